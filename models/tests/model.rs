//! The built-in HOAP-1 model: structure, masses, the standing pose, forward
//! kinematics and centre of mass, and the load errors of bad URDFs.

use hoap_models::{
    HOAP1_URDF, JOINT_COUNT, JOINT_NAMES, ModelError, Robot, Side, arm_joints, leg_joints,
};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

const EPS: f64 = 1e-12;

#[test]
fn hoap1_has_the_twenty_joints_in_order() {
    let robot = Robot::hoap1();
    assert_eq!(robot.joints.len(), JOINT_COUNT);
    assert_eq!(robot.links.len(), JOINT_COUNT + 1);
    assert_eq!(robot.links[0].name, "waist");
    for (i, joint) in robot.joints.iter().enumerate() {
        assert_eq!(joint.name, JOINT_NAMES[i]);
        assert_eq!(joint.child_link, i + 1);
        assert_eq!(robot.links[i + 1].parent_joint, Some(i));
        assert!(joint.lower < joint.upper, "{}", joint.name);
        assert_eq!(joint.effort, 9.0);
        assert_eq!(joint.velocity, 5.0);
    }
    assert_eq!(robot.links[robot.foot_link(Side::Right)].name, "r_foot");
    assert_eq!(robot.links[robot.foot_link(Side::Left)].name, "l_foot");
}

#[test]
fn limits_follow_the_reference_and_mirror() {
    let robot = Robot::hoap1();
    let deg = |j: usize| {
        (
            robot.joints[j].lower.to_degrees(),
            robot.joints[j].upper.to_degrees(),
        )
    };
    let close = |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).abs() < 1e-9 && (a.1 - b.1).abs() < 1e-9;
    let l = leg_joints(Side::Left);
    let r = leg_joints(Side::Right);
    let expected_left = [
        (-30.0, 90.0),
        (-20.0, 30.0),
        (-115.0, 70.0),
        (0.0, 120.0),
        (-60.0, 60.0),
        (-18.0, 18.0),
    ];
    for k in 0..6 {
        assert!(
            close(deg(l[k]), expected_left[k]),
            "{} {:?}",
            JOINT_NAMES[l[k]],
            deg(l[k])
        );
        let mirrored = if k == 0 || k == 1 || k == 5 {
            (-expected_left[k].1, -expected_left[k].0)
        } else {
            expected_left[k]
        };
        assert!(
            close(deg(r[k]), mirrored),
            "{} {:?}",
            JOINT_NAMES[r[k]],
            deg(r[k])
        );
    }
    let la = arm_joints(Side::Left);
    let ra = arm_joints(Side::Right);
    assert!(close(deg(la[1]), (0.0, 95.0)));
    assert!(close(deg(ra[1]), (-95.0, 0.0)));
    assert!(close(deg(la[3]), (-90.0, 1.0)));
    // The robot's shoulder pitch range [-90, 150] is relative to the arm held
    // forward; this model's zero has the arms down.
    assert!(close(deg(la[0]), (-180.0, 60.0)));
}

#[test]
fn total_mass_is_hoap1s() {
    let robot = Robot::hoap1();
    assert!(
        (robot.total_mass() - 5.885).abs() < 0.05,
        "{}",
        robot.total_mass()
    );
    assert!(robot.links.iter().all(|l| l.mass > 0.0));
    let mass = |name: &str| robot.links[robot.link_index(name).unwrap()].mass;
    assert!((mass("waist") - 2.3674).abs() < EPS);
    // Each limb keeps the source's total mass.
    let leg: f64 = [
        "r_hip_yaw_link",
        "r_hip_roll_link",
        "r_thigh",
        "r_shank",
        "r_ankle_pitch_link",
        "r_foot",
    ]
    .iter()
    .map(|n| mass(n))
    .sum();
    assert!((leg - (0.717 + 0.286 + 0.321)).abs() < 1e-9);
    let arm: f64 = [
        "l_shoulder_pitch_link",
        "l_shoulder_roll_link",
        "l_upper_arm",
        "l_forearm",
    ]
    .iter()
    .map(|n| mass(n))
    .sum();
    assert!((arm - (0.314 + 0.121)).abs() < 1e-9);
}

#[test]
fn geometry_matches_the_reference() {
    let robot = Robot::hoap1();
    assert!((robot.ankle_height() - 0.040).abs() < EPS);
    assert!((robot.sole.center_offset_x - 0.011).abs() < EPS);
    assert!((robot.sole.half_length - 0.047).abs() < EPS);
    assert!((robot.sole.half_width - 0.031).abs() < EPS);
    for side in Side::BOTH {
        let leg = robot.leg(side);
        assert!((leg.thigh - 0.097).abs() < EPS);
        assert!((leg.shank - 0.100).abs() < EPS);
        assert!((leg.hip_offset - Vector3::new(0.0, side.sign() * 0.039, 0.0)).norm() < EPS);
    }
}

#[test]
fn zero_pose_stands_on_flat_soles_with_the_com_inside_the_support() {
    let robot = Robot::hoap1();
    let stand = robot.standing_pose();
    assert!((stand.waist.translation.z - 0.237).abs() < EPS);
    assert!(stand.q.iter().all(|&a| a == 0.0));
    let poses = robot.forward_kinematics(&stand.waist, &stand.q);
    let mut corners = Vec::new();
    for side in Side::BOTH {
        let sole = robot.sole_pose(side, &poses);
        assert!(
            sole.translation.z.abs() < EPS,
            "{side} sole z {}",
            sole.translation.z
        );
        assert!(sole.rotation.angle() < EPS, "{side} sole tilted");
        assert!((sole.translation.y - side.sign() * 0.039).abs() < EPS);
        assert!(sole.translation.x.abs() < EPS);
        let c = robot.sole_corners(side, &sole);
        for k in 0..4 {
            assert!(c[k].z.abs() < EPS);
            let (a, b, d) = (c[k], c[(k + 1) % 4], c[(k + 2) % 4]);
            let turn = (b.x - a.x) * (d.y - b.y) - (b.y - a.y) * (d.x - b.x);
            assert!(
                turn > 0.0,
                "corners must be counter-clockwise seen from above"
            );
        }
        // The foot's collision box bottom is the sole rectangle.
        let foot = &robot.links[robot.foot_link(side)];
        let b = &foot.collision[0];
        let bottom = b.origin.translation.vector.z - b.half_extents.z;
        assert!((bottom + 0.040).abs() < EPS);
        corners.extend(c);
    }
    // Both soles span the same x range side by side, so the support polygon
    // (their convex hull) is the bounding rectangle of the eight corners.
    let min_x = corners.iter().map(|p| p.x).fold(f64::INFINITY, f64::min);
    let max_x = corners
        .iter()
        .map(|p| p.x)
        .fold(f64::NEG_INFINITY, f64::max);
    let min_y = corners.iter().map(|p| p.y).fold(f64::INFINITY, f64::min);
    let max_y = corners
        .iter()
        .map(|p| p.y)
        .fold(f64::NEG_INFINITY, f64::max);
    assert!((min_x + 0.036).abs() < EPS && (max_x - 0.058).abs() < EPS);
    assert!((max_y - 0.070).abs() < EPS && (min_y + 0.070).abs() < EPS);
    let com = robot.center_of_mass(&poses);
    assert!(
        com.x > min_x && com.x < max_x,
        "CoM x {} outside [{min_x}, {max_x}]",
        com.x
    );
    assert!(com.y > min_y && com.y < max_y, "CoM y {}", com.y);
    // Symmetric model: the CoM is on the mid-plane; it is also inside each sole's x range.
    assert!(com.y.abs() < 1e-9);
    assert!(com.z > 0.2 && com.z < 0.3, "CoM height {}", com.z);
}

#[test]
fn forward_kinematics_chains_the_joints() {
    let robot = Robot::hoap1();
    let waist = Isometry3::from_parts(
        Translation3::new(0.1, -0.2, 0.3),
        UnitQuaternion::from_euler_angles(0.1, -0.2, 0.3),
    );
    let mut q = [0.0; JOINT_COUNT];
    let knee = leg_joints(Side::Left)[3];
    q[knee] = 0.5;
    q[leg_joints(Side::Left)[2]] = -0.25;
    let poses = robot.forward_kinematics(&waist, &q);
    // The left ankle: hip, then the thigh pitched by -0.25, then the shank by -0.25 + 0.5.
    let hip = Vector3::new(0.0, 0.039, 0.0);
    let thigh = UnitQuaternion::from_euler_angles(0.0, -0.25, 0.0) * Vector3::new(0.0, 0.0, -0.097);
    let shank = UnitQuaternion::from_euler_angles(0.0, 0.25, 0.0) * Vector3::new(0.0, 0.0, -0.100);
    let expected = waist * Point3::from(hip + thigh + shank);
    let ankle = poses[robot.foot_link(Side::Left)].translation.vector;
    assert!((ankle - expected.coords).norm() < EPS);
    // The right foot did not move relative to the waist.
    let right = waist.inverse() * poses[robot.foot_link(Side::Right)];
    assert!((right.translation.vector - Vector3::new(0.0, -0.039, -0.197)).norm() < EPS);

    let mut buffer = hoap_models::LinkPoses::new();
    robot.forward_kinematics_into(&waist, &q, &mut buffer);
    assert_eq!(buffer, poses);
}

#[test]
fn center_of_mass_is_the_mass_weighted_link_coms() {
    let robot = Robot::hoap1();
    let mut q = [0.0; JOINT_COUNT];
    for (i, a) in q.iter_mut().enumerate() {
        *a = 0.05 * (i as f64 % 7.0) - 0.1;
    }
    let poses = robot.forward_kinematics(&Isometry3::translation(0.0, 0.0, 0.237), &q);
    let coms = robot.link_com_world(&poses);
    let mut sum = Vector3::zeros();
    for (link, c) in robot.links.iter().zip(&coms) {
        sum += c.coords * link.mass;
    }
    let com = robot.center_of_mass(&poses);
    assert!((sum / robot.total_mass() - com.coords).norm() < EPS);
    // Moving the waist moves the CoM rigidly.
    let shifted = robot.forward_kinematics(&Isometry3::translation(0.01, 0.02, 0.237), &q);
    let moved = robot.center_of_mass(&shifted);
    assert!((moved - com - Vector3::new(0.01, 0.02, 0.0)).norm() < EPS);
}

#[test]
fn inertias_are_symmetric_and_positive() {
    let robot = Robot::hoap1();
    for link in &robot.links {
        assert!(
            (link.inertia - link.inertia.transpose()).norm() < 1e-15,
            "{}",
            link.name
        );
        let eig = link.inertia.symmetric_eigenvalues();
        assert!(eig.iter().all(|&e| e > 0.0), "{}", link.name);
        assert!(
            !link.collision.is_empty(),
            "{} has no collision box",
            link.name
        );
    }
}

// ---- load errors ----

fn expect_err(text: &str) -> ModelError {
    match Robot::from_urdf_str(text, "test.urdf") {
        Ok(_) => panic!("loaded a bad URDF"),
        Err(e) => {
            assert_eq!(e.file(), "test.urdf");
            assert!(e.to_string().contains("test.urdf"), "{e}");
            e
        }
    }
}

#[test]
fn missing_file_names_the_file() {
    let err =
        Robot::from_urdf_file(std::path::Path::new("/nonexistent/dir/robot.urdf")).unwrap_err();
    assert!(matches!(err, ModelError::Read { .. }));
    assert!(
        err.to_string().contains("/nonexistent/dir/robot.urdf"),
        "{err}"
    );
}

#[test]
fn malformed_xml_names_the_file() {
    let err = expect_err("<robot name=\"x\">\n  <link name=\"waist\">\n</robot");
    assert!(matches!(err, ModelError::Parse { .. }), "{err:?}");
    let err = expect_err("not xml at all");
    assert!(matches!(err, ModelError::Parse { .. }), "{err:?}");
}

#[test]
fn file_on_disk_loads_like_the_built_in_model() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("hoap1/hoap1.urdf");
    let robot = Robot::from_urdf_file(&path).unwrap();
    let builtin = Robot::hoap1();
    assert_eq!(robot.links, builtin.links);
    assert_eq!(robot.joints, builtin.joints);
    assert_eq!(robot.source, path.display().to_string());
}

#[test]
fn missing_joint_is_named() {
    let start = HOAP1_URDF.find("<joint name=\"l_knee\"").unwrap();
    let end = start + HOAP1_URDF[start..].find("</joint>").unwrap() + "</joint>".len();
    let text = format!("{}{}", &HOAP1_URDF[..start], &HOAP1_URDF[end..]);
    match expect_err(&text) {
        ModelError::MissingJoint { joint, index, .. } => {
            assert_eq!(joint, "l_knee");
            assert_eq!(index, 13);
        }
        e => panic!("{e:?}"),
    }
}

#[test]
fn extra_joint_is_named() {
    let text = HOAP1_URDF.replace(
        "</robot>",
        "<link name=\"camera\"><inertial><mass value=\"0.1\"/><inertia ixx=\"1e-5\" iyy=\"1e-5\" izz=\"1e-5\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>\
         <joint name=\"neck\" type=\"revolute\"><parent link=\"waist\"/><child link=\"camera\"/><axis xyz=\"0 0 1\"/>\
         <limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint></robot>",
    );
    match expect_err(&text) {
        ModelError::UnexpectedJoint { joint, .. } => assert_eq!(joint, "neck"),
        e => panic!("{e:?}"),
    }
}

#[test]
fn non_revolute_joint_is_refused() {
    let text = HOAP1_URDF.replacen(
        "<joint name=\"r_elbow\" type=\"revolute\">",
        "<joint name=\"r_elbow\" type=\"fixed\">",
        1,
    );
    match expect_err(&text) {
        ModelError::NotRevolute { joint, kind, .. } => {
            assert_eq!(joint, "r_elbow");
            assert_eq!(kind, "fixed");
        }
        e => panic!("{e:?}"),
    }
}

#[test]
fn bad_mass_is_refused() {
    let text = HOAP1_URDF.replacen("<mass value=\"0.286\"/>", "<mass value=\"-1\"/>", 1);
    match expect_err(&text) {
        ModelError::BadLink { link, .. } => assert_eq!(link, "r_shank"),
        e => panic!("{e:?}"),
    }
}

#[test]
fn joints_out_of_order_are_refused() {
    let a = "<joint name=\"r_hip_yaw\"";
    let b = "<joint name=\"r_hip_roll\"";
    let text = HOAP1_URDF.replace(a, "@A@").replace(b, a).replace("@A@", b);
    match expect_err(&text) {
        ModelError::JointOrder {
            index,
            expected,
            found,
            ..
        } => {
            assert_eq!(index, 0);
            assert_eq!(expected, "r_hip_yaw");
            assert_eq!(found, "r_hip_roll");
        }
        e => panic!("{e:?}"),
    }
}

#[test]
fn a_leg_unfit_for_the_analytic_ik_is_refused() {
    // Tilt the left knee axis.
    let start = HOAP1_URDF.find("<joint name=\"l_knee\"").unwrap();
    let axis = start
        + HOAP1_URDF[start..]
            .find("<axis xyz=\"0.0 1.0 0.0\"/>")
            .unwrap();
    let text = format!(
        "{}<axis xyz=\"0.0 1.0 0.1\"/>{}",
        &HOAP1_URDF[..axis],
        &HOAP1_URDF[axis + "<axis xyz=\"0.0 1.0 0.0\"/>".len()..]
    );
    match expect_err(&text) {
        ModelError::LegGeometry { joint, side, .. } => {
            assert_eq!(joint, "l_knee");
            assert_eq!(side, Side::Left);
        }
        e => panic!("{e:?}"),
    }
}

#[test]
fn malformed_xml_reports_the_line() {
    match expect_err("<robot name=\"x\">\n  <link name=\"waist\">\n</robot") {
        ModelError::Parse { line, message, .. } => {
            assert!(line.is_some(), "{message}");
            assert!(line.unwrap() <= 3, "{line:?} {message}");
        }
        e => panic!("{e:?}"),
    }
    match expect_err("<robot name=\"x\">\n<link name=\"a\">\n</robot>\n") {
        ModelError::Parse { line, .. } => assert!(line.is_some()),
        e => panic!("{e:?}"),
    }
}

#[test]
fn collision_boxes_do_not_touch_in_the_zero_pose() {
    let robot = Robot::hoap1();
    let stand = robot.standing_pose();
    let poses = robot.forward_kinematics(&stand.waist, &stand.q);
    // In the zero pose every box is axis-aligned, so world AABBs are exact.
    let mut boxes = Vec::new();
    for (i, link) in robot.links.iter().enumerate() {
        for b in &link.collision {
            let pose = poses[i] * b.origin;
            assert!(pose.rotation.angle() < EPS);
            let c = pose.translation.vector;
            boxes.push((link.name.as_str(), c - b.half_extents, c + b.half_extents));
        }
    }
    for (k, a) in boxes.iter().enumerate() {
        for b in &boxes[k + 1..] {
            // Boxes of one link are one rigid body and may touch.
            let overlap = a.0 != b.0 && (0..3).all(|d| a.1[d] < b.2[d] && b.1[d] < a.2[d]);
            assert!(!overlap, "{} and {} overlap", a.0, b.0);
        }
        // Nothing below the floor; the soles are on it.
        assert!(a.1.z > -EPS, "{} below the floor", a.0);
    }
}

#[test]
fn every_link_is_drawn_as_it_collides() {
    // The viewer draws the <visual> shapes: they must be the <collision> ones.
    let urdf = urdf_rs::read_from_string(HOAP1_URDF).expect("the URDF parses");
    let mut boxes = 0;
    for link in &urdf.links {
        assert!(!link.collision.is_empty(), "{} has no collision", link.name);
        assert_eq!(
            link.visual.len(),
            link.collision.len(),
            "{}: visuals and collisions",
            link.name
        );
        for (v, c) in link.visual.iter().zip(&link.collision) {
            assert_eq!(v.origin.xyz.0, c.origin.xyz.0, "{} origin", link.name);
            assert_eq!(v.origin.rpy.0, c.origin.rpy.0, "{} rpy", link.name);
            match (&v.geometry, &c.geometry) {
                (urdf_rs::Geometry::Box { size: a }, urdf_rs::Geometry::Box { size: b }) => {
                    assert_eq!(a.0, b.0, "{} box size", link.name);
                    boxes += 1;
                }
                (a, b) => panic!("{}: visual {a:?} vs collision {b:?}", link.name),
            }
            assert!(v.material.is_some(), "{} visual has a colour", link.name);
        }
    }
    // 21 links: the waist has three boxes, every other link one.
    assert_eq!(boxes, 23);
}
