//! Footholds and the support polygon: the convex hull of the sole corners of
//! the feet on the floor, an inside test and a signed margin.
//!
//! Geometry is planar (x, y on the floor). The hull is counter-clockwise
//! (Andrew's monotone chain). The signed margin of a point is the smallest
//! signed distance to the hull's edge lines: positive inside (the distance to
//! the nearest edge), negative outside (then its magnitude is a lower bound of
//! the distance to the polygon, exact where the nearest feature is an edge).

use hoap_models::SoleRect;
use nalgebra::{Isometry3, Point3};

/// A point on the floor.
pub(crate) type P2 = [f64; 2];

/// The feet on the floor and their sole poses (a point on the sole plane under
/// the ankle, z = 0, sole flat), in world coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Support {
    pub left: Option<Isometry3<f64>>,
    pub right: Option<Isometry3<f64>>,
}

/// The centre of a sole rectangle in world coordinates, for a sole frame at `sole`.
pub(crate) fn sole_centre(rect: &SoleRect, sole: &Isometry3<f64>) -> P2 {
    let c = sole * Point3::new(rect.center_offset_x, 0.0, 0.0);
    [c.x, c.y]
}

/// The four sole corners projected on the floor.
pub(crate) fn sole_corners_2d(rect: &SoleRect, sole: &Isometry3<f64>) -> [P2; 4] {
    rect.corners(sole).map(|c| [c.x, c.y])
}

fn cross(o: P2, a: P2, b: P2) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

/// A convex polygon, counter-clockwise, without repeated or collinear vertices.
#[derive(Clone, Debug, PartialEq)]
pub struct Polygon {
    pub vertices: Vec<P2>,
}

impl Polygon {
    /// The convex hull of `points` (monotone chain).
    pub fn hull(points: &[P2]) -> Polygon {
        let mut pts: Vec<P2> = points.to_vec();
        pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
        pts.dedup();
        if pts.len() < 3 {
            return Polygon { vertices: pts };
        }
        let mut hull: Vec<P2> = Vec::with_capacity(2 * pts.len());
        for pass in 0..2 {
            let start = hull.len();
            let iter: Box<dyn Iterator<Item = &P2>> = if pass == 0 {
                Box::new(pts.iter())
            } else {
                Box::new(pts.iter().rev())
            };
            for &p in iter {
                while hull.len() >= start + 2
                    && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 1e-15
                {
                    hull.pop();
                }
                hull.push(p);
            }
            hull.pop();
        }
        Polygon { vertices: hull }
    }

    /// Smallest signed distance of `p` to the edge lines (positive inside).
    pub fn margin(&self, p: P2) -> f64 {
        let n = self.vertices.len();
        if n < 3 {
            return f64::NEG_INFINITY;
        }
        let mut m = f64::INFINITY;
        for i in 0..n {
            let a = self.vertices[i];
            let b = self.vertices[(i + 1) % n];
            let len = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
            m = m.min(cross(a, b, p) / len);
        }
        m
    }

    /// Whether `p` lies inside or on the boundary.
    pub fn contains(&self, p: P2) -> bool {
        self.margin(p) >= 0.0
    }

    /// The area centroid.
    pub fn centroid(&self) -> P2 {
        let n = self.vertices.len();
        let (mut a, mut cx, mut cy) = (0.0, 0.0, 0.0);
        for i in 0..n {
            let p = self.vertices[i];
            let q = self.vertices[(i + 1) % n];
            let c = p[0] * q[1] - q[0] * p[1];
            a += c;
            cx += (p[0] + q[0]) * c;
            cy += (p[1] + q[1]) * c;
        }
        [cx / (3.0 * a), cy / (3.0 * a)]
    }
}

/// The support polygon of the feet in `support`.
pub fn support_polygon(support: &Support, sole: &SoleRect) -> Polygon {
    let mut pts: Vec<P2> = Vec::with_capacity(8);
    for pose in [support.left, support.right].into_iter().flatten() {
        pts.extend(sole_corners_2d(sole, &pose));
    }
    Polygon::hull(&pts)
}

/// Whether two convex polygons overlap (separating axis test on edge normals).
pub(crate) fn overlap(a: &[P2], b: &[P2]) -> bool {
    for poly in [a, b] {
        let n = poly.len();
        for i in 0..n {
            let p = poly[i];
            let q = poly[(i + 1) % n];
            let axis = [q[1] - p[1], p[0] - q[0]];
            let proj = |s: &[P2]| {
                s.iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                        let d = v[0] * axis[0] + v[1] * axis[1];
                        (lo.min(d), hi.max(d))
                    })
            };
            let (a0, a1) = proj(a);
            let (b0, b1) = proj(b);
            if a1 < b0 || b1 < a0 {
                return false;
            }
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Translation3, UnitQuaternion};

    #[test]
    fn hull_of_two_feet_is_ccw_and_has_expected_margins() {
        let sole = SoleRect {
            center_offset_x: 0.011,
            half_length: 0.047,
            half_width: 0.031,
        };
        let left = Isometry3::from_parts(
            Translation3::new(0.0, 0.039, 0.0),
            UnitQuaternion::identity(),
        );
        let right = Isometry3::from_parts(
            Translation3::new(0.0, -0.039, 0.0),
            UnitQuaternion::identity(),
        );
        let both = support_polygon(
            &Support {
                left: Some(left),
                right: Some(right),
            },
            &sole,
        );
        assert_eq!(both.vertices.len(), 4);
        let c = both.centroid();
        assert!((c[0] - 0.011).abs() < 1e-12 && c[1].abs() < 1e-12);
        // Centre of the hull: 0.047 from front/back edges, 0.039 + 0.031 = 0.070 from the sides.
        assert!((both.margin(c) - 0.047).abs() < 1e-12);
        assert!(both.contains([0.05, 0.06]));
        assert!(!both.contains([0.06, 0.0]));
        assert!((both.margin([0.068, 0.0]) + 0.01).abs() < 1e-12);
        for i in 0..4 {
            let (a, b, p) = (
                both.vertices[i],
                both.vertices[(i + 1) % 4],
                both.vertices[(i + 2) % 4],
            );
            assert!(cross(a, b, p) > 0.0, "counter-clockwise");
        }
        let single = support_polygon(
            &Support {
                left: Some(left),
                right: None,
            },
            &sole,
        );
        assert!((single.margin([0.011, 0.039]) - 0.031).abs() < 1e-12);
    }

    #[test]
    fn overlap_test() {
        let sq = |x: f64, y: f64| vec![[x, y], [x + 1.0, y], [x + 1.0, y + 1.0], [x, y + 1.0]];
        assert!(overlap(&sq(0.0, 0.0), &sq(0.5, 0.5)));
        assert!(!overlap(&sq(0.0, 0.0), &sq(1.1, 0.0)));
        let diamond = vec![[1.6, 0.5], [2.1, 1.0], [1.6, 1.5], [1.1, 1.0]];
        assert!(!overlap(&sq(0.0, 0.0), &diamond));
    }
}
