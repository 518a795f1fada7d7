//! HOAP-1 as a rapier3d multibody in reduced coordinates: one rigid body per
//! link (mass, centre of mass and inertia from the model; box colliders), one
//! revolute multibody joint with a force-based position motor per joint, the
//! multibody's default damping removed (rapier gives every free DOF of a
//! multibody, the floating root too, 0.1 damping by default), placed at a given
//! waist pose and joint vector with its soles on the floor.
//!
//! Contacts inside the robot: the left leg's links touch the right leg's (so
//! crossing feet are caught); links joined by a joint never touch; the upper
//! body touches only the environment.

use nalgebra::{Isometry3, Matrix3, Point3, Translation3, Unit, Vector3};
use rapier3d::prelude::*;
use serde::{Deserialize, Serialize};

use super::convert::{iso_to_rapier, mat_to_rapier, vec_to_rapier};
use super::instance::{NOMINAL_SOLE_FRICTION, RobotInstance};
use super::scene::{MassMatrix, groups};
use super::servo::{ServoCommand, ServoControl, ServoParams};

/// Which collision family a link belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum LinkGroup {
    LeftLeg,
    RightLeg,
    UpperBody,
}

/// A link box collider: pose in the link frame and half extents [m].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BodyBox {
    pub origin: Isometry3<f64>,
    pub half_extents: Vector3<f64>,
}

/// One link as the simulation needs it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BodyLink {
    pub name: String,
    pub mass: f64,
    /// Centre of mass in the link frame [m].
    pub com: Vector3<f64>,
    /// Inertia about the centre of mass, link frame axes [kg m^2].
    pub inertia: Matrix3<f64>,
    pub boxes: Vec<BodyBox>,
    pub group: LinkGroup,
}

/// One revolute joint as the simulation needs it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BodyJoint {
    pub name: String,
    pub parent: usize,
    pub child: usize,
    /// Pose of the joint frame (the child frame at angle 0) in the parent frame.
    pub origin: Isometry3<f64>,
    /// Rotation axis in the joint frame.
    pub axis: Unit<Vector3<f64>>,
    pub lower: f64,
    pub upper: f64,
}

/// The robot as the simulation builds it. Joints are in the model's joint
/// order (the order of a trajectory's joint vector), each joint's parent comes
/// before it in the tree.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BodyModel {
    pub links: Vec<BodyLink>,
    pub joints: Vec<BodyJoint>,
    /// The floating root link (the waist).
    pub root: usize,
    /// The link whose speed and tilt are measured (HOAP-1's waist carries the chest).
    pub chest: usize,
    /// Left and right foot links: their boxes are the soles.
    pub feet: [usize; 2],
}

/// The smallest mass and principal inertia a link gets, so that massless
/// (virtual) links keep the multibody's mass matrix invertible.
const MIN_LINK_MASS: f64 = 1e-3;
const MIN_LINK_INERTIA: f64 = 1e-7;

/// Why a model cannot be simulated.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum BodyError {
    #[error("the model has no root link (every link has a parent joint)")]
    NoRoot,
    #[error("joint {0} refers to a link that does not exist")]
    BadLink(String),
    #[error("joint {0} comes before its parent link's joint: joints must be in tree order")]
    NotTreeOrder(String),
    #[error("could not find the {0} foot (a leaf link of a leg below the waist)")]
    NoFoot(&'static str),
    #[error("the initial joint vector has {got} entries, the robot {expected} joints")]
    JointCount { expected: usize, got: usize },
    #[error("link {0}: {1}")]
    BadLinkData(String, String),
    #[error("robot instance: {0}")]
    Instance(String),
    #[error("the scene has {got} robots: one world holds 1 to {max}")]
    RobotCount { got: usize, max: usize },
    #[error("the scene has {robots} robots but {motions} motions were given")]
    MotionCount { robots: usize, motions: usize },
}

impl BodyModel {
    /// World poses of every link for a root pose and joint vector (forward kinematics).
    pub fn link_poses(&self, root: &Isometry3<f64>, q: &[f64]) -> Vec<Isometry3<f64>> {
        let mut poses = vec![Isometry3::identity(); self.links.len()];
        poses[self.root] = *root;
        for (j, joint) in self.joints.iter().enumerate() {
            let rot = nalgebra::UnitQuaternion::from_axis_angle(&joint.axis, q[j]);
            poses[joint.child] = poses[joint.parent] * joint.origin * rot;
        }
        poses
    }

    /// World corners of every box of a link at `pose`.
    pub fn box_corners(&self, link: usize, pose: &Isometry3<f64>) -> Vec<Point3<f64>> {
        let mut out = Vec::new();
        for b in &self.links[link].boxes {
            let h = b.half_extents;
            for sx in [-1.0, 1.0] {
                for sy in [-1.0, 1.0] {
                    for sz in [-1.0, 1.0] {
                        let local = Point3::new(sx * h.x, sy * h.y, sz * h.z);
                        out.push(pose * (b.origin * local));
                    }
                }
            }
        }
        out
    }

    /// The toe of a foot in its link's frame: the middle of the front bottom
    /// edge of the foot's boxes (the point that meets the kick's ball).
    pub fn toe(&self, side: hoap_models::Side) -> Point3<f64> {
        let foot = self.feet[side.index()];
        let corners = self.box_corners(foot, &Isometry3::identity());
        let x = corners
            .iter()
            .map(|p| p.x)
            .fold(f64::NEG_INFINITY, f64::max);
        let z = corners.iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
        let y = corners.iter().map(|p| p.y).sum::<f64>() / corners.len().max(1) as f64;
        Point3::new(x, y, z)
    }

    /// Lowest point of the soles for a root pose and joint vector [m].
    pub fn lowest_sole_z(&self, root: &Isometry3<f64>, q: &[f64]) -> f64 {
        let poses = self.link_poses(root, q);
        self.feet
            .iter()
            .flat_map(|&f| self.box_corners(f, &poses[f]))
            .map(|p| p.z)
            .fold(f64::INFINITY, f64::min)
    }

    /// Total mass [kg].
    pub fn total_mass(&self) -> f64 {
        self.links.iter().map(|l| l.mass.max(MIN_LINK_MASS)).sum()
    }

    /// Checks the tree order and the link data.
    pub fn validate(&self) -> Result<(), BodyError> {
        let n = self.links.len();
        let mut reached = vec![false; n];
        reached[self.root] = true;
        for j in &self.joints {
            if j.parent >= n || j.child >= n {
                return Err(BodyError::BadLink(j.name.clone()));
            }
            if !reached[j.parent] {
                return Err(BodyError::NotTreeOrder(j.name.clone()));
            }
            reached[j.child] = true;
        }
        for l in &self.links {
            if !(l.mass.is_finite() && l.mass >= 0.0) {
                return Err(BodyError::BadLinkData(
                    l.name.clone(),
                    format!("mass {}", l.mass),
                ));
            }
            if l.inertia.iter().any(|v| !v.is_finite()) || l.com.iter().any(|v| !v.is_finite()) {
                return Err(BodyError::BadLinkData(
                    l.name.clone(),
                    "non-finite inertia or com".into(),
                ));
            }
        }
        Ok(())
    }
}

/// The robot inside a rapier world.
#[derive(Clone, Debug)]
pub struct SimRobot {
    /// Rigid body of every link, in the plan's link order.
    pub bodies: Vec<RigidBodyHandle>,
    /// Colliders of every link.
    pub colliders: Vec<Vec<ColliderHandle>>,
    /// Multibody joint of every joint, in the plan's joint order.
    pub joints: Vec<MultibodyJointHandle>,
    /// Link id of every joint's child inside the multibody.
    pub link_ids: Vec<usize>,
    /// Mass of every link as simulated [kg].
    pub masses: Vec<f64>,
    /// Centre of mass of every link in its frame [m].
    pub coms: Vec<Vector3<f64>>,
    /// The servo settings of every joint.
    pub servo: ServoParams,
    /// Every joint's zero offset ([`RobotInstance::zero_offsets_rad`]) [rad].
    pub zero_offsets: Vec<f64>,
    /// The angle last commanded to every joint [rad].
    pub command: Vec<f64>,
    /// Every joint's backlash ([`RobotInstance::backlash_rad`]) [rad].
    pub backlash: Vec<f64>,
    /// Where every joint's gear output stands within its backlash: the
    /// command after the play (the servo's target) [rad].
    pub played: Vec<f64>,
}

/// The collision groups of a link of family `group` on robot `index` of its
/// world: within a robot, the left leg touches the right and the upper body
/// neither; every link touches the environment and every link of the other
/// robots.
fn link_filter(group: LinkGroup, index: usize) -> (Group, Group) {
    let own = groups::robot(index);
    let others = groups::ROBOTS.difference(own);
    let (family, filter) = match group {
        LinkGroup::LeftLeg => (
            groups::LEFT_LEG,
            groups::ENVIRONMENT.union(groups::RIGHT_LEG),
        ),
        LinkGroup::RightLeg => (
            groups::RIGHT_LEG,
            groups::ENVIRONMENT.union(groups::LEFT_LEG),
        ),
        LinkGroup::UpperBody => (groups::UPPER_BODY, groups::ENVIRONMENT),
    };
    (family.union(own), filter.union(others))
}

impl SimRobot {
    /// Builds robot `index` of its world from `instance`, with its root at
    /// `root` (in the robot's frame, carried into the world by its
    /// placement) and its servos reading `q`, lifted or lowered along z so
    /// that its lowest sole point touches z = 0; its multibody builds its
    /// mass matrix as `mass_matrix` says.
    pub fn insert(
        world: &mut PhysicsWorld,
        instance: &RobotInstance,
        index: usize,
        mass_matrix: MassMatrix,
        root: &Isometry3<f64>,
        q: &[f64],
    ) -> Result<SimRobot, BodyError> {
        instance.validate()?;
        let plan = &instance.body;
        if q.len() != plan.joints.len() {
            return Err(BodyError::JointCount {
                expected: plan.joints.len(),
                got: q.len(),
            });
        }
        let offsets = &instance.zero_offsets_rad;
        let q: Vec<f64> = q.iter().zip(offsets).map(|(q, o)| q + o).collect();
        let q = &q[..];
        let root = instance.placement.place(root);
        let lift = -plan.lowest_sole_z(&root, q);
        let root = Translation3::new(0.0, 0.0, lift) * root;
        let poses = plan.link_poses(&root, q);

        let mut bodies = Vec::with_capacity(plan.links.len());
        let mut colliders = Vec::with_capacity(plan.links.len());
        let mut masses = Vec::with_capacity(plan.links.len());
        for (link, pose) in plan.links.iter().zip(&poses) {
            let mass = link.mass.max(MIN_LINK_MASS);
            let mut inertia = link.inertia;
            for i in 0..3 {
                inertia[(i, i)] = inertia[(i, i)].max(MIN_LINK_INERTIA);
            }
            let mprops = MassProperties::with_inertia_matrix(
                vec_to_rapier(&link.com),
                mass as Real,
                mat_to_rapier(&inertia),
            );
            let body = RigidBodyBuilder::dynamic()
                .pose(iso_to_rapier(pose))
                .additional_mass_properties(mprops)
                .can_sleep(false)
                .build();
            let handle = world.insert_body(body);
            let (membership, filter) = link_filter(link.group, index);
            // Every collider has the nominal friction; a sole that differs
            // scales its contacts with the floor (`SoleGrip`), and only those.
            let grip = plan.feet.contains(&bodies.len())
                && instance.sole_friction != NOMINAL_SOLE_FRICTION;
            let mut handles = Vec::new();
            for b in &link.boxes {
                let h = b.half_extents;
                let collider = ColliderBuilder::cuboid(h.x as Real, h.y as Real, h.z as Real)
                    .position(iso_to_rapier(&b.origin))
                    .density(0.0)
                    .friction(NOMINAL_SOLE_FRICTION as Real)
                    .collision_groups(InteractionGroups::new(
                        membership,
                        filter,
                        InteractionTestMode::And,
                    ));
                let collider = if grip {
                    collider
                        .active_hooks(ActiveHooks::MODIFY_SOLVER_CONTACTS)
                        .user_data(crate::grip::sole_data(
                            instance.sole_friction / NOMINAL_SOLE_FRICTION,
                        ))
                } else {
                    collider
                }
                .build();
                handles.push(world.insert_collider(collider, Some(handle)));
            }
            bodies.push(handle);
            colliders.push(handles);
            masses.push(mass);
        }

        let mut joints = Vec::with_capacity(plan.joints.len());
        for (j, joint) in plan.joints.iter().enumerate() {
            let axis = vec_to_rapier(&joint.axis.into_inner());
            let ra = GenericJoint::complete_ang_frame(axis);
            let origin = iso_to_rapier(&joint.origin);
            let frame1 = Pose::from_parts(origin.translation, origin.rotation * ra);
            let frame2 = Pose::from_parts(Vector::ZERO, ra);
            let data = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
                .local_frame1(frame1)
                .local_frame2(frame2)
                .limits(JointAxis::AngX, [joint.lower as Real, joint.upper as Real])
                .motor_model(JointAxis::AngX, MotorModel::ForceBased)
                .set_motor(
                    JointAxis::AngX,
                    q[j] as Real,
                    0.0,
                    instance.servo.stiffness as Real,
                    instance.servo.damping as Real,
                )
                .motor_max_force(JointAxis::AngX, instance.servo.max_torque_nm as Real)
                .contacts_enabled(false)
                .build();
            let handle = world
                .multibody_joints
                .insert(bodies[joint.parent], bodies[joint.child], data, true)
                .ok_or_else(|| BodyError::NotTreeOrder(joint.name.clone()))?;
            joints.push(handle);
        }

        // Zero the default damping, set the joint angles and the root pose.
        let mut link_ids = Vec::with_capacity(joints.len());
        if let Some(&first) = joints.first() {
            let (mb, _) = world
                .multibody_joints
                .get_mut(first)
                .expect("just inserted");
            mb.damping_mut().fill(0.0);
            mb.set_mass_matrix_mode(mass_matrix.rapier_mode());
            let mut disp: Vec<Real> = vec![0.0; mb.ndofs()];
            for j in 0..joints.len() {
                let link_id = world_link_id(mb, bodies[plan.joints[j].child]);
                let assembly = mb.link(link_id).expect("link").assembly_id();
                disp[assembly] = q[j] as Real;
                link_ids.push(link_id);
            }
            mb.apply_displacements(&disp);
            mb.forward_kinematics(&world.bodies, true);
            mb.update_rigid_bodies(&mut world.bodies, true);
        }
        Ok(SimRobot {
            bodies,
            colliders,
            joints,
            link_ids,
            masses,
            coms: plan.links.iter().map(|l| l.com).collect(),
            servo: instance.servo,
            zero_offsets: offsets.clone(),
            command: q.iter().zip(offsets).map(|(q, o)| q - o).collect(),
            backlash: instance.backlash_rad.clone(),
            played: q.iter().zip(offsets).map(|(q, o)| q - o).collect(),
        })
    }

    /// The command of joint `j` through its backlash, modelled as a play
    /// operator (a dead band of the backlash's width that the motor must
    /// cross before the output moves): the output follows the motor once
    /// the motor has taken up the slack, and holds while the motor turns
    /// within it. No backlash leaves the command as it is.
    fn through_backlash(&mut self, j: usize, cmd: ServoCommand) -> ServoCommand {
        let b = self.backlash.get(j).copied().unwrap_or(0.0);
        if b <= 0.0 {
            return cmd;
        }
        let half = 0.5 * b;
        let held = self.played[j];
        let position = if cmd.position > held + half {
            cmd.position - half
        } else if cmd.position < held - half {
            cmd.position + half
        } else {
            held
        };
        self.played[j] = position;
        ServoCommand {
            position,
            velocity: if position == held { 0.0 } else { cmd.velocity },
        }
    }

    /// Sends the next trajectory angles to the servos (slew-limited to the
    /// servo's top speed).
    pub fn command(&mut self, world: &mut PhysicsWorld, targets: &[f64], dt: f64) {
        let Some(&first) = self.joints.first() else {
            return;
        };
        let (mb, _) = world
            .multibody_joints
            .get_mut(first)
            .expect("robot multibody");
        for (j, &target) in targets.iter().enumerate().take(self.joints.len()) {
            let cmd = self.servo.slew(self.command[j], target, dt);
            self.command[j] = cmd.position;
            let cmd = self.through_backlash(j, cmd);
            if let Some(link) = mb.link_mut(self.link_ids[j]) {
                let offset = self.zero_offsets[j];
                let (position, velocity, stiffness) = match self.servo.control {
                    ServoControl::Position => {
                        (cmd.position + offset, cmd.velocity, self.servo.stiffness)
                    }
                    ServoControl::SpeedLimited => {
                        let angle = f64::from(link.joint().coords()[3]) - offset;
                        (0.0, self.servo.speed_target(&cmd, angle), 0.0)
                    }
                };
                link.joint.data.set_motor(
                    JointAxis::AngX,
                    position as Real,
                    velocity as Real,
                    stiffness as Real,
                    self.servo.damping as Real,
                );
            }
        }
    }

    /// The joint angles as the servos read them (the true angle less the
    /// zero offset) [rad], in joint order.
    pub fn joint_angles(&self, world: &PhysicsWorld) -> Vec<f64> {
        let Some(&first) = self.joints.first() else {
            return Vec::new();
        };
        let (mb, _) = world.multibody_joints.get(first).expect("robot multibody");
        self.link_ids
            .iter()
            .zip(&self.zero_offsets)
            .map(|(&id, o)| {
                mb.link(id)
                    .map_or(f64::NAN, |l| f64::from(l.joint().coords()[3]) - o)
            })
            .collect()
    }

    /// World pose of a link.
    pub fn link_pose(&self, world: &PhysicsWorld, link: usize) -> Isometry3<f64> {
        super::convert::iso_from_rapier(world.bodies[self.bodies[link]].position())
    }

    /// World centre of mass of a link.
    pub fn link_com(&self, world: &PhysicsWorld, link: usize) -> Point3<f64> {
        self.link_pose(world, link) * Point3::from(self.coms[link])
    }

    /// World centre of mass of the whole robot.
    pub fn com(&self, world: &PhysicsWorld) -> Point3<f64> {
        let mut sum = Vector3::zeros();
        let mut mass = 0.0;
        for (i, m) in self.masses.iter().enumerate() {
            sum += self.link_com(world, i).coords * *m;
            mass += m;
        }
        Point3::from(sum / mass)
    }
}

fn world_link_id(mb: &Multibody, body: RigidBodyHandle) -> usize {
    mb.links()
        .find(|l| l.rigid_body_handle() == body)
        .map(|l| l.link_id())
        .expect("every robot body is a multibody link")
}

impl BodyModel {
    /// The simulation's view of a model: links with their boxes and collision
    /// families (leg links by side, everything else upper body), the root
    /// (waist) as the chest link, and the two foot links.
    pub fn from_robot(robot: &hoap_models::Robot) -> BodyModel {
        use hoap_models::Side;
        let mut groups = vec![LinkGroup::UpperBody; robot.links.len()];
        for side in Side::BOTH {
            let group = match side {
                Side::Left => LinkGroup::LeftLeg,
                Side::Right => LinkGroup::RightLeg,
            };
            for j in side.leg_joints() {
                groups[robot.joints[j].child_link] = group;
            }
        }
        let links = robot
            .links
            .iter()
            .zip(&groups)
            .map(|(l, &group)| BodyLink {
                name: l.name.clone(),
                mass: l.mass,
                com: l.com,
                inertia: l.inertia,
                boxes: l
                    .collision
                    .iter()
                    .map(|b| BodyBox {
                        origin: b.origin,
                        half_extents: b.half_extents,
                    })
                    .collect(),
                group,
            })
            .collect();
        let joints = robot
            .joints
            .iter()
            .map(|j| BodyJoint {
                name: j.name.clone(),
                parent: j.parent_link,
                child: j.child_link,
                origin: j.origin,
                axis: j.axis,
                lower: j.lower,
                upper: j.upper,
            })
            .collect();
        BodyModel {
            links,
            joints,
            root: robot.root_link(),
            chest: robot.root_link(),
            feet: Side::BOTH.map(|side| robot.foot_link(side)),
        }
    }
}
