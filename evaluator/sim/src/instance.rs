//! One robot of a scene, as a value: its body (links with their masses,
//! centres of mass and inertias, joints with their limits), its servos, the
//! zero offset of every joint, the friction of its soles, and where it stands.
//!
//! [`RobotInstance::hoap1`] is the nominal HOAP-1 of the built-in URDF. A task
//! builds the robots of its scene from it and owns them (they travel inside
//! the task to every evaluator), so two robots of one world, or of two tasks,
//! may differ; no process-wide robot exists.

use nalgebra::{Isometry3, Vector3};
use serde::{Deserialize, Serialize};

use crate::robot::{BodyError, BodyModel};
use crate::servo::ServoParams;

/// Longest control latency a robot may have [steps] (0.2 s at 2 ms).
pub const MAX_LATENCY_STEPS: usize = 100;

/// Largest backlash of a joint [rad] (about 6°).
pub const MAX_BACKLASH_RAD: f64 = 0.1;

/// Sole friction coefficient of the nominal HOAP-1 (rubber pads), and the
/// friction of every other link's colliders.
pub const NOMINAL_SOLE_FRICTION: f64 = 1.0;

/// Where a robot stands on the floor: the origin of its motion's frame in the
/// world, and its heading (rotation about the vertical) [m, m, rad].
///
/// A motion is planned in the robot's own frame (x forward, y left); the
/// placement carries its start pose into the world.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Placement {
    pub x_m: f64,
    pub y_m: f64,
    pub heading_rad: f64,
}

impl Placement {
    /// At (`x_m`, `y_m`), facing `heading_rad` from the world's x axis.
    pub fn new(x_m: f64, y_m: f64, heading_rad: f64) -> Placement {
        Placement {
            x_m,
            y_m,
            heading_rad,
        }
    }

    /// The placement as a rigid transform of the robot's frame into the world.
    pub fn isometry(&self) -> Isometry3<f64> {
        Isometry3::new(
            Vector3::new(self.x_m, self.y_m, 0.0),
            Vector3::new(0.0, 0.0, self.heading_rad),
        )
    }

    /// `pose` (in the robot's frame) in the world. The origin placement
    /// leaves it bit for bit as it is.
    pub fn place(&self, pose: &Isometry3<f64>) -> Isometry3<f64> {
        if *self == Placement::default() {
            *pose
        } else {
            self.isometry() * pose
        }
    }
}

/// A push on a robot's chest link: a constant force at its centre of mass
/// for a while (world frame).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Push {
    /// When it starts [s].
    pub at_s: f64,
    /// How long it lasts [s].
    pub duration_s: f64,
    /// The force [N].
    pub force_n: [f64; 3],
}

impl Push {
    /// Whether the push acts during the step that starts at `time_s`.
    pub fn acts_at(&self, time_s: f64) -> bool {
        time_s >= self.at_s && time_s < self.at_s + self.duration_s
    }
}

/// One robot of a scene with its own physical parameters.
///
/// ```
/// use hoap_sim::{Placement, RobotInstance};
/// let nominal = RobotInstance::hoap1();
/// assert_eq!(nominal.zero_offsets_rad, vec![0.0; nominal.body.joints.len()]);
/// let heavy = RobotInstance::hoap1().with_mass_scale(1.1);
/// let ratio = heavy.body.total_mass() / nominal.body.total_mass();
/// assert!((ratio - 1.1).abs() < 1e-3);
/// let placed = RobotInstance::hoap1().placed(Placement::new(0.0, 0.5, 0.0));
/// assert_eq!(placed.placement.y_m, 0.5);
/// assert!(placed.validate().is_ok());
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RobotInstance {
    /// Links (mass, centre of mass, inertia, collision boxes) and joints
    /// (origin, axis, limits); from the URDF's nominal values.
    pub body: BodyModel,
    /// The servos of every joint (gains, torque and speed limits).
    pub servo: ServoParams,
    /// For every joint, in joint order, its true angle when its servo reads 0
    /// [rad]: the servo drives the joint to `command + offset` and reports the
    /// angle less the offset. Nominal: 0.
    pub zero_offsets_rad: Vec<f64>,
    /// For every joint, in joint order, the backlash of its gear train [rad]:
    /// the motor turns this far before a reversal reaches the joint (a play
    /// operator on the servo's target). Nominal: 0.
    pub backlash_rad: Vec<f64>,
    /// Friction coefficient of the soles on the floor, relative to
    /// [`NOMINAL_SOLE_FRICTION`]: a sole's contacts with the floor have the
    /// nominal pair's coefficient times `sole_friction / NOMINAL_SOLE_FRICTION`
    /// (0: frictionless); its contacts with anything else are the nominal
    /// foot's. Nominal: [`NOMINAL_SOLE_FRICTION`].
    pub sole_friction: f64,
    /// Where it stands. Nominal: the world's origin, facing +x.
    pub placement: Placement,
    /// Control latency: the servos receive each step's command this many
    /// steps late (holding the start pose meanwhile). Nominal: 0.
    pub latency_steps: usize,
    /// Pushes on the chest. Nominal: none.
    pub pushes: Vec<Push>,
}

impl RobotInstance {
    /// The nominal HOAP-1 of the built-in URDF: its links and joints, the
    /// default servos ([`ServoParams::default`]), no zero offsets, rubber
    /// soles, at the origin.
    pub fn hoap1() -> RobotInstance {
        RobotInstance::nominal(hoap_models::Robot::hoap1_ref())
    }

    /// The nominal instance of `robot`, with the defaults of [`Self::hoap1`].
    pub fn nominal(robot: &hoap_models::Robot) -> RobotInstance {
        let body = BodyModel::from_robot(robot);
        let joints = body.joints.len();
        RobotInstance {
            body,
            servo: ServoParams::default(),
            zero_offsets_rad: vec![0.0; joints],
            backlash_rad: vec![0.0; joints],
            sole_friction: NOMINAL_SOLE_FRICTION,
            placement: Placement::default(),
            latency_steps: 0,
            pushes: Vec::new(),
        }
    }

    /// The robot with other servos.
    pub fn with_servo(self, servo: ServoParams) -> RobotInstance {
        RobotInstance { servo, ..self }
    }

    /// The robot standing at `placement`.
    pub fn placed(self, placement: Placement) -> RobotInstance {
        RobotInstance { placement, ..self }
    }

    /// The robot with every link's mass and inertia multiplied by `factor`
    /// (the same shapes, of a denser material).
    pub fn with_mass_scale(mut self, factor: f64) -> RobotInstance {
        for link in &mut self.body.links {
            link.mass *= factor;
            link.inertia *= factor;
        }
        self
    }

    /// Checks the body (tree order, finite link data) and the instance's own
    /// parameters.
    pub fn validate(&self) -> Result<(), BodyError> {
        self.body.validate()?;
        let joints = self.body.joints.len();
        if self.zero_offsets_rad.len() != joints {
            return Err(BodyError::Instance(format!(
                "{} zero offsets for {joints} joints",
                self.zero_offsets_rad.len()
            )));
        }
        if self.zero_offsets_rad.iter().any(|o| !o.is_finite()) {
            return Err(BodyError::Instance("a zero offset is not finite".into()));
        }
        if self.backlash_rad.len() != joints {
            return Err(BodyError::Instance(format!(
                "{} backlash values for {joints} joints",
                self.backlash_rad.len()
            )));
        }
        if self
            .backlash_rad
            .iter()
            .any(|b| !(b.is_finite() && (0.0..=MAX_BACKLASH_RAD).contains(b)))
        {
            return Err(BodyError::Instance(format!(
                "a backlash is not a number in [0, {MAX_BACKLASH_RAD}] rad"
            )));
        }
        if !(self.sole_friction.is_finite() && self.sole_friction >= 0.0) {
            return Err(BodyError::Instance(format!(
                "sole friction {} is not a finite number >= 0",
                self.sole_friction
            )));
        }
        let p = self.placement;
        if ![p.x_m, p.y_m, p.heading_rad].iter().all(|v| v.is_finite()) {
            return Err(BodyError::Instance("the placement is not finite".into()));
        }
        if self.latency_steps > MAX_LATENCY_STEPS {
            return Err(BodyError::Instance(format!(
                "latency of {} steps, more than {MAX_LATENCY_STEPS}",
                self.latency_steps
            )));
        }
        for push in &self.pushes {
            let finite = [push.at_s, push.duration_s]
                .iter()
                .chain(&push.force_n)
                .all(|v| v.is_finite());
            if !finite || push.duration_s < 0.0 {
                return Err(BodyError::Instance(format!(
                    "a push is not finite and forward: {push:?}"
                )));
            }
        }
        Ok(())
    }
}
