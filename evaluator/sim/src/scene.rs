//! The world around the robot: the floor, the ball of the kick task and the box
//! of the sit task, with their documented and calibrated parameters, and the
//! rapier settings every simulation uses.
//!
//! Frame: z up, x forward, y left; the floor's top surface is z = 0.

use nalgebra::{Point3, Vector3};
use rapier3d::prelude::*;
use serde::{Deserialize, Serialize};

use super::convert::{point_to_rapier, vec_from_rapier, vec_to_rapier};

/// Gravity [m/s^2], along -z.
pub(crate) const GRAVITY: f64 = 9.81;

/// Collision groups: who touches whom.
pub(crate) mod groups {
    use rapier3d::prelude::Group;
    /// The floor.
    pub(crate) const FLOOR: Group = Group::GROUP_1;
    /// The kick task's ball.
    pub(crate) const BALL: Group = Group::GROUP_2;
    /// The sit task's box.
    pub(crate) const BOX: Group = Group::GROUP_3;
    /// Left leg links (thigh, shank, foot).
    pub(crate) const LEFT_LEG: Group = Group::GROUP_4;
    /// Right leg links.
    pub(crate) const RIGHT_LEG: Group = Group::GROUP_5;
    /// Waist, chest, head and arms.
    pub(crate) const UPPER_BODY: Group = Group::GROUP_6;
    /// Everything that is not a robot.
    pub(crate) const ENVIRONMENT: Group = FLOOR.union(BALL).union(BOX);
    /// The first of the groups that say which robot of a world a link is
    /// on (groups 7 to 22, one per robot).
    const FIRST_ROBOT: u32 = 6;
    /// Every robot's group.
    pub(crate) const ROBOTS: Group =
        Group::from_bits_truncate(((1u32 << crate::MAX_ROBOTS) - 1) << FIRST_ROBOT);
    /// The group of robot `index` (below [`crate::MAX_ROBOTS`]).
    pub(crate) fn robot(index: usize) -> Group {
        debug_assert!(index < crate::MAX_ROBOTS);
        Group::from_bits_truncate(1u32 << (FIRST_ROBOT + index as u32))
    }
}

/// The rapier step settings measured to work for this robot (in rapier 0.36:
/// reduced-coordinate multibody joints, force-based position motors, 2 ms steps).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct StepParams {
    /// Step length [s]: HOAP-1's control period.
    pub dt: f64,
    /// Solver iterations per step. In rapier 0.36 these are substeps, and every
    /// substep rebuilds the multibody's mass matrix (J^T M J over 26 DOFs) and
    /// its LU factorisation: a perf profile of a kick with 4 of them put 77% of
    /// the time there (quadform 33%, update_mass_matrix 27%, LU solve 16%).
    /// Measured when the project began: 4 substeps (and 2) stood and kicked.
    pub solver_iterations: usize,
    /// Projected Gauss-Seidel iterations inside each substep: nearly free.
    /// One substep with 4 PGS iterations costs a third of 4 substeps (0.36 s
    /// against 1.1 s of CPU per 4.4 s kick here) and gives the same kick
    /// (seed kick r 0.31 m against 0.29 m, Vmax 0.132 against 0.134 m/s, with
    /// the servo gains of that time), stands without creep (with the servo
    /// gains of `servo`), and passes every test; so it is the default.
    pub pgs_iterations: usize,
    /// Solve friction in the bias pass too: without it the standing feet creep
    /// about 0.8 mm/s.
    pub friction_in_bias_pass: bool,
    /// Rapier's contact recycling (on by default in rapier 0.36): a contact
    /// pair whose relative pose moved less than 0.05 m since its last full
    /// update keeps its old contact points. 0.05 m is a fifth of HOAP-1's
    /// leg: measured here, a waist lowered onto the sit task's box kept the
    /// contact points of its first touch (their `dist` frozen at 16 mm for
    /// over a second) and ended held 7.7 mm above the box by them, its centre
    /// of mass behind its heels: a phantom seat. So the sit scene turns it
    /// off ([`SceneParams::sit`]). The other scenes keep rapier's default for
    /// now: without it kick.toml with the golf ball falls at 2.93 s instead of
    /// sending the ball 0.07 m (the toy ball's 0.44 m is unchanged), so the
    /// kick results would move; that is for the kick's owner to decide.
    pub contact_recycling: bool,
    /// How rapier assembles and factorises the robot's mass matrix each
    /// substep (the vendored rapier's `MassMatrixMode`, documented and
    /// measured in `vendor/rapier3d/PATCHES.md`). See [`MassMatrix`].
    pub mass_matrix: MassMatrix,
}

/// How rapier builds and solves the robot's mass matrix, where rapier 0.36.1
/// spent two thirds of a kick's CPU (docs/figures.md, "Where a kick
/// evaluation's CPU goes"). Measured side by side in one process on the seed kick
/// (`cargo run --release -p hoap-tasks --example bench_modes`, 2 vCPU AMD
/// EPYC shared with another build, so ratios only), and on 54 kicks against
/// `Reference` (`evaluator/tasks/tests/mass_matrix_modes.rs`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum MassMatrix {
    /// rapier 0.36.1's code: dense `J^T M J` over all 26 DOFs for each of
    /// the 21 links, dense LU. The arithmetic every result in the guide
    /// (docs/) was made with.
    Reference,
    /// The same products restricted to each link's ancestor DOFs (at most 12
    /// of 26) with the same arithmetic, and one solve per servo for its limit
    /// and motor constraints: **bit-identical** to `Reference` (every status,
    /// objective, metric and step count of the 54 kicks), about 1.6x faster
    /// (1.69x: CPU per kick 0.263 s against 0.443 s, medians of 10
    /// alternating rounds; 1.54-1.62x in noisier runs of earlier code). The
    /// default.
    #[default]
    Sparse,
    /// `Sparse`, and the mass matrices factorised along the kinematic tree
    /// (Featherstone's LTDL) in place of the dense LU. Not bit-identical,
    /// and the kick is chaotic, so the other rounding grows: the same
    /// status for all 54 kicks (2 falls), but r differs by more than 2 % on
    /// 12 (up to 18.6 %) and V_max by up to 16 %, about what a change of the
    /// servo damping by one part in a million does to `Reference` itself (9
    /// of 54 beyond 2 %, up to 56 %); and at 26 DOFs it is barely faster
    /// than `Sparse` (1.75x against 1.69x in the steadiest measurement,
    /// 1.53x against 1.54x in others). Kept for measurement.
    Tree,
}

impl MassMatrix {
    /// The vendored rapier's setting.
    pub(crate) fn rapier_mode(self) -> MassMatrixMode {
        match self {
            MassMatrix::Reference => MassMatrixMode::Reference,
            MassMatrix::Sparse => MassMatrixMode::Sparse,
            MassMatrix::Tree => MassMatrixMode::Tree,
        }
    }
}

impl Default for StepParams {
    fn default() -> Self {
        StepParams {
            dt: 0.002,
            solver_iterations: 1,
            pgs_iterations: 4,
            friction_in_bias_pass: true,
            contact_recycling: true,
            mass_matrix: MassMatrix::default(),
        }
    }
}

impl StepParams {
    /// Rapier's integration parameters for these settings.
    pub fn integration_parameters(&self) -> IntegrationParameters {
        IntegrationParameters {
            dt: self.dt as Real,
            num_solver_iterations: self.solver_iterations,
            num_internal_pgs_iterations: self.pgs_iterations,
            friction_in_bias_pass: self.friction_in_bias_pass,
            contact_recycling: self.contact_recycling,
            ..IntegrationParameters::default()
        }
    }
}

/// The floor: a large fixed slab whose top is z = 0.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct FloorParams {
    /// Coulomb friction of the floor (combined with each collider's by rapier's
    /// default average rule). 1.0: rubber soles on carpet.
    pub friction: f64,
    /// Half extent of the slab in x and y [m].
    pub half_size_m: f64,
    /// The floor's tilt: a roll about x and a pitch about y [rad], simulated
    /// as gravity turned the other way (the same physics on a plane floor).
    /// Level by default. The tilt acts on the robots only: the ball rolls as
    /// on the level (its weight is turned back to straight down, during the
    /// motion and in its roll to rest), so that a kick's distance is the
    /// kick's, not the slope's.
    pub tilt_rad: [f64; 2],
}

impl Default for FloorParams {
    fn default() -> Self {
        FloorParams {
            friction: 1.0,
            half_size_m: 20.0,
            tilt_rad: [0.0, 0.0],
        }
    }
}

impl FloorParams {
    /// Gravity in the simulated world [m/s^2]: straight down on a level
    /// floor, turned by the opposite of the tilt on a tilted one.
    pub fn gravity(&self) -> Vector3<f64> {
        let down = Vector3::new(0.0, 0.0, -GRAVITY);
        if self.tilt_rad == [0.0, 0.0] {
            down
        } else {
            nalgebra::Rotation3::from_euler_angles(-self.tilt_rad[0], -self.tilt_rad[1], 0.0) * down
        }
    }
}

/// The kick task's ball. [`BallProfile`] names the calibrated balls.
///
/// Rapier has no rolling resistance, so two models stand in for it, either
/// or both:
/// - `rolling_resistance` C_rr, the physical one: a torque C_rr·m·g·r
///   against the ball's rolling while it touches the floor (the normal
///   force's offset ahead of the contact point, e = C_rr·r). A solid ball
///   (I = 2/5 m r^2) rolling without slipping then loses speed at the
///   constant rate a = C_rr·g / 1.4 and rolls v0^2 / (2a) from speed v0.
/// - `rolling_damping` c, an angular damping [1/s]: the speed decays as
///   dv/dt = -(2/7)·c·v, so the ball rolls 3.5·v0 / c, in proportion to v0.
///
/// The tests `ball_rolls_the_calibrated_distance_on_carpet` and
/// `golf_ball_rolls_the_stimpmeter_distance` check both in the simulator.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BallParams {
    /// Radius [m].
    pub radius_m: f64,
    /// Mass [kg].
    pub mass_kg: f64,
    /// Friction coefficient of the ball's surface.
    pub friction: f64,
    /// Restitution of the ball.
    pub restitution: f64,
    /// Angular damping standing in for rolling resistance [1/s] (see above).
    pub rolling_damping: f64,
    /// Rolling-resistance coefficient C_rr (dimensionless, see above).
    pub rolling_resistance: f64,
    /// Gap between the right toe and the ball at the start [m].
    pub toe_gap_m: f64,
}

impl Default for BallParams {
    /// The [`BallProfile::Toy`] ball.
    fn default() -> Self {
        BallProfile::Toy.params()
    }
}

/// A named, calibrated ball and surface.
///
/// ```
/// use hoap_sim::BallProfile;
/// let golf = BallProfile::Golf.params();
/// // Released at the stimpmeter's 1.83 m/s, it rolls 10 ft (3.048 m).
/// let decel = golf.rolling_resistance * 9.81 / 1.4;
/// assert!((1.83f64.powi(2) / (2.0 * decel) - 3.048).abs() < 0.001);
/// assert_eq!(BallProfile::from_name("toy"), Some(BallProfile::Toy));
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BallProfile {
    /// The project's first ball: a small toy ball (radius 0.035 m, a third
    /// of HOAP-1's shank, 50 g) whose rolling resistance is an angular
    /// damping of 2.1 /s, chosen so that it stops after 3.0 m from 1.83 m/s
    /// (the stimpmeter's numbers, see `Golf`). Its roll grows in proportion
    /// to the launch speed, which a real ball's does not (it rolls v0^2 / 2a);
    /// kept as the default so that earlier results stay comparable.
    #[default]
    Toy,
    /// A golf ball on a putting green, as their governing bodies specify
    /// them. The ball: the Rules of Golf's limits, diameter at least
    /// 42.67 mm and mass at most 45.93 g (R&A/USGA Equipment Rules, Part 4).
    /// The green: a medium-fast green reads 10 ft on the USGA stimpmeter,
    /// whose ramp releases the ball rolling at 6 ft/s, 1.83 m/s (USGA,
    /// "Stimpmeter Instruction Booklet"); so the ball decelerates at
    /// a = 1.83^2 / (2 x 3.048 m) = 0.549 m/s^2, and C_rr = 1.4 a / g = 0.0784.
    /// Restitution 0.3: it is struck by the robot's rubber sole, not a club.
    Golf,
}

impl BallProfile {
    /// Every profile, in the order the command line lists them.
    pub const ALL: [BallProfile; 2] = [BallProfile::Toy, BallProfile::Golf];

    /// Its name in configurations and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            BallProfile::Toy => "toy",
            BallProfile::Golf => "golf",
        }
    }

    /// The profile called `name`.
    pub fn from_name(name: &str) -> Option<BallProfile> {
        BallProfile::ALL.into_iter().find(|p| p.name() == name)
    }

    /// The ball's parameters.
    pub fn params(self) -> BallParams {
        match self {
            BallProfile::Toy => BallParams {
                radius_m: 0.035,
                mass_kg: 0.05,
                friction: 0.8,
                restitution: 0.3,
                rolling_damping: 2.1,
                rolling_resistance: 0.0,
                toe_gap_m: 0.005,
            },
            BallProfile::Golf => BallParams {
                radius_m: 0.042_67 / 2.0,
                mass_kg: 0.045_93,
                friction: 0.8,
                restitution: 0.3,
                rolling_damping: 0.0,
                rolling_resistance: 1.4 * (1.83f64.powi(2) / (2.0 * 3.048)) / GRAVITY,
                toe_gap_m: 0.005,
            },
        }
    }
}

/// Applies the rolling resistance of `ball` (see [`BallParams`]) to its body
/// for the next step of `dt`, while it touches the floor: the deceleration
/// a = C_rr·g / 1.4 of a solid ball rolling without slipping, as a force
/// m·a against its horizontal velocity and a torque (2/5)·m·r·a against its
/// rolling, so that the floor's friction need not couple them (rapier's does
/// so only loosely: with the torque alone, the ball slipped and stopped 12 %
/// short). Neither is ever more than stops its motion within the step.
pub(crate) fn apply_rolling_resistance(
    world: &mut PhysicsWorld,
    body: RigidBodyHandle,
    ball: &BallParams,
    dt: f64,
) {
    let rb = &mut world.bodies[body];
    rb.reset_forces(false);
    rb.reset_torques(false);
    if ball.rolling_resistance <= 0.0 || f64::from(rb.translation().z) > ball.radius_m + 0.001 {
        return;
    }
    let decel = ball.rolling_resistance * GRAVITY / 1.4;
    let (m, r) = (ball.mass_kg, ball.radius_m);
    let horizontal = |v: Vector3<f64>| Vector3::new(v.x, v.y, 0.0);
    let v = horizontal(vec_from_rapier(rb.linvel()));
    if v.norm() > 0.0 {
        let f = -v / v.norm() * (m * decel).min(m * v.norm() / dt);
        rb.add_force(vec_to_rapier(&f), true);
    }
    let w = horizontal(vec_from_rapier(rb.angvel()));
    if w.norm() > 0.0 {
        let inertia = 0.4 * m * r * r;
        let t = -w / w.norm() * (inertia * decel / r).min(inertia * w.norm() / dt);
        rb.add_torque(vec_to_rapier(&t), true);
    }
}

/// The sit task's box, behind the robot, centred on y = 0, placed for the
/// paper's final pose (Fig. 14: hip and knee pitch at 90°, ankle at 0, waist
/// upright): there the shanks stand vertical, the hip pitch axes are
/// 0.100 + 0.040 = 0.140 m up (shank plus ankle-to-sole) and 0.097 m (a
/// thigh) behind the ankle axes, and the waist link's lowest collider (its
/// pelvis box, 0.010 m above the hip axes) is 0.150 m up, between the
/// horizontal thighs' underside (0.115 m) and top (0.165 m).
///
/// So the top is 0.150 m high, where the waist of that pose rests on it,
/// and the front face 0.097 m behind the ankle axes, under the hip axes: the
/// back half of the pelvis box (0.045 m of its 0.08 m depth, with the
/// waist's centre of mass 0.027 m behind the hip axes) rests on the box, and
/// the thighs, whose colliders start 0.015 m ahead of the hip axes, clear its
/// front edge. `waist_on_box_in_the_papers_final_pose` checks these numbers
/// against the model.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BoxParams {
    /// Half extents in x (depth) and y (width) [m]; the box stands on the floor.
    pub half_extents_m: [f64; 2],
    /// Height of the top surface above the floor [m].
    pub top_height_m: f64,
    /// Distance of the box's front face behind the ankle axes [m].
    pub behind_ankles_m: f64,
    /// Friction coefficient of the box surface.
    pub friction: f64,
}

impl Default for BoxParams {
    fn default() -> Self {
        BoxParams {
            half_extents_m: [0.1, 0.15],
            top_height_m: 0.150,
            behind_ankles_m: 0.097,
            friction: 0.8,
        }
    }
}

/// Which objects share the floor with the robot.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Props {
    /// The robot alone.
    None,
    /// A ball in front of the right foot.
    Ball(BallParams),
    /// A box behind the robot.
    Box(BoxParams),
}

/// Everything about the world but the robot.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SceneParams {
    pub step: StepParams,
    pub floor: FloorParams,
    pub props: Props,
}

impl SceneParams {
    /// The robot alone on the floor.
    pub fn plain() -> Self {
        SceneParams {
            step: StepParams::default(),
            floor: FloorParams::default(),
            props: Props::None,
        }
    }

    /// The kick scene with the default ball.
    pub fn kick() -> Self {
        SceneParams {
            props: Props::Ball(BallParams::default()),
            ..Self::plain()
        }
    }

    /// The sit scene with the default box, without contact recycling (see
    /// [`StepParams::contact_recycling`]).
    pub fn sit() -> Self {
        SceneParams {
            step: StepParams {
                contact_recycling: false,
                ..StepParams::default()
            },
            props: Props::Box(BoxParams::default()),
            ..Self::plain()
        }
    }
}

/// Inserts the floor; returns its collider.
pub(crate) fn insert_floor(world: &mut PhysicsWorld, floor: &FloorParams) -> ColliderHandle {
    let h = floor.half_size_m as Real;
    let body =
        world.insert_body(RigidBodyBuilder::fixed().translation(Vector::new(0.0, 0.0, -0.5)));
    let collider = ColliderBuilder::cuboid(h, h, 0.5)
        .friction(floor.friction as Real)
        .collision_groups(InteractionGroups::new(
            groups::FLOOR,
            Group::ALL.difference(groups::FLOOR),
            InteractionTestMode::And,
        ))
        .build();
    world.insert_collider(collider, Some(body))
}

/// Inserts a ball resting on the floor with its centre above `ground_xy`;
/// returns its body and collider.
pub(crate) fn insert_ball(
    world: &mut PhysicsWorld,
    ball: &BallParams,
    centre: Point3<f64>,
    linvel: Vector3<f64>,
    angvel: Vector3<f64>,
) -> (RigidBodyHandle, ColliderHandle) {
    let r = ball.radius_m as Real;
    let body = RigidBodyBuilder::dynamic()
        .translation(point_to_rapier(&centre))
        .linvel(vec_to_rapier(&linvel))
        .angvel(vec_to_rapier(&angvel))
        .angular_damping(ball.rolling_damping as Real)
        .can_sleep(false)
        .build();
    let body = world.insert_body(body);
    // A solid ball: density from the mass and volume.
    let volume = 4.0 / 3.0 * std::f64::consts::PI * ball.radius_m.powi(3);
    let collider = ColliderBuilder::ball(r)
        .density((ball.mass_kg / volume) as Real)
        .friction(ball.friction as Real)
        .restitution(ball.restitution as Real)
        .collision_groups(InteractionGroups::new(
            groups::BALL,
            Group::ALL,
            InteractionTestMode::And,
        ))
        .build();
    let collider = world.insert_collider(collider, Some(body));
    (body, collider)
}

/// Inserts the box with its front face `behind_ankles_m` behind `ankle_x`,
/// centred on y = 0; returns its collider.
pub(crate) fn insert_box(
    world: &mut PhysicsWorld,
    params: &BoxParams,
    ankle_x: f64,
) -> ColliderHandle {
    let [hx, hy] = params.half_extents_m;
    let hz = params.top_height_m / 2.0;
    let centre = Vector3::new(
        ankle_x - params.behind_ankles_m - hx,
        0.0,
        params.top_height_m - hz,
    );
    let body = world.insert_body(RigidBodyBuilder::fixed().translation(vec_to_rapier(&centre)));
    let collider = ColliderBuilder::cuboid(hx as Real, hy as Real, hz as Real)
        .friction(params.friction as Real)
        .collision_groups(InteractionGroups::new(
            groups::BOX,
            Group::ALL.difference(groups::FLOOR),
            InteractionTestMode::And,
        ))
        .build();
    world.insert_collider(collider, Some(body))
}

/// A fresh world with the floor's gravity and the given step settings.
pub(crate) fn new_world(step: &StepParams, floor: &FloorParams) -> PhysicsWorld {
    PhysicsWorld {
        gravity: vec_to_rapier(&floor.gravity()),
        integration_parameters: step.integration_parameters(),
        ..PhysicsWorld::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Isometry3;

    /// The box of `BoxParams::default()` is where the paper's final pose
    /// (hip and knee pitch at 90°, ankle 0, feet flat) rests the waist: the
    /// pelvis box's underside at the box's top, the hip axes over its front
    /// face, and the thighs clear of it.
    #[test]
    fn waist_on_box_in_the_papers_final_pose() {
        let plan = &crate::RobotInstance::hoap1().body;
        let mut q = vec![0.0; plan.joints.len()];
        for leg in [[2, 3, 4], [12, 13, 14]] {
            q[leg[0]] = -std::f64::consts::FRAC_PI_2;
            q[leg[1]] = std::f64::consts::FRAC_PI_2;
            q[leg[2]] = 0.0;
        }
        let lift = -plan.lowest_sole_z(&Isometry3::identity(), &q);
        let root = Isometry3::translation(0.0, 0.0, lift);
        let poses = plan.link_poses(&root, &q);
        let b = BoxParams::default();
        let ankle_x = plan
            .feet
            .iter()
            .map(|&f| poses[f].translation.x)
            .fold(f64::INFINITY, f64::min);
        let front = ankle_x - b.behind_ankles_m;
        let pelvis = plan.box_corners(plan.root, &poses[plan.root]);
        let pelvis_bottom = pelvis.iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
        assert!(
            (pelvis_bottom - b.top_height_m).abs() < 1e-3,
            "pelvis underside {pelvis_bottom} m, box top {} m",
            b.top_height_m
        );
        assert!(
            (root.translation.x - front).abs() < 1e-3,
            "hip axes at x {}, box front at {front}",
            root.translation.x
        );
        let pelvis_back = pelvis.iter().map(|p| p.x).fold(f64::INFINITY, f64::min);
        assert!(
            front - pelvis_back > 0.04,
            "pelvis over the box by {}",
            front - pelvis_back
        );
        for j in [2, 12] {
            let thigh = plan.joints[j].child;
            let back = plan
                .box_corners(thigh, &poses[thigh])
                .iter()
                .map(|p| p.x)
                .fold(f64::INFINITY, f64::min);
            assert!(
                back > front + 0.01,
                "thigh reaches back to {back}, box front {front}"
            );
        }
    }

    #[test]
    fn the_sit_scene_has_contact_recycling_off() {
        let sit = SceneParams::sit().step;
        assert!(!sit.contact_recycling);
        assert!(!sit.integration_parameters().contact_recycling);
        // The others keep rapier's default (for now: see the field).
        assert!(SceneParams::kick().step.contact_recycling);
    }
}
