//! A sole's grip on the floor. Rapier combines two colliders' friction
//! coefficients by a rule (the average, by default), so a sole's coefficient
//! alone would also change its contacts with the ball and would reach the
//! floor only halved. Instead every collider keeps the nominal coefficient,
//! and the soles of a robot whose [`crate::RobotInstance::sole_friction`]
//! differs carry the ratio to the nominal in their user data; this hook
//! scales their contacts with the floor by it. The nominal robot's soles have
//! no hook at all, so their contacts are rapier's own.

use rapier3d::prelude::*;

/// The tag in the high half of a sole collider's user data.
const SOLE: u128 = 0x501e << 64;

/// A sole collider's user data: the tag and the ratio (as f64 bits).
pub(crate) fn sole_data(ratio: f64) -> u128 {
    SOLE | u128::from(ratio.to_bits())
}

/// The ratio a sole collider's user data holds, if it is a sole's.
fn ratio_of(data: u128) -> Option<f64> {
    (data >> 64 << 64 == SOLE).then(|| f64::from_bits(data as u64))
}

/// The hook that scales a sole's friction with the floor.
pub(crate) struct SoleGrip {
    pub floor: ColliderHandle,
}

impl PhysicsHooks for SoleGrip {
    fn modify_solver_contacts(&self, context: &mut ContactModificationContext) {
        let other = if context.collider1 == self.floor {
            context.collider2
        } else if context.collider2 == self.floor {
            context.collider1
        } else {
            return;
        };
        let Some(ratio) = context
            .colliders
            .get(other)
            .and_then(|c| ratio_of(c.user_data))
        else {
            return;
        };
        if let Some(manifold) = context.rigid_mut() {
            *manifold.friction = (f64::from(*manifold.friction) * ratio) as Real;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_soles_data_holds_its_ratio_and_others_hold_none() {
        assert_eq!(ratio_of(sole_data(0.75)), Some(0.75));
        assert_eq!(ratio_of(sole_data(0.0)), Some(0.0));
        assert_eq!(ratio_of(0), None);
        assert_eq!(ratio_of(12345), None);
    }
}
