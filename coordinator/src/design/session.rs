//! One design: its state (`Design`, what the design directory holds) and the
//! actions of the loop of §3.6, each of which either fails with a
//! [`DesignError`] and changes nothing (in memory or on disk), or is applied
//! and saved before it returns.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::anyhow;
use hoap_models::{Robot, Side};
use hoap_pipeline::{Keyframe, Landing, Motion, PipelineSettings, Plan, Pose, SupportType, plan};
use hoap_tasks::LimitsOptions;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::assisted;
use super::footstep::LandingArea;
use super::genes::{self, IEC_GENES, pose_of};
use super::model::Fit;
use super::store;
use crate::search::{
    CrossoverConfig, CrossoverKind, MutationConfig, MutationKind, RngState, crossover, mutate,
};

/// Ratings are in [0, RATING_MAX] (the sliders' range).
pub(crate) const RATING_MAX: f64 = 10.0;
/// Time from the last keyframe to a new one [s].
const DT_RANGE_S: (f64, f64) = (0.3, 3.0);
/// Draws allowed per wanted candidate before a generation gives up.
const DRAWS_PER_CANDIDATE: usize = 30;
/// Tournament size of the parents' selection.
pub(super) const TOURNAMENT: usize = 3;
/// Time of the probe keyframe that tests a landing point [s].
const PROBE_DT_S: f64 = 1.0;
/// Waist placements of the probe keyframe (double support, the standing
/// pose's arms), tried in order until one is feasible: height [m], roll
/// toward the previous support foot [rad], pitch [rad]. Each is inside the
/// genes' ranges, so a feasible probe is a keyframe the GA can draw: the
/// standing pose's waist (first, so that what it accepts stays accepted);
/// lowered and leaning toward the previous support (the farthest forward
/// and back); leaning and pitched forward, at the standing height and
/// lowered (sideways with φ, and back). Chosen by planning each of the
/// 27 placements {0.195, 0.215, 0.225} m × {-0.08, 0, 0.08} rad × {-0.08, 0,
/// 0.25} rad alone on 8 random left-support poses (docs/design.md, "Steps").
const PROBE_WAISTS: [(f64, f64, f64); 4] = [
    (0.215, 0.0, 0.0),
    (0.195, 0.08, 0.0),
    (0.215, 0.08, 0.25),
    (0.195, 0.08, 0.25),
];
/// Landing directions φ the area tries at each grid point, in order [rad]:
/// straight, toes inward (turning the foot moves the leg's sideways tilt
/// from the ankle roll, HOAP-1's ±18°, into the ankle pitch: the farthest
/// sideways), toes outward.
const PROBE_PHIS: [f64; 3] = [0.0, -0.5, 0.5];
/// Every `SAMPLE`-th 2 ms frame is sent to the page (20 ms).
const SAMPLE: usize = 10;
const FORMAT: u32 = 1;

pub(super) fn cx() -> CrossoverConfig {
    CrossoverConfig {
        operator: CrossoverKind::Sbx,
        probability: 0.9,
        blx_alpha: 0.5,
        sbx_eta: 10.0,
    }
}

pub(super) fn mutation() -> MutationConfig {
    MutationConfig {
        operator: MutationKind::Polynomial,
        probability: Some(2.0 / IEC_GENES as f64),
        polynomial_eta: 15.0,
        gaussian_sigma: 0.1,
    }
}

/// How a design breeds its next generation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub(crate) enum Breeding {
    /// The paper's interactive GA: the ratings are the fitness (`design --plain`;
    /// also every design saved before the model existed).
    #[default]
    Plain,
    /// Model-assisted: hundreds of candidates are bred and ranked by the
    /// model of the user (`model.rs`, `assisted.rs`).
    Model,
}

impl Breeding {
    pub(crate) fn name(self) -> &'static str {
        match self {
            Breeding::Plain => "plain",
            Breeding::Model => "model",
        }
    }
}

/// The scene the designed motion is simulated in ("simulate", `design
/// --task`): the kick's ball, the sit's box or the dance's plain floor. It
/// changes no candidate.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub(crate) enum Scene {
    /// The kick's (also every design saved before the scene was stored).
    #[default]
    Kick,
    Sit,
    Dance,
}

/// One generation of candidates for the open keyframe.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct Generation {
    /// The feasible candidates shown, 18 genes each.
    pub(crate) candidates: Vec<Vec<f64>>,
    /// The user's ratings, once given (bred from, or kept from).
    pub(crate) ratings: Option<Vec<f64>>,
    /// Poses drawn to find the candidates (feasible or not).
    pub(crate) draws: usize,
    /// Poses the pipeline rejected, by reason.
    pub(crate) rejected: BTreeMap<String, usize>,
    /// The candidate the user picked as the best ("pick the best").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) best: Option<usize>,
    /// The candidate the user marked as the worst ("mark the worst").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) worst: Option<usize>,
    /// The model's predicted rating and its standard deviation per candidate
    /// (model-assisted generations after the first).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) predicted: Option<Vec<[f64; 2]>>,
    /// Candidates bred and ranked by the model to choose these from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) bred: Option<usize>,
}

impl Generation {
    fn empty(capacity: usize) -> Generation {
        Generation {
            candidates: Vec::with_capacity(capacity),
            ratings: None,
            draws: 0,
            rejected: BTreeMap::new(),
            best: None,
            worst: None,
            predicted: None,
            bred: None,
        }
    }

    /// What the user said of this generation, as a fitness per candidate:
    /// the ratings (or the middle of the scale), the picked best above all,
    /// the marked worst below all. None before the user said anything.
    pub(crate) fn fitness(&self) -> Option<Vec<f64>> {
        if self.ratings.is_none() && self.best.is_none() && self.worst.is_none() {
            return None;
        }
        let n = self.candidates.len();
        let mut f = self
            .ratings
            .clone()
            .unwrap_or_else(|| vec![RATING_MAX / 2.0; n]);
        if let Some(b) = self.best {
            f[b] = RATING_MAX + 1.0;
        }
        if let Some(w) = self.worst {
            f[w] = -1.0;
        }
        Some(f)
    }
}

/// The keyframe being designed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct Open {
    pub(crate) support: SupportType,
    pub(crate) time_s: f64,
    pub(crate) landing: Landing,
    pub(crate) generations: Vec<Generation>,
}

/// A keyframe designed and kept.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct Designed {
    pub(crate) keyframe: Keyframe,
    pub(crate) generations: Vec<Generation>,
    /// (generation, candidate) kept.
    pub(crate) chosen: (usize, usize),
}

/// Everything a design is: the content of `design.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct Design {
    pub(crate) format: u32,
    pub(crate) population: usize,
    pub(crate) seed: u64,
    /// Plain or model-assisted (absent in designs saved before the model: plain).
    #[serde(default)]
    pub(crate) breeding: Breeding,
    /// The scene "simulate" plays the motion in (absent in designs saved
    /// before it was stored: the kick's).
    #[serde(default)]
    pub(crate) scene: Scene,
    /// The joint limits every plan of the design is held to: a candidate
    /// over them is redrawn, counted by its reason (`JointSpeed`,
    /// `JointTorque`). A new design's are the default `[limits]`, `hoap1`;
    /// a design saved before they were stored was planned unlimited, and
    /// stays so.
    #[serde(default = "unlimited")]
    pub(crate) limits: LimitsOptions,
    /// The motion file the design started from, if any.
    pub(crate) from: Option<String>,
    /// The keyframes the design started with (the standing pose, or --from's).
    pub(crate) base: Vec<Keyframe>,
    pub(crate) designed: Vec<Designed>,
    pub(crate) open: Option<Open>,
    pub(crate) rng: RngState,
    /// Actions applied so far.
    pub(crate) actions: usize,
    /// One line per action applied.
    pub(crate) log: Vec<String>,
}

/// The limits of a design saved before they were stored: none.
fn unlimited() -> LimitsOptions {
    LimitsOptions::UNLIMITED
}

/// An action refused; nothing changed.
#[derive(Debug, thiserror::Error)]
pub(crate) enum DesignError {
    /// Malformed or out-of-range input (400).
    #[error("{0}")]
    BadRequest(String),
    /// A generation or candidate that does not exist (404).
    #[error("{0}")]
    NotFound(String),
    /// Valid input that does not apply to the design's current state (409).
    #[error("{0}")]
    Conflict(String),
    /// The pipeline rejected every pose drawn (422).
    #[error("{0}")]
    Exhausted(String),
    /// The design directory could not be written (500).
    #[error("{0}")]
    Io(String),
}

/// "add keyframe": a new keyframe after the last one.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct AddKeyframe {
    pub(crate) support: SupportType,
    /// Time after the last keyframe [s].
    pub(crate) dt_s: f64,
    /// Where the landing foot lands (only when a foot lands; absent: r = θ = φ = 0).
    #[serde(default)]
    pub(crate) landing: Option<Landing>,
}

/// "next generation": the ratings of the current generation.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Next {
    pub(crate) generation: usize,
    pub(crate) ratings: Vec<f64>,
}

/// "best" / "worst": one candidate picked as the best or marked as the
/// worst of the current generation (a preference), and the next generation.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Choose {
    pub(crate) generation: usize,
    pub(crate) candidate: usize,
    /// Ratings given as well (the sliders), if any.
    #[serde(default)]
    pub(crate) ratings: Option<Vec<f64>>,
}

/// "keep": a candidate's pose becomes the keyframe.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Keep {
    pub(crate) generation: usize,
    pub(crate) candidate: usize,
    /// The ratings given to that generation, if any, recorded with it.
    #[serde(default)]
    pub(crate) ratings: Option<Vec<f64>>,
}

/// A motion's frames as the page plays them (every 20 ms).
#[derive(Clone, Debug, Serialize)]
pub(crate) struct Frames {
    pub(crate) dt: f64,
    pub(crate) duration_s: f64,
    pub(crate) q: Vec<Vec<f32>>,
    pub(crate) root: Vec<[f32; 7]>,
}

#[derive(Clone, Debug, Serialize)]
pub(crate) struct CandidateView {
    pub(crate) index: usize,
    pub(crate) genes: Vec<f64>,
    pub(crate) rating: Option<f64>,
    /// The model's predicted rating and its standard deviation (model-assisted designs).
    pub(crate) predicted: Option<f64>,
    pub(crate) predicted_sd: Option<f64>,
    pub(crate) frames: Frames,
}

#[derive(Clone, Debug, Serialize)]
pub(crate) struct OpenView {
    pub(crate) support: SupportType,
    pub(crate) time_s: f64,
    pub(crate) landing: Option<Landing>,
    pub(crate) generation: usize,
    pub(crate) candidates: Vec<CandidateView>,
    pub(crate) draws: usize,
    pub(crate) rejected: BTreeMap<String, usize>,
}

#[derive(Clone, Debug, Serialize)]
pub(crate) struct KeyView {
    pub(crate) time_s: f64,
    pub(crate) support: SupportType,
}

/// `GET /api/design`: what the page shows.
#[derive(Clone, Debug, Serialize)]
pub(crate) struct SessionView {
    pub(crate) dir: String,
    pub(crate) population: usize,
    pub(crate) seed: u64,
    /// "model" or "plain".
    pub(crate) breeding: &'static str,
    pub(crate) from: Option<String>,
    pub(crate) actions: usize,
    /// The kept keyframes (base and designed).
    pub(crate) keyframes: Vec<KeyView>,
    /// The motion so far (kept keyframes), if it has more than one keyframe.
    pub(crate) kept: Option<Frames>,
    pub(crate) open: Option<OpenView>,
    /// Where the foot that lands in the next keyframe may land (when one does).
    pub(crate) area: Option<LandingArea>,
    /// Support types of a next keyframe in which that foot lands.
    pub(crate) landing_supports: Vec<SupportType>,
    /// Redrawn poses of the whole design, by reason.
    pub(crate) rejected_total: BTreeMap<String, usize>,
    pub(crate) status: String,
    pub(crate) gene_names: Vec<&'static str>,
    pub(crate) rating_max: f64,
    pub(crate) dt_range_s: (f64, f64),
    /// The sole rectangle: centre offset ahead of the ankle, half length, half width [m].
    pub(crate) sole: [f64; 3],
}

/// A design in memory, with its directory and what is derived from it.
pub(crate) struct Session {
    dir: PathBuf,
    design: Design,
    robot: Robot,
    settings: PipelineSettings,
    /// Plans of the current generation's candidates (same order).
    plans: Vec<Plan>,
    /// Plan of the kept motion (None while it is one keyframe).
    kept_plan: Option<Plan>,
    area: Option<LandingArea>,
}

fn support_name(s: SupportType) -> &'static str {
    match s {
        SupportType::Both => "both",
        SupportType::Left => "left",
        SupportType::Right => "right",
    }
}

fn reason_counts(into: &mut BTreeMap<String, usize>, from: &BTreeMap<String, usize>) {
    for (k, v) in from {
        *into.entry(k.clone()).or_default() += v;
    }
}

fn reasons_text(r: &BTreeMap<String, usize>) -> String {
    r.iter()
        .map(|(k, v)| format!("{k} {v}"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn frames(p: &Plan) -> Frames {
    let f = &p.trajectory.frames;
    let mut idx: Vec<usize> = (0..f.len()).step_by(SAMPLE).collect();
    if idx.last() != Some(&(f.len() - 1)) {
        idx.push(f.len() - 1);
    }
    Frames {
        dt: p.trajectory.dt * SAMPLE as f64,
        duration_s: p.trajectory.duration(),
        q: idx
            .iter()
            .map(|&i| f[i].q.iter().map(|&v| v as f32).collect())
            .collect(),
        root: idx
            .iter()
            .map(|&i| {
                let t = f[i].waist.translation.vector;
                let r = f[i].waist.rotation.coords;
                [t.x, t.y, t.z, r.x, r.y, r.z, r.w].map(|v| v as f32)
            })
            .collect(),
    }
}

/// The foot that lands when a keyframe of `next` support follows one of `last`.
fn landing_foot(last: SupportType, next: SupportType) -> Option<Side> {
    let down = |s: SupportType, side: Side| match side {
        Side::Left => s.left_down(),
        Side::Right => s.right_down(),
    };
    Side::BOTH
        .into_iter()
        .find(|&side| !down(last, side) && down(next, side))
}

impl Design {
    fn kept(&self) -> Vec<Keyframe> {
        self.base
            .iter()
            .copied()
            .chain(self.designed.iter().map(|d| d.keyframe))
            .collect()
    }
}

impl Session {
    /// A new design in `dir` (which must not hold one), from the standing
    /// pose or from `from`'s keyframes.
    pub(crate) fn create(
        dir: &Path,
        from: Option<(String, Motion)>,
        population: usize,
        seed: u64,
        breeding: Breeding,
        scene: Scene,
    ) -> anyhow::Result<Session> {
        if !(2..=36).contains(&population) {
            return Err(anyhow!(
                "--population {population}: a design shows 2 to 36 candidates"
            ));
        }
        if dir.join(store::DESIGN_FILE).exists() {
            return Err(anyhow!(
                "{} already holds a design; continue it with `hoap-evo design --resume {}`",
                dir.display(),
                dir.display()
            ));
        }
        std::fs::create_dir_all(dir)
            .map_err(|e| anyhow!("{}: cannot create: {e}", dir.display()))?;
        let (from_name, base) = match from {
            Some((name, m)) => (Some(name), m.keyframes),
            None => (
                None,
                vec![Keyframe {
                    time_s: 0.0,
                    pose: Pose::upright(),
                }],
            ),
        };
        let design = Design {
            format: FORMAT,
            population,
            seed,
            breeding,
            scene,
            limits: LimitsOptions::default(),
            from: from_name,
            base,
            designed: Vec::new(),
            open: None,
            rng: RngState::of(&ChaCha8Rng::seed_from_u64(seed)),
            actions: 0,
            log: vec![format!(
                "created (population {population}, seed {seed}, {} breeding)",
                breeding.name()
            )],
        };
        let session = Session::on(dir, design)?;
        store::save(dir, &session.design)?;
        Ok(session)
    }

    /// The scene the designed motion is simulated in.
    pub(crate) fn scene(&self) -> Scene {
        self.design.scene
    }

    /// The design in `dir`, exactly as last saved.
    pub(crate) fn resume(dir: &Path) -> anyhow::Result<Session> {
        let design = store::load(dir)?;
        if design.format != FORMAT {
            return Err(anyhow!(
                "{}: design format {} (this hoap-evo reads {FORMAT})",
                dir.join(store::DESIGN_FILE).display(),
                design.format
            ));
        }
        Session::on(dir, design)
    }

    fn on(dir: &Path, design: Design) -> anyhow::Result<Session> {
        let settings = PipelineSettings {
            limits: design.limits.joint_limits(),
            ..PipelineSettings::default()
        };
        let mut s = Session {
            dir: dir.to_path_buf(),
            design,
            robot: Robot::hoap1(),
            settings,
            plans: Vec::new(),
            kept_plan: None,
            area: None,
        };
        s.kept_plan = s
            .plan_kept(&s.design.kept())
            .map_err(|e| anyhow!("the design's motion is infeasible: {e}"))?;
        if let Some(open) = &s.design.open {
            let kept = s.design.kept();
            let last = open
                .generations
                .last()
                .expect("an open keyframe has a generation");
            s.plans = last
                .candidates
                .iter()
                .map(|g| s.plan_candidate(&kept, open, g))
                .collect::<Result<_, _>>()
                .map_err(|e| anyhow!("a saved candidate is infeasible: {e}"))?;
        }
        s.area = s.compute_area(&s.design.kept());
        Ok(s)
    }

    fn plan_kept(&self, kept: &[Keyframe]) -> Result<Option<Plan>, hoap_pipeline::Infeasible> {
        if kept.len() < 2 {
            return Ok(None);
        }
        let motion = Motion {
            keyframes: kept.to_vec(),
        };
        plan(&self.robot, &motion, &self.settings).map(Some)
    }

    fn plan_candidate(
        &self,
        kept: &[Keyframe],
        open: &Open,
        genes: &[f64],
    ) -> Result<Plan, hoap_pipeline::Infeasible> {
        let mut keyframes = kept.to_vec();
        keyframes.push(Keyframe {
            time_s: open.time_s,
            pose: pose_of(open.support, open.landing, genes),
        });
        plan(&self.robot, &Motion { keyframes }, &self.settings)
    }

    /// Plans the kept motion plus a probe keyframe landing at `landing`: a
    /// double-support keyframe after `PROBE_DT_S` with the standing pose's
    /// arms and each of `PROBE_WAISTS` in turn, whose desired ZMP (and so its
    /// waist, by the balance) is over the middle of the new support polygon.
    /// The first feasible plan, or the standing waist's reason (the probe
    /// that the area was once judged by alone).
    fn probe(
        &self,
        kept: &[Keyframe],
        foot: Side,
        landing: &Landing,
    ) -> Result<Plan, hoap_pipeline::Infeasible> {
        let last = kept.last().expect("a design has a keyframe");
        let mut first_error = None;
        for &(height, lean, pitch) in &PROBE_WAISTS {
            let mut pose = Pose::upright();
            pose.landing = *landing;
            pose.waist.height_m = height;
            // toward the previous support foot: the landing foot's opposite side
            pose.waist.roll_rad = lean * foot.sign();
            pose.waist.pitch_rad = pitch;
            let mut keyframes = kept.to_vec();
            keyframes.push(Keyframe {
                time_s: last.time_s + PROBE_DT_S,
                pose,
            });
            match plan(&self.robot, &Motion { keyframes }, &self.settings) {
                Ok(p) => return Ok(p),
                Err(e) => {
                    first_error.get_or_insert(e);
                }
            }
        }
        Err(first_error.expect("a waist placement was tried"))
    }

    /// The landing area of the foot that is in the air in the last kept keyframe.
    fn compute_area(&self, kept: &[Keyframe]) -> Option<LandingArea> {
        let last = kept.last()?;
        let foot = landing_foot(last.pose.support, SupportType::Both)?;
        let sole = self.kept_plan.as_ref().and_then(|p| {
            let f = p.trajectory.frames.last()?;
            let s = match foot.opposite() {
                Side::Left => f.support.left,
                Side::Right => f.support.right,
            }?;
            let t = s.translation.vector;
            Some([t.x, t.y, s.rotation.euler_angles().2])
        })?;
        Some(LandingArea::compute(foot, sole, |r_m, theta_rad| {
            PROBE_PHIS.into_iter().find(|&phi_rad| {
                let l = Landing {
                    r_m,
                    theta_rad,
                    phi_rad,
                };
                self.probe(kept, foot, &l).is_ok()
            })
        }))
    }

    pub(crate) fn dir(&self) -> &Path {
        &self.dir
    }

    /// The motion designed so far (the kept keyframes).
    pub(crate) fn motion(&self) -> Motion {
        Motion {
            keyframes: self.design.kept(),
        }
    }

    /// Draws feasible candidates: `elite` first (if any), then poses from
    /// `draw` until `population` are feasible or the draws run out.
    fn fill(
        &self,
        kept: &[Keyframe],
        open: &Open,
        rng: &mut ChaCha8Rng,
        elite: Option<Vec<f64>>,
        mut draw: impl FnMut(&mut ChaCha8Rng) -> Vec<Vec<f64>>,
    ) -> Result<(Generation, Vec<Plan>), DesignError> {
        let want = self.design.population;
        let mut g = Generation::empty(want);
        let mut plans = Vec::with_capacity(want);
        let mut pending: Vec<Vec<f64>> = elite.into_iter().collect();
        let max_draws = want * DRAWS_PER_CANDIDATE;
        while g.candidates.len() < want && g.draws < max_draws {
            if pending.is_empty() {
                pending = draw(rng);
                pending.reverse();
            }
            let genes = pending.pop().expect("a draw gives poses");
            g.draws += 1;
            match self.plan_candidate(kept, open, &genes) {
                Ok(p) => {
                    g.candidates.push(genes);
                    plans.push(p);
                }
                Err(e) => *g.rejected.entry(format!("{:?}", e.reason)).or_default() += 1,
            }
        }
        if g.candidates.is_empty() {
            return Err(DesignError::Exhausted(format!(
                "the pipeline rejected all {} poses drawn for a {} keyframe at {:.2} s ({}); \
                 try another support type, time or landing point, or undo",
                g.draws,
                support_name(open.support),
                open.time_s,
                reasons_text(&g.rejected)
            )));
        }
        Ok((g, plans))
    }

    fn commit(
        &mut self,
        mut design: Design,
        what: String,
        plans: Vec<Plan>,
    ) -> Result<(), DesignError> {
        design.actions += 1;
        design.log.push(what);
        store::save(&self.dir, &design).map_err(|e| DesignError::Io(format!("{e:#}")))?;
        let kept_changed = design.kept() != self.design.kept();
        self.design = design;
        self.plans = plans;
        if kept_changed {
            let kept = self.design.kept();
            self.kept_plan = self.plan_kept(&kept).ok().flatten();
            self.area = self.compute_area(&kept);
        }
        Ok(())
    }

    /// Adds a keyframe after the last one and draws its first generation.
    pub(crate) fn add_keyframe(&mut self, req: &AddKeyframe) -> Result<(), DesignError> {
        if self.design.open.is_some() {
            return Err(DesignError::Conflict(
                "a keyframe is being designed: keep one of its poses or undo it first".into(),
            ));
        }
        let (lo, hi) = DT_RANGE_S;
        if !(req.dt_s >= lo && req.dt_s <= hi) {
            return Err(DesignError::BadRequest(format!(
                "dt_s = {}: the time after the last keyframe must be in [{lo}, {hi}] s",
                req.dt_s
            )));
        }
        let kept = self.design.kept();
        let last = kept.last().expect("a design has a keyframe");
        let lands = landing_foot(last.pose.support, req.support);
        let landing = match (lands, req.landing) {
            (None, Some(_)) => {
                return Err(DesignError::BadRequest(format!(
                    "no foot lands in a {} keyframe after a {} one: send no landing",
                    support_name(req.support),
                    support_name(last.pose.support)
                )));
            }
            (None, None) => Landing {
                r_m: 0.0,
                theta_rad: 0.0,
                phi_rad: 0.0,
            },
            (Some(foot), l) => {
                let l = l.unwrap_or(Landing {
                    r_m: 0.0,
                    theta_rad: 0.0,
                    phi_rad: 0.0,
                });
                let area = self.area.as_ref().ok_or_else(|| {
                    DesignError::Conflict("no landing area for this keyframe".into())
                })?;
                if let Some(why) = area.refuse(&l) {
                    return Err(DesignError::BadRequest(format!(
                        "the {} foot's {why}",
                        foot.name()
                    )));
                }
                if let Err(e) = self.probe(&kept, foot, &l) {
                    let hint = match area.phi_near(l.r_m, l.theta_rad) {
                        Some(phi) if (phi - l.phi_rad).abs() > 1e-9 => {
                            format!(
                                " (the area found the point there feasible with φ = {phi:.3} rad)"
                            )
                        }
                        _ => String::new(),
                    };
                    return Err(DesignError::BadRequest(format!(
                        "the {} foot cannot land at r = {:.3} m, θ = {:.3} rad, φ = {:.3} rad \
                         with any of the {} waist placements tried: {e}{hint}",
                        foot.name(),
                        l.r_m,
                        l.theta_rad,
                        l.phi_rad,
                        PROBE_WAISTS.len()
                    )));
                }
                l
            }
        };
        let mut design = self.design.clone();
        let mut open = Open {
            support: req.support,
            time_s: last.time_s + req.dt_s,
            landing,
            generations: Vec::new(),
        };
        let mut rng = design.rng.restore();
        let (g, plans) = self.fill(&kept, &open, &mut rng, None, |rng| {
            vec![(0..IEC_GENES).map(|_| rng.random::<f64>()).collect()]
        })?;
        design.rng = RngState::of(&rng);
        let what = format!(
            "keyframe {} ({}, {:.2} s{}): generation 0, {} candidates, {} draws",
            kept.len(),
            support_name(open.support),
            open.time_s,
            lands.map_or(String::new(), |f| format!(
                ", {} foot lands at r {:.3} θ {:.3} φ {:.3}",
                f.name(),
                landing.r_m,
                landing.theta_rad,
                landing.phi_rad
            )),
            g.candidates.len(),
            g.draws
        );
        open.generations.push(g);
        design.open = Some(open);
        self.commit(design, what, plans)
    }

    fn check_generation(&self, generation: usize) -> Result<&Open, DesignError> {
        let open = self.design.open.as_ref().ok_or_else(|| {
            DesignError::NotFound(format!(
                "generation {generation} does not exist: no keyframe is being designed (add one)"
            ))
        })?;
        let current = open.generations.len() - 1;
        if generation > current {
            return Err(DesignError::NotFound(format!(
                "generation {generation} does not exist; the current generation is {current}"
            )));
        }
        if generation < current {
            return Err(DesignError::Conflict(format!(
                "generation {generation} is past; the current generation is {current}"
            )));
        }
        Ok(open)
    }

    fn check_ratings(&self, ratings: &[f64], candidates: usize) -> Result<(), DesignError> {
        if ratings.len() != candidates {
            return Err(DesignError::BadRequest(format!(
                "{} ratings for {candidates} candidates",
                ratings.len()
            )));
        }
        if let Some((i, r)) = ratings
            .iter()
            .enumerate()
            .find(|(_, r)| !(r.is_finite() && **r >= 0.0 && **r <= RATING_MAX))
        {
            return Err(DesignError::BadRequest(format!(
                "rating {i} = {r} is outside [0, {RATING_MAX}]"
            )));
        }
        Ok(())
    }

    /// Records the ratings of the current generation and breeds the next.
    pub(crate) fn next(&mut self, req: &Next) -> Result<(), DesignError> {
        self.advance(req.generation, Some(req.ratings.clone()), None, None)
    }

    /// "pick the best": records the preference (and ratings, if given) and breeds the next generation.
    pub(crate) fn pick_best(&mut self, req: &Choose) -> Result<(), DesignError> {
        self.advance(
            req.generation,
            req.ratings.clone(),
            Some(req.candidate),
            None,
        )
    }

    /// "mark the worst": records the preference (and ratings, if given) and breeds the next generation.
    pub(crate) fn mark_worst(&mut self, req: &Choose) -> Result<(), DesignError> {
        self.advance(
            req.generation,
            req.ratings.clone(),
            None,
            Some(req.candidate),
        )
    }

    /// Records what the user said of the current generation and breeds the next.
    fn advance(
        &mut self,
        generation: usize,
        ratings: Option<Vec<f64>>,
        best: Option<usize>,
        worst: Option<usize>,
    ) -> Result<(), DesignError> {
        let open = self.check_generation(generation)?.clone();
        let parents = open
            .generations
            .last()
            .expect("a generation")
            .candidates
            .clone();
        let n = parents.len();
        if let Some(r) = &ratings {
            self.check_ratings(r, n)?;
        }
        if let Some(c) = best.or(worst).filter(|&c| c >= n) {
            return Err(DesignError::NotFound(format!(
                "candidate {c} does not exist; generation {generation} has {n} (0 to {})",
                n - 1
            )));
        }
        let mut said = open.generations.last().expect("a generation").clone();
        said.ratings = ratings;
        said.best = best;
        said.worst = worst;
        let fitness = said.fitness().expect("the user said something");
        let top = (0..n)
            .max_by(|&a, &b| fitness[a].total_cmp(&fitness[b]).then(b.cmp(&a)))
            .expect("candidates");
        let mut generations = open.generations.clone();
        *generations.last_mut().expect("a generation") = said.clone();
        let fit = match self.design.breeding {
            Breeding::Plain => None,
            Breeding::Model => {
                let obs = assisted::observations(&generations);
                Fit::new(&obs).map(|f| (f, obs))
            }
        };
        let mut design = self.design.clone();
        let mut rng = design.rng.restore();
        let kept = design.kept();
        let (g, plans) = match &fit {
            None => self.breed_plain(&kept, &open, &mut rng, &parents, &fitness, top)?,
            Some((fit, obs)) => {
                let proposal = assisted::propose(fit, obs, self.design.population, &mut rng);
                self.fill_assisted(&kept, &open, fit, parents[top].clone(), proposal)?
            }
        };
        design.rng = RngState::of(&rng);
        let told = match (best, worst, &said.ratings) {
            (Some(b), _, _) => format!("generation {generation}: candidate {b} picked as the best"),
            (_, Some(w), _) => {
                format!("generation {generation}: candidate {w} marked as the worst")
            }
            (None, None, Some(r)) => {
                format!("generation {generation} rated (best {top}: {})", r[top])
            }
            (None, None, None) => unreachable!("fitness() was Some"),
        };
        let what = format!(
            "{told}; generation {}: {} candidates, {} draws{}",
            generation + 1,
            g.candidates.len(),
            g.draws,
            match (&fit, g.bred) {
                (Some((f, obs)), Some(b)) => format!(
                    ", {b} bred and ranked by the model ({} pairs, prior precision {})",
                    obs.pairs.len(),
                    f.lambda
                ),
                _ => String::new(),
            }
        );
        let o = design.open.as_mut().expect("open");
        *o.generations.last_mut().expect("a generation") = said;
        o.generations.push(g);
        self.commit(design, what, plans)
    }

    /// The paper's GA: tournaments on the fitness, SBX, polynomial mutation,
    /// the best candidate carried over.
    fn breed_plain(
        &self,
        kept: &[Keyframe],
        open: &Open,
        rng: &mut ChaCha8Rng,
        parents: &[Vec<f64>],
        fitness: &[f64],
        best: usize,
    ) -> Result<(Generation, Vec<Plan>), DesignError> {
        let (cx, mutation) = (cx(), mutation());
        let pick = |rng: &mut ChaCha8Rng| {
            (0..TOURNAMENT)
                .map(|_| rng.random_range(0..parents.len()))
                .max_by(|&a, &b| fitness[a].total_cmp(&fitness[b]))
                .expect("a tournament")
        };
        self.fill(kept, open, rng, Some(parents[best].clone()), |rng| {
            let (a, b) = (pick(rng), pick(rng));
            let (mut c1, mut c2) = crossover(&cx, &parents[a], &parents[b], rng);
            mutate(&mutation, &mut c1, rng);
            mutate(&mutation, &mut c2, rng);
            vec![c1, c2]
        })
    }

    /// Model-assisted: `elite` first, then the bred candidates in the
    /// model's order until the places not kept for exploration are filled,
    /// then the exploration candidates, then the rest of the ranked ones;
    /// a candidate closer than `assisted::MIN_SEPARATION` to one already
    /// shown is skipped (not planned).
    fn fill_assisted(
        &self,
        kept: &[Keyframe],
        open: &Open,
        fit: &Fit,
        elite: Vec<f64>,
        proposal: assisted::Proposal,
    ) -> Result<(Generation, Vec<Plan>), DesignError> {
        let want = self.design.population;
        let max_draws = want * DRAWS_PER_CANDIDATE;
        let mut g = Generation::empty(want);
        g.bred = Some(proposal.bred);
        let mut plans = Vec::with_capacity(want);
        let mut try_one = |genes: Vec<f64>, g: &mut Generation| {
            if g.candidates
                .iter()
                .any(|c| assisted::distance(c, &genes) < assisted::MIN_SEPARATION)
            {
                return;
            }
            g.draws += 1;
            match self.plan_candidate(kept, open, &genes) {
                Ok(p) => {
                    g.candidates.push(genes);
                    plans.push(p);
                }
                Err(e) => *g.rejected.entry(format!("{:?}", e.reason)).or_default() += 1,
            }
        };
        try_one(elite, &mut g);
        let ranked_places = want - proposal.explore_places;
        let mut ranked = proposal.ranked.into_iter();
        while g.candidates.len() < ranked_places && g.draws < max_draws {
            let Some(c) = ranked.next() else { break };
            try_one(c, &mut g);
        }
        for c in proposal.explore.into_iter().chain(ranked) {
            if g.candidates.len() >= want || g.draws >= max_draws {
                break;
            }
            try_one(c, &mut g);
        }
        if g.candidates.is_empty() {
            return Err(DesignError::Exhausted(format!(
                "the pipeline rejected all {} poses bred for a {} keyframe at {:.2} s ({}); \
                 try another support type, time or landing point, or undo",
                g.draws,
                support_name(open.support),
                open.time_s,
                reasons_text(&g.rejected)
            )));
        }
        g.predicted = Some(
            g.candidates
                .iter()
                .map(|c| {
                    let p = fit.predict(c, RATING_MAX);
                    [p.rating, p.rating_sd]
                })
                .collect(),
        );
        Ok((g, plans))
    }

    /// Keeps a candidate's pose as the keyframe.
    pub(crate) fn keep(&mut self, req: &Keep) -> Result<(), DesignError> {
        let open = self.check_generation(req.generation)?.clone();
        let n = open
            .generations
            .last()
            .expect("a generation")
            .candidates
            .len();
        if req.candidate >= n {
            return Err(DesignError::NotFound(format!(
                "candidate {} does not exist; generation {} has {n} (0 to {})",
                req.candidate,
                req.generation,
                n - 1
            )));
        }
        if let Some(r) = &req.ratings {
            self.check_ratings(r, n)?;
        }
        let mut design = self.design.clone();
        let mut open = design.open.take().expect("open");
        let genes = open.generations[req.generation].candidates[req.candidate].clone();
        if let Some(r) = &req.ratings {
            open.generations[req.generation].ratings = Some(r.clone());
        }
        let keyframe = Keyframe {
            time_s: open.time_s,
            pose: pose_of(open.support, open.landing, &genes),
        };
        let what = format!(
            "kept candidate {} of generation {} as keyframe {} ({}, {:.2} s)",
            req.candidate,
            req.generation,
            design.kept().len(),
            support_name(open.support),
            open.time_s
        );
        design.designed.push(Designed {
            keyframe,
            generations: open.generations,
            chosen: (req.generation, req.candidate),
        });
        self.commit(design, what, Vec::new())
    }

    /// Undoes the keyframe being designed, or else the last designed keyframe.
    pub(crate) fn undo(&mut self) -> Result<(), DesignError> {
        let mut design = self.design.clone();
        let what = if let Some(open) = design.open.take() {
            format!(
                "undid the open keyframe at {:.2} s ({} generations)",
                open.time_s,
                open.generations.len()
            )
        } else if let Some(d) = design.designed.pop() {
            format!(
                "undid keyframe {} at {:.2} s",
                design.kept().len(),
                d.keyframe.time_s
            )
        } else {
            return Err(DesignError::Conflict(
                "nothing to undo: the design has only its starting keyframes".into(),
            ));
        };
        self.commit(design, what, Vec::new())
    }

    /// Writes the motion so far as `motion.toml` in the design directory.
    pub(crate) fn save_motion(&self) -> Result<PathBuf, DesignError> {
        let motion = self.motion();
        if motion.keyframes.len() < 2 {
            return Err(DesignError::Conflict(
                "the motion has one keyframe: keep a pose first".into(),
            ));
        }
        let text = format!(
            "# Designed with `hoap-evo design` (seed {}, population {}): {} keyframes.\n\
             # Units: metres, radians, seconds. Field meanings: evaluator/pipeline/src/pose.rs.\n\n{}",
            self.design.seed,
            self.design.population,
            motion.keyframes.len(),
            motion.to_toml_string()
        );
        store::write_atomic(&self.dir, store::MOTION_FILE, text.as_bytes())
            .map_err(|e| DesignError::Io(format!("{e:#}")))
    }

    fn status(&self) -> String {
        let kept = self.design.kept();
        let mut s = format!(
            "keyframes: {}, {:.2} s",
            kept.len(),
            kept.last().map_or(0.0, |k| k.time_s)
        );
        if let Some(open) = &self.design.open {
            let g = open.generations.last().expect("a generation");
            s.push_str(&format!(
                " · designing keyframe {} ({}, {:.2} s) · generation {} · {} candidates",
                kept.len(),
                support_name(open.support),
                open.time_s,
                open.generations.len() - 1,
                g.candidates.len()
            ));
            let redrawn: usize = g.rejected.values().sum();
            if redrawn > 0 {
                s.push_str(&format!(
                    " · {redrawn} infeasible poses redrawn ({})",
                    reasons_text(&g.rejected)
                ));
            }
            if g.candidates.len() < self.design.population {
                s.push_str(&format!(
                    " · only {} of {} feasible after {} draws",
                    g.candidates.len(),
                    self.design.population,
                    g.draws
                ));
            }
        }
        s
    }

    /// What the page shows.
    pub(crate) fn view(&self) -> SessionView {
        let kept = self.design.kept();
        let mut rejected_total = BTreeMap::new();
        for d in &self.design.designed {
            for g in &d.generations {
                reason_counts(&mut rejected_total, &g.rejected);
            }
        }
        let open = self.design.open.as_ref().map(|o| {
            for g in &o.generations {
                reason_counts(&mut rejected_total, &g.rejected);
            }
            let g = o.generations.last().expect("a generation");
            let last_support = kept.last().expect("a keyframe").pose.support;
            OpenView {
                support: o.support,
                time_s: o.time_s,
                landing: landing_foot(last_support, o.support).map(|_| o.landing),
                generation: o.generations.len() - 1,
                candidates: g
                    .candidates
                    .iter()
                    .zip(&self.plans)
                    .enumerate()
                    .map(|(index, (genes, p))| CandidateView {
                        index,
                        genes: genes.clone(),
                        rating: g.ratings.as_ref().map(|r| r[index]),
                        predicted: g.predicted.as_ref().map(|p| p[index][0]),
                        predicted_sd: g.predicted.as_ref().map(|p| p[index][1]),
                        frames: frames(p),
                    })
                    .collect(),
                draws: g.draws,
                rejected: g.rejected.clone(),
            }
        });
        let last_support = kept.last().expect("a keyframe").pose.support;
        let landing_supports = [SupportType::Both, SupportType::Left, SupportType::Right]
            .into_iter()
            .filter(|&s| landing_foot(last_support, s).is_some())
            .collect();
        let sole = &self.robot.sole;
        SessionView {
            dir: self.dir.display().to_string(),
            population: self.design.population,
            seed: self.design.seed,
            breeding: self.design.breeding.name(),
            from: self.design.from.clone(),
            actions: self.design.actions,
            keyframes: kept
                .iter()
                .map(|k| KeyView {
                    time_s: k.time_s,
                    support: k.pose.support,
                })
                .collect(),
            kept: self.kept_plan.as_ref().map(frames),
            open,
            area: self.area.clone(),
            landing_supports,
            rejected_total,
            status: self.status(),
            gene_names: genes::names(),
            rating_max: RATING_MAX,
            dt_range_s: DT_RANGE_S,
            sole: [sole.center_offset_x, sole.half_length, sole.half_width],
        }
    }
}

#[cfg(test)]
mod tests;
