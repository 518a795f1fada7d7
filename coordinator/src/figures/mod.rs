//! The paper's figures drawn from a run directory (`hoap-evo figures`): for
//! a kick run Figs. 17 to 20 (see [`kick_figures`]). Reads the run's
//! `evaluations.csv` and simulates the individuals it shows again; knows
//! nothing of how the run was searched.

mod kick;
mod records;

pub use kick::{KickFigures, Shown, kick_figures};
pub use records::{EvaluationRow, best_per_generation, read_evaluations};
