use super::*;

fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hoap-design-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn left(dt_s: f64) -> AddKeyframe {
    AddKeyframe {
        support: SupportType::Left,
        dt_s,
        landing: None,
    }
}

/// Rates each candidate by closeness of its genes to `target` (10 at distance 0).
fn rate(s: &Session, target: &[f64]) -> (Vec<f64>, f64) {
    let v = s.view();
    let o = v.open.expect("open");
    let d: Vec<f64> = o
        .candidates
        .iter()
        .map(|c| {
            c.genes
                .iter()
                .zip(target)
                .map(|(a, b)| (a - b).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .collect();
    let best = d.iter().copied().fold(f64::INFINITY, f64::min);
    let max = (IEC_GENES as f64).sqrt();
    (
        d.iter().map(|x| RATING_MAX * (1.0 - x / max)).collect(),
        best,
    )
}

#[test]
fn same_seed_and_ratings_give_the_same_candidates_and_resume_continues_exactly() {
    let (a, b) = (scratch("det-a"), scratch("det-b"));
    let mut s1 = Session::create(&a, None, 6, 11, Breeding::Model, Scene::Kick).unwrap();
    let mut s2 = Session::create(&b, None, 6, 11, Breeding::Model, Scene::Kick).unwrap();
    let target = vec![0.5; IEC_GENES];
    let t0 = std::time::Instant::now();
    s1.add_keyframe(&left(1.2)).unwrap();
    eprintln!("first generation in {:.2} s", t0.elapsed().as_secs_f64());
    s2.add_keyframe(&left(1.2)).unwrap();
    for g in 0..2 {
        let (r, _) = rate(&s1, &target);
        s1.next(&Next {
            generation: g,
            ratings: r.clone(),
        })
        .unwrap();
        s2.next(&Next {
            generation: g,
            ratings: r,
        })
        .unwrap();
    }
    assert_eq!(s1.design.open, s2.design.open);
    assert_eq!(s1.design.rng, s2.design.rng);
    // resume: the same state, and the next generation is the same as the live one's
    let mut s3 = Session::resume(&a).unwrap();
    assert_eq!(s3.design, s1.design);
    let (r, _) = rate(&s1, &target);
    s1.next(&Next {
        generation: 2,
        ratings: r.clone(),
    })
    .unwrap();
    s3.next(&Next {
        generation: 2,
        ratings: r,
    })
    .unwrap();
    assert_eq!(s3.design, s1.design);
    // other ratings breed other candidates
    let (mut r, _) = rate(&s2, &target);
    r.reverse();
    s2.next(&Next {
        generation: 2,
        ratings: r,
    })
    .unwrap();
    assert_ne!(s2.design.open, s1.design.open);
    let _ = std::fs::remove_dir_all(&a);
    let _ = std::fs::remove_dir_all(&b);
}

#[test]
fn bad_input_changes_nothing() {
    let dir = scratch("bad");
    let mut s = Session::create(&dir, None, 4, 3, Breeding::Model, Scene::Kick).unwrap();
    let file = || std::fs::read(dir.join(store::DESIGN_FILE)).unwrap();
    assert!(matches!(
        s.next(&Next {
            generation: 0,
            ratings: vec![1.0; 4]
        }),
        Err(DesignError::NotFound(_))
    ));
    assert!(matches!(
        s.add_keyframe(&left(0.01)),
        Err(DesignError::BadRequest(_))
    ));
    // a landing where no foot lands
    let bad = AddKeyframe {
        landing: Some(Landing {
            r_m: 0.0,
            theta_rad: 0.0,
            phi_rad: 0.0,
        }),
        ..left(1.0)
    };
    assert!(matches!(
        s.add_keyframe(&bad),
        Err(DesignError::BadRequest(_))
    ));
    s.add_keyframe(&left(1.0)).unwrap();
    let before = file();
    let n = s.view().open.unwrap().candidates.len();
    for r in [
        vec![11.0; n],
        vec![-1.0; n],
        vec![f64::NAN; n],
        vec![1.0; n + 1],
    ] {
        assert!(matches!(
            s.next(&Next {
                generation: 0,
                ratings: r
            }),
            Err(DesignError::BadRequest(_))
        ));
    }
    assert!(matches!(
        s.next(&Next {
            generation: 5,
            ratings: vec![1.0; n]
        }),
        Err(DesignError::NotFound(_))
    ));
    assert!(matches!(
        s.keep(&Keep {
            generation: 0,
            candidate: n,
            ratings: None
        }),
        Err(DesignError::NotFound(_))
    ));
    assert!(matches!(
        s.add_keyframe(&left(1.0)),
        Err(DesignError::Conflict(_))
    ));
    assert_eq!(file(), before);
    // keep, then a both-feet keyframe: the right foot lands; outside the area is refused
    s.keep(&Keep {
        generation: 0,
        candidate: 0,
        ratings: None,
    })
    .unwrap();
    let area = s.view().area.expect("the right foot lands next");
    assert_eq!(area.foot, "right");
    assert!(area.r_limit.iter().any(|r| r.is_some()), "{area:?}");
    let before = file();
    for l in [
        Landing {
            r_m: 0.5,
            theta_rad: 0.0,
            phi_rad: 0.0,
        },
        Landing {
            r_m: 0.0,
            theta_rad: 3.0,
            phi_rad: 0.0,
        },
        Landing {
            r_m: 0.0,
            theta_rad: 0.0,
            phi_rad: 2.0,
        },
    ] {
        let req = AddKeyframe {
            support: SupportType::Both,
            dt_s: 1.0,
            landing: Some(l),
        };
        assert!(
            matches!(s.add_keyframe(&req), Err(DesignError::BadRequest(_))),
            "{l:?}"
        );
    }
    assert_eq!(file(), before);
    s.undo().unwrap();
    assert!(matches!(s.undo(), Err(DesignError::Conflict(_))));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_scripted_user_brings_the_best_candidate_closer_to_a_hidden_target() {
    for breeding in [Breeding::Plain, Breeding::Model] {
        scripted_user_improves(breeding);
    }
}

fn scripted_user_improves(breeding: Breeding) {
    let mut improved = 0;
    for seed in 0..10u64 {
        let dir = scratch(&format!("user-{seed}"));
        let mut s = Session::create(&dir, None, 9, seed, breeding, Scene::Kick).unwrap();
        let mut hidden = ChaCha8Rng::seed_from_u64(1000 + seed);
        let target: Vec<f64> = (0..IEC_GENES).map(|_| hidden.random::<f64>()).collect();
        s.add_keyframe(&left(1.0)).unwrap();
        let mut best = Vec::new();
        for g in 0..10 {
            let (r, b) = rate(&s, &target);
            best.push(b);
            s.next(&Next {
                generation: g,
                ratings: r,
            })
            .unwrap();
        }
        best.push(rate(&s, &target).1);
        eprintln!(
            "{} seed {seed}: {}",
            breeding.name(),
            best.iter()
                .map(|b| format!("{b:.3}"))
                .collect::<Vec<_>>()
                .join(" ")
        );
        assert!(
            best.windows(2).all(|w| w[1] <= w[0] + 1e-12),
            "the elite keeps the best: {best:?}"
        );
        if best[10] < best[0] - 1e-9 {
            improved += 1;
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
    assert!(
        improved >= 9,
        "{}: improved in {improved} of 10 seeds",
        breeding.name()
    );
}

#[test]
fn a_resumed_design_plans_its_candidates_to_the_same_frames() {
    let dir = scratch("replan");
    let mut s = Session::create(&dir, None, 4, 21, Breeding::Model, Scene::Kick).unwrap();
    s.add_keyframe(&left(1.2)).unwrap();
    let r = Session::resume(&dir).unwrap();
    for (a, b) in s.plans.iter().zip(&r.plans) {
        assert_eq!(a.trajectory.frames[0].q, b.trajectory.frames[0].q);
    }
    let kept = s.design.kept();
    let open = s.design.open.clone().unwrap();
    let g = &open.generations[0].candidates[0];
    let p1 = s.plan_candidate(&kept, &open, g).unwrap();
    let p2 = s.plan_candidate(&kept, &open, g).unwrap();
    assert_eq!(
        p1.trajectory.frames[0].q, p2.trajectory.frames[0].q,
        "plan is repeatable"
    );
    assert_eq!(
        p1.trajectory.frames[0].q, s.plans[0].trajectory.frames[0].q,
        "same as the live plan"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The plain GA's candidates for seed 7 (population 9, a left-support
/// keyframe, three generations rated towards a fixed target), recorded from
/// the code before the model of the user existed (commit 600d49f): `--plain`
/// must give them bit for bit.
const PLAIN_PIN: &str = include_str!("plain_pin.json");

fn plain_pin_generations(dir: &Path) -> Vec<Vec<Vec<f64>>> {
    let mut s = Session::create(dir, None, 9, 7, Breeding::Plain, Scene::Kick).unwrap();
    let target: Vec<f64> = (0..IEC_GENES).map(|k| (k as f64 * 0.37) % 1.0).collect();
    s.add_keyframe(&left(1.0)).unwrap();
    for g in 0..3 {
        let (r, _) = rate(&s, &target);
        s.next(&Next {
            generation: g,
            ratings: r,
        })
        .unwrap();
    }
    s.design
        .open
        .as_ref()
        .unwrap()
        .generations
        .iter()
        .map(|g| g.candidates.clone())
        .collect()
}

#[test]
fn the_plain_ga_gives_the_recorded_candidates_bit_for_bit() {
    let dir = scratch("plain-pin");
    let got = plain_pin_generations(&dir);
    let want: Vec<Vec<Vec<f64>>> = serde_json::from_str(PLAIN_PIN).unwrap();
    assert_eq!(got.len(), want.len(), "generations");
    for (g, (a, b)) in got.iter().zip(&want).enumerate() {
        assert_eq!(a.len(), b.len(), "generation {g}: candidates");
        for (c, (x, y)) in a.iter().zip(b).enumerate() {
            let bits = |v: &[f64]| v.iter().map(|f| f.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(x), bits(y), "generation {g}, candidate {c}");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn best_and_worst_are_recorded_and_the_model_predicts_the_next_generation() {
    let dir = scratch("choose");
    let mut s = Session::create(&dir, None, 6, 5, Breeding::Model, Scene::Kick).unwrap();
    s.add_keyframe(&left(1.0)).unwrap();
    let v = s.view();
    assert_eq!(v.breeding, "model");
    let o = v.open.unwrap();
    assert!(
        o.candidates.iter().all(|c| c.predicted.is_none()),
        "no model before a rating"
    );
    let n = o.candidates.len();
    let before = std::fs::read(dir.join(store::DESIGN_FILE)).unwrap();
    for (g, c) in [(0, n), (1, 0)] {
        let req = Choose {
            generation: g,
            candidate: c,
            ratings: None,
        };
        assert!(
            matches!(s.pick_best(&req), Err(DesignError::NotFound(_))),
            "{g} {c}"
        );
        assert!(
            matches!(s.mark_worst(&req), Err(DesignError::NotFound(_))),
            "{g} {c}"
        );
    }
    assert_eq!(std::fs::read(dir.join(store::DESIGN_FILE)).unwrap(), before);
    let kept = s.design.open.as_ref().unwrap().generations[0].candidates[2].clone();
    s.pick_best(&Choose {
        generation: 0,
        candidate: 2,
        ratings: None,
    })
    .unwrap();
    let g0 = &s.design.open.as_ref().unwrap().generations[0];
    assert_eq!(
        (g0.best, g0.worst, g0.ratings.clone()),
        (Some(2), None, None)
    );
    let g1 = s.design.open.as_ref().unwrap().generations[1].clone();
    assert_eq!(g1.candidates[0], kept, "the picked one is carried over");
    assert_eq!(g1.bred, Some(assisted::BRED));
    let o = s.view().open.unwrap();
    for c in &o.candidates {
        let (p, sd) = (c.predicted.unwrap(), c.predicted_sd.unwrap());
        assert!((0.0..=RATING_MAX).contains(&p) && sd >= 0.0, "{p} ± {sd}");
    }
    let m = o.candidates.len();
    let r: Vec<f64> = (0..m).map(|i| i as f64).collect();
    s.mark_worst(&Choose {
        generation: 1,
        candidate: 0,
        ratings: Some(r.clone()),
    })
    .unwrap();
    let g1 = &s.design.open.as_ref().unwrap().generations[1];
    assert_eq!((g1.worst, g1.ratings.clone()), (Some(0), Some(r)));
    // the saved design says what was said, and resumes to the same state
    let again = Session::resume(&dir).unwrap();
    assert_eq!(again.design, s.design);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_design_saved_before_the_model_resumes_as_plain() {
    let dir = scratch("old-format");
    let mut s = Session::create(&dir, None, 4, 9, Breeding::Plain, Scene::Kick).unwrap();
    s.add_keyframe(&left(1.0)).unwrap();
    let path = dir.join(store::DESIGN_FILE);
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(
        text.contains("\"breeding\": \"plain\""),
        "the choice is stored"
    );
    assert!(
        !text.contains("predicted") && !text.contains("\"best\""),
        "plain adds nothing else"
    );
    let old = text.replace("  \"breeding\": \"plain\",\n", "");
    assert_ne!(old, text);
    std::fs::write(&path, old).unwrap();
    let r = Session::resume(&dir).unwrap();
    assert_eq!(r.design.breeding, Breeding::Plain);
    assert_eq!(r.design.open, s.design.open);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_scene_is_stored_and_resumed_and_old_designs_are_the_kicks() {
    let dir = scratch("scene");
    let s = Session::create(&dir, None, 4, 2, Breeding::Plain, Scene::Sit).unwrap();
    assert_eq!(s.scene(), Scene::Sit);
    drop(s);
    let text = std::fs::read_to_string(dir.join(store::DESIGN_FILE)).unwrap();
    assert!(text.contains("\"scene\": \"sit\""), "{text}");
    assert_eq!(Session::resume(&dir).unwrap().scene(), Scene::Sit);
    // A design.json written before the scene was stored: the kick's.
    let mut json: serde_json::Value = serde_json::from_str(&text).unwrap();
    json.as_object_mut().unwrap().remove("scene");
    std::fs::write(dir.join(store::DESIGN_FILE), json.to_string()).unwrap();
    assert_eq!(Session::resume(&dir).unwrap().scene(), Scene::Kick);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn steps_of_5_cm_forward_and_3_cm_sideways_land_after_a_left_support_pose() {
    use hoap_pipeline::LethalReason;
    let dir = scratch("steps");
    let mut s = Session::create(&dir, None, 9, 3, Breeding::Model, Scene::Kick).unwrap();
    s.add_keyframe(&left(1.0)).unwrap();
    s.keep(&Keep {
        generation: 0,
        candidate: 0,
        ratings: None,
    })
    .unwrap();
    let area = s.view().area.expect("the right foot lands next");
    let ray = |deg: f64| {
        area.thetas
            .iter()
            .position(|t| (t.to_degrees() - deg).abs() < 1e-9)
            .expect("a ray")
    };
    let (forward, outward) = (ray(90.0), ray(0.0));
    assert!(area.r_limit[forward] >= Some(0.05), "{:?}", area.r_limit);
    assert!(area.r_limit[outward] >= Some(0.03), "{:?}", area.r_limit);
    // 3 cm sideways is feasible with the toes turned in, and not with the
    // standing probe alone (the area once judged by it): the search matters
    let phi = area.phi[outward][3].expect("r = 0.03 sideways is feasible");
    assert_eq!(phi, -0.5);
    let kept = s.design.kept();
    let standing = |l: Landing| {
        let mut pose = Pose::upright();
        pose.landing = l;
        let mut k = kept.clone();
        k.push(Keyframe {
            time_s: kept.last().unwrap().time_s + PROBE_DT_S,
            pose,
        });
        plan(&s.robot, &Motion { keyframes: k }, &s.settings)
    };
    let sideways = Landing {
        r_m: 0.03,
        theta_rad: 0.0,
        phi_rad: 0.0,
    };
    let e = standing(sideways).unwrap_err();
    assert!(
        matches!(
            e.reason,
            LethalReason::JointLimit | LethalReason::IkUnreachable
        ),
        "{e}"
    );
    // the user's φ is kept: at φ = 0 the point is refused, naming the φ that works
    let req = |l: Landing| AddKeyframe {
        support: SupportType::Both,
        dt_s: 1.0,
        landing: Some(l),
    };
    let before = std::fs::read(dir.join(store::DESIGN_FILE)).unwrap();
    match s.add_keyframe(&req(sideways)) {
        Err(DesignError::BadRequest(m)) => {
            assert!(m.contains("feasible with φ = -0.500 rad"), "{m}")
        }
        other => panic!("{:?}", other.map(|_| ())),
    }
    assert_eq!(std::fs::read(dir.join(store::DESIGN_FILE)).unwrap(), before);
    s.add_keyframe(&req(Landing {
        phi_rad: phi,
        ..sideways
    }))
    .unwrap();
    assert!(!s.view().open.unwrap().candidates.is_empty());
    s.undo().unwrap();
    // 5 cm forward: the GA's candidates land there, and the kept motion plans
    s.add_keyframe(&req(Landing {
        r_m: 0.05,
        theta_rad: std::f64::consts::FRAC_PI_2,
        phi_rad: 0.0,
    }))
    .unwrap();
    let n = s.view().open.unwrap().candidates.len();
    assert_eq!(n, 9, "{}", s.status());
    s.keep(&Keep {
        generation: 0,
        candidate: 0,
        ratings: None,
    })
    .unwrap();
    let p = s.kept_plan.as_ref().expect("three keyframes plan");
    let last = p.trajectory.frames.last().unwrap();
    let (r, l) = (last.support.right.unwrap(), last.support.left.unwrap());
    let ahead = r.translation.x - l.translation.x;
    assert!(
        (ahead - 0.05).abs() < 1e-9,
        "the right foot is 5 cm ahead: {ahead}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A new design holds its plans to the default limits (`hoap1`): a fast
/// keyframe (0.3 s after the standing pose) draws poses whose plans are over
/// them, which are redrawn and counted by reason, and no candidate shown asks
/// a joint for more than 90 % of its speed or torque limit.
#[test]
fn a_new_design_shows_no_candidate_over_the_limits_and_counts_them() {
    let dir = scratch("limits");
    let mut s = Session::create(&dir, None, 9, 3, Breeding::Plain, Scene::Kick).unwrap();
    assert_eq!(s.design.limits, LimitsOptions::default());
    assert_eq!(s.settings.limits, Some(hoap_pipeline::JointLimits::HOAP1));
    s.add_keyframe(&left(0.3)).unwrap();
    let g = &s.design.open.as_ref().unwrap().generations[0];
    eprintln!("rejected {:?} in {} draws", g.rejected, g.draws);
    let over = g.rejected.get("JointSpeed").copied().unwrap_or(0)
        + g.rejected.get("JointTorque").copied().unwrap_or(0);
    assert!(over > 0, "no pose was over the limits: {:?}", g.rejected);
    assert_eq!(
        g.draws,
        g.candidates.len() + g.rejected.values().sum::<usize>()
    );
    let within = |p: &Plan| {
        let peaks = hoap_pipeline::dynamics::planned_peaks(&s.robot, &p.trajectory);
        peaks.speed.value.abs() <= 0.9 * peaks.speed_limit
            && peaks.torque.value.abs() <= 0.9 * peaks.torque_limit
    };
    assert!(
        s.plans.iter().all(within),
        "a candidate over the limits is shown"
    );
    let view = s.view();
    assert_eq!(view.open.unwrap().rejected, g.rejected);
    // A design.json without `limits` (saved before they were stored) is
    // unlimited, and resumes so.
    let text = std::fs::read_to_string(dir.join(store::DESIGN_FILE)).unwrap();
    let mut json: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(json["limits"]["joints"], "hoap1");
    json.as_object_mut().unwrap().remove("limits");
    let old = scratch("limits-old");
    std::fs::create_dir_all(&old).unwrap();
    std::fs::write(old.join(store::DESIGN_FILE), json.to_string()).unwrap();
    let r = Session::resume(&old).unwrap();
    assert_eq!(r.design.limits, LimitsOptions::UNLIMITED);
    assert_eq!(r.settings.limits, None);
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&old);
}
