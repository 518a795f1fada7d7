//! Robust evaluation (issue 26): a kick scored on K robots that differ.

use hoap_tasks::{
    Aggregate, KickTask, RobotDistribution, Robustness, Status, TaskKind, TaskSpec, TaskTables,
};

/// A distribution of width 0 draws the nominal robot, so K of them score
/// bit for bit as the nominal robot alone.
#[test]
fn robots_of_a_zero_width_distribution_score_as_the_nominal_one() {
    let zero = RobotDistribution::none();
    let nominal_robot = KickTask::builtin().settings.robot().clone();
    let scaled_to_nothing = RobotDistribution::default().scaled(0.0);
    assert_eq!(
        scaled_to_nothing.sample(&nominal_robot, 1, 0, 3.0).robot,
        nominal_robot
    );
    let nominal = KickTask::builtin();
    let seed = nominal.seed_genome().unwrap();
    let alone = nominal.evaluate(&seed);
    for aggregate in [Aggregate::Worst, Aggregate::Mean, Aggregate::Quantile(0.5)] {
        let task = KickTask::builtin().with_robustness(&zero, 3, 2, aggregate);
        let e = task.evaluate(&seed);
        assert_eq!(e.status, alone.status);
        assert_eq!(e.objectives, alone.objectives, "{aggregate:?}");
        assert_eq!(e.metrics, alone.metrics);
        assert_eq!(e.robots.len(), 2);
        assert_eq!(e.sim_steps, 2 * alone.sim_steps);
    }
}

/// Four robots of the default distribution: each scored on its own, the
/// worst case is the least r and the greatest V_max among them, and the
/// same task and genes give the same result again.
#[test]
fn the_worst_case_of_four_robots_that_differ() {
    let task =
        KickTask::builtin().with_robustness(&RobotDistribution::default(), 11, 4, Aggregate::Worst);
    let d = task.describe();
    assert_eq!(
        d.robot_values
            .iter()
            .map(|m| m.name.as_str())
            .collect::<Vec<_>>(),
        ["ball_distance_m", "chest_vmax_mps", "fell"]
    );
    let seed = task.seed_genome().unwrap();
    let e = task.evaluate(&seed);
    eprintln!(
        "status {:?}, objectives {:?}, robots {:?}",
        e.status, e.objectives, e.robots
    );
    assert_eq!(e.robots.len(), 4);
    let r: Vec<f64> = e.robots.iter().map(|v| v[0]).collect();
    let v: Vec<f64> = e.robots.iter().map(|v| v[1]).collect();
    assert!(r.iter().any(|&x| x != r[0]), "the robots differ: {r:?}");
    if e.status == Status::Ok {
        assert_eq!(
            e.objectives[0],
            r.iter().copied().fold(f64::INFINITY, f64::min)
        );
        assert_eq!(e.objectives[1], v.iter().copied().fold(0.0, f64::max));
    } else {
        assert!(e.robots.iter().any(|v| v[2] == 1.0));
    }
    let again = task.evaluate(&seed);
    assert!(e.same_result(&again));
}

/// A population played in parts (one plan per part) gives every robot the
/// values it has when played whole.
#[test]
fn a_population_split_into_parts_plays_as_the_whole() {
    let task =
        KickTask::builtin().with_robustness(&RobotDistribution::default(), 5, 5, Aggregate::Worst);
    let motion = task.decode_motion(&task.seed_genome().unwrap()).unwrap();
    let whole = task.evaluate_motion(&motion, false).evaluation;
    assert_eq!(whole.robots.len(), 5);
    let population = task.robustness.clone().unwrap();
    for parts in [2, 3, 5, 9] {
        let split = population.split(parts);
        assert!(split.len() <= parts && split.iter().all(|p| !p.robots.is_empty()));
        let per_robot: Vec<Vec<f64>> = split
            .into_iter()
            .flat_map(|part| {
                let spec = TaskSpec::Kick(task.clone()).on_robots(part).unwrap();
                let (report, _) = spec.evaluate_motion(&motion, false).unwrap();
                report.evaluation.robots
            })
            .collect();
        assert_eq!(per_robot, whole.robots, "{parts} parts");
    }
}

/// `[robots]` draws the task's robots from its seed, and its checks name
/// the field.
#[test]
fn the_robots_table_draws_its_sample_and_checks_its_fields() {
    let text = "[robots]\ncount = 4\nseed = 9\nscale = 0.5\n[robots.ranges]\npush_n = 20.0\n";
    let tables: TaskTables = toml::from_str(text).unwrap();
    tables.validate(TaskKind::Kick).unwrap();
    let TaskSpec::Kick(kick) = TaskSpec::build(TaskKind::Kick, &tables).unwrap() else {
        panic!("a kick")
    };
    let distribution = RobotDistribution {
        push_n: 20.0,
        ..RobotDistribution::default()
    }
    .scaled(0.5);
    let motion_s = KickTask::builtin()
        .decode_motion(&KickTask::builtin().seed_genome().unwrap())
        .unwrap()
        .duration();
    let want = Robustness::sample(
        &distribution,
        KickTask::builtin().settings.robot(),
        9,
        4,
        motion_s,
        Aggregate::Worst,
    );
    assert_eq!(kick.robustness.as_ref(), Some(&want));
    assert_eq!(kick.describe().robot_count, 4);
    // One robot, the default, is the nominal task itself.
    let nominal = TaskSpec::build(TaskKind::Kick, &TaskTables::default()).unwrap();
    assert_eq!(
        nominal,
        TaskSpec::Kick(KickTask::builtin().with_limits(Some(hoap_pipeline::JointLimits::HOAP1)))
    );
    let field = |text: &str, kind: TaskKind| {
        let t: TaskTables = toml::from_str(text).unwrap();
        t.validate(kind).unwrap_err().field
    };
    assert_eq!(
        field("[robots]\ncount = 0\n", TaskKind::Kick),
        "robots.count"
    );
    assert_eq!(
        field("[robots]\ncount = 17\n", TaskKind::Dance),
        "robots.count"
    );
    assert_eq!(
        field("[robots]\ncount = 2\n", TaskKind::Sit),
        "robots.count"
    );
    assert_eq!(
        field("[robots]\nquantile = 1.5\n", TaskKind::Kick),
        "robots.quantile"
    );
    assert_eq!(
        field("[robots]\nscale = 20.0\n", TaskKind::Kick),
        "robots.scale"
    );
    assert_eq!(
        field(
            "[robots.ranges]\nsole_friction = [0.9, 0.5]\n",
            TaskKind::Kick
        ),
        "robots.ranges.sole_friction"
    );
    // A latency in range, out of it once scaled.
    assert_eq!(
        field(
            "[robots]\nscale = 4.0\n[robots.ranges]\nmax_latency_steps = 30\n",
            TaskKind::Kick
        ),
        "robots.ranges.max_latency_steps"
    );
    assert!(toml::from_str::<TaskTables>("[robots.ranges]\nmass = 1.0\n").is_err());
}
