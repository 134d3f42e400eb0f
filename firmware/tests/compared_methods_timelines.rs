//! Scripted timelines of sotl-2012, max-pressure and actuated, with the exact tick of each lamp
//! change: on the paper's two-group crossing (yellow one tick, no all-red) and on the
//! four-phase site (`firmware/sites/four-phase.toml`, 100 ms ticks; its numbers are in
//! `firmware/tests/phase_timelines.rs`).

mod support;

use sotl_firmware::FixedRng;
use sotl_firmware::{
    ApproachDemand, Demand, Instant, Method, Params, PhaseController, Site, SiteDemand, Ticks,
};
use support::timeline::*;

fn counts(approaching: u16, near: u16, exit_stopped: u16, downstream: u16) -> ApproachDemand {
    ApproachDemand { approaching, near, stopped: 0, exit_stopped, downstream }
}

fn sotl_2012(
    ticks: u32,
    script: impl FnMut(u32) -> Demand,
) -> Vec<(u32, sotl_firmware::Aspect, sotl_firmware::Aspect)> {
    let mut c = controller(Method::Sotl2012, Params::SOTL_2012);
    changes(&run(&mut c, ticks, script))
}

#[test]
fn sotl_2012_rule_1_switches_once_kappa_passes_n_and_rule_2_holds_the_green_u_ticks() {
    // κ_B grows 5 a tick and passes n = 40 on tick 8, but u = 10 holds A to tick 10; then κ_A
    // grows 3 a tick from B's first green tick (11) and passes 40 on its 14th tick (24); κ_B
    // passes 40 again on A's ninth tick (33), and u holds A to its tenth (35).
    let lamps = sotl_2012(40, |_| demand(counts(3, 0, 0, 0), counts(5, 0, 0, 0)));
    assert_eq!(
        lamps,
        vec![(0, G, R), (10, Y, R), (11, R, G), (24, R, Y), (25, G, R), (35, Y, R), (36, R, G)]
    );
}

#[test]
fn sotl_2012_rule_3_keeps_a_short_platoon_and_rule_4_ends_an_empty_green_at_once() {
    // Two cars within r of A's stop line (m = 2) hold it whatever κ_B; a third lets it go.
    let lamps = sotl_2012(40, |t| demand(counts(3, if t < 30 { 2 } else { 3 }, 0, 0), counts(9, 0, 0, 0)));
    assert_eq!(lamps, vec![(0, G, R), (30, Y, R), (31, R, G)]);
    // Nothing approaches A, one car approaches B: rule 4 ends A's green on the first tick it
    // may (u does not hold it), and B keeps its green while its car approaches.
    let lamps = sotl_2012(40, |_| demand(counts(0, 0, 0, 0), counts(1, 0, 0, 0)));
    assert_eq!(lamps, vec![(0, G, R), (1, Y, R), (2, R, G)]);
}

#[test]
fn sotl_2012_rule_5_switches_on_spillback_and_rule_6_holds_all_red_until_one_exit_clears() {
    // Spillback beyond A from tick 5: A ends at once (before u), B's exit is free. κ_A passes n
    // on tick 19, but A's exit stays blocked, so B keeps the green.
    let lamps = sotl_2012(20, |t| demand(counts(3, 1, u16::from(t >= 5), 0), counts(1, 0, 0, 0)));
    assert_eq!(lamps, vec![(0, G, R), (5, Y, R), (6, R, G)]);
    // Both exits blocked from tick 5, B's clears on tick 20, A's on 25: A's yellow, then every
    // head red until B's exit is free, then B green; κ_A counted during the hold (3 a tick from
    // tick 6) has passed n, so A returns once B's u = 10 ticks are over.
    let lamps = sotl_2012(40, |t| {
        demand(
            counts(3, 0, u16::from((5..25).contains(&t)), 0),
            counts(1, 0, u16::from((5..20).contains(&t)), 0),
        )
    });
    assert_eq!(lamps, vec![(0, G, R), (5, Y, R), (6, R, R), (20, R, G), (30, R, Y), (31, G, R)]);
}

#[test]
fn sotl_2012_serves_a_group_held_red_by_a_platoon_for_ever_after_the_maximum_red() {
    // A short platoon stays within r of A's stop line: rule 3 would hold A for ever. B has
    // waited 600 ticks (the maximum red) on tick 599. κ_A, 3 a tick from tick 600, passes n on
    // B's 14th tick: A is back on 614.
    let lamps = sotl_2012(700, |_| demand(counts(3, 2, 0, 0), counts(1, 0, 0, 0)));
    assert_eq!(lamps, vec![(0, G, R), (599, Y, R), (600, R, G), (613, R, Y), (614, G, R)]);
}

#[test]
fn max_pressure_decides_every_delta_after_its_minimum_green_for_the_larger_pressure() {
    // Pressure A = 2 − 0, B = 5 − 1: at A's φ = 15 B wins. B keeps winning at its φ = 15 (tick
    // 31); its downstream queue grows to 5 on tick 40 (pressure 0), so at its next decision,
    // φ = 30 (tick 46), A's 2 wins.
    let mut c = controller(Method::MaxPressure, Params::for_method(Method::MaxPressure));
    let lamps = run(&mut c, 80, |t| demand(counts(2, 0, 0, 0), counts(5, 0, 0, if t < 40 { 1 } else { 5 })));
    assert_eq!(changes(&lamps), vec![(0, G, R), (15, Y, R), (16, R, G), (46, R, Y), (47, G, R)]);
}

#[test]
fn actuated_gaps_out_a_passage_after_the_last_actuation_and_maxes_out_under_continuous_traffic() {
    let p = Params::for_method(Method::Actuated);
    assert_eq!((p.actuated_min_green, p.passage, p.actuated_max_green), (Ticks(15), Ticks(6), Ticks(120)));
    // Cars over A's stop-line zone to tick 29: the 6-tick passage runs out on tick 35 (gap-out).
    // B's green sees no actuation: it gaps out at its minimum green of 15 (tick 51).
    let mut c = controller(Method::Actuated, p);
    let lamps = run(&mut c, 60, |t| demand(counts(1, u16::from(t < 30), 0, 0), counts(1, 0, 0, 0)));
    assert_eq!(changes(&lamps), vec![(0, G, R), (35, Y, R), (36, R, G), (51, R, Y), (52, G, R)]);
    // Continuous actuations on A, a call on B from tick 10: A maxes out 120 ticks after the call.
    let mut c = controller(Method::Actuated, p);
    let lamps = run(&mut c, 140, |t| demand(counts(1, 1, 0, 0), counts(u16::from(t >= 10), 0, 0, 0)));
    assert_eq!(changes(&lamps), vec![(0, G, R), (130, Y, R), (131, R, G)]);
    // No conflicting call: A rests in green.
    let mut c = controller(Method::Actuated, p);
    let lamps = run(&mut c, 300, |_| demand(counts(0, 0, 0, 0), counts(0, 0, 0, 0)));
    assert_eq!(changes(&lamps), vec![(0, G, R)]);
}

/// The four-phase site and the changes of its resting phase: `(tick, Some(phase 1..=4))` when
/// a phase begins to rest green, `(tick, None)` when it stops resting.
fn four_phase(
    method: Method,
    params: Params,
    ticks: u32,
    demand: impl Fn(u32, &sotl_site_file::SiteFile) -> SiteDemand,
) -> Vec<(u32, Option<u8>)> {
    let file = sotl_site_file::read_str(include_str!("../sites/four-phase.toml")).unwrap();
    let mut c: PhaseController = PhaseController::new(
        method,
        params,
        &file.intersection,
        Site::default(),
        Instant(0),
        &mut FixedRng(0),
    )
    .unwrap();
    let mut out = Vec::new();
    let mut last = None;
    for t in 0..ticks {
        c.step(Instant(t), &demand(t, &file));
        let now = c.timing().resting().map(|(p, _)| p.0 + 1);
        if last != Some(now) {
            out.push((t, now));
            last = Some(now);
        }
    }
    out
}

fn on(file: &sotl_site_file::SiteFile, mut d: SiteDemand, name: &str, counts: ApproachDemand) -> SiteDemand {
    d = d.with_group(file.group(name).unwrap(), counts);
    d
}

#[test]
fn on_the_four_phase_site_sotl_2012_holds_every_group_stopped_while_both_exits_are_blocked() {
    // The north-south lefts (phase 1) and the east-west throughs (phase 4) have cars. κ_4 (2 a
    // tick) passes n on tick 20; the site's minimum green of 50 holds phase 1 to tick 50, and
    // the change to 4 takes the lefts' intergreen of 50. From tick 200 every exit is blocked:
    // phase 4's change begins at once (rule 6) and nothing rests green until the east-west
    // exits clear on tick 600: phase 4, green before and free first, rests green on that tick.
    let lamps = four_phase(Method::Sotl2012, Params::SOTL_2012, 700, |t, f| {
        let blocked = u16::from(t >= 200);
        let ew = u16::from((200..600).contains(&t));
        let mut d = on(f, SiteDemand::NONE, "N_L", counts(2, 0, blocked, 0));
        d = on(f, d, "S_L", counts(2, 0, blocked, 0));
        for g in ["N_T", "S_T", "E_L", "W_L"] {
            d = on(f, d, g, counts(0, 0, blocked, 0));
        }
        d = on(f, d, "E_T", counts(1, 0, ew, 0));
        on(f, d, "W_T", counts(1, 0, ew, 0))
    });
    assert_eq!(lamps, vec![(0, Some(1)), (50, None), (100, Some(4)), (200, None), (600, Some(4))]);
}

#[test]
fn on_the_four_phase_site_max_pressure_and_actuated_skip_phases_without_demand() {
    // Only the east-west throughs (phase 4) have cars. Max-pressure's decisions fall at φ = 15,
    // 30, 45, 60: the site's minimum green of 50 refuses the first three, at 60 it goes
    // straight to phase 4; the change 1 → 4 takes the left turns' intergreen of 50 ticks.
    let cars = |_: u32, f: &sotl_site_file::SiteFile| {
        let d = on(f, SiteDemand::NONE, "E_T", counts(4, 1, 0, 0));
        on(f, d, "W_T", counts(4, 1, 0, 0))
    };
    let mp = four_phase(Method::MaxPressure, Params::for_method(Method::MaxPressure), 400, cars);
    assert_eq!(mp, vec![(0, Some(1)), (60, None), (110, Some(4))]);
    // Actuated: phase 1 has no actuation; it gaps out at the site's minimum green of 50 and
    // phases 2 and 3, without a call, are skipped.
    let act = four_phase(Method::Actuated, Params::for_method(Method::Actuated), 400, cars);
    assert_eq!(act, vec![(0, Some(1)), (50, None), (100, Some(4))]);
}
