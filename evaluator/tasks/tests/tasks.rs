//! The motion tasks end to end: shipped motions in the simulation, the kick
//! genome's seed, bad genomes, determinism.

use hoap_pipeline::Motion;
use hoap_tasks::{KickTask, simulation_inputs};

use hoap_tasks::SitTask;
use hoap_tasks::stability;
use hoap_tasks::{LethalReason, Status, TaskSpec};

fn motion(name: &str) -> Motion {
    Motion::load(format!(
        "{}/../../models/motions/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
}

#[test]
fn kick_toml_sends_the_ball_forward_without_falling() {
    let task = KickTask::builtin();
    let report = task.evaluate_motion(&motion("kick"), false);
    let e = report.evaluation;
    assert_eq!(e.status, Status::Ok, "{e:?}");
    let d = task.describe();
    let value = |name| d.value(&e, name).unwrap();
    let (r, v) = (value("ball_distance_m"), value("chest_vmax_mps"));
    assert!(r > 0.1, "ball went {r} m");
    assert_eq!(e.objectives, vec![r, v]);
    assert_eq!(e.metrics.len(), d.metrics.len());
    let f = (-v).exp() + 1.0 - (-r).exp();
    assert!((d.fitness_of(&e).unwrap() - f).abs() < 1e-12);
    assert!(value("toe_speed_simulated_mps") > 0.0);
}

#[test]
fn kick_seed_genome_reproduces_the_base_and_kicks() {
    let task = KickTask::builtin();
    let seed = task.seed_genome().unwrap();
    assert_eq!(seed.len(), 41);
    let m = task.decode_motion(&seed).unwrap();
    assert_eq!(m.keyframes.len(), 7);
    let base = motion("kick");
    for (i, k) in base.keyframes.iter().enumerate() {
        let d = &m.keyframes[2 * i];
        assert!(
            (d.time_s - k.time_s).abs() < 1e-9,
            "keyframe {i} time {} vs {}",
            d.time_s,
            k.time_s
        );
        assert_eq!(d.pose.support, k.pose.support);
        for (a, b) in d.pose.params().iter().zip(k.pose.params()) {
            if k.pose.support != hoap_pipeline::SupportType::Both {
                assert!((a - b).abs() < 1e-9, "keyframe {i}: {a} vs {b}");
            }
        }
    }
    let spec = TaskSpec::Kick(task);
    let e = spec.evaluate(&seed);
    assert_eq!(e.status, Status::Ok, "{e:?}");
    assert!(e.objectives[0] > 0.1);
    // Pure: the same genes give the same numbers.
    let again = spec.evaluate(&seed);
    assert_eq!(e.objectives, again.objectives);
    assert!(e.same_result(&again));
    assert_eq!(e.sim_steps, again.sim_steps);
    // The task survives the wire.
    let decoded = TaskSpec::decode(&spec.encode()).unwrap();
    assert_eq!(decoded.hash(), spec.hash());
}

#[test]
fn bad_kick_genomes_are_lethal_not_panics() {
    let task = KickTask::builtin();
    let spec = TaskSpec::Kick(task.clone());
    let mut genes = task.seed_genome().unwrap();
    genes[3] = f64::NAN;
    assert_eq!(
        spec.evaluate(&genes).status,
        Status::Lethal(LethalReason::BadGenome)
    );
    assert_eq!(
        spec.evaluate(&genes[..40]).status,
        Status::Lethal(LethalReason::BadGenome)
    );
    genes[3] = 1.5;
    assert_eq!(
        spec.evaluate(&genes).status,
        Status::Lethal(LethalReason::BadGenome)
    );
    // The corners of gene space decode or are lethal, never panic; numbers stay finite.
    for g in [0.0, 1.0] {
        let e = spec.evaluate(&vec![g; 41]);
        assert!(!matches!(e.status, Status::Error(_)), "{e:?}");
        assert!(e.objectives.iter().all(|v| v.is_finite()));
        assert!(e.metrics.iter().all(|v| v.is_finite()));
    }
}

#[test]
fn sit_and_dance_do_not_fall() {
    let sit = SitTask::builtin();
    let e = sit.evaluate_motion(&motion("sit"), false).evaluation;
    assert_eq!(e.status, Status::Ok, "sit: {e:?}");
    let traj = hoap_tasks::plan_motion(&motion("dance")).unwrap();
    let (root, q0, frames) = simulation_inputs(&traj);
    let motion = hoap_sim::RobotMotion {
        root: &root,
        q0: &q0,
        frames: &frames,
    };
    let s = hoap_sim::simulate(&stability::trial_settings(), &[motion], false).unwrap();
    assert!(
        s.outcome.first().fell.is_none() && s.outcome.error.is_none(),
        "dance: {:?}",
        s.outcome.first().fell
    );
}

#[test]
fn sit_seed_genome_is_scored_by_eq_2() {
    // The seed genome (sit.toml's half-way squat, then the paper's final pose
    // with hip and knee at 90°) stands, ends with its waist on the box
    // (r = 0), and scores eq. 2 on its three objectives.
    let sit = SitTask::builtin();
    let seed = sit.seed_genome().unwrap();
    assert_eq!(seed.len(), 8);
    let d = sit.describe();
    let e = TaskSpec::Sit(sit).evaluate(&seed);
    assert_eq!(e.status, Status::Ok, "{e:?}");
    let want = [0.1679653557253414, 0.49894969916889836, 0.0];
    for (got, want) in e.objectives.iter().zip(want) {
        assert!((got - want).abs() < 1e-9, "objectives {:?}", e.objectives);
    }
    assert_eq!(d.value(&e, "waist_box_distance_m"), Some(e.objectives[2]));
    // exp(-sin 0.16797) + exp(-0.49895) + 2 exp(-0), worked by hand.
    let fitness = d.fitness_of(&e).unwrap();
    assert!((fitness - 3.45322).abs() < 1e-4, "fitness {fitness}");
}

/// The servo and ball profiles of a run configuration reach the task, and so
/// its hash: an evaluator holding the other models refuses the jobs.
#[test]
fn servo_and_ball_profiles_are_part_of_the_task() {
    use hoap_tasks::{BallProfile, KickOptions, ServoProfile, SitOptions, TaskKind, TaskTables};
    let build = |kick: &KickOptions, sit: &SitOptions| {
        let options = TaskTables {
            kick: kick.clone(),
            sit: sit.clone(),
            ..TaskTables::default()
        };
        (
            TaskSpec::build(TaskKind::Kick, &options).unwrap(),
            TaskSpec::build(TaskKind::Sit, &options).unwrap(),
        )
    };
    let (kick, sit) = build(&KickOptions::default(), &SitOptions::default());
    let paper_kick = KickOptions {
        servo: ServoProfile::Paper,
        ball: BallProfile::Golf,
        ..KickOptions::default()
    };
    let paper_sit = SitOptions {
        servo: ServoProfile::Paper,
        ..SitOptions::default()
    };
    let (kick2, sit2) = build(&paper_kick, &paper_sit);
    assert_ne!(kick.hash(), kick2.hash());
    assert_ne!(sit.hash(), sit2.hash());
    let TaskSpec::Kick(k) = &kick2 else {
        panic!("{kick2:?}")
    };
    assert_eq!(k.settings.robot().servo, ServoProfile::Paper.params());
    assert_eq!(
        k.settings.scene.props,
        hoap_sim::Props::Ball(BallProfile::Golf.params())
    );
    // The options as a run configuration writes and reads them.
    let text = toml::to_string(&paper_kick).unwrap();
    assert!(
        text.contains("servo = \"paper\"") && text.contains("ball = \"golf\""),
        "{text}"
    );
    let back: KickOptions = toml::from_str(&text).unwrap();
    assert_eq!(back, paper_kick);
    let bad = toml::from_str::<KickOptions>("servo = \"warp\"").unwrap_err();
    assert!(bad.to_string().contains("unknown variant `warp`"), "{bad}");
}

/// `TaskTables::NAMES` lists exactly the tables `TaskTables` reads and
/// writes, in order: a run configuration routes those tables to it.
#[test]
fn task_tables_names_are_its_tables() {
    use hoap_tasks::{
        DanceOptions, JointLimitsProfile, LimitsOptions, RobotsOptions, ServoProfile, TaskTables,
    };
    // Every table set (a table at its default may be left out).
    let tables = TaskTables {
        dance: DanceOptions {
            servo: ServoProfile::Paper,
            ..DanceOptions::default()
        },
        limits: LimitsOptions {
            joints: JointLimitsProfile::None,
            ..LimitsOptions::default()
        },
        robots: RobotsOptions {
            count: 2,
            ..RobotsOptions::default()
        },
        ..TaskTables::default()
    };
    let text = toml::to_string(&tables).unwrap();
    let table: toml::Table = toml::from_str(&text).unwrap();
    let mut names: Vec<&str> = table.keys().map(String::as_str).collect();
    let mut want = TaskTables::NAMES.to_vec();
    names.sort_unstable();
    want.sort_unstable();
    assert_eq!(names, want, "{text}");
    let headers: Vec<&str> = text
        .lines()
        .filter_map(|l| l.strip_prefix('[')?.strip_suffix(']'))
        .filter(|h| !h.contains('.')) // [robots.ranges] is inside [robots]
        .collect();
    assert_eq!(headers, TaskTables::NAMES, "{text}");
}

/// The files of a genome: a motion file for a motion task, a genes file for
/// the sit, none for a benchmark.
#[test]
fn genome_files_are_the_tasks_own() {
    use hoap_tasks::{TaskKind, TaskTables};
    let tables = TaskTables::default();
    let suffixes = |kind| {
        let task = TaskSpec::build(kind, &tables).unwrap();
        let genes = task.seed_genome().unwrap_or(vec![0.5; task.gene_count()]);
        let files = task.genome_files(&genes).unwrap();
        files.iter().map(|f| f.suffix).collect::<Vec<_>>()
    };
    assert_eq!(suffixes(TaskKind::Kick), ["motion.toml"]);
    assert_eq!(suffixes(TaskKind::Dance), ["motion.toml"]);
    assert_eq!(suffixes(TaskKind::Sit), ["genes.toml"]);
    assert!(suffixes(TaskKind::Zdt1).is_empty());
}

/// `[dance]`: the base dance and the servos reach the task; without the table
/// the task is the built-in dance (held to the default `[limits]`).
#[test]
fn the_dance_table_sets_its_motion_and_servos() {
    use hoap_tasks::{DanceTask, ServoProfile, TaskKind, TaskTables};
    let build = |text: &str| {
        let tables: TaskTables = toml::from_str(text).unwrap();
        TaskSpec::build(TaskKind::Dance, &tables)
    };
    let builtin = build("").unwrap();
    assert_eq!(
        builtin,
        TaskSpec::Dance(DanceTask::builtin().with_limits(Some(hoap_pipeline::JointLimits::HOAP1))),
        "the built-in dance, held to the default limits"
    );
    // An unset table is not written, so a run's configuration is unchanged.
    assert!(
        !toml::to_string(&TaskTables::default())
            .unwrap()
            .contains("dance")
    );
    let TaskSpec::Dance(paper) = build("[dance]\nservo = \"paper\"\n").unwrap() else {
        panic!("not a dance")
    };
    assert_eq!(paper.settings.robot().servo, ServoProfile::Paper.params());
    let file = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../models/motions/dance.toml"
    );
    let same = build(&format!("[dance]\nmotion = {file:?}\n")).unwrap();
    assert_eq!(same.hash(), builtin.hash());
    // A base of fewer than 3 keyframes has nothing to evolve.
    let dir = std::env::temp_dir().join(format!("hoap-dance-table-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let short = dir.join("short.toml");
    let text = std::fs::read_to_string(file).unwrap();
    let motion = hoap_pipeline::Motion::from_toml_str(&text, "dance").unwrap();
    let mut two = motion.clone();
    two.keyframes.truncate(2);
    std::fs::write(&short, two.to_toml_string()).unwrap();
    let e = build(&format!("[dance]\nmotion = {short:?}\n"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("at least 3 keyframes"), "{e}");
    let e = toml::from_str::<TaskTables>("[dance]\ntempo = 2\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("tempo"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `[dance] lift_genes = true` appends one gene per middle single-support
/// keyframe that scales its swing foot's lift (0.2 to 1.8 times the base's);
/// gene 0.5 is the base dance, and the other genes keep their places.
#[test]
fn lift_genes_set_how_high_each_lifted_foot_goes() {
    use hoap_tasks::{DanceTask, TaskKind, TaskTables};
    let tables: TaskTables = toml::from_str("[dance]\nlift_genes = true\n").unwrap();
    let TaskSpec::Dance(lifts) = TaskSpec::build(TaskKind::Dance, &tables).unwrap() else {
        panic!("not a dance")
    };
    let plain = DanceTask::builtin();
    // dance.toml: keyframes 1 and 3 stand on one foot.
    assert_eq!(lifts.gene_count(), plain.gene_count() + 2);
    let names = lifts.describe().gene_names;
    assert_eq!(names[plain.gene_count()..], ["k1.lift", "k3.lift"]);
    assert_eq!(names[..plain.gene_count()], plain.describe().gene_names[..]);
    let base = lifts.decode_motion(&lifts.seed_genome().unwrap()).unwrap();
    assert_eq!(base, plain.base, "gene 0.5 is the base dance");
    let mut genes = vec![0.5; lifts.gene_count()];
    let n = genes.len();
    genes[n - 2] = 0.0;
    genes[n - 1] = 1.0;
    let m = lifts.decode_motion(&genes).unwrap();
    let h = |m: &hoap_pipeline::Motion, k: usize| m.keyframes[k].pose.swing.h_m;
    assert!((h(&m, 1) - 0.2 * h(&plain.base, 1)).abs() < 1e-15);
    assert!((h(&m, 3) - 1.8 * h(&plain.base, 3)).abs() < 1e-15);
    // Left out, the table writes no lift_genes: a run's configuration is unchanged.
    let unset: TaskTables = toml::from_str("[dance]\nservo = \"paper\"\n").unwrap();
    assert!(!toml::to_string(&unset).unwrap().contains("lift_genes"));
}

/// The sit's joint-keyframe genomes are checked like the pipeline's plans:
/// their planned speed and torque (the inverse dynamics of the joint
/// trajectory with both feet where they start) are metrics.
#[test]
fn the_sit_reports_its_planned_speed_and_torque() {
    let sit = SitTask::builtin();
    let d = sit.describe();
    let e = sit.evaluate(&sit.seed_genome().unwrap());
    let value = |name: &str| {
        let i = d.metrics.iter().position(|m| m.name == name).unwrap();
        e.metrics[i]
    };
    let (speed, torque) = (
        value("planned_max_joint_speed_rad_s"),
        value("planned_max_joint_torque_nm"),
    );
    eprintln!("sit seed: planned {speed} rad/s, {torque} N·m");
    assert!(speed > 0.1 && speed < 5.0, "{speed}");
    assert!(torque > 0.3 && torque < 9.0, "{torque}");
    // Standing still at the start, every joint's planned speed is 0 there.
    let g = sit.decode(&sit.seed_genome().unwrap());
    let t = sit.planned_trajectory(&sit.frames(&g));
    let loads = hoap_pipeline::dynamics::joint_loads(hoap_models::Robot::hoap1_ref(), &t);
    assert!(
        loads.speed[0].iter().all(|v| v.abs() < 0.05),
        "{:?}",
        loads.speed[0]
    );
    // The feet stay where they started.
    let robot = hoap_models::Robot::hoap1_ref();
    let foot = |f: &hoap_pipeline::Frame| {
        robot.forward_kinematics(&f.waist, &f.q)[robot.foot_link(hoap_models::Side::Right)]
            .translation
            .vector
    };
    let (first, last) = (foot(&t.frames[0]), foot(t.frames.last().unwrap()));
    assert!((first - last).norm() < 1e-9, "{first} {last}");
}

/// `[limits] joints = "hoap1"` reaches the kick: the shipped kick still
/// plans, and the paper's unlimited best kick is lethal for its hip's speed,
/// with the detail.
#[test]
fn the_kick_under_hoap1_limits_refuses_the_unlimited_best_kick() {
    use hoap_tasks::{JointLimitsProfile, LethalReason, TaskKind, TaskTables};
    // The default tables: `[limits] joints = "hoap1"`.
    let TaskSpec::Kick(kick) = TaskSpec::build(TaskKind::Kick, &TaskTables::default()).unwrap()
    else {
        panic!("a kick")
    };
    assert_eq!(kick.limits, Some(hoap_pipeline::JointLimits { share: 0.9 }));
    let e = kick.evaluate(&kick.seed_genome().unwrap());
    assert_eq!(e.status, Status::Ok, "{e:?}");
    let best = kick
        .evaluate_motion(&motion("unlimited/kick_paper_best"), false)
        .evaluation;
    assert_eq!(best.status, Status::Lethal(LethalReason::JointSpeed));
    let d = best.lethal.expect("the detail");
    assert!(d.value > 20.0 && (d.limit - 4.5).abs() < 1e-12, "{d:?}");
    // With the paper's unlimited planner it plans, and plays.
    let mut tables = TaskTables::default();
    tables.limits.joints = JointLimitsProfile::None;
    let TaskSpec::Kick(free) = TaskSpec::build(TaskKind::Kick, &tables).unwrap() else {
        panic!("a kick")
    };
    assert_eq!(free.limits, None);
    let e = free
        .evaluate_motion(&motion("unlimited/kick_paper_best"), false)
        .evaluation;
    assert!(!matches!(e.status, Status::Lethal(_)), "{:?}", e.status);
}
