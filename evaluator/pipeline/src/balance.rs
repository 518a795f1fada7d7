//! Nishiwaki's iterative waist correction (Nishiwaki et al. 2002; the paper's
//! eq. 1): find the waist's horizontal trajectory whose multibody ZMP follows
//! the desired ZMP, with the legs re-solved by IK for the fixed feet.
//!
//! Each iteration: solve both legs by IK in every frame, compute the link
//! centres of mass by forward kinematics, the multibody ZMP (`zmp`), and its
//! error e = p_desired − p_computed; then solve the cart-table system
//! a_i dx_{i−1} + b_i dx_i + a_i dx_{i+1} = e_i, a_i = −h_i / (g_i dt²),
//! b_i = 1 + 2 h_i / (g_i dt²) (h_i: CoM height above the floor, g_i = g + z̈_com
//! clamped to ≥ 1 m/s², the vertical-acceleration compensation) by the Thomas
//! algorithm, separately for x and y, and move the waist by dx. Repeat until
//! max |e| ≤ the tolerance.
//!
//! Decisions: the initial waist trajectory puts each frame's static centre of
//! mass over its desired ZMP (one static correction per frame). The ends use
//! the zero-velocity condition (dx_{−1} = dx_0, dx_n = dx_{n−1}, i.e. b += a in
//! the first and last rows), consistent with the ZMP's rest padding. Each
//! frame's accumulated correction is clamped to 0.2 m as a divergence guard
//! (choreonoid's WaistBalancer clamps at 1 m); an iteration that makes the
//! error grow past 1 m is reported as not converged.
//!
//! A limit of the method, reported as `PlanReport::rest_zmp_offset_m`: a
//! motion whose desired ZMP starts moving at t = 0 needs its centre of mass to
//! move first (the cart-table's preview). The solution starts with the centre
//! of mass a few millimetres off the desired ZMP (about 5 mm for the kick) and
//! a velocity of a fraction of a mm/s; under the rest padding the computed ZMP
//! still tracks within the tolerance, but a robot truly at rest in the first
//! frame has its ZMP at that offset until it moves (well inside the support
//! polygon: its margin there is over 40 mm). Likewise at the end.

use hoap_models::{Robot, Side, leg_joints};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

use super::feasibility::Infeasible;
use super::schedule::FrameRef;
use super::thomas;
use super::zmp::{ZmpSample, multibody_zmp};
use super::{JointVector, PipelineSettings};
use hoap_evaluation::LethalReason;

/// Largest accumulated horizontal waist correction [m].
pub(crate) const MAX_CORRECTION_M: f64 = 0.2;

/// The balanced motion: per frame the waist pose, joints and ZMP samples.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Balanced {
    pub waist: Vec<Isometry3<f64>>,
    pub q: Vec<JointVector>,
    pub samples: Vec<ZmpSample>,
    /// Corrections applied until the tolerance was met.
    pub iterations: usize,
    /// max |desired − computed| after the last correction [m].
    pub max_error_m: f64,
}

/// Reusable buffers, so that repeated plans do not allocate per frame.
///
/// Speed: only the legs change between iterations. The upper body (the root
/// link and the arms) is fixed relative to the waist in each frame, so its
/// link centres are computed once per plan (relative to the waist position)
/// and only translated afterwards; each iteration runs IK and forward
/// kinematics of the two legs only.
#[derive(Clone, Debug, Default)]
pub struct Balancer {
    poses: Vec<Isometry3<f64>>,
    /// Links whose pose does not depend on the legs (root and arms), then leg links.
    upper_links: Vec<usize>,
    leg_joints: Vec<usize>,
    /// Masses in the order of `points` (upper links, then leg links).
    masses: Vec<f64>,
    /// Upper-body link centres relative to the waist position, per frame.
    upper_rel: Vec<Vector3<f64>>,
    points: Vec<Point3<f64>>,
    lower: Vec<f64>,
    diag: Vec<f64>,
    upper: Vec<f64>,
    rhs_x: Vec<f64>,
    rhs_y: Vec<f64>,
}

fn waist_pose(r: &FrameRef, xy: [f64; 2]) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::new(xy[0], xy[1], r.waist_z), r.waist_rotation)
}

fn joint_step(robot: &Robot, poses: &mut [Isometry3<f64>], j: usize, angle: f64) {
    let joint = &robot.joints[j];
    let turn = UnitQuaternion::from_axis_angle(&joint.axis, angle);
    poses[joint.child_link] = poses[joint.parent_link] * joint.origin * turn;
}

impl Balancer {
    /// Solves the legs and fills `q` for one frame; IK failures are infeasible.
    fn legs(
        robot: &Robot,
        r: &FrameRef,
        waist: &Isometry3<f64>,
        q: &mut JointVector,
    ) -> Result<(), Infeasible> {
        for side in Side::BOTH {
            let angles = robot
                .leg_ik_unchecked(side, waist, &r.soles[side.index()])
                .map_err(|e| {
                    Infeasible::new(LethalReason::IkUnreachable, r.time_s, e.to_string())
                })?;
            for (&j, a) in leg_joints(side).iter().zip(angles) {
                q[j] = a;
            }
        }
        Ok(())
    }

    fn arms(r: &FrameRef, q: &mut JointVector) {
        for (j, a) in (6..10).chain(16..20).zip(r.arms) {
            q[j] = a;
        }
    }

    /// Sorts links into upper body and legs, and computes the upper body's
    /// link centres relative to the waist in every frame.
    fn prepare(&mut self, robot: &Robot, refs: &[FrameRef], q: &[JointVector]) {
        let links = robot.links.len();
        let leg: Vec<usize> = Side::BOTH.iter().flat_map(|&s| leg_joints(s)).collect();
        let mut is_leg_link = vec![false; links];
        self.leg_joints.clear();
        for (j, joint) in robot.joints.iter().enumerate() {
            if leg.contains(&j) || is_leg_link[joint.parent_link] {
                is_leg_link[joint.child_link] = true;
                self.leg_joints.push(j);
            }
        }
        self.upper_links.clear();
        self.upper_links
            .extend((0..links).filter(|&l| !is_leg_link[l]));
        self.masses.clear();
        self.masses
            .extend(self.upper_links.iter().map(|&l| robot.links[l].mass));
        self.masses.extend(
            self.leg_joints
                .iter()
                .map(|&j| robot.links[robot.joints[j].child_link].mass),
        );
        self.poses.clear();
        self.poses.resize(links, Isometry3::identity());
        self.upper_rel.clear();
        for (r, q) in refs.iter().zip(q) {
            self.poses[0] = Isometry3::from_parts(Translation3::identity(), r.waist_rotation);
            for (j, joint) in robot.joints.iter().enumerate() {
                if !is_leg_link[joint.child_link] {
                    joint_step(robot, &mut self.poses, j, q[j]);
                }
            }
            for &l in &self.upper_links {
                self.upper_rel
                    .push((self.poses[l] * Point3::from(robot.links[l].com)).coords);
            }
        }
    }

    /// Leg IK and leg forward kinematics of frame `i`; appends its link centres to `points`.
    fn frame_points(
        &mut self,
        robot: &Robot,
        r: &FrameRef,
        i: usize,
        waist: &Isometry3<f64>,
        q: &mut JointVector,
    ) -> Result<(), Infeasible> {
        Self::legs(robot, r, waist, q)?;
        let u = self.upper_links.len();
        let t = waist.translation.vector;
        for rel in &self.upper_rel[i * u..(i + 1) * u] {
            self.points.push(Point3::from(rel + t));
        }
        self.poses[0] = *waist;
        for &j in &self.leg_joints {
            joint_step(robot, &mut self.poses, j, q[j]);
            let child = robot.joints[j].child_link;
            self.points
                .push(self.poses[child] * Point3::from(robot.links[child].com));
        }
        Ok(())
    }

    /// The centre of mass of the points of the last frame pushed.
    fn last_com(&self) -> Point3<f64> {
        let n = self.masses.len();
        let pts = &self.points[self.points.len() - n..];
        let total: f64 = self.masses.iter().sum();
        let sum = pts
            .iter()
            .zip(&self.masses)
            .fold(Vector3::zeros(), |acc, (p, m)| acc + p.coords * *m);
        Point3::from(sum / total)
    }

    /// IK + FK of every frame into `self.points`, then the ZMP samples.
    fn evaluate(
        &mut self,
        robot: &Robot,
        refs: &[FrameRef],
        out: &mut Balanced,
        settings: &PipelineSettings,
    ) -> Result<(), Infeasible> {
        self.points.clear();
        for (i, r) in refs.iter().enumerate() {
            let waist = out.waist[i];
            self.frame_points(robot, r, i, &waist, &mut out.q[i])?;
        }
        multibody_zmp(
            &self.masses,
            &self.points,
            settings.dt,
            settings.gravity,
            &mut out.samples,
        );
        Ok(())
    }

    /// Runs the correction to convergence.
    pub fn balance(
        &mut self,
        robot: &Robot,
        refs: &[FrameRef],
        settings: &PipelineSettings,
    ) -> Result<Balanced, Infeasible> {
        let n = refs.len();
        let mut out = Balanced {
            waist: refs.iter().map(|r| waist_pose(r, r.zmp_desired)).collect(),
            q: vec![[0.0; 20]; n],
            samples: vec![ZmpSample::default(); n],
            iterations: 0,
            max_error_m: f64::INFINITY,
        };
        let mut xy: Vec<[f64; 2]> = refs.iter().map(|r| r.zmp_desired).collect();
        for (i, r) in refs.iter().enumerate() {
            Self::arms(r, &mut out.q[i]);
        }
        self.prepare(robot, refs, &out.q);
        // Initial guess: each frame's static centre of mass over its desired ZMP.
        for (i, r) in refs.iter().enumerate() {
            self.points.clear();
            let waist = out.waist[i];
            self.frame_points(robot, r, i, &waist, &mut out.q[i])?;
            let com = self.last_com();
            xy[i][0] += r.zmp_desired[0] - com.x;
            xy[i][1] += r.zmp_desired[1] - com.y;
            out.waist[i] = waist_pose(r, xy[i]);
        }
        let base: Vec<[f64; 2]> = xy.clone();
        for iteration in 0..=settings.max_iterations {
            self.evaluate(robot, refs, &mut out, settings)?;
            let mut max_error: f64 = 0.0;
            self.rhs_x.clear();
            self.rhs_y.clear();
            for (r, s) in refs.iter().zip(&out.samples) {
                let ex = r.zmp_desired[0] - s.zmp[0];
                let ey = r.zmp_desired[1] - s.zmp[1];
                max_error = max_error.max(ex.hypot(ey));
                self.rhs_x.push(ex);
                self.rhs_y.push(ey);
            }
            out.max_error_m = max_error;
            out.iterations = iteration;
            if !max_error.is_finite() || max_error > 1.0 {
                break;
            }
            if max_error <= settings.zmp_tolerance_m {
                return Ok(out);
            }
            if iteration == settings.max_iterations {
                break;
            }
            self.correct(refs, &out.samples, settings, &base, &mut xy);
            for (i, r) in refs.iter().enumerate() {
                out.waist[i] = waist_pose(r, xy[i]);
            }
        }
        Err(Infeasible::new(
            LethalReason::ZmpNotConverged,
            0.0,
            format!(
                "ZMP error {:.2} mm after {} iterations (tolerance {:.2} mm)",
                out.max_error_m * 1e3,
                out.iterations,
                settings.zmp_tolerance_m * 1e3
            ),
        ))
    }

    /// One Thomas solve per axis; moves `xy` by the correction.
    fn correct(
        &mut self,
        refs: &[FrameRef],
        samples: &[ZmpSample],
        settings: &PipelineSettings,
        base: &[[f64; 2]],
        xy: &mut [[f64; 2]],
    ) {
        let n = refs.len();
        let dt2 = settings.dt * settings.dt;
        self.lower.clear();
        self.diag.clear();
        for s in samples {
            let g = (settings.gravity + s.com_ddz).max(1.0);
            let c = s.com[2] / (g * dt2);
            self.lower.push(-c);
            self.diag.push(1.0 + 2.0 * c);
        }
        self.diag[0] += self.lower[0];
        self.diag[n - 1] += self.lower[n - 1];
        self.upper.clear();
        self.upper.extend_from_slice(&self.lower);
        thomas::solve_in_place(&self.lower, &self.diag, &mut self.upper, &mut self.rhs_x);
        self.upper.clear();
        self.upper.extend_from_slice(&self.lower);
        thomas::solve_in_place(&self.lower, &self.diag, &mut self.upper, &mut self.rhs_y);
        for i in 0..n {
            for (axis, dx) in [(0, self.rhs_x[i]), (1, self.rhs_y[i])] {
                let total =
                    (xy[i][axis] + dx - base[i][axis]).clamp(-MAX_CORRECTION_M, MAX_CORRECTION_M);
                xy[i][axis] = base[i][axis] + total;
            }
        }
    }
}
