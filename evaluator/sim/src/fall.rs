//! The fall detector: the robot has fallen once its chest leans past a tilt
//! threshold, its waist drops below a height threshold, or any link but a foot
//! presses on the floor. A fall is final: the detector latches the first one.
//!
//! Thresholds (model parameters):
//! - `max_tilt_rad` 1.0 rad (57°): HOAP-1's servos hold a rigid posture, and a
//!   chest leaning that far has its centre of mass well outside any support
//!   polygon the feet can make; no shipped motion leans more than about 0.3 rad.
//! - `min_waist_height_m` 0.08 m: the waist origin stands 0.237 m high, about
//!   0.14 m in a deep squat with thighs horizontal, and sits on the sit task's box
//!   at about 0.14 m; below 0.08 m the robot is on the floor.
//! - any non-foot link carrying contact force from the floor (hands, knees,
//!   waist, head).

use serde::{Deserialize, Serialize};

use super::sensors::Reading;

/// Why the robot was declared fallen.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum FallCause {
    Tilt,
    Height,
    FloorContact,
}

/// Thresholds of the fall detector.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct FallParams {
    pub max_tilt_rad: f64,
    pub min_waist_height_m: f64,
}

impl Default for FallParams {
    fn default() -> Self {
        FallParams {
            max_tilt_rad: 1.0,
            min_waist_height_m: 0.08,
        }
    }
}

/// A latched fall detector.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FallDetector {
    pub params: FallParams,
    /// The first fall seen: time and cause.
    pub fell: Option<(f64, FallCause)>,
}

impl FallDetector {
    pub fn new(params: FallParams) -> Self {
        FallDetector { params, fell: None }
    }

    /// Checks one step's reading; returns the (latched) fall, if any.
    pub fn check(&mut self, r: &Reading) -> Option<(f64, FallCause)> {
        if self.fell.is_none() {
            let cause = if r.tilt_rad > self.params.max_tilt_rad {
                Some(FallCause::Tilt)
            } else if r.waist_height_m < self.params.min_waist_height_m {
                Some(FallCause::Height)
            } else if r.non_sole_floor_contact {
                Some(FallCause::FloorContact)
            } else {
                None
            };
            self.fell = cause.map(|c| (r.time_s, c));
        }
        self.fell
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_fall_is_latched() {
        let mut d = FallDetector::new(FallParams::default());
        let upright = Reading {
            waist_height_m: 0.23,
            ..Reading::default()
        };
        assert!(d.check(&upright).is_none());
        let tilted = Reading {
            time_s: 1.0,
            tilt_rad: 1.2,
            ..upright
        };
        assert_eq!(d.check(&tilted), Some((1.0, FallCause::Tilt)));
        let later = Reading {
            time_s: 2.0,
            ..upright
        };
        assert_eq!(d.check(&later), Some((1.0, FallCause::Tilt)));
        let low = Reading {
            waist_height_m: 0.05,
            ..Reading::default()
        };
        assert_eq!(
            FallDetector::new(FallParams::default())
                .check(&low)
                .map(|f| f.1),
            Some(FallCause::Height)
        );
    }
}
