//! Speed of forward kinematics, centre of mass and leg IK on the built-in
//! HOAP-1 (`cargo bench -p hoap-models`). Plain timing loops; prints ns/call.

use std::hint::black_box;
use std::time::Instant;

use hoap_models::{JOINT_COUNT, LinkPoses, Robot, Side};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};

fn time(name: &str, iterations: usize, mut f: impl FnMut(usize)) {
    for i in 0..iterations / 10 {
        f(i);
    }
    let start = Instant::now();
    for i in 0..iterations {
        f(i);
    }
    let ns = start.elapsed().as_nanos() as f64 / iterations as f64;
    println!("{name:<40} {ns:>9.1} ns/call");
}

fn main() {
    let robot = Robot::hoap1();
    let n = 1_000_000;
    let waist = Isometry3::from_parts(
        Translation3::new(0.01, 0.0, 0.22),
        UnitQuaternion::from_euler_angles(0.02, 0.05, 0.1),
    );
    let qs: Vec<[f64; JOINT_COUNT]> = (0..64)
        .map(|k| std::array::from_fn(|i| 0.01 * ((k * 7 + i) % 13) as f64))
        .collect();
    let mut poses = LinkPoses::new();
    time("forward_kinematics_into", n, |i| {
        robot.forward_kinematics_into(black_box(&waist), &qs[i % 64], &mut poses);
        black_box(&poses);
    });
    time("forward_kinematics (allocating)", n, |i| {
        black_box(robot.forward_kinematics(black_box(&waist), &qs[i % 64]));
    });
    robot.forward_kinematics_into(&waist, &qs[0], &mut poses);
    time("center_of_mass", n, |_| {
        black_box(robot.center_of_mass(black_box(&poses)));
    });
    let soles: Vec<Isometry3<f64>> = qs
        .iter()
        .map(|q| {
            let p = robot.forward_kinematics(&waist, q);
            robot.sole_pose(Side::Left, &p)
        })
        .collect();
    time("leg_ik", n, |i| {
        black_box(robot.leg_ik(Side::Left, black_box(&waist), &soles[i % 64])).ok();
    });
}
