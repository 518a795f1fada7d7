//! Robots that differ: a distribution of HOAP-1s around the nominal one,
//! and a fixed, reproducible sample of it.
//!
//! No measured unit-to-unit variation of HOAP-1 is published, so every
//! default range below is an assumption, chosen to be the size of a
//! plausible build tolerance or calibration error, and stated as such. The
//! parameters are those that robustness studies perturb: link masses and
//! centres of mass, joint zero offsets, servo gains, friction (Peng et al.
//! 2018, "Sim-to-Real Transfer of Robotic Control with Dynamics
//! Randomization"; Collins et al. name friction and actuator speed as the
//! parameters that matter most), the floor's tilt, a control latency, and
//! random pushes, which Valassakis et al. 2020 found as good as randomising
//! the dynamics, and the backlash of the servos' gears.
//!
//! A sample is a pure function of (distribution, nominal robot, seed,
//! index): robot `k` of a run is the same on every evaluator and after a
//! resume. Draws use SplitMix64 (Steele, Lea and Flood 2014), so they do not
//! depend on a random-number crate's version.

use serde::{Deserialize, Serialize};

use crate::instance::{Push, RobotInstance};

/// How far robots stray from the nominal one. Every range is uniform and
/// independent; 0 (or an empty range) leaves the parameter nominal. As a
/// table (`[robots.ranges]` of a run configuration) a field left out keeps
/// its default.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RobotDistribution {
    /// Each link's mass and inertia scaled by a factor in [1 - s, 1 + s].
    /// Assumed: 0.10.
    pub mass_spread: f64,
    /// Each link's centre of mass moved by up to this much along each axis
    /// [m]. Assumed: 0.005.
    pub com_shift_m: f64,
    /// Each joint's zero offset within ± this [rad] (a servo's calibration).
    /// Assumed: 0.01 (0.6°).
    pub zero_offset_rad: f64,
    /// Each joint's backlash drawn from [0, this] [rad] (the play of a
    /// hobby-servo gear train). Assumed: 0.01 (0.6°).
    pub backlash_rad: f64,
    /// The servos' stiffness and damping each scaled by a factor in
    /// [1 - s, 1 + s] (the same for every joint of a robot). Assumed: 0.2.
    pub gain_spread: f64,
    /// The soles' friction coefficient, drawn from [lo, hi]. Assumed:
    /// [0.7, 1.0] (the nominal 1.0, rubber on carpet, down to worn pads).
    pub sole_friction: [f64; 2],
    /// The floor tilted by up to this about each horizontal axis [rad].
    /// Assumed: 0.02 (1.1°).
    pub floor_tilt_rad: f64,
    /// A control latency of 0 to this many steps. Assumed: 5 (10 ms).
    pub max_latency_steps: usize,
    /// One push on the chest, horizontal, in a random direction, of up to
    /// this force [N], at a random time of the motion. Assumed: 10.
    pub push_n: f64,
    /// How long the push lasts [s]. Assumed: 0.1.
    pub push_s: f64,
}

impl Default for RobotDistribution {
    fn default() -> Self {
        RobotDistribution {
            mass_spread: 0.10,
            com_shift_m: 0.005,
            zero_offset_rad: 0.01,
            backlash_rad: 0.01,
            gain_spread: 0.2,
            sole_friction: [0.7, 1.0],
            floor_tilt_rad: 0.02,
            max_latency_steps: 5,
            push_n: 10.0,
            push_s: 0.1,
        }
    }
}

/// One robot drawn from a distribution, with the floor it stands on.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RobotSample {
    pub robot: RobotInstance,
    /// The floor's tilt (roll about x, pitch about y) [rad].
    pub floor_tilt_rad: [f64; 2],
}

/// A sampled robot's parameters against the nominal robot, as a person
/// reads them: factors, the largest deviation of each kind, the draws.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RobotParameters {
    /// Total mass over the nominal's.
    pub mass_factor: f64,
    /// The largest shift of a link's centre of mass along an axis [m].
    pub max_com_shift_m: f64,
    /// The largest |zero offset| of a joint [rad].
    pub max_zero_offset_rad: f64,
    /// The largest backlash of a joint [rad].
    pub max_backlash_rad: f64,
    /// Servo stiffness and damping over the nominal's.
    pub stiffness_factor: f64,
    pub damping_factor: f64,
    pub sole_friction: f64,
    /// Roll and pitch of the floor [rad].
    pub floor_tilt_rad: [f64; 2],
    pub latency_steps: usize,
    /// The pushes on its chest.
    pub pushes: Vec<Push>,
}

impl RobotSample {
    /// Its parameters against `nominal` (the robot it was drawn around).
    pub fn parameters(&self, nominal: &RobotInstance) -> RobotParameters {
        let r = &self.robot;
        let max_abs = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let com_shift = r
            .body
            .links
            .iter()
            .zip(&nominal.body.links)
            .flat_map(|(a, b)| (a.com - b.com).iter().map(|d| d.abs()).collect::<Vec<_>>())
            .fold(0.0f64, f64::max);
        let offsets: Vec<f64> = r
            .zero_offsets_rad
            .iter()
            .zip(&nominal.zero_offsets_rad)
            .map(|(a, b)| a - b)
            .collect();
        RobotParameters {
            mass_factor: r.body.total_mass() / nominal.body.total_mass(),
            max_com_shift_m: com_shift,
            max_zero_offset_rad: max_abs(&offsets),
            max_backlash_rad: max_abs(&r.backlash_rad),
            stiffness_factor: r.servo.stiffness / nominal.servo.stiffness,
            damping_factor: r.servo.damping / nominal.servo.damping,
            sole_friction: r.sole_friction,
            floor_tilt_rad: self.floor_tilt_rad,
            latency_steps: r.latency_steps,
            pushes: r.pushes.clone(),
        }
    }
}

/// SplitMix64: a stream of 64-bit numbers from a seed.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [lo, hi].
    fn between(&mut self, lo: f64, hi: f64) -> f64 {
        lo + self.unit() * (hi - lo)
    }

    /// Uniform in [-a, a].
    fn within(&mut self, a: f64) -> f64 {
        self.between(-a, a)
    }
}

impl RobotDistribution {
    /// No spread at all: every sample is the nominal robot on a level floor.
    pub fn none() -> RobotDistribution {
        RobotDistribution {
            mass_spread: 0.0,
            com_shift_m: 0.0,
            zero_offset_rad: 0.0,
            backlash_rad: 0.0,
            gain_spread: 0.0,
            sole_friction: [crate::NOMINAL_SOLE_FRICTION; 2],
            floor_tilt_rad: 0.0,
            max_latency_steps: 0,
            push_n: 0.0,
            push_s: 0.0,
        }
    }

    /// Every range times `factor` (0: [`Self::none`]; 2: twice as wide): the
    /// spreads, shifts, offsets, backlash, tilt and push force scale, the
    /// friction range keeps its upper end and stretches down from it (not
    /// below 0), the latency rounds to whole steps. The push lasts as long.
    ///
    /// ```
    /// use hoap_sim::RobotDistribution;
    /// let d = RobotDistribution::default();
    /// let twice = d.scaled(2.0);
    /// assert_eq!(twice.mass_spread, 2.0 * d.mass_spread);
    /// assert!((twice.sole_friction[0] - 0.4).abs() < 1e-12 && twice.sole_friction[1] == 1.0);
    /// assert_eq!(twice.max_latency_steps, 10);
    /// assert_eq!(d.scaled(1.0), d);
    /// ```
    pub fn scaled(&self, factor: f64) -> RobotDistribution {
        let [lo, hi] = self.sole_friction;
        RobotDistribution {
            mass_spread: self.mass_spread * factor,
            com_shift_m: self.com_shift_m * factor,
            zero_offset_rad: self.zero_offset_rad * factor,
            backlash_rad: self.backlash_rad * factor,
            gain_spread: self.gain_spread * factor,
            sole_friction: [(hi - (hi - lo) * factor).max(0.0), hi],
            floor_tilt_rad: self.floor_tilt_rad * factor,
            max_latency_steps: (self.max_latency_steps as f64 * factor).round() as usize,
            push_n: self.push_n * factor,
            push_s: self.push_s,
        }
    }

    /// Robot `index` of the sample drawn with `seed` around `nominal`; its
    /// push falls within the first `motion_s` seconds.
    ///
    /// ```
    /// use hoap_sim::{RobotDistribution, RobotInstance};
    /// let d = RobotDistribution::default();
    /// let nominal = RobotInstance::hoap1();
    /// let a = d.sample(&nominal, 7, 0, 3.0);
    /// assert_eq!(a, d.sample(&nominal, 7, 0, 3.0)); // reproducible
    /// assert_ne!(a, d.sample(&nominal, 7, 1, 3.0)); // robots differ
    /// let m = a.robot.body.total_mass() / nominal.body.total_mass();
    /// assert!((m - 1.0).abs() <= 0.1);
    /// ```
    pub fn sample(
        &self,
        nominal: &RobotInstance,
        seed: u64,
        index: usize,
        motion_s: f64,
    ) -> RobotSample {
        // One stream per (seed, robot): SplitMix64's own mixing of the pair.
        let mut rng = SplitMix64(seed ^ (index as u64).wrapping_mul(0xd1b5_4a32_d192_ed03));
        rng.next();
        let mut robot = nominal.clone();
        for link in &mut robot.body.links {
            let f = rng.between(1.0 - self.mass_spread, 1.0 + self.mass_spread);
            link.mass *= f;
            link.inertia *= f;
            for c in link.com.iter_mut() {
                *c += rng.within(self.com_shift_m);
            }
        }
        for o in &mut robot.zero_offsets_rad {
            *o += rng.within(self.zero_offset_rad);
        }
        robot.servo.stiffness *= rng.between(1.0 - self.gain_spread, 1.0 + self.gain_spread);
        robot.servo.damping *= rng.between(1.0 - self.gain_spread, 1.0 + self.gain_spread);
        robot.sole_friction = rng.between(self.sole_friction[0], self.sole_friction[1]);
        let floor_tilt_rad = [
            rng.within(self.floor_tilt_rad),
            rng.within(self.floor_tilt_rad),
        ];
        robot.latency_steps = (rng.unit() * (self.max_latency_steps + 1) as f64) as usize;
        robot.latency_steps = robot.latency_steps.min(self.max_latency_steps);
        if self.push_n > 0.0 && self.push_s > 0.0 {
            let (magnitude, direction) = (
                rng.between(0.0, self.push_n),
                rng.within(std::f64::consts::PI),
            );
            robot.pushes.push(Push {
                at_s: rng.between(0.0, motion_s.max(0.0)),
                duration_s: self.push_s,
                force_n: [
                    magnitude * direction.cos(),
                    magnitude * direction.sin(),
                    0.0,
                ],
            });
        }
        // Drawn last, so that the other parameters keep their draws.
        for b in &mut robot.backlash_rad {
            *b = rng.between(0.0, self.backlash_rad);
        }
        RobotSample {
            robot,
            floor_tilt_rad,
        }
    }

    /// Checks the ranges; an error names the field.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        let spread = |name, v: f64| {
            if v.is_finite() && (0.0..1.0).contains(&v) {
                Ok(())
            } else {
                Err((name, format!("{v} is not in [0, 1)")))
            }
        };
        spread("mass_spread", self.mass_spread)?;
        spread("gain_spread", self.gain_spread)?;
        for (name, v, max) in [
            ("com_shift_m", self.com_shift_m, 0.05),
            ("zero_offset_rad", self.zero_offset_rad, 0.5),
            ("backlash_rad", self.backlash_rad, crate::MAX_BACKLASH_RAD),
            ("floor_tilt_rad", self.floor_tilt_rad, 0.5),
            ("push_n", self.push_n, 1000.0),
            ("push_s", self.push_s, 10.0),
        ] {
            if !(v.is_finite() && (0.0..=max).contains(&v)) {
                return Err((name, format!("{v} is not in [0, {max}]")));
            }
        }
        let [lo, hi] = self.sole_friction;
        if !(lo.is_finite() && hi.is_finite() && 0.0 <= lo && lo <= hi && hi <= 5.0) {
            return Err((
                "sole_friction",
                format!("[{lo}, {hi}] is not a range within [0, 5]"),
            ));
        }
        if self.max_latency_steps > crate::MAX_LATENCY_STEPS {
            return Err((
                "max_latency_steps",
                format!(
                    "{} is more than {}",
                    self.max_latency_steps,
                    crate::MAX_LATENCY_STEPS
                ),
            ));
        }
        Ok(())
    }
}
