//! The joint servos of the simulated HOAP-1: a position servo on every joint,
//! modelled as rapier's force-based position motor (torque = stiffness x angle
//! error + damping x speed error, saturated at the servo torque), fed by a
//! command that is slew-limited to the servo's top speed.
//!
//! The numbers are model parameters, not HOAP-1 datasheet values:
//! - `max_torque_nm` 9 N·m and `max_speed_rps` 5 rad/s are the servo limits
//!   the Webots HOAP-2 model uses on every joint (REFERENCE.md §1);
//! - `stiffness` 500 N·m/rad, in the range REFERENCE.md §4 found to stand and
//!   kick in rapier3d 0.36 with force-based motors (300–1000). At 500 a joint
//!   deflects 1 mrad per 0.5 N·m of load.
//! - `damping` 40 N·m·s/rad. Measured here (zero pose standing 5 s, 4 solver
//!   iterations): with damping 5 and 10 (stiffness / 100 and / 50) the standing
//!   robot rocks in a slow limit cycle (knees ±4 mrad, feet creeping mm; at 300
//!   it fell over backwards); 20 still creeps 0.07 mm/s; 40 settles within
//!   0.5 s to a still stance (feet 0.12 mm from where they were placed, then
//!   no creep). The command's velocity is fed forward, so the damping brakes
//!   only the speed error and does not slow the tracking of fast motions.

use serde::{Deserialize, Serialize};

/// Gains and limits shared by every joint servo.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ServoParams {
    /// Position gain [N·m/rad].
    pub stiffness: f64,
    /// Velocity gain [N·m·s/rad].
    pub damping: f64,
    /// Torque saturation [N·m].
    pub max_torque_nm: f64,
    /// Top speed of the commanded angle [rad/s].
    pub max_speed_rps: f64,
}

impl Default for ServoParams {
    fn default() -> Self {
        ServoParams {
            stiffness: 500.0,
            damping: 40.0,
            max_torque_nm: 9.0,
            max_speed_rps: 5.0,
        }
    }
}

/// The command actually sent to one servo in one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ServoCommand {
    /// Target angle [rad].
    pub position: f64,
    /// Target speed [rad/s] (feed-forward of the slew-limited command).
    pub velocity: f64,
}

impl ServoParams {
    /// Moves the previous command `previous` towards `target` by at most
    /// `max_speed_rps * dt`: the servo cannot follow a trajectory faster than its
    /// top speed.
    pub fn slew(&self, previous: f64, target: f64, dt: f64) -> ServoCommand {
        let max_step = self.max_speed_rps * dt;
        let step = (target - previous).clamp(-max_step, max_step);
        ServoCommand {
            position: previous + step,
            velocity: step / dt,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slew_limits_the_command_speed() {
        let servo = ServoParams::default();
        let c = servo.slew(0.0, 1.0, 0.002);
        assert!((c.position - 0.01).abs() < 1e-12);
        assert!((c.velocity - 5.0).abs() < 1e-9);
        let c = servo.slew(0.5, 0.501, 0.002);
        assert!((c.position - 0.501).abs() < 1e-12);
    }
}
