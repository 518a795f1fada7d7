//! A motion: a list of keyframes (time, pose), and its TOML file format.
//!
//! File format (physical units, named fields, unknown fields rejected):
//!
//! ```toml
//! [[keyframe]]
//! time_s = 0.0
//! support = "both"            # "both" | "left" | "right"
//! waist = { height_m = 0.215, roll_rad = 0.0, pitch_rad = 0.0, yaw_rad = 0.0 }
//! arms = { r_shoulder_pitch_rad = 0.0, r_shoulder_roll_rad = -0.15, r_upper_arm_yaw_rad = 0.0,
//!          r_elbow_rad = -0.3, l_shoulder_pitch_rad = 0.0, l_shoulder_roll_rad = 0.15,
//!          l_upper_arm_yaw_rad = 0.0, l_elbow_rad = -0.3 }
//! swing = { r_m = 0.0, theta_rad = 0.0, h_m = 0.03, roll_rad = 0.0, pitch_rad = 0.0, yaw_rad = 0.0 }
//! landing = { r_m = 0.0, theta_rad = 0.0, phi_rad = 0.0 }
//! ```
//!
//! `swing` is required in single support and optional in double support (where
//! it is ignored). `landing` is optional: absent means `r = θ = φ = 0`, the
//! standard stance; it only matters when a foot lands (see `pose`). Every
//! number must lie in its parameter's valid range (`pose::RANGES`); keyframe
//! times must start at 0 and strictly increase. Every error names the file, the
//! line and the field.

use std::path::Path;

use serde::{Deserialize, Serialize};
use toml::Spanned;

use super::pose::{Arms, Pose, RANGES, SupportType, Swing};
use crate::toml_place::{field_from_toml_message, place};

/// Largest motion file read [bytes].
pub const MAX_MOTION_BYTES: u64 = 1 << 20;
/// Most keyframes of a motion file.
pub const MAX_KEYFRAMES: usize = 64;
/// Latest keyframe time of a motion file [s] (30,000 frames at 2 ms). The
/// pipeline itself plans up to [`MAX_PLAN_DURATION_S`], room for the kick
/// genome's durations of up to 3 times its base motion's.
pub const MAX_MOTION_DURATION_S: f64 = 60.0;
/// Smallest time between two keyframes of a motion file [s]: one 2 ms control period.
pub const MIN_KEYFRAME_GAP_S: f64 = 0.002;
/// Longest motion `plan` converts [s] (100,000 frames at 2 ms, about 100 MB
/// of buffers); a longer one is infeasible (`KeyframeTimes`). Raise both
/// bounds together.
pub const MAX_PLAN_DURATION_S: f64 = 200.0;

/// One keyframe: the pose to reach at `time_s`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Keyframe {
    pub time_s: f64,
    pub pose: Pose,
}

/// A keyframe motion. The robot starts at rest in the first keyframe's pose
/// (at time 0) and ends at rest in the last one's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Motion {
    pub keyframes: Vec<Keyframe>,
}

/// A motion file that could not be read, parsed or validated.
#[derive(Debug, thiserror::Error)]
pub enum MotionError {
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
}

impl MotionError {
    /// The line the error points at (1-based), if any.
    pub fn line(&self) -> Option<usize> {
        match self {
            MotionError::Io { .. } => None,
            MotionError::Invalid { line, .. } => Some(*line),
        }
    }
    /// The field the error names, if any.
    pub fn field(&self) -> Option<&str> {
        match self {
            MotionError::Io { .. } => None,
            MotionError::Invalid { field, .. } => Some(field),
        }
    }
}

// File-format mirror of the pose types, generic over the number type so that
// one definition both deserialises with spans (`Spanned<f64>`) and serialises
// plain numbers.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileT<F> {
    #[serde(rename = "keyframe")]
    keyframes: Vec<KeyT<F>>,
}

#[derive(Serialize, Deserialize)]
#[serde(
    deny_unknown_fields,
    bound(deserialize = "F: Deserialize<'de>", serialize = "F: Serialize")
)]
struct KeyT<F> {
    time_s: F,
    support: Spanned<SupportType>,
    waist: WaistT<F>,
    arms: ArmsT<F>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    swing: Option<SwingT<F>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    landing: Option<LandingT<F>>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct WaistT<F> {
    height_m: F,
    roll_rad: F,
    pitch_rad: F,
    yaw_rad: F,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ArmsT<F> {
    r_shoulder_pitch_rad: F,
    r_shoulder_roll_rad: F,
    r_upper_arm_yaw_rad: F,
    r_elbow_rad: F,
    l_shoulder_pitch_rad: F,
    l_shoulder_roll_rad: F,
    l_upper_arm_yaw_rad: F,
    l_elbow_rad: F,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct SwingT<F> {
    r_m: F,
    theta_rad: F,
    h_m: F,
    roll_rad: F,
    pitch_rad: F,
    yaw_rad: F,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct LandingT<F> {
    r_m: F,
    theta_rad: F,
    phi_rad: F,
}

/// Turns one spanned keyframe into parameters in gene order, checking ranges.
struct Checker<'a> {
    text: &'a str,
    source: &'a str,
}

impl Checker<'_> {
    fn error(&self, span: std::ops::Range<usize>, field: String, message: String) -> MotionError {
        MotionError::Invalid {
            file: self.source.to_string(),
            line: place(self.text, span.start).line,
            field,
            message,
        }
    }

    fn param(&self, k: usize, index: usize, v: &Spanned<f64>) -> Result<f64, MotionError> {
        let r = &RANGES[index];
        let x = *v.get_ref();
        if !(x.is_finite() && x >= r.valid.0 && x <= r.valid.1) {
            return Err(self.error(
                v.span(),
                format!("keyframe[{k}].{}", r.name),
                format!(
                    "{x} is outside its valid range [{}, {}]",
                    r.valid.0, r.valid.1
                ),
            ));
        }
        Ok(x)
    }
}

fn spanned(range: std::ops::Range<usize>, v: f64) -> Spanned<f64> {
    Spanned::new(range, v)
}

/// Keyframe times of the paper's Table 3 motions: upright, a pose, upright [s].
pub const THREE_KEYFRAME_TIMES: [f64; 3] = [0.0, 1.5, 3.0];

/// The paper's Table 3 setup: upright at 0 s, `pose` at 1.5 s, upright at 3 s.
pub fn three_keyframe_motion(pose: Pose) -> Motion {
    let [a, b, c] = THREE_KEYFRAME_TIMES;
    Motion {
        keyframes: vec![
            Keyframe {
                time_s: a,
                pose: Pose::upright(),
            },
            Keyframe { time_s: b, pose },
            Keyframe {
                time_s: c,
                pose: Pose::upright(),
            },
        ],
    }
}

/// [`three_keyframe_motion`] of the pose decoded from `genes` (`pose::GENE_COUNT` of them).
pub fn random_three_keyframe_motion(genes: &[f64]) -> Motion {
    three_keyframe_motion(Pose::from_genes(genes))
}

/// The text of the file at `path` if it has at most `max_bytes` bytes
/// (`None` if it has more; only `max_bytes + 1` are read to find out).
pub fn read_at_most(path: &Path, max_bytes: u64) -> std::io::Result<Option<String>> {
    use std::io::Read;
    let mut text = String::new();
    std::fs::File::open(path)?
        .take(max_bytes + 1)
        .read_to_string(&mut text)?;
    Ok((text.len() as u64 <= max_bytes).then_some(text))
}

impl Motion {
    /// Reads and validates a motion file.
    pub fn load(path: impl AsRef<Path>) -> Result<Motion, MotionError> {
        let path = path.as_ref();
        let file = path.display().to_string();
        let io = |source| MotionError::Io {
            file: file.clone(),
            source,
        };
        let Some(text) = read_at_most(path, MAX_MOTION_BYTES).map_err(io)? else {
            return Err(MotionError::Invalid {
                file,
                line: 1,
                field: "(file)".into(),
                message: format!("is larger than {MAX_MOTION_BYTES} bytes"),
            });
        };
        Motion::from_toml_str(&text, &file)
    }

    /// Parses and validates motion text; `source_name` names it in errors.
    pub fn from_toml_str(text: &str, source_name: &str) -> Result<Motion, MotionError> {
        let raw: FileT<Spanned<f64>> = toml::from_str(text).map_err(|e| {
            let place = place(text, e.span().map_or(0, |s| s.start));
            MotionError::Invalid {
                file: source_name.to_string(),
                line: place.line,
                field: field_from_toml_message(e.message())
                    .or(place.key)
                    .unwrap_or_else(|| "(syntax)".to_string()),
                message: e.message().trim().to_string(),
            }
        })?;
        let check = Checker {
            text,
            source: source_name,
        };
        if raw.keyframes.is_empty() {
            return Err(check.error(
                0..0,
                "keyframe".into(),
                "a motion needs at least one [[keyframe]]".into(),
            ));
        }
        if raw.keyframes.len() > MAX_KEYFRAMES {
            return Err(check.error(
                raw.keyframes[MAX_KEYFRAMES].time_s.span(),
                "keyframe".into(),
                format!(
                    "{} keyframes; a motion has at most {MAX_KEYFRAMES}",
                    raw.keyframes.len()
                ),
            ));
        }
        let mut keyframes = Vec::with_capacity(raw.keyframes.len());
        let mut previous_time = f64::NEG_INFINITY;
        for (k, key) in raw.keyframes.iter().enumerate() {
            let t = *key.time_s.get_ref();
            let time_field = format!("keyframe[{k}].time_s");
            if !t.is_finite() || t < 0.0 {
                return Err(check.error(
                    key.time_s.span(),
                    time_field,
                    format!("{t} is not a time >= 0"),
                ));
            }
            if t > MAX_MOTION_DURATION_S {
                return Err(check.error(
                    key.time_s.span(),
                    time_field,
                    format!(
                        "{t} s is later than {MAX_MOTION_DURATION_S} s, the longest motion \
                         (MAX_MOTION_DURATION_S in evaluator/pipeline/src/motion.rs)"
                    ),
                ));
            }
            if k == 0 && t != 0.0 {
                return Err(check.error(
                    key.time_s.span(),
                    time_field,
                    "the first keyframe must be at time 0".into(),
                ));
            }
            if t <= previous_time {
                return Err(check.error(
                    key.time_s.span(),
                    time_field,
                    format!("{t} s does not come after the previous keyframe's {previous_time} s"),
                ));
            }
            if t - previous_time < MIN_KEYFRAME_GAP_S {
                return Err(check.error(
                    key.time_s.span(),
                    time_field,
                    format!(
                        "{t} s is less than {MIN_KEYFRAME_GAP_S} s (one control period) after \
                         the previous keyframe's {previous_time} s"
                    ),
                ));
            }
            previous_time = t;
            let support = *key.support.get_ref();
            let swing = match (&key.swing, support) {
                (Some(s), _) => Some(s),
                (None, SupportType::Both) => None,
                (None, _) => {
                    return Err(check.error(
                        key.support.span(),
                        format!("keyframe[{k}].swing"),
                        "a single-support keyframe needs a `swing` table".into(),
                    ));
                }
            };
            let neutral = Pose::upright();
            let zero = |v: f64| spanned(key.support.span(), v);
            let landing = key.landing.as_ref();
            let l_r = landing.map(|l| l.r_m.clone()).unwrap_or_else(|| zero(0.0));
            let l_t = landing
                .map(|l| l.theta_rad.clone())
                .unwrap_or_else(|| zero(0.0));
            let l_p = landing
                .map(|l| l.phi_rad.clone())
                .unwrap_or_else(|| zero(0.0));
            let ns = neutral.swing;
            let s = |f: fn(&SwingT<Spanned<f64>>) -> &Spanned<f64>, d: f64| {
                swing.map(|s| f(s).clone()).unwrap_or_else(|| zero(d))
            };
            let a = &key.arms;
            let w = &key.waist;
            let fields: [Spanned<f64>; 21] = [
                l_r,
                l_t,
                l_p,
                s(|s| &s.r_m, ns.r_m),
                s(|s| &s.theta_rad, ns.theta_rad),
                s(|s| &s.h_m, ns.h_m),
                s(|s| &s.roll_rad, ns.roll_rad),
                s(|s| &s.pitch_rad, ns.pitch_rad),
                s(|s| &s.yaw_rad, ns.yaw_rad),
                a.r_shoulder_pitch_rad.clone(),
                a.r_shoulder_roll_rad.clone(),
                a.r_upper_arm_yaw_rad.clone(),
                a.r_elbow_rad.clone(),
                a.l_shoulder_pitch_rad.clone(),
                a.l_shoulder_roll_rad.clone(),
                a.l_upper_arm_yaw_rad.clone(),
                a.l_elbow_rad.clone(),
                w.height_m.clone(),
                w.roll_rad.clone(),
                w.pitch_rad.clone(),
                w.yaw_rad.clone(),
            ];
            let mut v = [0.0; 21];
            for (i, f) in fields.iter().enumerate() {
                v[i] = check.param(k, i, f)?;
            }
            keyframes.push(Keyframe {
                time_s: t,
                pose: Pose::from_params(support, &v),
            });
        }
        Ok(Motion { keyframes })
    }

    /// Writes the motion in the file format; `from_toml_str` reads it back
    /// unchanged (floats are written in shortest round-trip form).
    pub fn to_toml_string(&self) -> String {
        let file = FileT::<f64> {
            keyframes: self
                .keyframes
                .iter()
                .map(|k| {
                    let p = &k.pose;
                    KeyT {
                        time_s: k.time_s,
                        support: Spanned::new(0..0, p.support),
                        waist: WaistT {
                            height_m: p.waist.height_m,
                            roll_rad: p.waist.roll_rad,
                            pitch_rad: p.waist.pitch_rad,
                            yaw_rad: p.waist.yaw_rad,
                        },
                        arms: arms_t(&p.arms),
                        swing: Some(swing_t(&p.swing)),
                        landing: Some(LandingT {
                            r_m: p.landing.r_m,
                            theta_rad: p.landing.theta_rad,
                            phi_rad: p.landing.phi_rad,
                        }),
                    }
                })
                .collect(),
        };
        toml::to_string(&file).expect("a motion always serialises")
    }

    /// Time of the last keyframe (the first is at 0).
    pub fn duration(&self) -> f64 {
        self.keyframes.last().map_or(0.0, |k| k.time_s)
    }
}

fn arms_t(a: &Arms) -> ArmsT<f64> {
    ArmsT {
        r_shoulder_pitch_rad: a.r_shoulder_pitch_rad,
        r_shoulder_roll_rad: a.r_shoulder_roll_rad,
        r_upper_arm_yaw_rad: a.r_upper_arm_yaw_rad,
        r_elbow_rad: a.r_elbow_rad,
        l_shoulder_pitch_rad: a.l_shoulder_pitch_rad,
        l_shoulder_roll_rad: a.l_shoulder_roll_rad,
        l_upper_arm_yaw_rad: a.l_upper_arm_yaw_rad,
        l_elbow_rad: a.l_elbow_rad,
    }
}

fn swing_t(s: &Swing) -> SwingT<f64> {
    SwingT {
        r_m: s.r_m,
        theta_rad: s.theta_rad,
        h_m: s.h_m,
        roll_rad: s.roll_rad,
        pitch_rad: s.pitch_rad,
        yaw_rad: s.yaw_rad,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"
[[keyframe]]
time_s = 0.0
support = "both"
waist = { height_m = 0.215, roll_rad = 0.0, pitch_rad = 0.0, yaw_rad = 0.0 }
arms = { r_shoulder_pitch_rad = 0.0, r_shoulder_roll_rad = -0.15, r_upper_arm_yaw_rad = 0.0, r_elbow_rad = -0.3, l_shoulder_pitch_rad = 0.0, l_shoulder_roll_rad = 0.15, l_upper_arm_yaw_rad = 0.0, l_elbow_rad = -0.3 }

[[keyframe]]
time_s = 1.5
support = "left"
waist = { height_m = 0.21, roll_rad = 0.0, pitch_rad = 0.1, yaw_rad = 0.0 }
arms = { r_shoulder_pitch_rad = 0.3, r_shoulder_roll_rad = -0.15, r_upper_arm_yaw_rad = 0.0, r_elbow_rad = -0.3, l_shoulder_pitch_rad = 0.0, l_shoulder_roll_rad = 0.15, l_upper_arm_yaw_rad = 0.0, l_elbow_rad = -0.3 }
swing = { r_m = 0.02, theta_rad = 1.0, h_m = 0.03, roll_rad = 0.0, pitch_rad = 0.0, yaw_rad = 0.0 }
"#;

    #[test]
    fn parses_and_round_trips() {
        let m = Motion::from_toml_str(GOOD, "good.toml").unwrap();
        assert_eq!(m.keyframes.len(), 2);
        assert_eq!(m.keyframes[1].pose.support, SupportType::Left);
        assert_eq!(m.keyframes[1].pose.swing.theta_rad, 1.0);
        assert_eq!(m.duration(), 1.5);
        let text = m.to_toml_string();
        let back = Motion::from_toml_str(&text, "back.toml").unwrap();
        assert_eq!(back, m);
    }

    fn err(text: &str) -> MotionError {
        Motion::from_toml_str(text, "bad.toml").unwrap_err()
    }

    #[test]
    fn out_of_range_names_line_and_field() {
        let e = err(&GOOD.replace("height_m = 0.21,", "height_m = 0.5,"));
        assert_eq!(e.line(), Some(11));
        assert_eq!(e.field(), Some("keyframe[1].waist.height_m"));
        assert!(
            e.to_string()
                .starts_with("bad.toml:11: keyframe[1].waist.height_m"),
            "{e}"
        );
    }

    #[test]
    fn unknown_field_is_rejected_with_its_line() {
        let e = err(&GOOD.replace("time_s = 1.5", "time_s = 1.5\nspeed = 2.0"));
        assert_eq!(e.field(), Some("speed"));
        assert!(e.line().unwrap() >= 9, "{e}");
    }

    #[test]
    fn missing_swing_and_bad_times_are_errors() {
        let no_swing: String = GOOD
            .lines()
            .filter(|l| !l.starts_with("swing"))
            .collect::<Vec<_>>()
            .join("\n");
        assert_eq!(err(&no_swing).field(), Some("keyframe[1].swing"));
        let e = err(&GOOD.replace("time_s = 1.5", "time_s = 0.0"));
        assert_eq!(e.field(), Some("keyframe[1].time_s"));
        assert_eq!(e.line(), Some(9));
        let e = err(&GOOD.replace("time_s = 0.0", "time_s = 0.2"));
        assert_eq!(e.field(), Some("keyframe[0].time_s"));
        assert_eq!(
            err(&GOOD.replace("\"left\"", "\"middle\"")).line(),
            Some(10)
        );
        assert_eq!(err("").field(), Some("keyframe"));
    }
}
