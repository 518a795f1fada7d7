//! The simulator's fast mass-matrix setting against rapier 0.36.1's
//! (`hoap_sim::MassMatrix`, the vendored rapier's patches in
//! `vendor/rapier3d/PATCHES.md`), on a fixed set of kicks:
//!
//! - 50 genomes: the kick's seed genome and the first 49 genomes drawn
//!   uniform in [0, 1] (ChaCha8, seed 16) that the pipeline accepts (about 9 %
//!   of uniform genomes are; the rejected ones never reach the simulator, so
//!   they would compare nothing);
//! - the shipped kick motions `kick.toml` and `unlimited/kick_paper_best.toml`, each
//!   with both servo profiles (`kick_paper_best` falls with the `hoap1`
//!   servos: a fall to compare).
//!
//! Each is evaluated with `MassMatrix::Reference` and with the default
//! setting. Asserted: the same status (a fall or not, and which lethal
//! reason) for every one, and r within 2 % of the reference's, or within
//! 5 mm for kicks shorter than 0.25 m (the floor for near-zero kicks). The
//! default, `Sparse`, is documented as bit-identical, so that is asserted
//! too (`Evaluation::same_result`). The differences are printed, with V_max's.
//!
//! The `Tree` mode's differences are measured by an ignored test (it is not
//! within 2 %: the kick is chaotic and any change of rounding grows; another
//! ignored test measures how much a millionth of the servo damping moves the
//! same kicks):
//! `cargo test --release -p hoap-tasks --test mass_matrix_modes -- --ignored --nocapture`.

use hoap_pipeline::Motion;
use hoap_sim::{MassMatrix, StepParams};
use hoap_tasks::{BallProfile, Evaluation, KickTask, ServoProfile, Status, TaskSpec, plan_motion};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Genomes compared: the seed and this many accepted uniform ones.
const UNIFORM_GENOMES: usize = 49;
/// Relative tolerance of r.
const R_RELATIVE: f64 = 0.02;
/// Absolute tolerance of r [m]; it decides below 0.25 m.
const R_ABSOLUTE_M: f64 = 0.005;

/// What is evaluated: a genome of the built-in kick task, or a motion file
/// with a servo profile.
#[derive(Clone)]
enum Case {
    Genome(Vec<f64>),
    Motion(&'static str, ServoProfile),
}

fn motion(name: &str) -> Motion {
    Motion::load(format!(
        "{}/../../models/motions/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
}

fn cases() -> Vec<Case> {
    let task = KickTask::builtin();
    let mut cases = vec![Case::Genome(task.seed_genome().unwrap())];
    let mut rng = ChaCha8Rng::seed_from_u64(16);
    let mut draws = 0;
    while cases.len() < 1 + UNIFORM_GENOMES {
        draws += 1;
        assert!(draws < 5_000, "too few uniform genomes are feasible");
        let g: Vec<f64> = (0..task.gene_count()).map(|_| rng.random()).collect();
        let accepted = task
            .decode_motion(&g)
            .ok()
            .is_some_and(|m| plan_motion(&m).is_ok());
        if accepted {
            cases.push(Case::Genome(g));
        }
    }
    for name in ["kick", "unlimited/kick_paper_best"] {
        for servo in [ServoProfile::Hoap1, ServoProfile::Paper] {
            cases.push(Case::Motion(name, servo));
        }
    }
    cases
}

/// A change of the task's settings.
type Setting = fn(&mut KickTask);

fn evaluate(case: &Case, setting: Setting) -> Evaluation {
    let mut task = KickTask::builtin();
    if let Case::Motion(_, servo) = case {
        task = task.with_models(*servo, BallProfile::Toy);
    }
    setting(&mut task);
    match case {
        Case::Genome(g) => TaskSpec::Kick(task).evaluate(g),
        Case::Motion(name, _) => task.evaluate_motion(&motion(name), false).evaluation,
    }
}

fn reference(task: &mut KickTask) {
    task.settings.scene.step.mass_matrix = MassMatrix::Reference;
}

/// Every case evaluated with `Reference` and with `fast`, on two threads.
fn pairs(fast: Setting) -> Vec<(Evaluation, Evaluation)> {
    let cases = cases();
    let half = cases.len().div_ceil(2);
    std::thread::scope(|s| {
        let parts: Vec<_> = cases
            .chunks(half)
            .map(|part| {
                s.spawn(move || {
                    part.iter()
                        .map(|c| (evaluate(c, reference), evaluate(c, fast)))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        parts.into_iter().flat_map(|p| p.join().unwrap()).collect()
    })
}

fn same_kind(a: &Status, b: &Status) -> bool {
    match (a, b) {
        (Status::Fell { .. }, Status::Fell { .. }) => true,
        _ => a == b,
    }
}

/// Prints the comparison; returns the cases out of tolerance (index, why).
fn compare(fast: &str, pairs: &[(Evaluation, Evaluation)]) -> Vec<(usize, String)> {
    let mut bad = Vec::new();
    let (mut simulated, mut falls, mut identical) = (0, 0, 0);
    let (mut worst_r, mut worst_r_at, mut worst_v) = (0.0f64, 0, 0.0f64);
    for (i, (reference, other)) in pairs.iter().enumerate() {
        if reference.same_result(other) {
            identical += 1;
        }
        if !same_kind(&reference.status, &other.status) {
            bad.push((
                i,
                format!("status {:?} against {:?}", reference.status, other.status),
            ));
            continue;
        }
        if reference.sim_steps == 0 {
            continue;
        }
        simulated += 1;
        if matches!(reference.status, Status::Fell { .. }) {
            falls += 1;
        }
        let (r0, r1) = (reference.objectives[0], other.objectives[0]);
        let dr = (r1 - r0).abs();
        if dr > (R_RELATIVE * r0).max(R_ABSOLUTE_M) {
            bad.push((i, format!("r {r0:.6} m against {r1:.6} m")));
        }
        let rel = dr / r0.max(R_ABSOLUTE_M / R_RELATIVE);
        if rel > worst_r {
            (worst_r, worst_r_at) = (rel, i);
        }
        let (v0, v1) = (reference.objectives[1], other.objectives[1]);
        worst_v = worst_v.max((v1 - v0).abs() / v0.max(1e-9));
    }
    eprintln!(
        "{fast} against Reference: {} cases, {simulated} simulated ({falls} falls), \
         {identical} bit-identical; largest r difference {:.3} % of max(r, 0.25 m) (case \
         {worst_r_at}), largest V_max difference {:.3} %; {} out of tolerance",
        pairs.len(),
        100.0 * worst_r,
        100.0 * worst_v,
        bad.len()
    );
    bad
}

#[test]
fn the_default_mass_matrix_gives_the_reference_kicks() {
    let fast = StepParams::default().mass_matrix;
    let pairs =
        pairs(|task| task.settings.scene.step.mass_matrix = StepParams::default().mass_matrix);
    let bad = compare(&format!("{fast:?}"), &pairs);
    assert!(bad.is_empty(), "{bad:?}");
    // Some kicks simulated and one fell, or the comparison is hollow.
    assert!(pairs.iter().filter(|(r, _)| r.sim_steps > 0).count() >= 50);
    assert!(
        pairs
            .iter()
            .any(|(r, _)| matches!(r.status, Status::Fell { .. }))
    );
    if fast == MassMatrix::Sparse {
        for (i, (reference, other)) in pairs.iter().enumerate() {
            assert!(
                reference.same_result(other),
                "case {i}: {reference:?} against {other:?}"
            );
        }
    }
}

/// Measures `Tree` (not within tolerance; see the module doc): prints its
/// differences and asserts only that every status is the same.
#[test]
#[ignore = "a measurement of the Tree mode, about a minute in release"]
fn the_tree_factorisation_against_the_reference() {
    let pairs = pairs(|task| task.settings.scene.step.mass_matrix = MassMatrix::Tree);
    let bad = compare("Tree", &pairs);
    for (i, why) in &bad {
        eprintln!("  case {i}: {why}");
    }
    assert!(
        bad.iter().all(|(_, why)| !why.starts_with("status")),
        "{bad:?}"
    );
}

/// How chaotic the kicks are: `Reference` against itself with the servos'
/// damping gain changed by one part in a million (about 8 units in the last
/// place of rapier's f32), a change of rounding as small as `Tree`'s. Prints
/// the differences; asserts only that the change reached the results.
#[test]
#[ignore = "a measurement of the kicks' sensitivity, about a minute in release"]
fn a_millionth_of_the_servo_damping_moves_the_kicks() {
    let pairs = pairs(|task| {
        reference(task);
        task.settings.robots[0].servo.damping *= 1.0 + 1e-6;
    });
    let bad = compare("Reference with damping x (1 + 1e-6)", &pairs);
    for (i, why) in &bad {
        eprintln!("  case {i}: {why}");
    }
    assert!(pairs.iter().any(|(a, b)| !a.same_result(b)));
}
