//! The group file: a TOML list of `[[robot]]` tables, each naming its motion
//! file (relative to the group file), its place in the formation and how it
//! plays the motion.
//!
//! ```toml
//! [[robot]]
//! motion = "dance.toml"   # a motion file, relative to this file
//! x_m = 0.0               # where the robot's own frame lies in the world [m]
//! y_m = 0.4
//! heading_rad = 0.0       # optional, default 0: facing the world's x axis
//! mirror = true           # optional, default false: the motion's mirror image
//! offset_s = 0.5          # optional, default 0: starts this much later [s]
//!
//! [robot.differs]         # optional: this robot's own differences
//! zero_offsets_rad = { r_ankle_roll = 0.02 }  # added to its joints' zero offsets
//! backlash_rad = { r_ankle_roll = 0.01 }      # its joints' backlash
//! servo_gain_scale = 0.8  # its servos' stiffness and damping times this
//! sole_friction = 0.8     # its soles' friction (nominal 1)
//! latency_steps = 2       # its control latency [2 ms steps]
//!
//! [differ]                # optional: robots that differ (docs/robots.md)
//! seed = 7                # robot k is draw k of this seed
//! scale = 1.0             # optional, default 1: every range times this
//! pushes = false          # optional, default true: the distribution's pushes
//! ```
//!
//! Without `[differ]` every robot is the nominal HOAP-1. With it, robot k
//! is draw k of the default distribution of robots that differ, but for the
//! floor tilt: the robots share one floor, which stays level. A robot's
//! `[robot.differs]` then changes that robot (nominal or drawn) explicitly.
//!
//! Every error names the group file, its line and the field; an error inside
//! a motion file names that file's own line and field as well.

use std::path::{Path, PathBuf};

use hoap_pipeline::toml_place::{field_from_toml_message, place};
use hoap_pipeline::{Motion, MotionError};
use hoap_sim::Placement;
use serde::Deserialize;
use toml::Spanned;

use super::{Group, Member, RobotChanges};

/// Largest group file read [bytes].
pub const MAX_GROUP_BYTES: u64 = 64 << 10;
/// Largest |x| or |y| of a robot's place [m].
pub const MAX_PLACE_M: f64 = 20.0;
/// Largest |heading| [rad].
pub const MAX_HEADING_RAD: f64 = 2.0 * std::f64::consts::PI;
/// Latest start of a robot's motion [s].
pub const MAX_OFFSET_S: f64 = 60.0;

/// A group file that could not be read, parsed or validated.
#[derive(Debug, thiserror::Error)]
pub enum GroupError {
    #[error("{file}: cannot read")]
    Io {
        file: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{file}:{line}: {field}: {message}")]
    Invalid {
        file: String,
        line: usize,
        field: String,
        message: String,
    },
    /// A robot's motion file is unreadable or malformed.
    #[error("{file}:{line}: {field}: {source}")]
    Motion {
        file: String,
        line: usize,
        field: String,
        #[source]
        source: Box<MotionError>,
    },
}

impl GroupError {
    /// The line of the group file the error points at, if any.
    pub fn line(&self) -> Option<usize> {
        match self {
            GroupError::Io { .. } => None,
            GroupError::Invalid { line, .. } | GroupError::Motion { line, .. } => Some(*line),
        }
    }

    /// The field of the group file the error names, if any.
    pub fn field(&self) -> Option<&str> {
        match self {
            GroupError::Io { .. } => None,
            GroupError::Invalid { field, .. } | GroupError::Motion { field, .. } => Some(field),
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileT {
    #[serde(rename = "robot", default)]
    robots: Vec<RobotT>,
    #[serde(default)]
    differ: Option<DifferT>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DifferT {
    seed: u64,
    #[serde(default)]
    scale: Option<Spanned<f64>>,
    #[serde(default)]
    pushes: Option<bool>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RobotT {
    motion: Spanned<String>,
    x_m: Spanned<f64>,
    y_m: Spanned<f64>,
    #[serde(default)]
    heading_rad: Option<Spanned<f64>>,
    #[serde(default)]
    mirror: Option<bool>,
    #[serde(default)]
    offset_s: Option<Spanned<f64>>,
    #[serde(default)]
    differs: Option<DiffersT>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DiffersT {
    #[serde(default)]
    zero_offsets_rad: std::collections::BTreeMap<String, Spanned<f64>>,
    #[serde(default)]
    backlash_rad: std::collections::BTreeMap<String, Spanned<f64>>,
    #[serde(default)]
    servo_gain_scale: Option<Spanned<f64>>,
    #[serde(default)]
    sole_friction: Option<Spanned<f64>>,
    #[serde(default)]
    latency_steps: Option<Spanned<i64>>,
}

/// Largest |zero offset| a robot's `differs` adds [rad].
pub const MAX_ZERO_OFFSET_RAD: f64 = 0.5;
/// Largest servo gain scale.
pub const MAX_GAIN_SCALE: f64 = 10.0;
/// Largest sole friction (relative to the nominal 1).
pub const MAX_SOLE_FRICTION: f64 = 2.0;

/// Whether a TOML text is a group file rather than a motion file: it has
/// `[[robot]]` tables (a motion has `[[keyframe]]`s). Text that is not TOML
/// is neither; the motion parser then says where it breaks.
pub fn is_group_text(text: &str) -> bool {
    text.parse::<toml::Table>()
        .is_ok_and(|t| t.contains_key("robot"))
}

/// Reads the text of a group file, at most [`MAX_GROUP_BYTES`].
pub(super) fn read_text(path: &Path) -> Result<String, GroupError> {
    let file = path.display().to_string();
    hoap_pipeline::read_at_most(path, MAX_GROUP_BYTES)
        .map_err(|source| GroupError::Io {
            file: file.clone(),
            source,
        })?
        .ok_or_else(|| GroupError::Invalid {
            file,
            line: 1,
            field: "(file)".into(),
            message: format!("is larger than {MAX_GROUP_BYTES} bytes"),
        })
}

/// Parses and validates group text; `source_name` names it in errors, and
/// motion files are found relative to `base_dir`.
pub(super) fn parse(text: &str, source_name: &str, base_dir: &Path) -> Result<Group, GroupError> {
    let invalid = |at: usize, field: String, message: String| {
        let p = place(text, at);
        GroupError::Invalid {
            file: source_name.to_string(),
            line: p.line,
            field,
            message,
        }
    };
    let raw: FileT = toml::from_str(text).map_err(|e| {
        let at = e.span().map_or(0, |s| s.start);
        let field = field_from_toml_message(e.message())
            .or(place(text, at).key)
            .unwrap_or_else(|| "(syntax)".into());
        invalid(at, field, e.message().trim().to_string())
    })?;
    if raw.robots.is_empty() {
        return Err(invalid(
            0,
            "robot".into(),
            "a group needs at least one [[robot]]".into(),
        ));
    }
    if raw.robots.len() > hoap_sim::MAX_ROBOTS {
        return Err(invalid(
            raw.robots[hoap_sim::MAX_ROBOTS].motion.span().start,
            "robot".into(),
            format!(
                "{} robots; a group has at most {}",
                raw.robots.len(),
                hoap_sim::MAX_ROBOTS
            ),
        ));
    }
    let mut members = Vec::with_capacity(raw.robots.len());
    for (k, r) in raw.robots.iter().enumerate() {
        let number = |v: &Spanned<f64>, name: &str, lo: f64, hi: f64, what: &str| {
            let x = *v.get_ref();
            if x.is_finite() && (lo..=hi).contains(&x) {
                Ok(x)
            } else {
                Err(invalid(
                    v.span().start,
                    format!("robot[{k}].{name}"),
                    format!("{x} is not {what} in [{lo}, {hi}]"),
                ))
            }
        };
        let x_m = number(&r.x_m, "x_m", -MAX_PLACE_M, MAX_PLACE_M, "a place")?;
        let y_m = number(&r.y_m, "y_m", -MAX_PLACE_M, MAX_PLACE_M, "a place")?;
        let heading_rad = match &r.heading_rad {
            Some(h) => number(
                h,
                "heading_rad",
                -MAX_HEADING_RAD,
                MAX_HEADING_RAD,
                "a heading",
            )?,
            None => 0.0,
        };
        let offset_s = match &r.offset_s {
            Some(o) => number(o, "offset_s", 0.0, MAX_OFFSET_S, "a start time")?,
            None => 0.0,
        };
        let motion_file = r.motion.get_ref().clone();
        let field = format!("robot[{k}].motion");
        if motion_file.trim().is_empty() {
            return Err(invalid(
                r.motion.span().start,
                field,
                "names no motion file".into(),
            ));
        }
        let path: PathBuf = base_dir.join(&motion_file);
        let motion = Motion::load(&path).map_err(|source| GroupError::Motion {
            file: source_name.to_string(),
            line: place(text, r.motion.span().start).line,
            field: field.clone(),
            source: Box::new(source),
        })?;
        let changes = match &r.differs {
            None => RobotChanges::default(),
            Some(d) => {
                let joint = |name: &String, v: &Spanned<f64>, table: &str, lo: f64, hi: f64| {
                    let field = format!("robot[{k}].differs.{table}.{name}");
                    if !super::joint_names().iter().any(|j| j == name) {
                        return Err(invalid(
                            v.span().start,
                            field,
                            format!(
                                "no such joint (HOAP-1's: {})",
                                super::joint_names().join(", ")
                            ),
                        ));
                    }
                    let x = *v.get_ref();
                    if x.is_finite() && (lo..=hi).contains(&x) {
                        Ok((name.clone(), x))
                    } else {
                        Err(invalid(
                            v.span().start,
                            field,
                            format!("{x} is not in [{lo}, {hi}] rad"),
                        ))
                    }
                };
                let zero_offsets_rad = d
                    .zero_offsets_rad
                    .iter()
                    .map(|(n, v)| {
                        joint(
                            n,
                            v,
                            "zero_offsets_rad",
                            -MAX_ZERO_OFFSET_RAD,
                            MAX_ZERO_OFFSET_RAD,
                        )
                    })
                    .collect::<Result<Vec<_>, _>>()?;
                let backlash_rad = d
                    .backlash_rad
                    .iter()
                    .map(|(n, v)| joint(n, v, "backlash_rad", 0.0, hoap_sim::MAX_BACKLASH_RAD))
                    .collect::<Result<Vec<_>, _>>()?;
                let servo_gain_scale = match &d.servo_gain_scale {
                    Some(v) if *v.get_ref() <= 0.0 => {
                        return Err(invalid(
                            v.span().start,
                            format!("robot[{k}].differs.servo_gain_scale"),
                            format!("{} is not a scale in (0, {MAX_GAIN_SCALE}]", v.get_ref()),
                        ));
                    }
                    Some(v) => Some(number(
                        v,
                        "differs.servo_gain_scale",
                        0.0,
                        MAX_GAIN_SCALE,
                        "a scale",
                    )?),
                    None => None,
                };
                let sole_friction = match &d.sole_friction {
                    Some(v) => Some(number(
                        v,
                        "differs.sole_friction",
                        0.0,
                        MAX_SOLE_FRICTION,
                        "a friction",
                    )?),
                    None => None,
                };
                let latency_steps = match &d.latency_steps {
                    Some(v) => {
                        let n = *v.get_ref();
                        if !(0..=hoap_sim::MAX_LATENCY_STEPS as i64).contains(&n) {
                            return Err(invalid(
                                v.span().start,
                                format!("robot[{k}].differs.latency_steps"),
                                format!(
                                    "{n} is not a latency in [0, {}] steps",
                                    hoap_sim::MAX_LATENCY_STEPS
                                ),
                            ));
                        }
                        Some(n as usize)
                    }
                    None => None,
                };
                RobotChanges {
                    zero_offsets_rad,
                    backlash_rad,
                    servo_gain_scale,
                    sole_friction,
                    latency_steps,
                }
            }
        };
        members.push(Member {
            motion,
            motion_file,
            placement: Placement::new(x_m, y_m, heading_rad),
            mirror: r.mirror.unwrap_or(false),
            offset_s,
            changes,
        });
    }
    let differ = match raw.differ {
        None => None,
        Some(d) => {
            let scale = match &d.scale {
                None => 1.0,
                Some(s) => {
                    let x = *s.get_ref();
                    if !(x.is_finite() && (0.0..=crate::MAX_ROBOTS_SCALE).contains(&x)) {
                        return Err(invalid(
                            s.span().start,
                            "differ.scale".into(),
                            format!("{x} is not a scale in [0, {}]", crate::MAX_ROBOTS_SCALE),
                        ));
                    }
                    x
                }
            };
            Some(super::Differ {
                seed: d.seed,
                scale,
                pushes: d.pushes.unwrap_or(true),
            })
        }
    };
    Ok(Group { members, differ })
}

/// The group as file text, naming each robot's motion file as it was read.
pub(super) fn to_text(group: &Group) -> String {
    let mut out = String::from(
        "# A group motion (hoap-evo): one [[robot]] per robot; motion files are\n\
         # relative to this file. Units: metres, radians, seconds.\n",
    );
    for m in &group.members {
        let p = m.placement;
        out.push_str(&format!(
            "\n[[robot]]\nmotion = {}\nx_m = {:?}\ny_m = {:?}\nheading_rad = {:?}\nmirror = {}\noffset_s = {:?}\n",
            toml::Value::String(m.motion_file.clone()),
            p.x_m,
            p.y_m,
            p.heading_rad,
            m.mirror,
            m.offset_s
        ));
        out.push_str(&m.changes.to_text());
    }
    if let Some(d) = group.differ {
        out.push_str(&format!(
            "\n[differ]\nseed = {}\nscale = {:?}\npushes = {}\n",
            d.seed, d.scale, d.pushes
        ));
    }
    out
}
