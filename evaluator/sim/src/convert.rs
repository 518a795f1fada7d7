//! Conversions between our nalgebra `f64` types and rapier's glam `f32` math at
//! the boundary of the simulation. Nothing else in the crate touches glam.

use nalgebra::{Isometry3, Matrix3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};
use rapier3d::math::{Pose, Real, Rotation, Vector};

/// A nalgebra vector as a rapier vector.
pub(crate) fn vec_to_rapier(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x as Real, v.y as Real, v.z as Real)
}

/// A nalgebra point as a rapier vector.
pub(crate) fn point_to_rapier(p: &Point3<f64>) -> Vector {
    Vector::new(p.x as Real, p.y as Real, p.z as Real)
}

/// A rapier vector as a nalgebra vector.
pub(crate) fn vec_from_rapier(v: Vector) -> Vector3<f64> {
    Vector3::new(f64::from(v.x), f64::from(v.y), f64::from(v.z))
}

/// A rapier vector as a nalgebra point.
pub(crate) fn point_from_rapier(v: Vector) -> Point3<f64> {
    Point3::new(f64::from(v.x), f64::from(v.y), f64::from(v.z))
}

/// A nalgebra rotation as a rapier rotation.
pub(crate) fn rot_to_rapier(q: &UnitQuaternion<f64>) -> Rotation {
    let c = q.quaternion().coords;
    Rotation::from_xyzw(c.x as Real, c.y as Real, c.z as Real, c.w as Real).normalize()
}

/// A rapier rotation as a nalgebra rotation.
pub(crate) fn rot_from_rapier(q: Rotation) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(Quaternion::new(
        f64::from(q.w),
        f64::from(q.x),
        f64::from(q.y),
        f64::from(q.z),
    ))
}

/// A nalgebra isometry as a rapier pose.
pub(crate) fn iso_to_rapier(iso: &Isometry3<f64>) -> Pose {
    Pose::from_parts(
        vec_to_rapier(&iso.translation.vector),
        rot_to_rapier(&iso.rotation),
    )
}

/// A rapier pose as a nalgebra isometry.
pub(crate) fn iso_from_rapier(pose: &Pose) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(vec_from_rapier(pose.translation)),
        rot_from_rapier(pose.rotation),
    )
}

/// A nalgebra 3x3 matrix as a rapier matrix (column-major in both).
pub(crate) fn mat_to_rapier(m: &Matrix3<f64>) -> rapier3d::math::Matrix {
    let col = |j: usize| Vector::new(m[(0, j)] as Real, m[(1, j)] as Real, m[(2, j)] as Real);
    rapier3d::math::Matrix::from_cols(col(0), col(1), col(2))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn isometry_round_trips_through_rapier() {
        let iso = Isometry3::new(Vector3::new(0.1, -0.2, 0.3), Vector3::new(0.3, -0.1, 0.7));
        let back = iso_from_rapier(&iso_to_rapier(&iso));
        assert!((back.translation.vector - iso.translation.vector).norm() < 1e-6);
        assert!(back.rotation.angle_to(&iso.rotation) < 1e-6);
        let p = Point3::new(0.5, 0.2, -0.1);
        let a = iso * p;
        let b = point_from_rapier(iso_to_rapier(&iso).transform_point(point_to_rapier(&p)));
        assert!((a - b).norm() < 1e-6);
    }
}
