//! Scripted detector timelines for every method, with the exact tick of each lamp change.

mod support;

use sotl_firmware::FixedRng;
use sotl_firmware::methods::fixed_time::FixedTimePlan;
use sotl_firmware::methods::optim;
use sotl_firmware::{ApproachDemand, Controller, Demand, Instant, Method, Params, Site, Ticks};
use support::timeline::*;

fn any_demand(t: u32) -> Demand {
    // Demand the fixed-time methods must ignore.
    let n = (t * 7 % 13) as u16;
    demand(
        ApproachDemand { approaching: n, near: n % 5, stopped: n % 4, exit_stopped: 0, downstream: 0 },
        approaching(13 - n),
    )
}

#[test]
fn marching_has_period_2p_with_yellow_at_p_minus_1() {
    let mut c = controller(Method::Marching, Params::PAPER);
    let lamps = run(&mut c, 2 * 166 + 1, any_demand);
    assert_eq!(
        changes(&lamps),
        vec![
            (0, G, R),
            (82, Y, R),
            (83, R, G),
            (165, R, Y),
            (166, G, R),
            (248, Y, R),
            (249, R, G),
            (331, R, Y),
            (332, G, R),
        ]
    );
}

#[test]
fn marching_with_long_yellow_and_all_red_still_starts_greens_at_phase_0() {
    let params = Params { yellow: Ticks(3), all_red: Ticks(2), ..Params::PAPER };
    let mut c = controller(Method::Marching, params);
    let lamps = run(&mut c, 170, any_demand);
    assert_eq!(
        changes(&lamps),
        vec![(0, G, R), (78, Y, R), (81, R, R), (83, R, G), (161, R, Y), (164, R, R), (166, G, R)]
    );
}

#[test]
fn optim_offsets_follow_the_formula_with_yellow_one_tick_earlier() {
    let r = 80;
    for (x, y) in [(0, 0), (-65, 65), (80, -80), (-48, 14), (64, 49)] {
        let site = Site { x, y, r };
        let offset = optim::offset(site).get();
        assert_eq!(offset, ((2 * i32::from(r) + i32::from(x) - i32::from(y) + 2) / 4) as u32);
        let mut c =
            Controller::new(Method::Optim, Params::PAPER, site, Instant(0), &mut FixedRng(0)).unwrap();
        let lamps = run(&mut c, 400, any_demand);
        let a_greens: Vec<u32> =
            changes(&lamps).iter().filter(|(_, a, b)| (*a, *b) == (G, R)).map(|(t, _, _)| *t).collect();
        let expected: Vec<u32> =
            (0..3).map(|k| offset + 166 * k).filter(|&t| t < 400 && t > 0).collect::<Vec<_>>();
        let got: Vec<u32> = a_greens.into_iter().filter(|&t| t > 0).collect();
        assert_eq!(got, expected, "A greens at ({x},{y})");
        for &t in &expected {
            assert_eq!(
                (lamps[t as usize - 1].a, lamps[t as usize - 1].b),
                (R, Y),
                "B yellow just before {t}"
            );
        }
    }
}

#[test]
fn no_corr_offsets_come_from_the_rng_and_cover_the_whole_cycle() {
    // The offset is uniform on [0, 2p): next_u32 = 2^31 gives p, i.e. B's half first.
    let p = Params::PAPER;
    let mut c =
        Controller::new(Method::NoCorr, p, Site::default(), Instant(0), &mut FixedRng(1 << 31)).unwrap();
    let lamps = run(&mut c, 200, any_demand);
    // Offset 83: tick 0 is phase 0 of B's half cycle, A's green begins at 83.
    assert_eq!(changes(&lamps), vec![(0, R, G), (82, R, Y), (83, G, R), (165, Y, R), (166, R, G)]);
    let mut c =
        Controller::new(Method::NoCorr, p, Site::default(), Instant(0), &mut FixedRng(u32::MAX)).unwrap();
    let lamps = run(&mut c, 5, any_demand);
    // Offset 165 = 2p - 1: A's green starts at tick 165, so tick 0 is one tick into A's green.
    assert_eq!(changes(&lamps), vec![(0, G, R)]);
    let plan = FixedTimePlan::new(&p, Ticks(165), Instant(0));
    assert_eq!(plan.position(Instant(0)).phase, Ticks(1));
}

#[test]
fn sotl_request_switches_on_the_tick_kappa_reaches_theta() {
    let mut c = controller(Method::SotlRequest, Params::PAPER);
    // 10 cars wait at B's red: κ = 10, 20, 30, 40, 50 at ticks 0..4 → 50 ≥ 41 on tick 4.
    // Then nobody waits at A's red until tick 30, when 41 arrive at once.
    let lamps = run(&mut c, 40, |t| {
        if t < 5 {
            demand(approaching(0), approaching(10))
        } else if t < 30 {
            demand(approaching(0), approaching(3))
        } else {
            demand(approaching(41), approaching(0))
        }
    });
    assert_eq!(changes(&lamps), vec![(0, G, R), (4, Y, R), (5, R, G), (30, R, Y), (31, G, R)]);
}

#[test]
fn sotl_request_has_no_minimum_green() {
    let mut c = controller(Method::SotlRequest, Params::PAPER);
    let lamps = run(&mut c, 8, |_| demand(approaching(41), approaching(41)));
    // A light that changed on a tick is not decided again on that tick: green 1 tick, yellow 1.
    assert_eq!(
        changes(&lamps),
        vec![(0, G, R), (1, Y, R), (2, R, G), (3, R, Y), (4, G, R), (5, Y, R), (6, R, G), (7, R, Y)]
    );
}

#[test]
fn sotl_request_kappa_restarts_after_a_switch() {
    let mut c = controller(Method::SotlRequest, Params::PAPER);
    let _ = run(&mut c, 3, |_| demand(approaching(0), approaching(20)));
    // κ = 20, 40, 60 → switch at tick 2, κ back to 0.
    assert_eq!(c.kappa(), 0);
    c.step(Instant(3), &demand(approaching(7), approaching(0)));
    assert_eq!(c.kappa(), 7, "counting A, now red, from the tick B's green began");
}

#[test]
fn sotl_phase_does_not_switch_before_phi_min() {
    let mut c = controller(Method::SotlPhase, Params::PAPER);
    let lamps = run(&mut c, 64, |_| demand(approaching(41), approaching(41)));
    assert_eq!(
        changes(&lamps),
        vec![(0, G, R), (20, Y, R), (21, R, G), (41, R, Y), (42, G, R), (62, Y, R), (63, R, G)]
    );
}

#[test]
fn sotl_phase_switches_when_kappa_reaches_theta_after_phi_min() {
    let mut c = controller(Method::SotlPhase, Params::PAPER);
    // One car waits at B: κ(t) = t + 1 reaches 41 at tick 40, well after φ_min = 20.
    let lamps = run(&mut c, 45, |_| demand(approaching(0), approaching(1)));
    assert_eq!(changes(&lamps), vec![(0, G, R), (40, Y, R), (41, R, G)]);
}

fn platoon_demand(near_a: u16) -> Demand {
    demand(
        ApproachDemand { approaching: near_a, near: near_a, stopped: 0, exit_stopped: 0, downstream: 0 },
        approaching(50),
    )
}

#[test]
fn sotl_platoon_holds_while_a_short_platoon_approaches_the_green() {
    let mut c = controller(Method::SotlPlatoon, Params::PAPER);
    // κ ≥ θ from tick 0, φ ≥ φ_min from tick 20; 2 cars (≤ μ = 3) within ω until tick 29.
    let lamps = run(&mut c, 40, |t| platoon_demand(if t < 30 { 2 } else { 0 }));
    assert_eq!(changes(&lamps), vec![(0, G, R), (30, Y, R), (31, R, G)]);
}

#[test]
fn sotl_platoon_holds_at_exactly_mu() {
    let mut c = controller(Method::SotlPlatoon, Params::PAPER);
    let lamps = run(&mut c, 30, |t| platoon_demand(if t < 25 { 3 } else { 0 }));
    assert_eq!(changes(&lamps), vec![(0, G, R), (25, Y, R), (26, R, G)]);
}

#[test]
fn sotl_platoon_cuts_a_long_platoon_at_phi_min() {
    let mut c = controller(Method::SotlPlatoon, Params::PAPER);
    let lamps = run(&mut c, 30, |_| platoon_demand(4));
    assert_eq!(changes(&lamps), vec![(0, G, R), (20, Y, R), (21, R, G)]);
}

#[test]
fn sotl_platoon_switches_at_phi_min_when_no_car_is_near() {
    let mut c = controller(Method::SotlPlatoon, Params::PAPER);
    let lamps = run(&mut c, 30, |_| platoon_demand(0));
    assert_eq!(changes(&lamps), vec![(0, G, R), (20, Y, R), (21, R, G)]);
}

fn stopped(n: u16) -> ApproachDemand {
    ApproachDemand { approaching: n, near: n, stopped: n, exit_stopped: 0, downstream: 0 }
}

#[test]
fn cut_off_switches_when_lambda_cars_stand_after_its_minimum_green() {
    let mut c = controller(Method::CutOff, Params::PAPER);
    // B's queue: 2 stopped (below λ = 3) until tick 30, then 3.
    let lamps = run(&mut c, 40, |t| demand(stopped(0), stopped(if t < 30 { 2 } else { 3 })));
    assert_eq!(changes(&lamps), vec![(0, G, R), (30, Y, R), (31, R, G)]);
    let mut c = controller(Method::CutOff, Params::PAPER);
    let lamps = run(&mut c, 30, |t| demand(stopped(0), stopped(if t < 5 { 0 } else { 3 })));
    assert_eq!(changes(&lamps), vec![(0, G, R), (20, Y, R), (21, R, G)], "not before its minimum green");
}

#[test]
fn cut_off_literal_reading_flips_every_two_ticks_when_both_queues_are_full() {
    let params = Params { cutoff_min_green: Ticks(0), ..Params::PAPER };
    let mut c = controller(Method::CutOff, params);
    let lamps = run(&mut c, 6, |_| demand(stopped(3), stopped(3)));
    assert_eq!(changes(&lamps), vec![(0, G, R), (1, Y, R), (2, R, G), (3, R, Y), (4, G, R), (5, Y, R)]);
}

#[test]
fn cut_off_counts_only_stopped_cars() {
    let mut c = controller(Method::CutOff, Params::PAPER);
    let moving = ApproachDemand { approaching: 16, near: 4, stopped: 2, exit_stopped: 0, downstream: 0 };
    let lamps = run(&mut c, 200, |_| demand(approaching(0), moving));
    assert_eq!(changes(&lamps), vec![(0, G, R)]);
}

#[test]
fn a_reset_during_a_green_clears_it_through_yellow_and_all_red_then_restarts_at_group_a_green() {
    let mut c = controller(Method::SotlPhase, Params::PAPER);
    let _ = run(&mut c, 25, |_| demand(approaching(41), approaching(41)));
    assert_eq!(c.lamps().b, G);
    c.reset(Instant(25));
    assert_eq!(c.kappa(), 0);
    let lamps: Vec<_> =
        (25..60).map(|t| c.step(Instant(t), &demand(approaching(0), approaching(41)))).collect();
    let shifted: Vec<_> = changes(&lamps).into_iter().map(|(t, a, b)| (t + 25, a, b)).collect();
    // B's yellow, one tick of all-red (the paper's all-red is 0; a clearance has at least one),
    // then A green from tick 27 with φ restarted: its φ_min = 20 ends on tick 47.
    assert_eq!(shifted, vec![(25, R, Y), (26, R, R), (27, G, R), (47, Y, R), (48, R, G)]);
}

#[test]
fn a_reset_restarts_fixed_time_cycles_at_the_reset_tick_after_the_clearance() {
    let mut c = controller(Method::Marching, Params::PAPER);
    let _ = run(&mut c, 100, any_demand);
    assert_eq!(c.lamps().b, G);
    c.reset(Instant(100));
    let lamps: Vec<_> = (100..300).map(|t| c.step(Instant(t), &any_demand(t))).collect();
    let shifted: Vec<_> = changes(&lamps).into_iter().map(|(t, a, b)| (t + 100, a, b)).collect();
    // The restarted cycle serves A from tick 100; the lamps join it once B is cleared.
    assert_eq!(
        shifted,
        vec![(100, R, Y), (101, R, R), (102, G, R), (182, Y, R), (183, R, G), (265, R, Y), (266, G, R)]
    );
}

#[test]
fn a_reset_during_its_own_clearance_never_restarts_the_clearance() {
    let params = Params { yellow: Ticks(3), all_red: Ticks(2), ..Params::PAPER };
    let mut c = controller(Method::SotlRequest, params);
    let _ = run(&mut c, 5, |_| demand(approaching(0), approaching(0)));
    assert_eq!(c.lamps().a, G);
    let mut lamps = Vec::new();
    for t in 5..12 {
        if t < 10 {
            c.reset(Instant(t));
        }
        lamps.push(c.step(Instant(t), &demand(approaching(0), approaching(0))));
    }
    let shifted: Vec<_> = changes(&lamps).into_iter().map(|(t, a, b)| (t + 5, a, b)).collect();
    assert_eq!(shifted, vec![(5, Y, R), (8, R, R), (10, G, R)]);
}

#[test]
fn a_missed_fixed_time_tick_is_caught_up_not_skipped() {
    let mut c = controller(Method::Marching, Params::PAPER);
    let _ = run(&mut c, 82, any_demand);
    // Tick 82 (the switch tick) is never stepped; at tick 90 the plan serves B: A must end now.
    let l = c.step(Instant(90), &any_demand(90));
    assert_eq!((l.a, l.b), (Y, R));
}

#[test]
fn faulty_intersections_run_their_fixed_phase_whatever_the_method() {
    let p = Params::PAPER;
    let plan = FixedTimePlan::new(&p, Ticks(10), Instant(0));
    let mut c = Controller::fixed_time(Method::SotlPlatoon, p, plan, Instant(0)).unwrap();
    let lamps = run(&mut c, 20, |_| demand(approaching(50), approaching(50)));
    assert_eq!(changes(&lamps), vec![(0, R, G), (9, R, Y), (10, G, R)]);
    assert_eq!(c.method(), Method::SotlPlatoon);
}

#[test]
fn invalid_params_are_refused_not_run() {
    let bad = Params { yellow: Ticks(0), ..Params::PAPER };
    for m in Method::ALL {
        assert!(Controller::new(m, bad, Site::default(), Instant(0), &mut FixedRng(0)).is_err());
    }
}

#[test]
fn max_green_ends_a_green_held_by_its_platoon_rule_when_the_red_has_demand() {
    let params = Params { max_green: Some(Ticks(50)), ..Params::PAPER };
    let mut c = controller(Method::SotlPlatoon, params);
    // A's near zone always shows 2 cars (a stuck count): the platoon rule would hold A for ever.
    let lamps = run(&mut c, 60, |_| platoon_demand(2));
    assert_eq!(changes(&lamps), vec![(0, G, R), (50, Y, R), (51, R, G)]);
    assert_eq!(c.kappa(), 9 * 2, "κ restarted at the forced switch and counts A's 2 cars from tick 51");
}

#[test]
fn max_green_never_ends_a_green_for_an_empty_approach() {
    let params = Params { max_green: Some(Ticks(30)), ..Params::PAPER };
    for method in [Method::SotlRequest, Method::SotlPhase, Method::SotlPlatoon, Method::CutOff] {
        let mut c = controller(method, params);
        let lamps = run(&mut c, 100, |_| demand(approaching(5), approaching(0)));
        assert_eq!(changes(&lamps), vec![(0, G, R)], "{method}");
    }
    let mut c = controller(Method::CutOff, params);
    let lamps = run(&mut c, 40, |_| demand(approaching(0), stopped(1)));
    assert_eq!(changes(&lamps), vec![(0, G, R), (30, Y, R), (31, R, G)], "cut-off capped at 30");
}

#[test]
fn a_fixed_time_plan_joined_in_its_clearance_starts_all_red() {
    // Offset 84: tick 0 is phase 82 of A's half cycle, the tick A's green would turn yellow.
    // A yellow nobody saw begin would be too short for the monitor: all-red until B's green.
    let mut rng = FixedRng(2_173_356_946);
    let mut c =
        Controller::new(Method::NoCorr, Params::PAPER, Site::default(), Instant(0), &mut rng).unwrap();
    let lamps = run(&mut c, 90, any_demand);
    assert_eq!(changes(&lamps), vec![(0, R, R), (1, R, G), (83, R, Y), (84, G, R)]);
}
