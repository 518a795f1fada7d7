//! A group motion: several HOAP-1s on one floor, each at its place of a
//! formation, each playing its own motion file or a shared one, mirrored
//! (left and right swapped) and started later as its group file says.
//!
//! How a group is played:
//! 1. every distinct motion is planned once by the pipeline, in the robot's
//!    own frame; a mirrored robot plays the mirror image of its plan
//!    ([`hoap_models::MirrorMap`]: exact, since HOAP-1 is symmetric), a
//!    later one holds its first frame for its offset (rounded to the 2 ms
//!    control period);
//! 2. the kinematic pre-check ([`first_collision`]) carries every robot's
//!    planned collision boxes into the world, frame by frame, and refuses a
//!    group whose robots would touch (`RobotsCollide`, with both robots and
//!    the time);
//! 3. all robots are simulated together in one rapier world, each with its
//!    own parameters; contacts between robots are reported per robot
//!    ([`hoap_sim::RobotTouch`]);
//! 4. per robot: its fall, chest speed, tilt, tracking error and when it
//!    reached each keyframe; for the group: how many stand, and the
//!    synchrony.
//!
//! **Synchrony.** Robot i's keyframe k is due at `t_ik = offset_i +
//! time_ik`. Its lag there is the time shift of its plan that best fits its
//! simulated joints (least squares over the 20 joints, from half the gap to
//! the keyframe before to half the gap to the one after; shifts from
//! −0.1 s to +0.3 s, the smallest of equal fits); it *arrives* at due + lag.
//! The group's sync error is the largest spread of the standing robots'
//! lags at one keyframe index (keyframes are matched by index; keyframe 0,
//! the standing start, is not counted; a robot with fewer keyframes takes
//! part in its own). Robots that share a motion and a clock have a sync
//! error of 0 when every robot plays it alike; a robot whose servos lag
//! shows as the spread. The choreography's own spread, the largest spread
//! of due times at one keyframe index, is reported beside it.

mod clearance;
mod file;

pub use clearance::{Collision, first_collision};
pub use file::{
    GroupError, MAX_GAIN_SCALE, MAX_GROUP_BYTES, MAX_HEADING_RAD, MAX_OFFSET_S, MAX_PLACE_M,
    MAX_SOLE_FRICTION, MAX_ZERO_OFFSET_RAD, is_group_text,
};

use std::path::Path;

use hoap_evaluation::{LethalDetail, LethalReason};
use hoap_models::{MirrorMap, Robot, mirror_pose};
use hoap_pipeline::dynamics::PlannedPeaks;
use hoap_pipeline::{Frame, JointLimits, Motion, Support, Trajectory};
use hoap_sim::{
    BodyError, FallCause, Placement, RobotInstance, RobotMotion, RobotSample, RobotTouch,
    SceneParams, SimSettings, TraceRow,
};
use serde::{Deserialize, Serialize};

/// One robot of a group: what it plays and where.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Member {
    pub motion: Motion,
    /// The motion file, as the group file names it (relative to it).
    pub motion_file: String,
    pub placement: Placement,
    /// Plays the motion's mirror image (left and right swapped).
    pub mirror: bool,
    /// Starts this long after the group's start [s].
    pub offset_s: f64,
    /// Its own differences from the group's robot (nominal or drawn).
    pub changes: RobotChanges,
}

/// Explicit differences of one robot, applied over the robot it would
/// otherwise be (the nominal one, or its draw of `[differ]`): a group
/// file's `[robot.differs]`. Empty: no change.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RobotChanges {
    /// (joint, angle added to its zero offset [rad]), by joint name.
    pub zero_offsets_rad: Vec<(String, f64)>,
    /// (joint, its backlash [rad]), by joint name.
    pub backlash_rad: Vec<(String, f64)>,
    /// The servos' stiffness and damping times this.
    pub servo_gain_scale: Option<f64>,
    /// The soles' friction (relative to the nominal 1).
    pub sole_friction: Option<f64>,
    /// The control latency [steps].
    pub latency_steps: Option<usize>,
}

impl RobotChanges {
    /// Whether it changes nothing.
    pub fn is_empty(&self) -> bool {
        *self == RobotChanges::default()
    }

    /// `robot` with these changes (joints by name; a name it lacks is left alone).
    pub fn apply(&self, mut robot: RobotInstance) -> RobotInstance {
        let index = |robot: &RobotInstance, name: &str| {
            robot.body.joints.iter().position(|j| j.name == name)
        };
        for (name, x) in &self.zero_offsets_rad {
            if let Some(i) = index(&robot, name) {
                robot.zero_offsets_rad[i] += x;
            }
        }
        for (name, x) in &self.backlash_rad {
            if let Some(i) = index(&robot, name) {
                robot.backlash_rad[i] = *x;
            }
        }
        if let Some(g) = self.servo_gain_scale {
            robot.servo.stiffness *= g;
            robot.servo.damping *= g;
        }
        if let Some(f) = self.sole_friction {
            robot.sole_friction = f * hoap_sim::NOMINAL_SOLE_FRICTION;
        }
        if let Some(n) = self.latency_steps {
            robot.latency_steps = n;
        }
        robot
    }

    /// Its `[robot.differs]` table as group-file text (nothing if empty).
    fn to_text(&self) -> String {
        if self.is_empty() {
            return String::new();
        }
        let table = |pairs: &[(String, f64)]| {
            let items: Vec<String> = pairs.iter().map(|(n, x)| format!("{n} = {x:?}")).collect();
            format!("{{ {} }}", items.join(", "))
        };
        let mut out = String::from("\n[robot.differs]\n");
        if !self.zero_offsets_rad.is_empty() {
            out += &format!("zero_offsets_rad = {}\n", table(&self.zero_offsets_rad));
        }
        if !self.backlash_rad.is_empty() {
            out += &format!("backlash_rad = {}\n", table(&self.backlash_rad));
        }
        if let Some(g) = self.servo_gain_scale {
            out += &format!("servo_gain_scale = {g:?}\n");
        }
        if let Some(f) = self.sole_friction {
            out += &format!("sole_friction = {f:?}\n");
        }
        if let Some(n) = self.latency_steps {
            out += &format!("latency_steps = {n}\n");
        }
        out
    }
}

/// HOAP-1's joint names, in joint order.
pub(crate) fn joint_names() -> &'static [String] {
    static NAMES: std::sync::OnceLock<Vec<String>> = std::sync::OnceLock::new();
    NAMES.get_or_init(|| {
        RobotInstance::hoap1()
            .body
            .joints
            .iter()
            .map(|j| j.name.clone())
            .collect()
    })
}

/// Robots that dance together.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Group {
    pub members: Vec<Member>,
    /// The robots differ, drawn from the default distribution; `None`:
    /// every robot is the nominal one.
    pub differ: Option<Differ>,
}

/// How a group's robots are drawn: robot k is draw k of `seed` from the
/// default [`hoap_sim::RobotDistribution`] scaled by `scale`, on a level
/// floor, with its pushes or without (`pushes`: the robots differ, nothing
/// pushes them; the other parameters keep their draws).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Differ {
    pub seed: u64,
    pub scale: f64,
    pub pushes: bool,
}

/// Why a group cannot be played: a robot's motion is infeasible, or two
/// robots would collide.
#[derive(Clone, Debug, PartialEq)]
pub struct GroupInfeasible {
    /// The robot whose motion is infeasible (`None` for a collision).
    pub robot: Option<usize>,
    pub reason: LethalReason,
    /// On the group's clock [s].
    pub time_s: f64,
    pub detail: String,
    pub data: Option<LethalDetail>,
}

/// The group's plans, every robot's in its own frame on the group's clock.
#[derive(Clone, Debug, PartialEq)]
pub struct GroupPlan {
    pub trajectories: Vec<Trajectory>,
    /// Every robot's worst planned joint speed and torque (its own joint, on
    /// the group's clock).
    pub peaks: Vec<PlannedPeaks>,
    /// Every robot's keyframes' due times on the group's clock [s].
    pub due_s: Vec<Vec<f64>>,
    /// Every robot's largest |desired − computed| ZMP of its plan [m].
    pub max_zmp_error_m: Vec<f64>,
}

/// What one robot of a played group did.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MemberResult {
    /// The first fall: time [s] and cause.
    pub fell_at_s: Option<f64>,
    pub fall_cause: Option<String>,
    pub chest_vmax_mps: f64,
    pub max_tilt_rad: f64,
    /// Smallest margin of its measured ZMP inside its support polygon [m].
    pub min_zmp_margin_m: f64,
    pub max_tracking_error_rad: f64,
    /// The first touch of another robot: time [s] and the other robot.
    pub touched_at_s: Option<f64>,
    pub touched_robot: Option<usize>,
    /// When it reached keyframes 1.. (see the module docs) [s]; empty after a fall.
    pub arrivals_s: Vec<f64>,
    /// Mean of arrival − due over those keyframes [s].
    pub mean_lag_s: Option<f64>,
    /// The plan's worst joint speed [rad/s] and torque [N·m].
    pub planned_max_joint_speed_rad_s: f64,
    pub planned_max_joint_torque_nm: f64,
}

/// A played group.
#[derive(Clone, Debug, PartialEq)]
pub struct GroupRun {
    pub robots: Vec<MemberResult>,
    /// Robots that did not fall.
    pub standing: usize,
    /// The largest spread of the standing robots' lags at one keyframe [s]
    /// (`None` with fewer than two standing robots).
    pub sync_error_s: Option<f64>,
    /// The largest spread of due times at one keyframe: the choreography's [s].
    pub due_spread_s: f64,
    /// The simulation failed (non-finite or exploded state).
    pub error: Option<hoap_evaluation::ErrorKind>,
    /// The error, else the first fall of any robot, else Ok.
    pub status: hoap_evaluation::Status,
    pub steps: u64,
    /// Every robot's recorded steps.
    pub traces: Vec<Vec<TraceRow>>,
}

impl Group {
    /// Reads and validates a group file and every motion file it names.
    pub fn load(path: impl AsRef<Path>) -> Result<Group, GroupError> {
        let path = path.as_ref();
        let text = file::read_text(path)?;
        let base = path.parent().unwrap_or(Path::new("."));
        Group::from_toml_str(&text, &path.display().to_string(), base)
    }

    /// Parses group text; `source_name` names it in errors, motion files are
    /// read relative to `base_dir`.
    pub fn from_toml_str(
        text: &str,
        source_name: &str,
        base_dir: &Path,
    ) -> Result<Group, GroupError> {
        file::parse(text, source_name, base_dir)
    }

    /// The group as a group file's text (motion files named as read).
    pub fn to_toml_string(&self) -> String {
        file::to_text(self)
    }

    pub fn placements(&self) -> Vec<Placement> {
        self.members.iter().map(|m| m.placement).collect()
    }

    /// [`Group::robots`]' robots alone (pushes within the group's duration).
    pub fn instances(&self, nominal: &RobotInstance) -> Vec<RobotInstance> {
        self.robots(nominal, self.duration())
            .into_iter()
            .map(|s| s.robot)
            .collect()
    }

    /// The group's robots: `nominal` for each, or with `[differ]` drawn
    /// around it (pushes within the group's longest plan, `duration_s`).
    /// The floor stays level: its tilt is one for all, and is not drawn.
    pub fn robots(&self, nominal: &RobotInstance, duration_s: f64) -> Vec<RobotSample> {
        (0..self.members.len())
            .map(|k| {
                let mut s = match self.differ {
                    None => RobotSample {
                        robot: nominal.clone(),
                        floor_tilt_rad: [0.0, 0.0],
                    },
                    Some(d) => {
                        let mut s = hoap_sim::RobotDistribution::default()
                            .scaled(d.scale)
                            .sample(nominal, d.seed, k, duration_s);
                        s.floor_tilt_rad = [0.0, 0.0];
                        if !d.pushes {
                            s.robot.pushes.clear();
                        }
                        s
                    }
                };
                s.robot = self.members[k].changes.apply(s.robot);
                s
            })
            .collect()
    }

    /// A plain floor with `robots[k]` (its own parameters) at member k's
    /// place, every robot's servos as they are.
    pub fn settings(&self, robots: &[RobotInstance]) -> SimSettings {
        let mut settings = SimSettings::new(SceneParams::plain());
        settings.robots = self
            .members
            .iter()
            .zip(robots)
            .map(|(m, r)| r.clone().placed(m.placement))
            .collect();
        settings
    }

    /// The group with every robot playing `motion`.
    pub fn with_motion(&self, motion: &Motion) -> Group {
        let mut g = self.clone();
        for m in &mut g.members {
            m.motion = motion.clone();
        }
        g
    }

    /// The longest of the robots' motions, each from its start [s].
    pub fn duration(&self) -> f64 {
        self.members
            .iter()
            .map(|m| m.offset_s + m.motion.duration())
            .fold(0.0, f64::max)
    }

    /// Plans every robot's motion (each distinct one once), mirrors and
    /// delays it, and checks that no two robots' planned bodies meet.
    pub fn plan(&self, limits: Option<JointLimits>) -> Result<GroupPlan, GroupInfeasible> {
        let robot = Robot::hoap1_ref();
        let map = robot
            .mirror_map()
            .expect("the built-in HOAP-1 is left-right symmetric");
        // Each distinct motion planned once, with its peaks.
        let mut planned: Vec<(&Motion, hoap_pipeline::Plan, PlannedPeaks)> = Vec::new();
        let mut out = GroupPlan {
            trajectories: Vec::new(),
            peaks: Vec::new(),
            due_s: Vec::new(),
            max_zmp_error_m: Vec::new(),
        };
        for (k, m) in self.members.iter().enumerate() {
            let (plan, peaks) = match planned.iter().find(|(motion, ..)| **motion == m.motion) {
                Some((_, p, peaks)) => (p.clone(), *peaks),
                None => {
                    let p = crate::simulate::plan_motion_full(&m.motion, limits).map_err(|e| {
                        GroupInfeasible {
                            robot: Some(k),
                            reason: e.reason,
                            time_s: e.time_s + m.offset_s,
                            detail: format!("robot {k} ({}): {}", m.motion_file, e.detail),
                            data: e.data.map(|d| LethalDetail {
                                joint: d.joint.map(|j| {
                                    if m.mirror {
                                        map.partner[j as usize] as u32
                                    } else {
                                        j
                                    }
                                }),
                                at_s: d.at_s.map(|t| t + m.offset_s),
                                ..d
                            }),
                        }
                    })?;
                    let peaks = p.report.peaks.unwrap_or_else(|| {
                        hoap_pipeline::dynamics::planned_peaks(robot, &p.trajectory)
                    });
                    planned.push((&m.motion, p.clone(), peaks));
                    (p, peaks)
                }
            };
            let mut traj = plan.trajectory;
            if m.mirror {
                traj = mirrored(&traj, &map);
            }
            let steps = (m.offset_s / traj.dt).round() as usize;
            let traj = delayed(&traj, steps);
            let start = steps as f64 * traj.dt;
            out.due_s.push(
                m.motion
                    .keyframes
                    .iter()
                    .map(|k| start + k.time_s)
                    .collect(),
            );
            // The peaks of this robot's plan: its own joint, on the group's clock.
            let own = |p: hoap_pipeline::dynamics::Peak| hoap_pipeline::dynamics::Peak {
                joint: if m.mirror {
                    map.partner[p.joint]
                } else {
                    p.joint
                },
                at_s: p.at_s + start,
                ..p
            };
            let peaks = PlannedPeaks {
                speed: own(peaks.speed),
                torque: own(peaks.torque),
                ..peaks
            };
            out.trajectories.push(traj);
            out.peaks.push(peaks);
            out.max_zmp_error_m.push(plan.report.max_zmp_error_m);
        }
        if let Some(c) = first_collision(robot, &self.placements(), &out.trajectories) {
            return Err(GroupInfeasible {
                robot: None,
                reason: LethalReason::RobotsCollide,
                time_s: c.at_s,
                detail: format!(
                    "robots {} and {} meet at {:.3} s ({} against {}, {:.1} mm deep)",
                    c.robots[0],
                    c.robots[1],
                    c.at_s,
                    c.links[0],
                    c.links[1],
                    c.depth_m * 1e3
                ),
                data: Some(LethalDetail {
                    joint: None,
                    at_s: Some(c.at_s),
                    value: c.depth_m,
                    limit: 0.0,
                    robots: Some([c.robots[0] as u32, c.robots[1] as u32]),
                }),
            });
        }
        Ok(out)
    }
}

/// The mirror image of a trajectory (in the robot's own frame): joints by
/// `map`, every pose and point reflected in the sagittal plane, the feet
/// swapped.
pub fn mirrored(traj: &Trajectory, map: &MirrorMap) -> Trajectory {
    let flip = |p: [f64; 2]| [p[0], -p[1]];
    Trajectory {
        dt: traj.dt,
        frames: traj
            .frames
            .iter()
            .map(|f| Frame {
                time_s: f.time_s,
                q: map.joints(&f.q),
                waist: mirror_pose(&f.waist),
                zmp_desired: flip(f.zmp_desired),
                zmp_computed: flip(f.zmp_computed),
                com: [f.com[0], -f.com[1], f.com[2]],
                support: Support {
                    left: f.support.right.map(|p| mirror_pose(&p)),
                    right: f.support.left.map(|p| mirror_pose(&p)),
                },
            })
            .collect(),
    }
}

/// A trajectory that holds its first frame for `steps` periods, then plays
/// (frame j at time j·dt).
pub fn delayed(traj: &Trajectory, steps: usize) -> Trajectory {
    if steps == 0 {
        return traj.clone();
    }
    let mut frames = Vec::with_capacity(traj.frames.len() + steps);
    for i in 0..steps {
        let mut f = traj.frames[0];
        f.time_s = i as f64 * traj.dt;
        frames.push(f);
    }
    // Times by index, as the pipeline's own frames have them.
    for (i, f) in traj.frames.iter().enumerate() {
        let mut f = *f;
        f.time_s = (steps + i) as f64 * traj.dt;
        frames.push(f);
    }
    Trajectory {
        dt: traj.dt,
        frames,
    }
}

/// Simulates the group's robots together (robot k of `settings` playing
/// `plan.trajectories[k]`), recording every step, and measures each robot
/// and the group.
pub fn play(settings: &SimSettings, plan: &GroupPlan) -> Result<GroupRun, BodyError> {
    let inputs: Vec<_> = plan
        .trajectories
        .iter()
        .map(crate::simulate::simulation_inputs)
        .collect();
    let motions: Vec<RobotMotion> = inputs
        .iter()
        .map(|(root, q0, frames)| RobotMotion { root, q0, frames })
        .collect();
    let mut sim = hoap_sim::simulate(settings, &motions, true)?;
    let status = crate::simulate::run_status(&sim.outcome);
    let outcome = &mut sim.outcome;
    let mut robots = Vec::with_capacity(outcome.robots.len());
    let mut traces = Vec::with_capacity(outcome.robots.len());
    for (k, o) in outcome.robots.iter_mut().enumerate() {
        let trace = std::mem::take(&mut o.trace);
        let arrivals_s = if o.fell.is_none() && outcome.error.is_none() {
            arrivals(&plan.trajectories[k], &plan.due_s[k], &trace)
        } else {
            Vec::new()
        };
        let lags: Vec<f64> = arrivals_s
            .iter()
            .zip(&plan.due_s[k][1..])
            .map(|(a, d)| a - d)
            .collect();
        let peaks = &plan.peaks[k];
        robots.push(MemberResult {
            fell_at_s: o.fell.map(|(t, _)| t),
            fall_cause: o.fell.map(|(_, c): (f64, FallCause)| format!("{c:?}")),
            chest_vmax_mps: o.chest_vmax_mps,
            max_tilt_rad: o.max_tilt_rad,
            min_zmp_margin_m: o.min_zmp_margin_m,
            max_tracking_error_rad: o.max_tracking_error_rad,
            touched_at_s: o.touched.map(|t: RobotTouch| t.at_s),
            touched_robot: o.touched.map(|t| t.other),
            mean_lag_s: (!lags.is_empty()).then(|| lags.iter().sum::<f64>() / lags.len() as f64),
            arrivals_s,
            planned_max_joint_speed_rad_s: peaks.speed.value.abs(),
            planned_max_joint_torque_nm: peaks.torque.value.abs(),
        });
        traces.push(trace);
    }
    let standing = robots.iter().filter(|r| r.fell_at_s.is_none()).count();
    Ok(GroupRun {
        sync_error_s: sync_error(&robots, &plan.due_s),
        due_spread_s: due_spread(&plan.due_s),
        standing,
        robots,
        error: outcome.error,
        status,
        steps: outcome.steps,
        traces,
    })
}

/// How far the servos may run behind the plan, or ahead of it, in the
/// search for a robot's lag at a keyframe [s].
const MAX_LAG_S: f64 = 0.3;
const MAX_LEAD_S: f64 = 0.1;

/// When the robot reached each keyframe but the first: due time plus its
/// lag there, the time shift of the plan that best fits (least squares over
/// the 20 joints) the simulated joints within half the gaps to the
/// neighbouring keyframes.
fn arrivals(traj: &Trajectory, due_s: &[f64], trace: &[TraceRow]) -> Vec<f64> {
    let dt = traj.dt;
    let step = |t: f64| (t / dt).round() as i64;
    let last = traj.frames.len() as i64 - 1;
    let mut out = Vec::with_capacity(due_s.len().saturating_sub(1));
    for k in 1..due_s.len() {
        let before = (due_s[k] - due_s[k - 1]) / 2.0;
        let after = due_s.get(k + 1).map_or(before, |n| (n - due_s[k]) / 2.0);
        // Trace row s holds the joints after step s + 1, which played frame s + 1.
        let start = (step(due_s[k] - before) - 1).max(0);
        let end = (step(due_s[k] + after) - 1).min(trace.len() as i64);
        if start >= end {
            continue;
        }
        let misfit = |shift: i64| -> f64 {
            (start..end)
                .map(|s| {
                    let frame = (s + 1 - shift).clamp(0, last) as usize;
                    trace[s as usize]
                        .q
                        .iter()
                        .zip(&traj.frames[frame].q)
                        .map(|(a, b)| (a - b) * (a - b))
                        .sum::<f64>()
                })
                .sum()
        };
        let best = (-step(MAX_LEAD_S)..=step(MAX_LAG_S))
            .map(|shift| (shift, misfit(shift)))
            .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.abs().cmp(&b.0.abs())));
        if let Some((shift, _)) = best {
            out.push(due_s[k] + shift as f64 * dt);
        }
    }
    out
}

/// The largest spread of the standing robots' lags at one keyframe index.
fn sync_error(robots: &[MemberResult], due_s: &[Vec<f64>]) -> Option<f64> {
    let keyframes = due_s.iter().map(|d| d.len()).max().unwrap_or(0);
    let mut worst: Option<f64> = None;
    for k in 1..keyframes {
        let lags: Vec<f64> = robots
            .iter()
            .zip(due_s)
            .filter_map(|(r, d)| Some(r.arrivals_s.get(k - 1)? - d.get(k)?))
            .collect();
        if lags.len() >= 2 {
            let spread = lags.iter().copied().fold(f64::NEG_INFINITY, f64::max)
                - lags.iter().copied().fold(f64::INFINITY, f64::min);
            worst = Some(worst.map_or(spread, |w: f64| w.max(spread)));
        }
    }
    worst
}

/// The largest spread of due times at one keyframe index.
fn due_spread(due_s: &[Vec<f64>]) -> f64 {
    let keyframes = due_s.iter().map(|d| d.len()).max().unwrap_or(0);
    (0..keyframes)
        .map(|k| {
            let at: Vec<f64> = due_s.iter().filter_map(|d| d.get(k).copied()).collect();
            at.iter().copied().fold(f64::NEG_INFINITY, f64::max)
                - at.iter().copied().fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max)
}
