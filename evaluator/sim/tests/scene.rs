//! A scene holds several robots, each a value with its own parameters:
//! robots standing apart in one world do what each does alone, and a
//! heavier robot sags more on its servos in proportion to its weight.

use hoap_sim::{
    Placement, RobotInstance, RobotMotion, RobotOutcome, SceneParams, SimSettings, Simulated,
    StepParams,
};
use nalgebra::Isometry3;

/// The knees (right, left) in joint order.
const KNEES: [usize; 2] = [3, 13];

/// A stance with the knees bent (hip pitch -a, knee 2a, ankle pitch -a, so
/// the soles stay flat), which loads the knee servos.
fn bent_knees(a: f64) -> [f64; 20] {
    let mut q = [0.0; 20];
    for [hip, knee, ankle] in [[2, 3, 4], [12, 13, 14]] {
        q[hip] = -a;
        q[knee] = 2.0 * a;
        q[ankle] = -a;
    }
    q
}

/// The robots of `robots` standing 1 s in pose `q`, in one world stepped
/// with `step`.
fn stand_with(robots: Vec<RobotInstance>, q: [f64; 20], step: StepParams) -> Simulated {
    let mut settings = SimSettings {
        robots,
        hold_s: 0.0,
        ..SimSettings::new(SceneParams::plain())
    };
    settings.scene.step = step;
    let steps = (1.0 / settings.scene.step.dt).round() as usize;
    play(&settings, &q, &vec![q; steps])
}

/// Every robot of `settings` playing `frames` from the pose `q0`, recorded.
fn play(settings: &SimSettings, q0: &[f64; 20], frames: &[[f64; 20]]) -> Simulated {
    let root = Isometry3::identity();
    let motions: Vec<RobotMotion> = settings
        .robots
        .iter()
        .map(|_| RobotMotion {
            root: &root,
            q0,
            frames,
        })
        .collect();
    hoap_sim::simulate(settings, &motions, true).expect("the scene builds")
}

/// A nominal robot at y = -1 m and `other` at y = +1 m, on the plain floor.
fn beside_a_nominal_one(other: RobotInstance) -> SimSettings {
    SimSettings {
        robots: vec![
            RobotInstance::hoap1().placed(Placement::new(0.0, -1.0, 0.0)),
            other.placed(Placement::new(0.0, 1.0, 0.0)),
        ],
        hold_s: 0.0,
        ..SimSettings::new(SceneParams::plain())
    }
}

/// The robots of `robots` standing 1 s in pose `q`, with the default step.
fn stand(robots: Vec<RobotInstance>, q: [f64; 20]) -> Simulated {
    stand_with(robots, q, StepParams::default())
}

/// The largest difference between two robots' outcomes: every summary
/// number, and every recorded joint angle and root pose (the root relative
/// to each robot's placement).
fn largest_difference(a: &RobotOutcome, pa: &Placement, b: &RobotOutcome, pb: &Placement) -> f64 {
    assert_eq!(a.fell, b.fell);
    assert_eq!(a.trace.len(), b.trace.len());
    let mut d: f64 = [
        a.chest_vmax_mps - b.chest_vmax_mps,
        a.max_tilt_rad - b.max_tilt_rad,
        a.min_zmp_margin_m - b.min_zmp_margin_m,
        a.max_tracking_error_rad - b.max_tracking_error_rad,
        a.seated_s - b.seated_s,
    ]
    .iter()
    .fold(0.0, |m, x| m.max(x.abs()));
    let (ia, ib) = (pa.isometry().inverse(), pb.isometry().inverse());
    for (ra, rb) in a.trace.iter().zip(&b.trace) {
        for (qa, qb) in ra.q.iter().zip(&rb.q) {
            d = d.max((qa - qb).abs());
        }
        let (la, lb) = (ia * ra.root, ib * rb.root);
        d = d.max((la.translation.vector - lb.translation.vector).amax());
        d = d.max(la.rotation.angle_to(&lb.rotation));
        d = d.max((ra.reading.tilt_rad - rb.reading.tilt_rad).abs());
        d = d.max((ra.reading.foot_force_n - rb.reading.foot_force_n).abs() * 1e-3);
    }
    d
}

/// Robots a metre apart in a row are solved independently, bit for bit.
/// (Measured: so are robots 0.8 m apart; at 0.6 m their bounding boxes
/// meet, rapier solves them together, and the order of its Gauss-Seidel
/// sweeps moves the middle robot's joints by about 5e-5 rad within a
/// second. See also the turned robot below.)
#[test]
fn three_robots_standing_apart_each_do_what_a_lone_robot_does() {
    let q = bent_knees(0.2);
    let places = [
        Placement::new(0.0, -1.0, 0.0),
        Placement::new(0.0, 0.0, 0.0),
        Placement::new(0.0, 1.0, 0.0),
    ];
    let three = stand(
        places
            .iter()
            .map(|&p| RobotInstance::hoap1().placed(p))
            .collect(),
        q,
    );
    assert!(three.outcome.error.is_none(), "{:?}", three.outcome.error);
    assert_eq!(three.outcome.robots.len(), 3);
    let origin = Placement::default();
    let alone_at_origin = stand(vec![RobotInstance::hoap1()], q);
    for (k, place) in places.iter().enumerate() {
        let mine = &three.outcome.robots[k];
        assert!(mine.fell.is_none(), "robot {k} fell: {:?}", mine.fell);
        assert_eq!(mine.trace.len(), 500);
        let alone = stand(vec![RobotInstance::hoap1().placed(*place)], q);
        let d = largest_difference(mine, place, alone.outcome.first(), place);
        eprintln!("robot {k}: largest difference from the lone robot in its place {d:e}");
        assert!(d < 1e-9, "robot {k} differs from the lone robot by {d}");
        // rapier computes in f32: a robot moved elsewhere rounds otherwise,
        // and a second of standing grows that to about 1e-5.
        let d = largest_difference(mine, place, alone_at_origin.outcome.first(), &origin);
        eprintln!("robot {k}: largest difference from the lone robot at the origin {d:e}");
        assert!(
            d < 1e-4,
            "robot {k} differs from the robot at the origin by {d}"
        );
    }
}

/// A robot turned and moved off the row, a metre from the others, is not
/// always bit for bit the lone robot in its place. Measured: beside one
/// robot it is (4e-19); beside two (at y = -1 and 0) it differs by 7.2e-4
/// rad within a second, though nothing touches it. Not established why;
/// the suspect is the order in which rapier's solver meets the world's
/// contacts, which the default step (one substep of 4 Gauss-Seidel
/// iterations, unconverged by about 1e-3 rad: see the heavy robot below)
/// lets show. Bounded here at the size of that residual.
#[test]
fn a_turned_robot_differs_from_a_lone_one_by_at_most_the_solvers_residual() {
    let q = bent_knees(0.2);
    let turned = Placement::new(0.4, 1.0, 0.5);
    let alone = stand(vec![RobotInstance::hoap1().placed(turned)], q);
    for others in [vec![-1.0], vec![-1.0, 0.0]] {
        let mut robots: Vec<RobotInstance> = others
            .iter()
            .map(|&y| RobotInstance::hoap1().placed(Placement::new(0.0, y, 0.0)))
            .collect();
        robots.push(RobotInstance::hoap1().placed(turned));
        let world = stand(robots, q);
        let mine = world.outcome.robots.last().unwrap();
        assert!(mine.fell.is_none());
        let d = largest_difference(mine, &turned, alone.outcome.first(), &turned);
        eprintln!(
            "turned robot beside {} others: largest difference from the lone robot {d:e}",
            others.len()
        );
        assert!(d < 2e-3, "the turned robot differs by {d}");
    }
}

/// The static error of both knee servos at the end of a second of standing [rad].
fn knee_error(outcome: &RobotOutcome, q: &[f64; 20]) -> f64 {
    let last = outcome.trace.last().expect("recorded");
    KNEES.iter().map(|&k| (last.q[k] - q[k]).abs()).sum::<f64>() / 2.0
}

/// The knee errors of a nominal robot and of one 10 % heavier, side by
/// side in one world stepped with `step`, and their ratio.
fn knee_errors(step: StepParams) -> (f64, f64, f64) {
    let q = bent_knees(0.3);
    let both = stand_with(
        vec![
            RobotInstance::hoap1().placed(Placement::new(0.0, -0.4, 0.0)),
            RobotInstance::hoap1()
                .with_mass_scale(1.1)
                .placed(Placement::new(0.0, 0.4, 0.0)),
        ],
        q,
        step,
    );
    let [nominal, heavy] = [0, 1].map(|k| &both.outcome.robots[k]);
    assert!(nominal.fell.is_none() && heavy.fell.is_none());
    let (en, eh) = (knee_error(nominal, &q), knee_error(heavy, &q));
    (en, eh, eh / en)
}

/// A servo holds its load with an error of load / stiffness, so a robot
/// 10 % heavier sags 10 % more, once the solver has converged: with 8
/// substeps of 50 PGS iterations. The default step (1 substep of 4) leaves
/// about 1e-3 rad of unconverged residual on every servo, loaded or not
/// (2.7e-3 rad on a free shoulder, whatever its mass or stiffness), which
/// dilutes the ratio to about 1.04: printed, not asserted.
#[test]
fn a_robot_ten_percent_heavier_sags_ten_percent_more_on_its_knees() {
    let converged = StepParams {
        solver_iterations: 8,
        pgs_iterations: 50,
        ..StepParams::default()
    };
    let (en, eh, ratio) = knee_errors(converged);
    eprintln!(
        "converged solver: static knee error nominal {en:e} rad, 10 % heavier {eh:e} rad, ratio {ratio:.4}"
    );
    assert!(
        en > 1e-4,
        "the knees carry too little load to measure: {en}"
    );
    assert!((ratio - 1.10).abs() <= 0.02, "ratio {ratio}");
    let (en, eh, ratio) = knee_errors(StepParams::default());
    eprintln!(
        "default step: static knee error nominal {en:e} rad, 10 % heavier {eh:e} rad, ratio {ratio:.4}"
    );
}

#[test]
fn a_scene_refuses_a_wrong_number_of_robots_or_motions() {
    let q = [0.0; 20];
    let root = Isometry3::identity();
    let motion = RobotMotion {
        root: &root,
        q0: &q,
        frames: &[],
    };
    let none = SimSettings {
        robots: Vec::new(),
        ..SimSettings::new(SceneParams::plain())
    };
    let e = hoap_sim::simulate(&none, &[], false).unwrap_err();
    assert!(e.to_string().contains("0 robots"), "{e}");
    let too_many = SimSettings {
        robots: vec![RobotInstance::hoap1(); hoap_sim::MAX_ROBOTS + 1],
        ..SimSettings::new(SceneParams::plain())
    };
    let motions = vec![motion; hoap_sim::MAX_ROBOTS + 1];
    let e = hoap_sim::simulate(&too_many, &motions, false).unwrap_err();
    assert!(e.to_string().contains("17 robots"), "{e}");
    let one = SimSettings::new(SceneParams::plain());
    let e = hoap_sim::simulate(&one, &[motion, motion], false).unwrap_err();
    assert!(e.to_string().contains("2 motions"), "{e}");
    let mut bad = RobotInstance::hoap1();
    bad.zero_offsets_rad.pop();
    let bad = SimSettings {
        robots: vec![bad],
        ..SimSettings::new(SceneParams::plain())
    };
    let e = hoap_sim::simulate(&bad, &[motion], false).unwrap_err();
    assert!(
        e.to_string().contains("19 zero offsets for 20 joints"),
        "{e}"
    );
}

/// A joint's zero offset shifts the true joint, not what its servo reads.
#[test]
fn a_zero_offset_moves_the_joint_but_not_its_reading() {
    let q = bent_knees(0.2);
    let mut off = RobotInstance::hoap1().placed(Placement::new(0.0, 0.5, 0.0));
    off.zero_offsets_rad[6] = 0.1; // right shoulder pitch
    let both = stand(
        vec![
            RobotInstance::hoap1().placed(Placement::new(0.0, -0.5, 0.0)),
            off,
        ],
        q,
    );
    let [a, b] = [0, 1].map(|k| both.outcome.robots[k].trace.last().unwrap());
    // The servo reads (nearly) the same angle on both robots...
    assert!((a.q[6] - b.q[6]).abs() < 5e-3, "{} {}", a.q[6], b.q[6]);
    // ...but the offset robot's arm hangs 0.1 rad further: its centre of
    // mass moves.
    let com_a = a.reading.com - Isometry3::translation(0.0, -0.5, 0.0).translation.vector;
    let com_b = b.reading.com - Isometry3::translation(0.0, 0.5, 0.0).translation.vector;
    assert!((com_a - com_b).norm() > 1e-4, "{com_a} {com_b}");
}

/// A push on the chest moves a standing robot; a hard one fells it.
#[test]
fn a_push_on_the_chest_moves_a_robot_and_a_hard_one_fells_it() {
    let q = bent_knees(0.2);
    let pushed = |newtons: f64| {
        let mut r = RobotInstance::hoap1();
        r.pushes.push(hoap_sim::Push {
            at_s: 0.3,
            duration_s: 0.1,
            force_n: [newtons, 0.0, 0.0],
        });
        r
    };
    let world = stand(
        vec![
            RobotInstance::hoap1().placed(Placement::new(0.0, -1.0, 0.0)),
            pushed(5.0).placed(Placement::new(0.0, 0.0, 0.0)),
            pushed(150.0).placed(Placement::new(0.0, 1.0, 0.0)),
        ],
        q,
    );
    let [calm, nudged, shoved] = [0, 1, 2].map(|k| &world.outcome.robots[k]);
    eprintln!(
        "chest V_max: calm {}, 5 N {}, 150 N {} m/s; falls {:?} {:?} {:?}",
        calm.chest_vmax_mps,
        nudged.chest_vmax_mps,
        shoved.chest_vmax_mps,
        calm.fell,
        nudged.fell,
        shoved.fell
    );
    assert!(calm.fell.is_none() && nudged.fell.is_none());
    assert!(nudged.chest_vmax_mps > 2.0 * calm.chest_vmax_mps);
    let (t, _) = shoved.fell.expect("150 N for 0.1 s fells it");
    assert!(t > 0.3, "it falls after the push, at {t}");
}

/// With a control latency the servos start late.
#[test]
fn a_robot_with_latency_moves_late() {
    let start = bent_knees(0.2);
    let mut target = start;
    target[6] -= 0.3; // right shoulder pitch
    let mut late = RobotInstance::hoap1();
    late.latency_steps = 25;
    let s = play(&beside_a_nominal_one(late), &start, &[target; 100]);
    let moved = |k: usize, step: usize| start[6] - s.outcome.robots[k].trace[step].q[6];
    eprintln!(
        "shoulder moved after 20 steps: {} (prompt), {} (25 steps late); after 60: {} {}",
        moved(0, 19),
        moved(1, 19),
        moved(0, 59),
        moved(1, 59)
    );
    assert!(moved(0, 19) > 0.1);
    assert!(moved(1, 19).abs() < 0.01);
    assert!(moved(1, 59) > 0.1);
}

/// On a floor pitched forward the weight, and so the centre of pressure,
/// moves forward.
#[test]
fn a_tilted_floor_shifts_the_centre_of_pressure() {
    let q = bent_knees(0.2);
    let zmp_x = |tilt: f64| {
        let mut settings = SimSettings {
            hold_s: 0.0,
            ..SimSettings::new(SceneParams::plain())
        };
        settings.scene.floor.tilt_rad = [0.0, tilt];
        let g = settings.scene.floor.gravity();
        assert!((g.norm() - 9.81).abs() < 1e-12);
        let s = play(&settings, &q, &[q; 500]);
        let o = s.outcome.first();
        assert!(o.fell.is_none());
        o.trace.last().unwrap().reading.zmp.unwrap().x
    };
    let (level, tilted) = (zmp_x(0.0), zmp_x(0.05));
    eprintln!("centre of pressure x: level {level} m, 0.05 rad {tilted} m");
    assert!(tilted - level > 0.005, "{level} {tilted}");
}

/// The root's horizontal travel over a robot's recorded run [m].
fn root_travel(outcome: &RobotOutcome) -> f64 {
    let first = outcome.trace.first().unwrap().root.translation.vector;
    let last = outcome.trace.last().unwrap().root.translation.vector;
    (last - first).xy().norm()
}

/// On a floor pitched 0.1 rad, a robot with frictionless soles slides
/// downhill; one with the nominal soles stands where it stood.
#[test]
fn a_robot_with_frictionless_soles_slides_on_a_slope() {
    let q = bent_knees(0.2);
    let mut slippery = RobotInstance::hoap1();
    slippery.sole_friction = 0.0;
    let mut settings = beside_a_nominal_one(slippery);
    settings.scene.floor.tilt_rad = [0.0, 0.1];
    let steps = (1.0 / settings.scene.step.dt).round() as usize;
    let s = play(&settings, &q, &vec![q; steps]);
    let [grip, slide] = [0, 1].map(|k| root_travel(&s.outcome.robots[k]));
    eprintln!(
        "root travel in 1 s on a 0.1 rad slope: nominal soles {grip} m, frictionless {slide} m"
    );
    // g sin(0.1) = 0.98 m/s^2: half a metre in a second, friction-free.
    assert!(slide > 0.2, "{slide}");
    assert!(grip < 0.01, "{grip}");
}

/// A joint's backlash: after the motor has moved one way, the joint stops
/// half the backlash short of where the motor stands (the play operator),
/// on the same robot in the same pose.
#[test]
fn a_joint_with_backlash_stops_short_by_half_its_play() {
    let start = bent_knees(0.2);
    let mut target = start;
    target[6] -= 0.3; // right shoulder pitch
    let mut loose = RobotInstance::hoap1();
    loose.backlash_rad[6] = 0.08;
    let s = play(&beside_a_nominal_one(loose), &start, &vec![target; 400]);
    let end = |k: usize| s.outcome.robots[k].trace.last().unwrap().q[6];
    let short = end(1) - end(0);
    eprintln!(
        "shoulder after 0.8 s: tight {}, loose {}; short by {short}",
        end(0),
        end(1)
    );
    assert!((short - 0.04).abs() < 0.005, "{short}");
    let mut bad = RobotInstance::hoap1();
    bad.backlash_rad[0] = -0.01;
    assert!(bad.validate().unwrap_err().to_string().contains("backlash"));
}

/// On a tilted floor the robot stands on the slope, but the ball rolls as
/// on the level: before the kick it lies still (a ball on a slope would roll
/// away on its own and make the kick's distance the slope's).
#[test]
fn the_ball_lies_still_on_a_tilted_floor() {
    let q = bent_knees(0.2);
    let mut settings = SimSettings {
        hold_s: 0.0,
        ..SimSettings::new(SceneParams::kick())
    };
    settings.scene.floor.tilt_rad = [0.02, -0.02];
    let s = play(&settings, &q, &vec![q; 1000]);
    let trace = &s.outcome.first().trace;
    let ball = |i: usize| trace[i].reading.ball.expect("the kick scene has a ball").0;
    let moved = (ball(trace.len() - 1) - ball(0)).norm();
    eprintln!("ball moved {moved} m in 2 s on a floor tilted (0.02, -0.02) rad");
    assert!(s.outcome.first().fell.is_none());
    assert!(moved < 1e-3, "{moved}");
}
