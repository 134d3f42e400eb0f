//! Scripted timelines on the four-phase site (`firmware/sites/four-phase.toml`, 100 ms ticks):
//! the exact tick of every phase change for each method, a phase without demand skipped, and a
//! pedestrian call served after the clearance of the groups it conflicts with.
//!
//! The site's numbers, in ticks: phases 1 {N_L, S_L} and 3 {E_L, W_L} have a minimum green of
//! 50, phases 2 {N_T, S_T, P_E, P_W} and 4 {E_T, W_T, P_N, P_S} of 100; a left turn's intergreen
//! is 50 (3.5 s yellow + 1.5 s red clearance), a through's 55, a crosswalk's 180 (north and
//! south: 15 s flashing don't-walk + 3 s) or 155 (east and west). So the changes 1→2 and 3→4 take
//! 50 ticks, 2→3 155 and 4→1 180, and the paper's splits (`p = 83`, raised to each phase's
//! shortest green plus the change after it) are 100, 255, 100 and 280: a cycle of 735.

mod support;

use sotl_firmware::FixedRng;
use sotl_firmware::site::{GroupId, Indication, Intersection};
use sotl_firmware::{ApproachDemand, Instant, Method, Params, PhaseController, Site, SiteDemand};

struct FourPhase {
    site: Intersection,
    names: sotl_site_file::SiteFile,
}

impl FourPhase {
    fn read() -> FourPhase {
        let names = sotl_site_file::read_str(include_str!("../sites/four-phase.toml")).unwrap();
        FourPhase { site: names.intersection.clone(), names }
    }

    fn group(&self, name: &str) -> GroupId {
        self.names.group(name).unwrap()
    }

    fn controller(&self, method: Method, params: Params, position: Site, seed: u32) -> PhaseController {
        PhaseController::new(method, params, &self.site, position, Instant(0), &mut FixedRng(seed)).unwrap()
    }
}

/// Each tick the resting phase changes: `(tick, Some(phase number 1..=4))` when it begins to
/// rest green, `(tick, None)` when a change begins.
fn changes(
    c: &mut PhaseController,
    ticks: u32,
    demand: impl Fn(u32) -> SiteDemand,
) -> Vec<(u32, Option<u8>)> {
    let mut out = Vec::new();
    let mut last: Option<Option<u8>> = None;
    for t in 0..ticks {
        c.step(Instant(t), &demand(t));
        let now = c.timing().resting().map(|(p, _)| p.0 + 1);
        if last != Some(now) {
            out.push((t, now));
            last = Some(now);
        }
    }
    out
}

fn cars(n: u16) -> ApproachDemand {
    ApproachDemand { approaching: n, near: 0, stopped: 0, exit_stopped: 0, downstream: 0 }
}

#[test]
fn marching_cycles_through_the_four_phases_on_their_split_boundaries() {
    let f = FourPhase::read();
    let mut c = f.controller(Method::Marching, Params::PAPER, Site::default(), 0);
    let busy = |_| SiteDemand::NONE.with_group(f.group("E_L"), cars(9));
    assert_eq!(
        changes(&mut c, 800, busy),
        [
            (0, Some(1)),
            (50, None),
            (100, Some(2)),
            (200, None),
            (355, Some(3)),
            (405, None),
            (455, Some(4)),
            (555, None),
            (735, Some(1)),
            (785, None),
        ]
    );
}

#[test]
fn optim_shifts_the_cycle_by_its_offset_and_joins_it_in_a_change_all_red() {
    let f = FourPhase::read();
    // Offset round((160 + 0 - 0) / 4) = 40: at tick 0 the cycle is 695 ticks in, inside the
    // change 4 → 1, so every group stays red until phase 1's split begins at tick 40.
    let mut c = f.controller(Method::Optim, Params::PAPER, Site { x: 0, y: 0, r: 80 }, 0);
    assert_eq!(
        changes(&mut c, 800, |_| SiteDemand::NONE),
        [
            (0, None),
            (40, Some(1)),
            (90, None),
            (140, Some(2)),
            (240, None),
            (395, Some(3)),
            (445, None),
            (495, Some(4)),
            (595, None),
            (775, Some(1))
        ]
    );
    assert!(c.lamps().as_slice().iter().all(|i| *i != Indication::Dark));
}

#[test]
fn no_corr_draws_its_offset_over_the_whole_cycle_and_joins_a_green_where_it_stands() {
    let f = FourPhase::read();
    // Offset (0x845A_8ECE · 735) >> 32 = 380: at tick 0 the cycle is 355 ticks in, where phase
    // 3's split begins: its whole 50-tick green is ahead, so the plan joins it.
    let mut c = f.controller(Method::NoCorr, Params::PAPER, Site::default(), 0x845A_8ECE);
    assert_eq!(
        changes(&mut c, 500, |_| SiteDemand::NONE),
        [(0, Some(3)), (50, None), (100, Some(4)), (200, None), (380, Some(1)), (430, None), (480, Some(2))]
    );
}

#[test]
fn no_corr_never_joins_a_green_with_less_than_its_minimum_green_ahead() {
    let f = FourPhase::read();
    // Offset (2³¹ · 735) >> 32 = 367: at tick 0 the cycle is 368 ticks in, 13 into phase 3's
    // green, which ends 37 ticks later: shown from there it would be a 37-tick green, shorter
    // than phase 3's minimum green of 50, so every group stays stopped until phase 4's split.
    let mut c = f.controller(Method::NoCorr, Params::PAPER, Site::default(), 1 << 31);
    assert_eq!(
        changes(&mut c, 500, |_| SiteDemand::NONE),
        [(0, None), (87, Some(4)), (187, None), (367, Some(1)), (417, None), (467, Some(2))]
    );
}

#[test]
fn sotl_request_skips_a_phase_without_demand_and_keeps_the_minimum_green() {
    let f = FourPhase::read();
    let mut c = f.controller(Method::SotlRequest, Params::PAPER, Site::default(), 0);
    // Five cars approach E_L every tick: κ of phase 3 reaches θ = 41 on tick 8, the minimum
    // green of phase 1 holds it to tick 50, and phase 2, without demand, is skipped.
    let demand = |_| SiteDemand::NONE.with_group(f.group("E_L"), cars(5));
    assert_eq!(changes(&mut c, 400, demand), [(0, Some(1)), (50, None), (100, Some(3))]);
    let lamps = c.lamps();
    assert_eq!(lamps.get(f.group("N_T")), Some(Indication::Red), "phase 2 was never shown");
}

#[test]
fn sotl_phase_waits_for_phi_min_after_kappa_reached_theta() {
    let f = FourPhase::read();
    let params = Params { phi_min: sotl_firmware::Ticks(80), ..Params::PAPER };
    let mut c = f.controller(Method::SotlPhase, params, Site::default(), 0);
    // κ of phase 2 reaches 42 on tick 20; φ_min = 80 holds the green to tick 80; the change
    // 1 → 2 takes 50.
    let demand = |_| SiteDemand::NONE.with_group(f.group("N_T"), cars(2));
    assert_eq!(changes(&mut c, 300, demand), [(0, Some(1)), (80, None), (130, Some(2))]);
}

#[test]
fn sotl_platoon_holds_the_green_for_a_short_platoon_on_the_green_approaches() {
    let f = FourPhase::read();
    let mut c = f.controller(Method::SotlPlatoon, Params::PAPER, Site::default(), 0);
    // κ of phase 4 reaches θ on tick 13 and φ_min and the minimum green are over on tick 50,
    // but two cars (0 < n_ω ≤ μ) stay within ω of N_L's stop line until tick 120.
    let demand = |t: u32| {
        let platoon = ApproachDemand {
            approaching: 2,
            near: if t < 120 { 2 } else { 0 },
            stopped: 0,
            ..ApproachDemand::NONE
        };
        SiteDemand::NONE.with_group(f.group("E_T"), cars(3)).with_group(f.group("N_L"), platoon)
    };
    // N_L's two cars approach too: κ of phase 1 reaches θ while phase 4 rests, which ends
    // with its minimum green on tick 270.
    assert_eq!(changes(&mut c, 300, demand), [(0, Some(1)), (120, None), (170, Some(4)), (270, None)]);
    let mut c = f.controller(Method::SotlPlatoon, Params::PAPER, Site::default(), 0);
    changes(&mut c, 171, demand);
    assert_eq!(
        c.lamps().get(f.group("P_N")),
        Some(Indication::Walk),
        "the crosswalks of phase 4 walk with it"
    );
}

#[test]
fn cut_off_changes_when_a_waiting_queue_reaches_lambda_in_cyclic_order() {
    let f = FourPhase::read();
    let mut c = f.controller(Method::CutOff, Params::PAPER, Site::default(), 0);
    // λ = 3 cars stand at W_L from the start (phase 3, phase 2 skipped), then at N_T once
    // phase 3 is green: the next phase with demand after 3 is 2 (4 and 1 have none).
    let queue = ApproachDemand { approaching: 3, near: 1, stopped: 3, exit_stopped: 0, downstream: 0 };
    let demand = |t: u32| {
        if t < 100 {
            SiteDemand::NONE.with_group(f.group("W_L"), queue)
        } else {
            SiteDemand::NONE.with_group(f.group("N_T"), queue)
        }
    };
    assert_eq!(
        changes(&mut c, 400, demand),
        [(0, Some(1)), (50, None), (100, Some(3)), (150, None), (200, Some(2))]
    );
}

#[test]
fn a_pedestrian_call_is_served_after_the_clearance_of_the_groups_it_conflicts_with() {
    let f = FourPhase::read();
    let mut c = f.controller(Method::SotlRequest, Params::PAPER, Site::default(), 0);
    let (p_n, n_l) = (f.group("P_N"), f.group("N_L"));
    // The button of P_N (phase 4) is pressed on tick 10: the call adds 1 to κ of phase 4 every
    // tick, which reaches θ = 41 on tick 50, the end of phase 1's minimum green. N_L's yellow
    // (35 ticks) and red clearance (15) are over on tick 100: the walk begins then. From tick
    // 200 cars approach N_L: κ of phase 1 reaches 45 on tick 208, past phase 4's minimum green
    // and P_N's 70-tick walk, so P_N flashes don't-walk for 150 ticks from 208 and N_L turns
    // green 180 ticks after P_N's walk ended.
    let mut walk = Vec::new();
    let mut n_l_green = None;
    for t in 0..500u32 {
        let mut demand = if t == 10 { SiteDemand::NONE.with_call(p_n) } else { SiteDemand::NONE };
        if t >= 200 {
            demand = demand.with_group(n_l, cars(5));
        }
        let lamps = c.step(Instant(t), &demand);
        if t == 50 {
            assert!(c.calls().contains(p_n), "the call waits until the walk begins");
        }
        walk.push(lamps.get(p_n).unwrap());
        if n_l_green.is_none() && t > 208 && lamps.get(n_l) == Some(Indication::Green) {
            n_l_green = Some(t);
        }
    }
    let first = |i: Indication| walk.iter().position(|w| *w == i).unwrap();
    assert_eq!(first(Indication::Walk), 100);
    assert!(!c.calls().contains(p_n), "the walk served the call");
    assert_eq!(first(Indication::FlashingDontWalk), 208);
    assert!(walk[208..358].iter().all(|w| *w == Indication::FlashingDontWalk));
    assert_eq!(walk[358], Indication::DontWalk);
    assert_eq!(n_l_green, Some(388));
}

#[test]
fn without_any_call_or_car_the_demand_methods_rest_in_phase_one() {
    let f = FourPhase::read();
    for method in [Method::SotlRequest, Method::SotlPhase, Method::SotlPlatoon, Method::CutOff] {
        let mut c = f.controller(method, Params::PAPER, Site::default(), 0);
        assert_eq!(changes(&mut c, 2000, |_| SiteDemand::NONE), [(0, Some(1))], "{method}");
    }
}
