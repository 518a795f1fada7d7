//! Stepping the simulated robot through a joint trajectory: one rapier world
//! (robot, floor and the scene's props), servo commands every step, sensors and
//! the fall detector after every step, early stop on a fall, and a summary of
//! the run. Also the ball-alone world that rolls a kicked ball to rest.

use nalgebra::{Isometry3, Point3, Vector3};
use rapier3d::prelude::*;
use serde::{Deserialize, Serialize};

use super::convert::{point_from_rapier, vec_from_rapier};
use super::fall::{FallCause, FallDetector, FallParams};
use super::instance::RobotInstance;
use super::robot::{BodyError, BodyModel, SimRobot};
use super::scene::{self, BallParams, Props, SceneParams, StepParams};
use super::sensors::{self, Reading};
use super::servo::ServoParams;
use hoap_evaluation::ErrorKind;
use hoap_models::Side;

/// Speeds and distances past which the state is declared exploded.
const EXPLODED_SPEED_MPS: f64 = 100.0;
const EXPLODED_DISTANCE_M: f64 = 100.0;

/// Everything that defines a simulation apart from the motions: the scene a
/// task builds and owns (its world, its props and its robots), the fall
/// detector, and how a run ends.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SimSettings {
    pub scene: SceneParams,
    /// The robots of the world, 1 to [`crate::MAX_ROBOTS`], each with its own
    /// parameters and place. The props (ball, box) are placed for robot 0.
    pub robots: Vec<RobotInstance>,
    pub fall: FallParams,
    /// Stop once every robot has fallen (on by default: a fall is final).
    pub stop_on_fall: bool,
    /// Time the last frame is held after the trajectory ends [s].
    pub hold_s: f64,
}

impl SimSettings {
    /// `scene` with one nominal HOAP-1 ([`RobotInstance::hoap1`]) at the
    /// origin, the default fall detector, stopping at the fall and holding
    /// the last frame 0.5 s.
    pub fn new(scene: SceneParams) -> Self {
        SimSettings {
            scene,
            robots: vec![RobotInstance::hoap1()],
            fall: FallParams::default(),
            stop_on_fall: true,
            hold_s: 0.5,
        }
    }

    /// The settings with every robot's servos set to `servo`.
    pub fn with_servo(mut self, servo: ServoParams) -> Self {
        for r in &mut self.robots {
            r.servo = servo;
        }
        self
    }

    /// Robot 0, the one the props are placed for.
    pub fn robot(&self) -> &RobotInstance {
        &self.robots[0]
    }
}

/// One row of a recorded run.
#[derive(Clone, Debug, PartialEq)]
pub struct TraceRow {
    pub reading: Reading,
    /// Measured joint angles [rad], joint order.
    pub q: Vec<f64>,
    /// World pose of the root (waist) link at the end of the step.
    pub root: Isometry3<f64>,
}

/// One robot inside a live simulation.
pub struct SceneRobot {
    /// Its body, as built.
    pub plan: BodyModel,
    pub robot: SimRobot,
    pub fall: FallDetector,
    /// The last step's reading.
    pub reading: Reading,
    /// Commands on their way to the servos (the robot's control latency).
    in_flight: std::collections::VecDeque<Vec<f64>>,
    latency_steps: usize,
    pushes: Vec<crate::instance::Push>,
    foot_colliders: Vec<ColliderHandle>,
    other_colliders: Vec<ColliderHandle>,
    prev_chest: Point3<f64>,
    contacts: Vec<(Point3<f64>, f64)>,
}

/// Where a robot starts: its root (waist) pose in its own frame and its joint
/// angles, as its servos read them.
#[derive(Clone, Copy, Debug)]
pub struct Start<'a> {
    pub root: &'a Isometry3<f64>,
    pub q: &'a [f64],
}

/// A live simulation.
pub struct Simulation {
    pub world: PhysicsWorld,
    /// The robots, in the order of [`SimSettings::robots`].
    pub robots: Vec<SceneRobot>,
    pub floor: ColliderHandle,
    pub ball: Option<(RigidBodyHandle, ColliderHandle)>,
    pub box_collider: Option<ColliderHandle>,
    /// On a tilted floor, the force that turns the ball's weight back to
    /// straight down: the tilt perturbs the robots, and the ball rolls as on
    /// the level (on a slope it could not lie still until the kick).
    ball_levelling: Option<Vector>,
    /// With several robots: the robot each robot collider belongs to.
    owners: std::collections::HashMap<ColliderHandle, usize>,
    pub settings: SimSettings,
    pub time_s: f64,
    pub steps: u64,
}

impl Simulation {
    /// Builds the world with every robot of `settings` at its start (lowered
    /// onto the floor), and the props placed for robot 0.
    pub fn new(settings: &SimSettings, starts: &[Start<'_>]) -> Result<Simulation, BodyError> {
        let n = settings.robots.len();
        if n == 0 || n > crate::MAX_ROBOTS {
            return Err(BodyError::RobotCount {
                got: n,
                max: crate::MAX_ROBOTS,
            });
        }
        if starts.len() != n {
            return Err(BodyError::MotionCount {
                robots: n,
                motions: starts.len(),
            });
        }
        let mut world = scene::new_world(&settings.scene.step, &settings.scene.floor);
        let floor = scene::insert_floor(&mut world, &settings.scene.floor);
        let mut robots = Vec::with_capacity(n);
        for (index, (instance, start)) in settings.robots.iter().zip(starts).enumerate() {
            let robot = SimRobot::insert(
                &mut world,
                instance,
                index,
                settings.scene.step.mass_matrix,
                start.root,
                start.q,
            )?;
            robots.push(SceneRobot::new(instance, robot, &world, settings.fall));
        }
        let mut ball = None;
        let mut box_collider = None;
        let first = &robots[0];
        match settings.scene.props {
            Props::None => {}
            Props::Ball(b) => {
                let centre = ball_start(&first.plan, &first.robot, &world, &b);
                ball = Some(scene::insert_ball(
                    &mut world,
                    &b,
                    centre,
                    Vector3::zeros(),
                    Vector3::zeros(),
                ));
            }
            Props::Box(b) => {
                let ankles_x = first
                    .plan
                    .feet
                    .iter()
                    .map(|&f| first.robot.link_pose(&world, f).translation.vector.x)
                    .fold(f64::INFINITY, f64::min);
                box_collider = Some(scene::insert_box(&mut world, &b, ankles_x));
            }
        }
        let tilt = &settings.scene.floor;
        let ball_levelling = match settings.scene.props {
            Props::Ball(b) if tilt.tilt_rad != [0.0, 0.0] => {
                let level = Vector3::new(0.0, 0.0, -scene::GRAVITY);
                Some(crate::convert::vec_to_rapier(
                    &((level - tilt.gravity()) * b.mass_kg),
                ))
            }
            _ => None,
        };
        let owners = if n > 1 {
            robots
                .iter()
                .enumerate()
                .flat_map(|(k, r)| r.robot.colliders.iter().flatten().map(move |&c| (c, k)))
                .collect()
        } else {
            std::collections::HashMap::new()
        };
        Ok(Simulation {
            world,
            robots,
            floor,
            ball,
            box_collider,
            ball_levelling,
            owners,
            settings: settings.clone(),
            time_s: 0.0,
            steps: 0,
        })
    }

    /// Commands `targets` (one joint vector per robot), steps the world once
    /// and reads every robot's sensors (into [`SceneRobot::reading`]). A
    /// non-finite target is an error before anything moves.
    pub fn step<T: AsRef<[f64]>>(&mut self, targets: &[T]) -> Result<(), ErrorKind> {
        if targets
            .iter()
            .any(|t| t.as_ref().iter().any(|t| !t.is_finite()))
        {
            return Err(ErrorKind::NonFinite);
        }
        let dt = self.settings.scene.step.dt;
        let time_s = self.time_s;
        for (r, t) in self.robots.iter_mut().zip(targets) {
            let t = t.as_ref();
            if r.latency_steps == 0 {
                r.robot.command(&mut self.world, t, dt);
            } else {
                r.in_flight.push_back(t.to_vec());
                let late = r
                    .in_flight
                    .pop_front()
                    .expect("latency_steps commands in flight");
                r.robot.command(&mut self.world, &late, dt);
            }
            if !r.pushes.is_empty() {
                let chest = &mut self.world.bodies[r.robot.bodies[r.plan.chest]];
                chest.reset_forces(false);
                for push in r.pushes.iter().filter(|p| p.acts_at(time_s)) {
                    let f = Vector3::from(push.force_n);
                    chest.add_force(crate::convert::vec_to_rapier(&f), true);
                }
            }
        }
        if let (Some((b, _)), Props::Ball(ball)) = (self.ball, self.settings.scene.props) {
            scene::apply_rolling_resistance(&mut self.world, b, &ball, dt);
            if let Some(f) = self.ball_levelling {
                self.world.bodies[b].add_force(f, true);
            }
        }
        self.world
            .step_with_events(&crate::grip::SoleGrip { floor: self.floor }, &());
        self.steps += 1;
        self.time_s = self.steps as f64 * dt;
        let ball = self.ball.map(|(b, _)| {
            let body = &self.world.bodies[b];
            (
                point_from_rapier(body.translation()),
                vec_from_rapier(body.linvel()),
            )
        });
        for (i, r) in self.robots.iter_mut().enumerate() {
            // The box presses on robot 0's waist.
            let box_collider = if i == 0 { self.box_collider } else { None };
            r.read(&self.world, self.floor, box_collider, self.time_s, dt);
            r.reading.ball = ball;
            check_state(&r.reading)?;
        }
        Ok(())
    }
}

impl Simulation {
    /// The pairs of robots (lower index first) whose colliders are in
    /// contact after the last step, each pair once, in order.
    pub fn robot_contacts(&self) -> Vec<(usize, usize)> {
        let mut pairs = Vec::new();
        if self.owners.is_empty() {
            return pairs;
        }
        for pair in self.world.contact_pairs() {
            let (Some(&a), Some(&b)) = (
                self.owners.get(&pair.collider1),
                self.owners.get(&pair.collider2),
            ) else {
                continue;
            };
            if a != b && pair.has_any_active_contact() {
                pairs.push((a.min(b), a.max(b)));
            }
        }
        pairs.sort_unstable();
        pairs.dedup();
        pairs
    }
}

impl SceneRobot {
    fn new(
        instance: &RobotInstance,
        robot: SimRobot,
        world: &PhysicsWorld,
        fall: FallParams,
    ) -> SceneRobot {
        let plan = &instance.body;
        let mut foot_colliders = Vec::new();
        let mut other_colliders = Vec::new();
        for (i, cs) in robot.colliders.iter().enumerate() {
            if plan.feet.contains(&i) {
                foot_colliders.extend(cs);
            } else {
                other_colliders.extend(cs);
            }
        }
        let prev_chest = robot.link_com(world, plan.chest);
        let in_flight =
            std::iter::repeat_n(robot.command.clone(), instance.latency_steps).collect();
        SceneRobot {
            in_flight,
            latency_steps: instance.latency_steps,
            pushes: instance.pushes.clone(),
            plan: plan.clone(),
            robot,
            fall: FallDetector::new(fall),
            reading: Reading::default(),
            foot_colliders,
            other_colliders,
            prev_chest,
            contacts: Vec::new(),
        }
    }

    fn read(
        &mut self,
        world: &PhysicsWorld,
        floor: ColliderHandle,
        box_collider: Option<ColliderHandle>,
        time_s: f64,
        dt: f64,
    ) {
        let chest_pose = self.robot.link_pose(world, self.plan.chest);
        let chest = chest_pose * Point3::from(self.robot.coms[self.plan.chest]);
        let chest_velocity = (chest - self.prev_chest) / dt;
        self.prev_chest = chest;
        let up = chest_pose.rotation * Vector3::z();
        let tilt_rad = up.z.clamp(-1.0, 1.0).acos();
        let waist_height_m = self
            .robot
            .link_pose(world, self.plan.root)
            .translation
            .vector
            .z;

        self.contacts.clear();
        sensors::floor_contacts(world, floor, &self.foot_colliders, &mut self.contacts);
        let cop = sensors::centre_of_pressure(&self.contacts);
        let zmp_margin_m = cop.and_then(|(zmp, _)| {
            let pts: Vec<_> = self.contacts.iter().map(|(p, _)| p.xy()).collect();
            sensors::polygon_margin(&sensors::convex_hull(&pts), &zmp)
        });
        let non_sole_floor_contact = sensors::touches_floor(world, floor, &self.other_colliders);
        let box_force_n = box_collider.map_or(0.0, |b| {
            self.contacts.clear();
            sensors::floor_contacts(
                world,
                b,
                &self.robot.colliders[self.plan.root],
                &mut self.contacts,
            );
            self.contacts.iter().map(|(_, f)| f).sum()
        });
        self.reading = Reading {
            time_s,
            chest_velocity,
            chest_position: chest,
            tilt_rad,
            waist_height_m,
            com: self.robot.com(world),
            zmp: cop.map(|c| c.0),
            foot_force_n: cop.map_or(0.0, |c| c.1),
            zmp_margin_m,
            non_sole_floor_contact,
            ball: None,
            box_force_n,
        };
    }
}

fn check_state(r: &Reading) -> Result<(), ErrorKind> {
    let values = [
        r.chest_position.x,
        r.chest_position.y,
        r.chest_position.z,
        r.chest_velocity.x,
        r.chest_velocity.y,
        r.chest_velocity.z,
        r.com.x,
        r.com.y,
        r.com.z,
        r.tilt_rad,
    ];
    if values.iter().any(|v| !v.is_finite()) {
        return Err(ErrorKind::NonFinite);
    }
    if let Some((p, v)) = r.ball {
        if p.iter().chain(v.iter()).any(|x| !x.is_finite()) {
            return Err(ErrorKind::NonFinite);
        }
        if v.norm() > EXPLODED_SPEED_MPS || p.coords.norm() > EXPLODED_DISTANCE_M {
            return Err(ErrorKind::Exploded);
        }
    }
    if r.chest_velocity.norm() > EXPLODED_SPEED_MPS
        || r.chest_position.coords.norm() > EXPLODED_DISTANCE_M
    {
        return Err(ErrorKind::Exploded);
    }
    Ok(())
}

/// Where the ball starts: on the floor, in front of the right foot's toe by
/// the scene's gap, level with the foot's centre line.
fn ball_start(
    plan: &BodyModel,
    robot: &SimRobot,
    world: &PhysicsWorld,
    ball: &BallParams,
) -> Point3<f64> {
    let right = plan.feet[Side::Right.index()];
    let corners = plan.box_corners(right, &robot.link_pose(world, right));
    let toe_x = corners
        .iter()
        .map(|p| p.x)
        .fold(f64::NEG_INFINITY, f64::max);
    let y = corners.iter().map(|p| p.y).sum::<f64>() / corners.len() as f64;
    Point3::new(toe_x + ball.toe_gap_m + ball.radius_m, y, ball.radius_m)
}

/// The summary of one run: the world's, and one [`RobotOutcome`] per robot.
#[derive(Clone, Debug, PartialEq)]
pub struct SimOutcome {
    /// The evaluation failed (non-finite or exploded state).
    pub error: Option<ErrorKind>,
    pub steps: u64,
    /// Ball start, and its state (position, velocity, angular velocity) at the end.
    pub ball: Option<BallEnd>,
    /// The first touch of the ball (kick scene) by robot 0, if the ball was touched.
    pub ball_contact: Option<BallContact>,
    /// The first step with the box pressing on robot 0's waist (sit scene):
    /// the moment the weight starts moving from the feet onto the box [s].
    pub box_first_contact_s: Option<f64>,
    /// Every robot's outcome, in the order of [`SimSettings::robots`].
    pub robots: Vec<RobotOutcome>,
}

impl SimOutcome {
    /// Robot 0's outcome (every world has one).
    pub fn first(&self) -> &RobotOutcome {
        &self.robots[0]
    }
}

/// What one robot of a run did.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotOutcome {
    /// First fall (time, cause), if any.
    pub fell: Option<(f64, FallCause)>,
    /// Largest chest-link speed [m/s].
    pub chest_vmax_mps: f64,
    /// Largest chest tilt [rad].
    pub max_tilt_rad: f64,
    /// Smallest ZMP margin inside the support polygon over steps with foot contact [m].
    pub min_zmp_margin_m: f64,
    /// Largest |measured - planned| joint angle over every step and joint
    /// [rad]: how far the motion executed left the motion planned.
    pub max_tracking_error_rad: f64,
    /// Pose of the root link at the end.
    pub final_root: Isometry3<f64>,
    /// How long the robot sat at the end (sit scene) [s]: the length of the
    /// last unbroken stretch of steps, ending with the run, in which it was
    /// [`seated`]. 0 if the last step was not.
    pub seated_s: f64,
    /// The first touch of another robot of the world, if any.
    pub touched: Option<RobotTouch>,
    /// Recorded steps, if asked for.
    pub trace: Vec<TraceRow>,
}

impl RobotOutcome {
    /// Before the first step.
    pub fn new() -> RobotOutcome {
        RobotOutcome {
            fell: None,
            chest_vmax_mps: 0.0,
            max_tilt_rad: 0.0,
            min_zmp_margin_m: f64::INFINITY,
            max_tracking_error_rad: 0.0,
            final_root: Isometry3::identity(),
            seated_s: 0.0,
            touched: None,
            trace: Vec::new(),
        }
    }
}

/// A robot's first contact with another robot of its world.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobotTouch {
    /// The end of the first step with a contact [s].
    pub at_s: f64,
    /// The other robot (its index in [`SimSettings::robots`]).
    pub other: usize,
}

impl Default for RobotOutcome {
    fn default() -> Self {
        RobotOutcome::new()
    }
}

/// When the ball was first set moving, and how fast the right toe was going.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BallContact {
    /// The step after which the ball first moved faster than
    /// [`BALL_MOVING_MPS`] (1-based: step k plays trajectory frame k).
    pub step: u64,
    /// Speed of the right toe ([`BodyModel::toe`]) over the step before
    /// (just before the impact) [m/s].
    pub toe_speed_mps: f64,
}

/// The ball counts as set moving above this speed [m/s].
pub const BALL_MOVING_MPS: f64 = 0.01;

/// Seated (sit scene): the box carries at least this share of the robot's
/// weight through the waist link...
pub const SEATED_MIN_WEIGHT_SHARE: f64 = 0.25;
/// ...the chest (waist) link leans less than this from vertical [rad]
/// (20°: upright, not lying back on the box)...
pub const SEATED_MAX_TILT_RAD: f64 = 0.35;
/// ...and its centre of mass moves slower than this [m/s] (still).
pub const SEATED_MAX_SPEED_MPS: f64 = 0.02;
/// The robot really sits when it was seated for this long at the end [s].
pub const SEATED_HOLD_S: f64 = 1.0;

/// Whether one step's reading is seated on the box: the box carries at
/// least [`SEATED_MIN_WEIGHT_SHARE`] of `weight_n` through the waist, the
/// chest leans less than [`SEATED_MAX_TILT_RAD`] and moves slower than
/// [`SEATED_MAX_SPEED_MPS`].
pub fn seated(r: &Reading, weight_n: f64) -> bool {
    r.box_force_n >= SEATED_MIN_WEIGHT_SHARE * weight_n
        && r.tilt_rad < SEATED_MAX_TILT_RAD
        && r.chest_velocity.norm() < SEATED_MAX_SPEED_MPS
}

/// The ball at the start and at the end of the robot's motion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BallEnd {
    pub start: Point3<f64>,
    pub position: Point3<f64>,
    pub linvel: Vector3<f64>,
    pub angvel: Vector3<f64>,
}

/// What the run loop tracks of one robot between steps.
struct Tracker {
    weight_n: f64,
    seated_steps: u64,
    next: usize,
}

/// Runs every robot's `frames` (one joint vector per step of `dt`, robot `k`
/// playing `frames[k]`), then holds each robot's last frame until the
/// longest has been played and `settings.hold_s` more. Stops once every
/// robot has fallen if `settings.stop_on_fall`.
pub fn run<F: AsRef<[f64]>>(sim: &mut Simulation, frames: &[&[F]], record: bool) -> SimOutcome {
    let ball_start = sim
        .ball
        .map(|(b, _)| point_from_rapier(sim.world.bodies[b].translation()));
    let mut out = SimOutcome {
        error: None,
        steps: 0,
        ball: None,
        ball_contact: None,
        box_first_contact_s: None,
        robots: vec![RobotOutcome::new(); sim.robots.len()],
    };
    let mut trackers: Vec<Tracker> = sim
        .robots
        .iter()
        .map(|r| Tracker {
            weight_n: r.robot.masses.iter().sum::<f64>() * scene::GRAVITY,
            seated_steps: 0,
            next: 0,
        })
        .collect();
    // Every robot's frame commanded last (held once its frames run out).
    let mut last: Vec<Vec<f64>> = sim.robots.iter().map(|r| r.robot.command.clone()).collect();
    let hold_steps = (sim.settings.hold_s / sim.settings.scene.step.dt).round() as usize;
    let longest = frames.iter().map(|f| f.len()).max().unwrap_or(0);
    let total = longest + hold_steps;
    let right_foot = sim.robots[0].plan.feet[Side::Right.index()];
    let toe = sim.robots[0].plan.toe(Side::Right);
    let toe_at = |sim: &Simulation| sim.robots[0].robot.link_pose(&sim.world, right_foot) * toe;
    let mut prev_toe = toe_at(sim);
    let mut toe_speed_mps = 0.0;
    let dt = sim.settings.scene.step.dt;
    for _ in 0..total {
        for ((t, f), last) in trackers.iter_mut().zip(frames).zip(&mut last) {
            if let Some(frame) = f.get(t.next) {
                last.clear();
                last.extend_from_slice(frame.as_ref());
                t.next += 1;
            }
        }
        if let Err(e) = sim.step(&last) {
            out.error = Some(e);
            break;
        }
        for (k, r) in sim.robots.iter_mut().enumerate() {
            let reading = r.reading;
            let o = &mut out.robots[k];
            let t = &mut trackers[k];
            // The first step's finite difference starts from rest.
            o.chest_vmax_mps = o.chest_vmax_mps.max(reading.chest_velocity.norm());
            o.max_tilt_rad = o.max_tilt_rad.max(reading.tilt_rad);
            if let Some(m) = reading.zmp_margin_m {
                o.min_zmp_margin_m = o.min_zmp_margin_m.min(m);
            }
            let q = r.robot.joint_angles(&sim.world);
            let error = q
                .iter()
                .zip(&last[k])
                .map(|(q, t)| (q - t).abs())
                .fold(0.0, f64::max);
            o.max_tracking_error_rad = o.max_tracking_error_rad.max(error);
            t.seated_steps = if seated(&reading, t.weight_n) {
                t.seated_steps + 1
            } else {
                0
            };
            if record {
                o.trace.push(TraceRow {
                    reading,
                    q,
                    root: r.robot.link_pose(&sim.world, r.plan.root),
                });
            }
            if let Some(f) = r.fall.check(&reading) {
                o.fell = Some(f);
            }
        }
        let first = sim.robots[0].reading;
        let toe_now = toe_at(sim);
        let moving = first.ball.is_some_and(|(_, v)| v.norm() > BALL_MOVING_MPS);
        if moving && out.ball_contact.is_none() {
            out.ball_contact = Some(BallContact {
                step: sim.steps,
                toe_speed_mps,
            });
        }
        toe_speed_mps = (toe_now - prev_toe).norm() / dt;
        prev_toe = toe_now;
        if first.box_force_n > 0.0 && out.box_first_contact_s.is_none() {
            out.box_first_contact_s = Some(first.time_s);
        }
        for (a, b) in sim.robot_contacts() {
            for (k, other) in [(a, b), (b, a)] {
                let o = &mut out.robots[k];
                if o.touched.is_none() {
                    o.touched = Some(RobotTouch {
                        at_s: sim.time_s,
                        other,
                    });
                }
            }
        }
        if sim.settings.stop_on_fall && out.robots.iter().all(|o| o.fell.is_some()) {
            break;
        }
    }
    out.steps = sim.steps;
    for ((o, t), r) in out.robots.iter_mut().zip(&trackers).zip(&sim.robots) {
        o.seated_s = t.seated_steps as f64 * dt;
        if !o.min_zmp_margin_m.is_finite() {
            o.min_zmp_margin_m = 0.0;
        }
        o.final_root = r.robot.link_pose(&sim.world, r.plan.root);
    }
    if let (Some(start), Some((b, _))) = (ball_start, sim.ball) {
        let body = &sim.world.bodies[b];
        out.ball = Some(BallEnd {
            start,
            position: point_from_rapier(body.translation()),
            linvel: vec_from_rapier(body.linvel()),
            angvel: vec_from_rapier(body.angvel()),
        });
    }
    out
}

/// Settings of the ball-alone world that rolls a ball to rest.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RollParams {
    /// Step length [s]: a ball alone on a plane needs no 2 ms steps.
    pub dt: f64,
    /// Longest time simulated [s].
    pub cap_s: f64,
    /// The ball is at rest below this speed [m/s]; with the exponential decay of
    /// angular damping the distance still to go is then 3.5 v / c (3 mm).
    pub rest_speed_mps: f64,
}

impl Default for RollParams {
    fn default() -> Self {
        RollParams {
            dt: 0.01,
            cap_s: 20.0,
            rest_speed_mps: 0.002,
        }
    }
}

/// Rapier turns a body by at most this angle per step (rapier3d 0.36,
/// `MAX_ROTATION` in `dynamics/solver/staged_island_solver/worker.rs`): it
/// clamps the angular velocity to (π/4) / dt.
const MAX_ROTATION_PER_STEP: f64 = std::f64::consts::FRAC_PI_4;

/// The step of the ball-alone world: `roll.dt`, or shorter when the ball
/// starts fast enough that rapier's rotation cap would brake it (a ball of
/// radius r cannot roll faster than (π/4)·r/dt: 1.7 m/s for a golf ball at
/// 10 ms), keeping its rolling rate under half the cap.
fn roll_dt(ball: &BallParams, roll: &RollParams, start: &BallEnd) -> f64 {
    let rate = (start.linvel.norm() / ball.radius_m).max(start.angvel.norm());
    if rate * roll.dt < 0.5 * MAX_ROTATION_PER_STEP {
        roll.dt
    } else {
        0.5 * MAX_ROTATION_PER_STEP / rate
    }
}

/// Where a ball comes to rest: simulated alone on the floor from its state
/// (position, velocity, angular velocity) until its speed drops below the rest
/// speed or the cap. Returns the rest position and the steps simulated.
pub fn roll_to_rest(
    floor: &scene::FloorParams,
    ball: &BallParams,
    roll: &RollParams,
    start: &BallEnd,
) -> Result<(Point3<f64>, u64), ErrorKind> {
    let dt = roll_dt(ball, roll, start);
    let step = StepParams {
        dt,
        ..StepParams::default()
    };
    let mut world = scene::new_world(&step, floor);
    scene::insert_floor(&mut world, floor);
    let (b, _) = scene::insert_ball(&mut world, ball, start.position, start.linvel, start.angvel);
    let max_steps = (roll.cap_s / dt).ceil() as u64;
    let mut steps = 0;
    // Let the ball settle a few steps before testing for rest (it may be in the air).
    while steps < max_steps {
        scene::apply_rolling_resistance(&mut world, b, ball, dt);
        world.step();
        steps += 1;
        let body = &world.bodies[b];
        let p = point_from_rapier(body.translation());
        let v = vec_from_rapier(body.linvel());
        if p.iter().chain(v.iter()).any(|x| !x.is_finite()) {
            return Err(ErrorKind::NonFinite);
        }
        if v.norm() > EXPLODED_SPEED_MPS {
            return Err(ErrorKind::Exploded);
        }
        let on_floor = p.z <= ball.radius_m + 0.002;
        if steps > 10 && on_floor && v.norm() < roll.rest_speed_mps {
            break;
        }
        if p.x.abs() > floor.half_size_m || p.y.abs() > floor.half_size_m {
            break;
        }
    }
    Ok((point_from_rapier(world.bodies[b].translation()), steps))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::FloorParams;

    /// Seated: the box carries a quarter of the weight through the waist,
    /// the chest is upright and still; any one missing is not seated.
    #[test]
    fn seated_needs_weight_on_the_box_upright_and_still() {
        let weight = 57.8;
        let sitting = Reading {
            box_force_n: 0.3 * weight,
            tilt_rad: 0.1,
            ..Reading::default()
        };
        assert!(seated(&sitting, weight));
        let hovering = Reading {
            box_force_n: 0.2 * weight,
            ..sitting
        };
        assert!(!seated(&hovering, weight));
        let lying_back = Reading {
            tilt_rad: 0.5,
            ..sitting
        };
        assert!(!seated(&lying_back, weight));
        let sliding = Reading {
            chest_velocity: Vector3::new(-0.03, 0.0, 0.0),
            ..sitting
        };
        assert!(!seated(&sliding, weight));
    }

    /// The calibration of `BallParams::rolling_damping`: a ball launched
    /// rolling at 1.83 m/s stops after about 3.0 m ("stimp 10" carpet).
    #[test]
    fn ball_rolls_the_calibrated_distance_on_carpet() {
        let ball = BallParams::default();
        let v = 1.83;
        let start = BallEnd {
            start: Point3::new(0.0, 0.0, ball.radius_m),
            position: Point3::new(0.0, 0.0, ball.radius_m),
            linvel: Vector3::new(v, 0.0, 0.0),
            angvel: Vector3::new(0.0, v / ball.radius_m, 0.0),
        };
        let (rest, steps) = roll_to_rest(
            &FloorParams::default(),
            &ball,
            &RollParams::default(),
            &start,
        )
        .unwrap();
        let d = (rest - start.position).xy().norm();
        eprintln!("rolled {d} m in {steps} steps");
        assert!((d - 3.0).abs() < 0.3, "rolled {d} m");
        assert!(rest.y.abs() < 1e-3);
    }

    /// How far a ball launched rolling at `v` [m/s] along x rolls, in the
    /// ball-alone world.
    fn rolled(ball: &BallParams, v: f64) -> f64 {
        let start = BallEnd {
            start: Point3::new(0.0, 0.0, ball.radius_m),
            position: Point3::new(0.0, 0.0, ball.radius_m),
            linvel: Vector3::new(v, 0.0, 0.0),
            angvel: Vector3::new(0.0, v / ball.radius_m, 0.0),
        };
        let (rest, _) = roll_to_rest(
            &FloorParams::default(),
            ball,
            &RollParams::default(),
            &start,
        )
        .unwrap();
        assert!(rest.y.abs() < 1e-3, "{rest}");
        (rest - start.position).xy().norm()
    }

    /// The calibration of `BallProfile::Golf`: released at the stimpmeter's
    /// 1.83 m/s the golf ball rolls the green's 10 ft (3.048 m), and at other
    /// speeds the distance of constant deceleration, v^2 / 2a (within 2 %).
    #[test]
    fn golf_ball_rolls_the_stimpmeter_distance() {
        let ball = crate::BallProfile::Golf.params();
        let decel = ball.rolling_resistance * scene::GRAVITY / 1.4;
        for v in [0.5, 1.0, 1.83, 2.5] {
            let d = rolled(&ball, v);
            let expected = v * v / (2.0 * decel);
            eprintln!("v {v} m/s: rolled {d:.4} m, model {expected:.4} m");
            assert!(
                (d / expected - 1.0).abs() < 0.02,
                "v {v}: {d} m against {expected} m"
            );
        }
        assert!((rolled(&ball, 1.83) - 3.048).abs() < 0.05);
    }
}
