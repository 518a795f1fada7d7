//! Loading a URDF (parsed by `urdf-rs`) into a [`Robot`], and every check that
//! makes the result safe to use: the 20 expected revolute joints in order, a
//! tree whose parents come before their children, positive masses and
//! physical inertias, finite limits, box collision shapes, the sole box, and
//! legs of the shape the analytic IK needs.

use std::collections::HashMap;

use nalgebra::{Isometry3, Matrix3, Translation3, Unit, UnitQuaternion, Vector3};

use crate::robot::{BoxShape, Joint, LegGeometry, Link, Robot};
use crate::{
    JOINT_COUNT, JOINT_NAMES, MAX_URDF_DEPTH, MAX_URDF_LENGTH, MAX_URDF_QUANTITY, ModelError, Side,
    SoleRect,
};

/// Tolerance for the geometric shape checks (m, or unit-vector components).
const SHAPE_TOL: f64 = 1e-9;

pub(crate) fn load(text: &str, file: &str) -> Result<Robot, ModelError> {
    if let Some((line, message)) = too_deep(text) {
        return Err(ModelError::Parse {
            file: file.to_string(),
            line: Some(line),
            message,
        });
    }
    let urdf =
        urdf_rs::read_from_string(text).map_err(|e| parse_error(file, text, &e.to_string()))?;
    check_joint_names(file, &urdf.joints)?;

    let link_by_name = index_links(file, &urdf.links)?;
    let links = order_links(file, &urdf, &link_by_name)?;
    let joints = convert_joints(file, &urdf.joints, &links)?;

    let mut robot = Robot {
        name: urdf.name.clone(),
        source: file.to_string(),
        links,
        joints,
        sole: SoleRect {
            center_offset_x: 0.0,
            half_length: 0.0,
            half_width: 0.0,
        },
        ankle_height: 0.0,
        legs: [LegGeometry {
            hip_offset: Vector3::zeros(),
            thigh: 0.0,
            shank: 0.0,
        }; 2],
    };
    for side in Side::BOTH {
        robot.legs[side.index()] = leg_geometry(file, &robot, side)?;
    }
    let (sole, ankle_height) = sole_geometry(file, &robot)?;
    robot.sole = sole;
    robot.ankle_height = ankle_height;
    Ok(robot)
}

fn parse_error(file: &str, text: &str, message: &str) -> ModelError {
    // urdf-rs's XML errors rarely say where; a second pass with quick-xml
    // finds the line of a well-formedness error.
    let (line, message) = match xml_problem(text) {
        Some((line, problem)) => (Some(line), problem),
        None => (line_of(message), message.trim().to_string()),
    };
    ModelError::Parse {
        file: file.to_string(),
        line,
        message,
    }
}

/// Where an XML text nests deeper than [`MAX_URDF_DEPTH`], without recursion.
fn too_deep(text: &str) -> Option<(usize, String)> {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_str(text);
    let mut depth = 0usize;
    loop {
        let before = reader.buffer_position();
        match reader.read_event() {
            // Malformed XML is reported (with its line) by the real parse.
            Err(_) | Ok(Event::Eof) => return None,
            Ok(Event::Start(_)) => {
                depth += 1;
                if depth > MAX_URDF_DEPTH {
                    let pos = (before as usize).min(text.len());
                    let line = 1 + text.as_bytes()[..pos]
                        .iter()
                        .filter(|&&b| b == b'\n')
                        .count();
                    return Some((
                        line,
                        format!("elements nested deeper than {MAX_URDF_DEPTH} levels"),
                    ));
                }
            }
            Ok(Event::End(_)) => depth = depth.saturating_sub(1),
            Ok(_) => {}
        }
    }
}

/// The first well-formedness problem of an XML text: its line and a message.
fn xml_problem(text: &str) -> Option<(usize, String)> {
    use quick_xml::events::Event;
    let line_at = |pos: u64| {
        let pos = (pos as usize).min(text.len());
        1 + text.as_bytes()[..pos]
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
    };
    let mut reader = quick_xml::Reader::from_str(text);
    let mut open: Vec<(String, u64)> = Vec::new();
    let mut elements = 0usize;
    loop {
        let before = reader.buffer_position();
        match reader.read_event() {
            Err(e) => {
                return Some((
                    line_at(reader.error_position()),
                    format!("malformed XML: {e}"),
                ));
            }
            Ok(Event::Start(tag)) => {
                elements += 1;
                open.push((
                    String::from_utf8_lossy(tag.name().as_ref()).into_owned(),
                    before,
                ));
            }
            Ok(Event::Empty(_)) => elements += 1,
            Ok(Event::End(_)) => {
                open.pop();
            }
            Ok(Event::Text(t)) if open.is_empty() && !t.iter().all(u8::is_ascii_whitespace) => {
                return Some((line_at(before), "text outside the root element".into()));
            }
            Ok(Event::Eof) => {
                return match open.last() {
                    Some((name, at)) => {
                        Some((line_at(*at), format!("element <{name}> is never closed")))
                    }
                    None if elements == 0 => Some((1, "no XML element found".into())),
                    None => None,
                };
            }
            Ok(_) => {}
        }
    }
}

/// The first `line N` / `N:M` position an XML parser message mentions.
fn line_of(message: &str) -> Option<usize> {
    let lower = message.to_ascii_lowercase();
    if let Some(at) = lower.find("line") {
        let digits: String = lower[at + 4..]
            .trim_start_matches([' ', ':'])
            .chars()
            .take_while(char::is_ascii_digit)
            .collect();
        if let Ok(n) = digits.parse() {
            return Some(n);
        }
    }
    // RustyXML reports "<line>:<col>".
    let bytes = message.as_bytes();
    for (i, w) in message.char_indices() {
        if w.is_ascii_digit() && (i == 0 || !bytes[i - 1].is_ascii_digit()) {
            let digits: String = message[i..]
                .chars()
                .take_while(char::is_ascii_digit)
                .collect();
            let rest = &message[i + digits.len()..];
            if rest.starts_with(':') && rest[1..].starts_with(|c: char| c.is_ascii_digit()) {
                return digits.parse().ok();
            }
        }
    }
    None
}

fn check_joint_names(file: &str, joints: &[urdf_rs::Joint]) -> Result<(), ModelError> {
    let mut seen: HashMap<&str, usize> = HashMap::new();
    for j in joints {
        if !JOINT_NAMES.contains(&j.name.as_str()) {
            return Err(ModelError::UnexpectedJoint {
                file: file.to_string(),
                joint: j.name.clone(),
            });
        }
        if seen.insert(&j.name, 0).is_some() {
            return Err(ModelError::DuplicateJoint {
                file: file.to_string(),
                joint: j.name.clone(),
            });
        }
    }
    for (index, name) in JOINT_NAMES.iter().enumerate() {
        if !seen.contains_key(name) {
            return Err(ModelError::MissingJoint {
                file: file.to_string(),
                joint: name.to_string(),
                index,
            });
        }
    }
    for (index, (j, expected)) in joints.iter().zip(JOINT_NAMES).enumerate() {
        if j.name != expected {
            return Err(ModelError::JointOrder {
                file: file.to_string(),
                index,
                expected: expected.to_string(),
                found: j.name.clone(),
            });
        }
    }
    Ok(())
}

fn index_links<'a>(
    file: &str,
    links: &'a [urdf_rs::Link],
) -> Result<HashMap<&'a str, &'a urdf_rs::Link>, ModelError> {
    let mut by_name = HashMap::new();
    for l in links {
        if by_name.insert(l.name.as_str(), l).is_some() {
            return Err(ModelError::BadLink {
                file: file.to_string(),
                link: l.name.clone(),
                reason: "defined more than once".into(),
            });
        }
    }
    Ok(by_name)
}

/// Links in model order: the root, then the child of each joint in joint order.
fn order_links(
    file: &str,
    urdf: &urdf_rs::Robot,
    by_name: &HashMap<&str, &urdf_rs::Link>,
) -> Result<Vec<Link>, ModelError> {
    let structure = |reason: String| ModelError::Structure {
        file: file.to_string(),
        reason,
    };
    let children: Vec<&str> = urdf.joints.iter().map(|j| j.child.link.as_str()).collect();
    for j in &urdf.joints {
        for link in [&j.parent.link, &j.child.link] {
            if !by_name.contains_key(link.as_str()) {
                return Err(ModelError::BadJoint {
                    file: file.to_string(),
                    joint: j.name.clone(),
                    reason: format!("refers to undefined link `{link}`"),
                });
            }
        }
    }
    let roots: Vec<&str> = urdf
        .links
        .iter()
        .map(|l| l.name.as_str())
        .filter(|n| !children.contains(n))
        .collect();
    let [root] = roots.as_slice() else {
        return Err(structure(format!(
            "expected exactly one root link (a link that is no joint's child), found {}: {}",
            roots.len(),
            roots.join(", ")
        )));
    };
    if urdf.links.len() != JOINT_COUNT + 1 {
        return Err(structure(format!(
            "expected {} links (the root and one child per joint), found {}",
            JOINT_COUNT + 1,
            urdf.links.len()
        )));
    }
    let mut names: Vec<&str> = vec![root];
    for (j, joint) in urdf.joints.iter().enumerate() {
        if names.contains(&joint.child.link.as_str()) {
            return Err(ModelError::BadJoint {
                file: file.to_string(),
                joint: joint.name.clone(),
                reason: format!("child link `{}` already has a parent", joint.child.link),
            });
        }
        if !names.contains(&joint.parent.link.as_str()) {
            return Err(ModelError::BadJoint {
                file: file.to_string(),
                joint: joint.name.clone(),
                reason: format!(
                    "parent link `{}` is neither the root nor the child of an earlier joint",
                    joint.parent.link
                ),
            });
        }
        names.push(&joint.child.link);
        debug_assert_eq!(names.len(), j + 2);
    }
    names
        .iter()
        .enumerate()
        .map(|(i, name)| convert_link(file, by_name[name], (i > 0).then(|| i - 1)))
        .collect()
}

fn pose(p: &urdf_rs::Pose) -> Isometry3<f64> {
    let [x, y, z] = p.xyz.0;
    let [r, pi, ya] = p.rpy.0;
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(r, pi, ya),
    )
}

/// Finite and within [`MAX_URDF_LENGTH`] (so that sums of poses stay finite).
fn pose_is_finite(p: &urdf_rs::Pose) -> bool {
    p.xyz
        .0
        .iter()
        .chain(&p.rpy.0)
        .all(|v| v.is_finite() && v.abs() <= MAX_URDF_LENGTH)
}

/// A finite number of magnitude at most [`MAX_URDF_QUANTITY`].
fn bounded(v: f64) -> bool {
    v.is_finite() && v.abs() <= MAX_URDF_QUANTITY
}

fn convert_link(
    file: &str,
    l: &urdf_rs::Link,
    parent_joint: Option<usize>,
) -> Result<Link, ModelError> {
    let bad = |reason: String| ModelError::BadLink {
        file: file.to_string(),
        link: l.name.clone(),
        reason,
    };
    let mass = l.inertial.mass.value;
    if !(bounded(mass) && mass > 0.0) {
        return Err(bad(format!(
            "mass {mass} must be positive and at most {MAX_URDF_QUANTITY} (is the <inertial> element missing?)"
        )));
    }
    if !pose_is_finite(&l.inertial.origin) {
        return Err(bad(format!(
            "inertial origin {:?} {:?} is not finite within {MAX_URDF_LENGTH}",
            l.inertial.origin.xyz.0, l.inertial.origin.rpy.0
        )));
    }
    let i = &l.inertial.inertia;
    let local = Matrix3::new(
        i.ixx, i.ixy, i.ixz, //
        i.ixy, i.iyy, i.iyz, //
        i.ixz, i.iyz, i.izz,
    );
    if local.iter().any(|v| !bounded(*v)) {
        return Err(bad(format!(
            "inertia is not finite within {MAX_URDF_QUANTITY}"
        )));
    }
    let frame = pose(&l.inertial.origin);
    let rot = frame.rotation.to_rotation_matrix();
    let inertia = rot.matrix() * local * rot.matrix().transpose();
    check_inertia(&inertia).map_err(bad)?;

    let mut collision = Vec::with_capacity(l.collision.len());
    for c in &l.collision {
        let urdf_rs::Geometry::Box { size } = &c.geometry else {
            return Err(bad(format!(
                "collision geometry {:?} is not supported (boxes only)",
                c.geometry
            )));
        };
        if !pose_is_finite(&c.origin)
            || size
                .0
                .iter()
                .any(|s| !(s.is_finite() && *s > 0.0 && *s <= MAX_URDF_LENGTH))
        {
            return Err(bad(format!(
                "collision box {:?} (or its origin) is not positive and within {MAX_URDF_LENGTH}",
                size.0
            )));
        }
        collision.push(BoxShape {
            origin: pose(&c.origin),
            half_extents: Vector3::from(size.0) / 2.0,
        });
    }
    Ok(Link {
        name: l.name.clone(),
        mass,
        com: frame.translation.vector,
        inertia,
        collision,
        parent_joint,
    })
}

/// A physical inertia tensor: positive principal moments that satisfy the
/// triangle inequality.
fn check_inertia(inertia: &Matrix3<f64>) -> Result<(), String> {
    let eig = inertia.symmetric_eigenvalues();
    let scale = eig.amax();
    if eig.iter().any(|&e| e <= 0.0) {
        return Err(format!(
            "inertia is not positive definite (principal moments {:?})",
            eig.as_slice()
        ));
    }
    let (a, b, c) = (eig[0], eig[1], eig[2]);
    let tol = 1e-9 * scale;
    if a > b + c + tol || b > a + c + tol || c > a + b + tol {
        return Err(format!(
            "principal moments {:?} violate the triangle inequality",
            eig.as_slice()
        ));
    }
    Ok(())
}

fn convert_joints(
    file: &str,
    joints: &[urdf_rs::Joint],
    links: &[Link],
) -> Result<Vec<Joint>, ModelError> {
    joints
        .iter()
        .enumerate()
        .map(|(index, j)| {
            let bad = |reason: String| ModelError::BadJoint {
                file: file.to_string(),
                joint: j.name.clone(),
                reason,
            };
            if j.joint_type != urdf_rs::JointType::Revolute {
                return Err(ModelError::NotRevolute {
                    file: file.to_string(),
                    joint: j.name.clone(),
                    kind: format!("{:?}", j.joint_type).to_lowercase(),
                });
            }
            if !pose_is_finite(&j.origin) {
                return Err(bad(format!(
                    "origin is not finite within {MAX_URDF_LENGTH}"
                )));
            }
            let axis = Vector3::from(j.axis.xyz.0);
            if axis.iter().any(|v| !bounded(*v)) || axis.norm() < 1e-12 {
                return Err(bad(format!(
                    "axis {:?} is not a finite non-zero vector",
                    j.axis.xyz.0
                )));
            }
            let lim = &j.limit;
            if !(lim.lower.abs() <= MAX_URDF_LENGTH
                && lim.upper.abs() <= MAX_URDF_LENGTH
                && lim.lower <= lim.upper)
            {
                return Err(bad(format!(
                    "limits [{}, {}] must be finite within {MAX_URDF_LENGTH} with lower <= upper (is <limit> missing?)",
                    lim.lower, lim.upper
                )));
            }
            if !(bounded(lim.effort) && lim.effort > 0.0) {
                return Err(bad(format!(
                    "effort {} must be positive and finite",
                    lim.effort
                )));
            }
            if !(bounded(lim.velocity) && lim.velocity > 0.0) {
                return Err(bad(format!(
                    "velocity {} must be positive and finite",
                    lim.velocity
                )));
            }
            let parent_link = links
                .iter()
                .position(|l| l.name == j.parent.link)
                .expect("checked by order_links");
            Ok(Joint {
                name: j.name.clone(),
                parent_link,
                child_link: index + 1,
                origin: pose(&j.origin),
                axis: Unit::new_normalize(axis),
                lower: lim.lower,
                upper: lim.upper,
                effort: lim.effort,
                velocity: lim.velocity,
            })
        })
        .collect()
}

/// Checks one leg against the shape of Kajita's closed form and measures it.
fn leg_geometry(file: &str, robot: &Robot, side: Side) -> Result<LegGeometry, ModelError> {
    let idx = side.leg_joints();
    let joint = |k: usize| &robot.joints[idx[k]];
    let fail = |k: usize, reason: String| ModelError::LegGeometry {
        file: file.to_string(),
        side,
        joint: joint(k).name.clone(),
        reason,
    };
    let expected_axes = [
        Vector3::z(),
        Vector3::x(),
        Vector3::y(),
        Vector3::y(),
        Vector3::y(),
        Vector3::x(),
    ];
    for (k, expected_axis) in expected_axes.iter().enumerate() {
        let j = joint(k);
        if (j.axis.into_inner() - expected_axis).norm() > SHAPE_TOL {
            return Err(fail(
                k,
                format!(
                    "axis {:?} should be {:?} (leg axes: yaw z, roll x, pitch y, knee y, ankle pitch y, ankle roll x)",
                    j.axis.as_slice(),
                    expected_axis.as_slice()
                ),
            ));
        }
        if j.origin.rotation.angle() > SHAPE_TOL {
            return Err(fail(k, "origin must not rotate the frame (rpy = 0)".into()));
        }
        let expected_parent = if k == 0 { 0 } else { joint(k - 1).child_link };
        if j.parent_link != expected_parent {
            return Err(fail(
                k,
                "parent must be the waist (hip yaw) or the previous leg joint's child".into(),
            ));
        }
    }
    let offset = |k: usize| joint(k).origin.translation.vector;
    for k in [1, 2, 5] {
        if offset(k).norm() > SHAPE_TOL {
            return Err(fail(
                k,
                format!(
                    "origin {:?} must be zero (the hip axes, and the ankle axes, must meet in one point)",
                    offset(k).as_slice()
                ),
            ));
        }
    }
    let straight_down = |k: usize| -> Result<f64, ModelError> {
        let o = offset(k);
        if o.x.abs() > SHAPE_TOL || o.y.abs() > SHAPE_TOL || o.z >= -SHAPE_TOL {
            return Err(fail(
                k,
                format!(
                    "origin {:?} must be straight down (0, 0, -length)",
                    o.as_slice()
                ),
            ));
        }
        Ok(-o.z)
    };
    let thigh = straight_down(3)?;
    let shank = straight_down(4)?;
    Ok(LegGeometry {
        hip_offset: offset(0),
        thigh,
        shank,
    })
}

/// The sole rectangle is the bottom face of each foot's first collision box.
fn sole_geometry(file: &str, robot: &Robot) -> Result<(SoleRect, f64), ModelError> {
    let mut found: Vec<(SoleRect, f64)> = Vec::new();
    for side in Side::BOTH {
        let link = &robot.links[robot.foot_link(side)];
        let bad = |reason: String| ModelError::BadLink {
            file: file.to_string(),
            link: link.name.clone(),
            reason,
        };
        let Some(b) = link.collision.first() else {
            return Err(bad(
                "the foot needs a collision box (its bottom face is the sole)".into(),
            ));
        };
        if b.origin.rotation.angle() > SHAPE_TOL {
            return Err(bad("the sole box must not be rotated".into()));
        }
        let c = b.origin.translation.vector;
        if c.y.abs() > SHAPE_TOL {
            return Err(bad(format!(
                "the sole box must be centred on the ankle in y (y = {})",
                c.y
            )));
        }
        let ankle_height = b.half_extents.z - c.z;
        if ankle_height <= 0.0 {
            return Err(bad(
                "the sole box's bottom face must be below the ankle axes".into(),
            ));
        }
        found.push((
            SoleRect {
                center_offset_x: c.x,
                half_length: b.half_extents.x,
                half_width: b.half_extents.y,
            },
            ankle_height,
        ));
    }
    let (right, left) = (found[0], found[1]);
    let same = (right.0.center_offset_x - left.0.center_offset_x).abs() < SHAPE_TOL
        && (right.0.half_length - left.0.half_length).abs() < SHAPE_TOL
        && (right.0.half_width - left.0.half_width).abs() < SHAPE_TOL
        && (right.1 - left.1).abs() < SHAPE_TOL;
    if !same {
        return Err(ModelError::Structure {
            file: file.to_string(),
            reason: format!("the two soles differ: right {right:?}, left {left:?}"),
        });
    }
    Ok(right)
}
