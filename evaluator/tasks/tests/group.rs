//! Group motions: the file's errors, the mirror, the kinematic pre-check of
//! robots that would touch, contacts in the simulation, and synchrony.

use std::path::{Path, PathBuf};

use hoap_sim::RobotInstance;
use hoap_tasks::LethalReason;
use hoap_tasks::group::{Group, GroupError, play};

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures")
}

fn motions() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/motions")
}

/// Two robots face to face, `apart` metres, raising their arms forward.
fn arms_meeting(apart: f64) -> Group {
    let text = format!(
        "[[robot]]\nmotion = \"arms_forward.toml\"\nx_m = 0.0\ny_m = 0.0\n\n\
         [[robot]]\nmotion = \"arms_forward.toml\"\nx_m = {apart}\ny_m = 0.0\nheading_rad = 3.141592653589793\n"
    );
    Group::from_toml_str(&text, "arms.toml", &fixtures()).unwrap()
}

fn nominal(n: usize) -> Vec<RobotInstance> {
    vec![RobotInstance::hoap1(); n]
}

#[test]
fn robots_whose_arms_meet_are_refused_with_both_robots_and_the_time() {
    let e = arms_meeting(0.25).plan(None).unwrap_err();
    assert_eq!(e.reason, LethalReason::RobotsCollide, "{e:?}");
    let d = e.data.expect("a detail");
    assert_eq!(d.robots, Some([0, 1]));
    // The arms rise from 0 s to 1.0 s: they meet on the way up.
    assert!(e.time_s > 0.2 && e.time_s < 1.0, "{e:?}");
    assert_eq!(d.at_s, Some(e.time_s));
    assert!(d.value > 0.0, "{d:?}");
    assert!(e.detail.contains("robots 0 and 1"), "{}", e.detail);
    assert!(
        e.detail.contains("arm") || e.detail.contains("forearm"),
        "{}",
        e.detail
    );
}

#[test]
fn the_same_robots_half_a_metre_apart_pass_and_stand_untouched() {
    let group = arms_meeting(0.5);
    let plan = group.plan(None).expect("no collision 0.5 m apart");
    let run = play(&group.settings(&nominal(2)), &plan).unwrap();
    assert_eq!(run.error, None);
    assert_eq!(run.standing, 2, "{:?}", run.robots);
    for r in &run.robots {
        assert_eq!(r.touched_at_s, None, "{r:?}");
    }
}

#[test]
fn a_simulated_contact_between_robots_is_reported_for_both() {
    // Planned 0.5 m apart (the pre-check passes), played 0.25 m apart: the
    // simulation's own contacts are what is reported.
    let plan = arms_meeting(0.5).plan(None).unwrap();
    let close = arms_meeting(0.25);
    let run = play(&close.settings(&nominal(2)), &plan).unwrap();
    let (a, b) = (&run.robots[0], &run.robots[1]);
    assert_eq!(a.touched_robot, Some(1), "{a:?}");
    assert_eq!(b.touched_robot, Some(0), "{b:?}");
    let at = a.touched_at_s.unwrap();
    assert_eq!(b.touched_at_s, Some(at));
    assert!(at > 0.2 && at < 1.2, "touched at {at}");
}

#[test]
fn a_mirrored_robot_plays_the_mirror_image() {
    // The dance turns its waist and swings its arms unevenly: a mirror
    // image differs from the original.
    let text = "[[robot]]\nmotion = \"dance.toml\"\nx_m = 0.0\ny_m = 0.0\n\n\
                [[robot]]\nmotion = \"dance.toml\"\nx_m = 0.0\ny_m = 1.0\nmirror = true\n";
    let group = Group::from_toml_str(text, "g.toml", &motions()).unwrap();
    let plan = group.plan(None).unwrap();
    let robot = hoap_models::Robot::hoap1();
    let map = robot.mirror_map().unwrap();
    let (l_roll, r_roll) = (17, 7); // shoulder rolls
    let (original, mirrored) = (&plan.trajectories[0], &plan.trajectories[1]);
    for (f, m) in original.frames.iter().zip(&mirrored.frames) {
        assert_eq!(m.q, map.joints(&f.q));
        assert_eq!(m.q[r_roll], -f.q[l_roll]);
        assert_eq!(m.waist.translation.y, -f.waist.translation.y);
        assert_eq!(m.support.left.is_some(), f.support.right.is_some());
    }
    // The mirror's peaks are its own joints': the partners of the original's.
    let (p0, p1) = (plan.peaks[0], plan.peaks[1]);
    assert_eq!(p1.speed.joint, map.partner[p0.speed.joint]);
    assert_eq!(p1.torque.joint, map.partner[p0.torque.joint]);
    assert_eq!(p1.speed.value.abs(), p0.speed.value.abs());
    assert_eq!(p1.speed.at_s, p0.speed.at_s);
    // At 1.6 s the dance stands on its left foot; the mirror on its right.
    let k = 800;
    assert!(original.frames[k].support.right.is_none());
    assert!(mirrored.frames[k].support.left.is_none());
    assert!(original.frames[k].q != mirrored.frames[k].q);
    let run = play(&group.settings(&nominal(2)), &plan).unwrap();
    assert_eq!(run.standing, 2, "{:?}", run.robots);
    // Simulated, the mirror image's joints are the original's, mirrored, to
    // within the servos' tracking.
    for s in [400, 800, 1600] {
        let (a, b) = (&run.traces[0][s].q, &run.traces[1][s].q);
        let expected = map.joints(&a.as_slice().try_into().unwrap());
        let worst = expected
            .iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        assert!(worst < 0.02, "step {s}: {worst} rad apart");
    }
    // And its waist sways to the other side of its place.
    let y = |k: usize, s: usize| run.traces[k][s].root.translation.y;
    assert!(
        (y(0, 800) + (y(1, 800) - 1.0)).abs() < 0.005,
        "{} {}",
        y(0, 800),
        y(1, 800)
    );
    assert!(
        y(0, 800).abs() > 0.01,
        "the dance shifts its weight: {}",
        y(0, 800)
    );
}

#[test]
fn the_shipped_trio_stands_in_unison_and_a_lagging_robot_shows_in_the_sync_error() {
    let group = Group::load(motions().join("trio.toml")).unwrap();
    assert_eq!(group.members.len(), 3);
    let plan = group.plan(None).expect("the trio is feasible");
    // The middle robot follows 0.8 s later, its peaks too.
    assert!((plan.due_s[1][1] - plan.due_s[0][1] - 0.8).abs() < 1e-9);
    assert!((plan.peaks[1].speed.at_s - plan.peaks[0].speed.at_s - 0.8).abs() < 1e-9);
    assert_eq!(plan.peaks[1].speed.joint, plan.peaks[0].speed.joint);
    let run = play(&group.settings(&nominal(3)), &plan).unwrap();
    assert_eq!(run.error, None);
    assert_eq!(run.standing, 3, "{:?}", run.robots);
    assert!(
        (run.due_spread_s - 0.8).abs() < 1e-9,
        "{}",
        run.due_spread_s
    );
    let sync = run.sync_error_s.unwrap();
    eprintln!(
        "nominal trio: sync error {sync} s, lags {:?}",
        run.robots.iter().map(|r| r.mean_lag_s).collect::<Vec<_>>()
    );
    // Nominal robots lag their plans alike (to a step or two).
    assert!(sync <= 0.006, "sync error {sync}");
    for r in &run.robots {
        assert_eq!(r.touched_at_s, None);
        assert_eq!(r.arrivals_s.len(), 4);
    }
    // Robot 2 hears its commands 20 steps (40 ms) late.
    let mut robots = nominal(3);
    robots[2].latency_steps = 20;
    let late = play(&group.settings(&robots), &plan).unwrap();
    let sync = late.sync_error_s.unwrap();
    eprintln!("robot 2 late by 40 ms: sync error {sync} s");
    assert!((0.03..=0.05).contains(&sync), "sync error {sync}");
    let lag = |k: usize| late.robots[k].mean_lag_s.unwrap();
    assert!(lag(2) - lag(0) > 0.03, "{} {}", lag(2), lag(0));
}

#[test]
fn group_files_name_the_line_and_the_field_of_what_is_wrong() {
    let err = |text: &str| Group::from_toml_str(text, "g.toml", &fixtures()).unwrap_err();
    let e = err("[[robot]]\nmotion = \"arms_forward.toml\"\nx_m = 0.0\ny_m = nan\n");
    assert_eq!(
        (e.line(), e.field()),
        (Some(4), Some("robot[0].y_m")),
        "{e}"
    );
    let e = err("[[robot]]\nmotion = \"arms_forward.toml\"\nx_m = 0.0\n");
    assert_eq!(e.field(), Some("y_m"), "{e}");
    let e = err("[[robot]]\nmotion = \"arms_forward.toml\"\nx_m = 0.0\ny_m = 0.0\nspeed = 2\n");
    assert_eq!((e.line(), e.field()), (Some(5), Some("speed")), "{e}");
    let e = err("[[robot]]\nmotion = \"arms_forward.toml\"\nx_m = 0.0\ny_m = 0.0\noffset_s = -1\n");
    assert_eq!(e.field(), Some("robot[0].offset_s"), "{e}");
    let e = err("[[robot]]\nmotion = \"nowhere.toml\"\nx_m = 0.0\ny_m = 0.0\n");
    assert!(matches!(e, GroupError::Motion { .. }), "{e}");
    assert_eq!((e.line(), e.field()), (Some(2), Some("robot[0].motion")));
    assert!(e.to_string().contains("nowhere.toml"), "{e}");
    let robot = "[[robot]]\nmotion = \"arms_forward.toml\"\nx_m = 0.0\ny_m = 0.0\n";
    let e = err(&format!("{robot}[differ]\nseed = 3\nscale = 20.0\n"));
    assert_eq!(
        (e.line(), e.field()),
        (Some(7), Some("differ.scale")),
        "{e}"
    );
    let e = err(&format!("{robot}[differ]\nseed = -1\n"));
    assert_eq!(e.line(), Some(6), "{e}");
    let e = err(&format!("{robot}[differ]\nscale = 1.0\n"));
    assert_eq!(e.field(), Some("seed"), "{e}");
    let e = err("# nothing\n");
    assert_eq!(e.field(), Some("robot"), "{e}");
    let many = "[[robot]]\nmotion = \"arms_forward.toml\"\nx_m = 0.0\ny_m = 0.0\n".repeat(17);
    let e = err(&many);
    assert!(e.to_string().contains("at most 16"), "{e}");
    // A bad motion file names its own line and field too.
    let dir = std::env::temp_dir().join(format!("hoap-group-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("bad.toml"), "[[keyframe]]\ntime_s = \"soon\"\n").unwrap();
    let e = Group::from_toml_str(
        "[[robot]]\nmotion = \"bad.toml\"\nx_m = 0.0\ny_m = 0.0\n",
        "g.toml",
        &dir,
    )
    .unwrap_err();
    std::fs::remove_dir_all(&dir).unwrap();
    let text = e.to_string();
    assert!(text.starts_with("g.toml:2: robot[0].motion: "), "{text}");
    assert!(text.contains("bad.toml:2"), "{text}");
}

#[test]
fn a_group_file_written_reads_back_the_same() {
    let group = Group::load(motions().join("trio.toml")).unwrap();
    let text = group.to_toml_string();
    let again = Group::from_toml_str(&text, "again.toml", &motions()).unwrap();
    assert_eq!(again, group);
    assert!(hoap_tasks::group::is_group_text(&text));
    assert!(!hoap_tasks::group::is_group_text(
        &std::fs::read_to_string(motions().join("dance.toml")).unwrap()
    ));
}

#[test]
fn differ_draws_each_robot_and_can_leave_out_the_pushes() {
    let text = |pushes: &str| {
        format!(
            "[[robot]]\nmotion = \"dance.toml\"\nx_m = 0.0\ny_m = 0.0\n\n\
             [[robot]]\nmotion = \"dance.toml\"\nx_m = 0.0\ny_m = 0.6\n\n\
             [differ]\nseed = 3\nscale = 2.0\n{pushes}"
        )
    };
    let nominal = RobotInstance::hoap1();
    let with = Group::from_toml_str(&text(""), "g.toml", &motions()).unwrap();
    let without = Group::from_toml_str(&text("pushes = false\n"), "g.toml", &motions()).unwrap();
    let (a, b) = (with.robots(&nominal, 6.4), without.robots(&nominal, 6.4));
    assert_ne!(a[0].robot, a[1].robot, "the robots differ");
    assert_ne!(a[0].robot, nominal);
    for (x, y) in a.iter().zip(&b) {
        assert!(!x.robot.pushes.is_empty());
        assert!(y.robot.pushes.is_empty());
        assert_eq!(x.floor_tilt_rad, [0.0, 0.0], "one level floor");
        let mut x = x.robot.clone();
        x.pushes.clear();
        assert_eq!(x, y.robot, "the other draws are the same");
    }
    let again = Group::from_toml_str(&without.to_toml_string(), "again.toml", &motions()).unwrap();
    assert_eq!(again, without);
}

#[test]
fn a_robots_own_differences_apply_over_its_draw_and_read_back() {
    let text = |differs: &str| {
        format!(
            "[[robot]]\nmotion = \"dance.toml\"\nx_m = 0.0\ny_m = 0.0\n\n\
             [[robot]]\nmotion = \"dance.toml\"\nx_m = 0.0\ny_m = 0.6\n{differs}\n\
             [differ]\nseed = 3\nscale = 1.0\npushes = false\n"
        )
    };
    let differs = "[robot.differs]\n\
        zero_offsets_rad = { r_ankle_roll = 0.05, l_hip_roll = -0.02 }\n\
        backlash_rad = { r_knee = 0.03 }\n\
        servo_gain_scale = 0.5\nsole_friction = 0.6\nlatency_steps = 4\n";
    let nominal = RobotInstance::hoap1();
    let plain = Group::from_toml_str(&text(""), "g.toml", &motions()).unwrap();
    let changed = Group::from_toml_str(&text(differs), "g.toml", &motions()).unwrap();
    let (a, b) = (plain.robots(&nominal, 6.4), changed.robots(&nominal, 6.4));
    assert_eq!(
        a[0].robot, b[0].robot,
        "robot 0 has no differences of its own"
    );
    let joint = |name: &str| {
        nominal
            .body
            .joints
            .iter()
            .position(|j| j.name == name)
            .unwrap()
    };
    let (drawn, own) = (&a[1].robot, &b[1].robot);
    for (name, dx) in [("r_ankle_roll", 0.05), ("l_hip_roll", -0.02)] {
        let i = joint(name);
        assert_eq!(
            own.zero_offsets_rad[i],
            drawn.zero_offsets_rad[i] + dx,
            "{name}"
        );
    }
    assert_eq!(own.backlash_rad[joint("r_knee")], 0.03);
    assert_eq!(own.servo.stiffness, drawn.servo.stiffness * 0.5);
    assert_eq!(own.servo.damping, drawn.servo.damping * 0.5);
    assert_eq!(own.sole_friction, 0.6 * hoap_sim::NOMINAL_SOLE_FRICTION);
    assert_eq!(own.latency_steps, 4);
    // Everything else is the draw's.
    let mut undone = own.clone();
    undone.zero_offsets_rad = drawn.zero_offsets_rad.clone();
    undone.backlash_rad[joint("r_knee")] = drawn.backlash_rad[joint("r_knee")];
    undone.servo = drawn.servo;
    undone.sole_friction = drawn.sole_friction;
    undone.latency_steps = drawn.latency_steps;
    assert_eq!(&undone, drawn);
    let again = Group::from_toml_str(&changed.to_toml_string(), "again.toml", &motions()).unwrap();
    assert_eq!(again, changed);
}

#[test]
fn a_robots_bad_differences_name_the_line_and_the_field() {
    let err = |differs: &str| {
        let text = format!(
            "[[robot]]\nmotion = \"dance.toml\"\nx_m = 0.0\ny_m = 0.0\n[robot.differs]\n{differs}\n"
        );
        Group::from_toml_str(&text, "g.toml", &motions())
            .unwrap_err()
            .to_string()
    };
    for (differs, expected) in [
        (
            "zero_offsets_rad = { r_ankel_roll = 0.01 }",
            "g.toml:6: robot[0].differs.zero_offsets_rad.r_ankel_roll: no such joint",
        ),
        (
            "zero_offsets_rad = { r_ankle_roll = 0.9 }",
            "g.toml:6: robot[0].differs.zero_offsets_rad.r_ankle_roll: 0.9 is not in [-0.5, 0.5]",
        ),
        (
            "backlash_rad = { r_knee = -0.01 }",
            "g.toml:6: robot[0].differs.backlash_rad.r_knee: -0.01 is not in [0, 0.1]",
        ),
        (
            "servo_gain_scale = 0.0",
            "g.toml:6: robot[0].differs.servo_gain_scale: 0 is not a scale in (0, 10]",
        ),
        (
            "sole_friction = 3.0",
            "g.toml:6: robot[0].differs.sole_friction: 3 is not a friction in [0, 2]",
        ),
        (
            "latency_steps = -1",
            "g.toml:6: robot[0].differs.latency_steps: -1 is not a latency in [0, 100] steps",
        ),
        ("stiffness = 2.0", "g.toml:6: "),
    ] {
        let e = err(differs);
        assert!(e.starts_with(expected), "{differs}: {e}");
    }
    assert!(err("stiffness = 2.0").contains("stiffness"));
}

/// The paper's observation (§3.8), as scripts/paper_trio.sh found it: with
/// 5 cm foot lifts the robot whose ankle rolls are 0.05 rad off falls and
/// the other two stand; with 2 cm lifts (the manual fix) and with the GA's
/// dance all three stand.
#[test]
fn the_papers_unstable_robot_falls_when_it_lifts_its_feet_high_and_stands_when_low() {
    let robots = |group: &Group| {
        let nominal = RobotInstance::hoap1().with_servo(hoap_sim::ServoProfile::Hoap1.params());
        group.instances(&nominal)
    };
    let run = |file: &str| {
        let group = Group::load(motions().join(file)).unwrap();
        let plan = group
            .plan(Some(hoap_pipeline::JointLimits::HOAP1))
            .expect("within HOAP-1's limits");
        play(&group.settings(&robots(&group)), &plan).unwrap()
    };
    let high = run("trio_unstable.toml");
    let fell: Vec<bool> = high.robots.iter().map(|r| r.fell_at_s.is_some()).collect();
    assert_eq!(fell, [false, false, true], "{:?}", high.robots);
    let at = high.robots[2].fell_at_s.unwrap();
    eprintln!("5 cm lifts: robot 2 falls at {at:.2} s");
    let low = run("trio_unstable_lift2.toml");
    assert_eq!(low.standing, 3, "{:?}", low.robots);
    // The GA's fix (a front member of scripts/paper_trio.sh's run): all stand.
    let ga = run("trio_unstable_ga.toml");
    assert_eq!(ga.standing, 3, "{:?}", ga.robots);
    // Without its calibration error, robot 2 stands through the high lifts:
    // the fall is the offset's, not the draw's.
    let text = std::fs::read_to_string(motions().join("trio_unstable.toml")).unwrap();
    let table =
        "[robot.differs]\nzero_offsets_rad = { r_ankle_roll = 0.05, l_ankle_roll = 0.05 }\n";
    assert!(text.contains(table));
    let group = Group::from_toml_str(&text.replace(table, ""), "g.toml", &motions()).unwrap();
    let plan = group.plan(Some(hoap_pipeline::JointLimits::HOAP1)).unwrap();
    let calibrated = play(&group.settings(&robots(&group)), &plan).unwrap();
    assert_eq!(calibrated.standing, 3, "{:?}", calibrated.robots);
}
