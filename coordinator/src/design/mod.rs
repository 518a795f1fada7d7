//! The paper's phase 1 (§3.1, §3.6, Table 2, Fig. 4 and 10): designing a
//! motion by interactive evolution, without a browser. `hoap-evo design`
//! (`commands/design.rs`) serves it through hoap-web; everything that decides
//! is here and is tested here.
//!
//! - `genes`: the 18 genes of Table 2 (swing ankle position 3 and attitude 3,
//!   arms 8, waist height 1 and attitude 3) and the pose they make with a
//!   support type and a landing point chosen by the user.
//! - `session`: the design loop of §3.6: a keyframe is added (support type,
//!   time, landing), N random candidate poses are drawn, each is converted by
//!   the pipeline (`hoap_pipeline::plan`) and only feasible ones are kept
//!   (rejections counted by `LethalReason`), the user's ratings are the
//!   fitness of a real-valued GA (tournament, SBX, polynomial mutation, one
//!   elite; the search's own operators), a pose is kept, a keyframe undone.
//! - `model`: the model of the user, a Bradley-Terry preference model on
//!   the order of the ratings within each generation (a quadratic utility
//!   per gene, Laplace posterior), learned from everything said of the
//!   keyframe being designed.
//! - `assisted`: model-assisted breeding (the default; `--plain` keeps the
//!   paper's GA): hundreds of bred candidates ranked by an upper confidence
//!   bound of the model, with exploration places and the elite kept.
//! - `footstep`: the area of the floor where a landing point (r, θ) is
//!   feasible, from the pipeline's ranges and plans of each point (a probe
//!   keyframe with the waist placements and foot directions φ of
//!   `session::probe`).
//! - `store`: the design directory (`design.json`, written atomically after
//!   every action; `motion.toml` on save).
//!
//! Determinism: the only randomness is a seeded ChaCha8 stream whose state is
//! saved with the design, so the same seed and the same ratings give the same
//! candidates, and a resumed design continues exactly.

mod assisted;
mod footstep;
mod genes;
mod model;
#[cfg(test)]
mod scripted;
mod session;
mod store;

pub(crate) use session::{AddKeyframe, Breeding, Choose, DesignError, Keep, Next, Scene, Session};
