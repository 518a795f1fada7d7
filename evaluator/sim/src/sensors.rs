//! What the simulation measures every step: the chest link's velocity and tilt,
//! the measured ZMP (the centre of pressure of the floor contact forces under
//! the feet), the support polygon of the feet in contact and the ZMP's margin
//! inside it, the contacts of other links with the floor, the ball's state, and
//! the force of the sit task's box on the waist.

use nalgebra::{Point2, Point3, Vector3};
use rapier3d::prelude::*;

use super::convert::point_from_rapier;

/// One step's readings.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Reading {
    /// Simulated time at the end of the step [s].
    pub time_s: f64,
    /// Chest link centre-of-mass velocity (finite difference over the step) [m/s].
    pub chest_velocity: Vector3<f64>,
    /// Chest link centre of mass [m].
    pub chest_position: Point3<f64>,
    /// Angle between the chest link's z axis and the vertical [rad].
    pub tilt_rad: f64,
    /// Height of the root (waist) link origin above the floor [m].
    pub waist_height_m: f64,
    /// Whole-robot centre of mass [m].
    pub com: Point3<f64>,
    /// Centre of pressure of the foot-floor normal forces, if any force [m].
    pub zmp: Option<Point2<f64>>,
    /// Total normal force of the floor on the feet [N].
    pub foot_force_n: f64,
    /// Signed distance of the ZMP inside the support polygon (negative outside) [m].
    pub zmp_margin_m: Option<f64>,
    /// Whether a link other than a foot presses on the floor.
    pub non_sole_floor_contact: bool,
    /// Ball centre and velocity, in the kick scene.
    pub ball: Option<(Point3<f64>, Vector3<f64>)>,
    /// Total normal force of the box on the waist (root) link's colliders, in
    /// the sit scene [N]: positive while the waist touches the box.
    pub box_force_n: f64,
}

/// The floor contact points and normal forces of the collider pairs (floor, c)
/// for every `c` in `colliders` (`floor` may be any collider: the sit task's
/// box too). A point carries force when the solver's impulse on it is positive.
pub(crate) fn floor_contacts(
    world: &PhysicsWorld,
    floor: ColliderHandle,
    colliders: &[ColliderHandle],
    out: &mut Vec<(Point3<f64>, f64)>,
) {
    let dt = f64::from(world.integration_parameters.dt);
    for &c in colliders {
        let Some(pair) = world.narrow_phase.contact_pair(floor, c) else {
            continue;
        };
        let Some(rigid) = pair.rigid() else { continue };
        let pose1 = world.colliders[pair.collider1].position();
        for manifold in rigid.solver_manifolds() {
            for pt in &manifold.points {
                let impulse = f64::from(pt.data.impulse);
                if impulse > 0.0 {
                    let p = point_from_rapier(pose1.transform_point(pt.local_p1));
                    out.push((p, impulse / dt));
                }
            }
        }
    }
}

/// Whether any collider of `colliders` carries a contact force from the floor.
pub(crate) fn touches_floor(
    world: &PhysicsWorld,
    floor: ColliderHandle,
    colliders: &[ColliderHandle],
) -> bool {
    colliders.iter().any(|&c| {
        world
            .narrow_phase
            .contact_pair(floor, c)
            .and_then(|pair| pair.rigid())
            .is_some_and(|rigid| {
                rigid
                    .solver_manifolds()
                    .iter()
                    .any(|m| m.points.iter().any(|pt| pt.data.impulse > 0.0))
            })
    })
}

/// Centre of pressure of weighted points (x, y), if the total force is positive.
pub(crate) fn centre_of_pressure(points: &[(Point3<f64>, f64)]) -> Option<(Point2<f64>, f64)> {
    let total: f64 = points.iter().map(|(_, f)| f).sum();
    if total <= 0.0 {
        return None;
    }
    let x = points.iter().map(|(p, f)| p.x * f).sum::<f64>() / total;
    let y = points.iter().map(|(p, f)| p.y * f).sum::<f64>() / total;
    Some((Point2::new(x, y), total))
}

/// Convex hull (counter-clockwise, no collinear points) of 2D points: Andrew's monotone chain.
pub(crate) fn convex_hull(points: &[Point2<f64>]) -> Vec<Point2<f64>> {
    let mut pts: Vec<Point2<f64>> = points.to_vec();
    pts.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    pts.dedup_by(|a, b| (a.x - b.x).abs() < 1e-9 && (a.y - b.y).abs() < 1e-9);
    if pts.len() < 3 {
        return pts;
    }
    let cross = |o: &Point2<f64>, a: &Point2<f64>, b: &Point2<f64>| {
        (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x)
    };
    let mut hull: Vec<Point2<f64>> = Vec::with_capacity(pts.len() * 2);
    for p in &pts {
        while hull.len() >= 2 && cross(&hull[hull.len() - 2], &hull[hull.len() - 1], p) <= 0.0 {
            hull.pop();
        }
        hull.push(*p);
    }
    let lower_len = hull.len() + 1;
    for p in pts.iter().rev().skip(1) {
        while hull.len() >= lower_len
            && cross(&hull[hull.len() - 2], &hull[hull.len() - 1], p) <= 0.0
        {
            hull.pop();
        }
        hull.push(*p);
    }
    hull.pop();
    hull
}

/// Signed distance of `p` inside a counter-clockwise convex polygon (negative
/// outside: then the distance to the nearest edge line, a lower bound of the
/// true distance). Polygons of fewer than 3 points have no inside: `None`.
pub(crate) fn polygon_margin(hull: &[Point2<f64>], p: &Point2<f64>) -> Option<f64> {
    if hull.len() < 3 {
        return None;
    }
    let mut margin = f64::INFINITY;
    for i in 0..hull.len() {
        let a = hull[i];
        let b = hull[(i + 1) % hull.len()];
        let e = b - a;
        let len = e.norm();
        if len < 1e-12 {
            continue;
        }
        // Left of a counter-clockwise edge is inside.
        let d = (e.x * (p.y - a.y) - e.y * (p.x - a.x)) / len;
        margin = margin.min(d);
    }
    Some(margin)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hull_and_margin_of_a_square() {
        let pts: Vec<Point2<f64>> = [
            (0.0, 0.0),
            (1.0, 0.0),
            (1.0, 1.0),
            (0.0, 1.0),
            (0.5, 0.5),
            (0.5, 0.0),
        ]
        .iter()
        .map(|&(x, y)| Point2::new(x, y))
        .collect();
        let hull = convex_hull(&pts);
        assert_eq!(hull.len(), 4);
        let m = polygon_margin(&hull, &Point2::new(0.5, 0.25)).unwrap();
        assert!((m - 0.25).abs() < 1e-12);
        let m = polygon_margin(&hull, &Point2::new(1.5, 0.5)).unwrap();
        assert!((m + 0.5).abs() < 1e-12);
    }

    #[test]
    fn centre_of_pressure_weights_points_by_force() {
        let pts = [
            (Point3::new(0.0, 0.0, 0.0), 1.0),
            (Point3::new(1.0, 2.0, 0.0), 3.0),
        ];
        let (c, f) = centre_of_pressure(&pts).unwrap();
        assert!((c.x - 0.75).abs() < 1e-12 && (c.y - 1.5).abs() < 1e-12 && (f - 4.0).abs() < 1e-12);
        assert!(centre_of_pressure(&[]).is_none());
    }
}
