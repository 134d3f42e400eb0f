//! Bounded service: with a maximum red set, no group of any adaptive method (the sotl family,
//! cut-off, sotl-2012 with its rule-6 all-red, max-pressure, actuated) waits longer than the
//! bound below under any demand, fed by ideal counts or by loops, and the lamps stay safe.
//!
//! A wait is a run of ticks on which the group is not at its go while its approach has a call
//! (a vehicle approaching or standing, a push button pending). The bounds:
//! - two-group crossing: the maximum red plus one change, yellow and all-red (at least one
//!   tick): the red clock counts from the end of the group's green (its own yellow included),
//!   and once it runs out the other group's green turns yellow, then the all-red runs. For
//!   sotl-2012 one tick more: in a rule-6 all-red hold both groups wait, and the other group,
//!   whose red clock counts from *its* last green, not from its call, may be past its maximum
//!   red too and longer; it is released first and shows the one tick of green every green
//!   shows before this group's overdue call ends it;
//! - a site's phases: the maximum red plus, for each phase, the longest of its minimum green
//!   and walks and the site's longest change (a phase already past its maximum red may be
//!   served first, and a minimum green or a walk is never cut).

mod support;

use proptest::prelude::*;
use sotl_firmware::FixedRng;
use sotl_firmware::detector::{ApproachSensor, LoopApproach, LoopApproachConfig, LoopSample};
use sotl_firmware::site::{GroupId, Indication, Intersection};
use sotl_firmware::{
    ApproachDemand, Aspect, Controller, Demand, Instant, Lamps, Method, Params, PhaseController, Site,
    SiteDemand, Ticks,
};
use support::lamp_sequence::{check, min_green_of};
use support::sites::{Judge, is_go, longest_change, shipped_sites};
use support::strategies::arb_approach;

const ADAPTIVE: [Method; 7] = [
    Method::SotlRequest,
    Method::SotlPhase,
    Method::SotlPlatoon,
    Method::CutOff,
    Method::Sotl2012,
    Method::MaxPressure,
    Method::Actuated,
];

fn arb_adaptive() -> impl Strategy<Value = Method> {
    prop::sample::select(ADAPTIVE.to_vec())
}

/// `method`'s own profile with a maximum red `extra` ticks above the shortest it accepts.
fn params_with_max_red(method: Method, extra: u32, yellow: u32, all_red: u32) -> Params {
    let base = Params { yellow: Ticks(yellow), all_red: Ticks(all_red), ..Params::for_method(method) };
    let longest_min = [base.phi_min, base.cutoff_min_green, base.pressure_min_green, base.actuated_min_green]
        .iter()
        .map(|t| t.get())
        .max()
        .unwrap();
    let p = Params { max_red: Some(Ticks(longest_min + yellow + all_red + extra)), ..base };
    p.validate().unwrap()
}

/// The longest wait of each group (ticks not green while its approach has a call).
fn longest_waits(lamps: &[Lamps], demands: &[Demand]) -> [u32; 2] {
    let mut run = [0u32; 2];
    let mut longest = [0u32; 2];
    for (l, d) in lamps.iter().zip(demands) {
        for (k, (aspect, counts)) in [(l.a, d.a), (l.b, d.b)].into_iter().enumerate() {
            run[k] = if aspect != Aspect::Green && counts.has_call() { run[k] + 1 } else { 0 };
            longest[k] = longest[k].max(run[k]);
        }
    }
    longest
}

fn bound(method: Method, p: &Params) -> u32 {
    let rival_green = u32::from(method == Method::Sotl2012);
    p.max_red.unwrap().get() + rival_green + p.yellow.get() + p.all_red.get().max(1)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn no_group_of_the_two_group_crossing_waits_past_the_maximum_red_with_ideal_counts(
        method in arb_adaptive(),
        extra in 0u32..200,
        yellow in 1u32..4,
        all_red in 0u32..3,
        // Long stretches of one demand, so platoons, spillback and stuck calls last.
        script in prop::collection::vec(((arb_approach(), arb_approach()), 1usize..200), 1..40),
    ) {
        let params = params_with_max_red(method, extra, yellow, all_red);
        let mut c = Controller::new(method, params, Site::default(), Instant(0), &mut FixedRng(0)).unwrap();
        let demands: Vec<Demand> =
            script.iter().flat_map(|((a, b), n)| std::iter::repeat_n(Demand::new(*a, *b), *n)).collect();
        let lamps: Vec<Lamps> = demands.iter().enumerate().map(|(t, d)| c.step(Instant(t as u32), d)).collect();
        if let Err(e) = check(&lamps, &params, min_green_of(method, &params)) {
            prop_assert!(false, "{method}: {e}");
        }
        let waits = longest_waits(&lamps, &demands);
        prop_assert!(waits.iter().all(|w| *w <= bound(method, &params)), "{method} {params:?}: waits {waits:?}, bound {}", bound(method, &params));
    }

    #[test]
    fn no_group_of_the_two_group_crossing_waits_past_the_maximum_red_fed_by_loops(
        method in arb_adaptive(),
        extra in 0u32..200,
        // Each loop's presence as runs of one state (stuck, chattering and gapless traffic).
        script in prop::collection::vec((any::<[bool; 8]>(), 1usize..150), 1..40),
    ) {
        let params = params_with_max_red(method, extra, 1, 0);
        let mut c = Controller::new(method, params, Site::default(), Instant(0), &mut FixedRng(0)).unwrap();
        let mut loops = [LoopApproach::new(LoopApproachConfig::simulation(params.lambda)); 2];
        let mut lamps = Vec::new();
        let mut demands = Vec::new();
        for (bits, n) in &script {
            for _ in 0..*n {
                for (k, l) in loops.iter_mut().enumerate() {
                    let b = &bits[4 * k..4 * k + 4];
                    l.sample(LoopSample { entry: b[0], near: b[1], queue: b[2], stop: b[3] });
                }
                let d = Demand::new(loops[0].demand(), loops[1].demand());
                lamps.push(c.step(Instant(lamps.len() as u32), &d));
                demands.push(d);
            }
        }
        if let Err(e) = check(&lamps, &params, min_green_of(method, &params)) {
            prop_assert!(false, "{method}: {e}");
        }
        let waits = longest_waits(&lamps, &demands);
        prop_assert!(waits.iter().all(|w| *w <= bound(method, &params)), "{method}: waits {waits:?}, bound {}", bound(method, &params));
    }
}

/// Runs `method` with a maximum red of `max_red` on `site` for `ticks_run` ticks of `demand`
/// (stretches of one demand per group); returns the longest wait and the first safety problem.
fn site_run(
    site: &Intersection,
    method: Method,
    max_red: u32,
    seed: u64,
    ticks_run: u32,
) -> Result<(u32, u32), String> {
    let params = Params { max_red: Some(Ticks(max_red)), ..Params::for_method(method) };
    let mut c: PhaseController =
        PhaseController::new(method, params, site, Site::default(), Instant(0), &mut FixedRng(seed as u32))
            .unwrap();
    let program = c.timing().program().clone();
    let change = longest_change(site);
    let bound = max_red
        + program
            .phases()
            .iter()
            .map(|p| {
                let walks =
                    p.groups.iter().map(|g| program.groups()[g.index()].walk.get()).max().unwrap_or(0);
                p.min_green.get().max(walks) + change
            })
            .sum::<u32>();
    let n = site.groups().len();
    let mut state = seed | 1;
    let mut draw = |below: u64| {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 16) % below
    };
    let mut judge = Judge::new(site);
    let mut counts = vec![ApproachDemand::NONE; n];
    let mut run = vec![0u32; n];
    let mut longest = 0;
    for t in 0..ticks_run {
        let mut demand = SiteDemand::NONE;
        for (g, cell) in counts.iter_mut().enumerate() {
            if draw(300) == 0 {
                let v = |d: &mut dyn FnMut(u64) -> u64, below: u64| d(below) as u16;
                *cell = ApproachDemand {
                    approaching: v(&mut draw, 6),
                    near: v(&mut draw, 4),
                    stopped: v(&mut draw, 4),
                    exit_stopped: if draw(3) == 0 { 1 } else { 0 },
                    downstream: v(&mut draw, 10),
                };
            }
            let id = GroupId(g as u8);
            if site.group(id).unwrap().is_pedestrian() {
                if cell.approaching > 3 {
                    demand = demand.with_call(id);
                }
            } else {
                demand = demand.with_group(id, *cell);
            }
        }
        let lamps = c.step(Instant(t), &demand);
        let shown: Vec<Indication> = lamps.as_slice().to_vec();
        judge.observe(t, &shown)?;
        for g in 0..n {
            let id = GroupId(g as u8);
            let called = if site.group(id).unwrap().is_pedestrian() {
                c.calls().contains(id)
            } else {
                counts[g].has_call()
            };
            run[g] = if !is_go(shown[g]) && called { run[g] + 1 } else { 0 };
            longest = longest.max(run[g]);
            if run[g] > bound {
                return Err(format!("tick {t}: group {g} waited {} ticks, bound {bound}", run[g]));
            }
        }
    }
    Ok((longest, bound))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    #[test]
    fn no_group_of_any_shipped_site_waits_past_its_bound_under_any_demand(
        method in arb_adaptive(),
        seed in any::<u64>(),
        max_red in 300u32..900,
    ) {
        for (name, file) in shipped_sites() {
            let result = site_run(&file.intersection, method, max_red, seed, 4000);
            prop_assert!(result.is_ok(), "{name}, {method}: {}", result.unwrap_err());
        }
    }
}

#[test]
fn the_bound_is_tight_enough_to_fail_without_the_maximum_red() {
    // A short platoon held near A's stop line keeps sotl-platoon's and sotl-2012's green for
    // ever without a maximum red: the check above would fail.
    for method in [Method::SotlPlatoon, Method::Sotl2012] {
        let hold = ApproachDemand { approaching: 3, near: 2, ..ApproachDemand::NONE };
        let call = ApproachDemand { approaching: 1, ..ApproachDemand::NONE };
        let d = Demand::new(hold, call);
        let unbounded = Params { max_red: None, ..Params::for_method(method) };
        let mut c =
            Controller::new(method, unbounded, Site::default(), Instant(0), &mut FixedRng(0)).unwrap();
        let lamps: Vec<Lamps> = (0..2000).map(|t| c.step(Instant(t), &d)).collect();
        assert_eq!(longest_waits(&lamps, &vec![d; 2000])[1], 2000, "{method}");
        let bounded = params_with_max_red(method, 100, 1, 0);
        let mut c = Controller::new(method, bounded, Site::default(), Instant(0), &mut FixedRng(0)).unwrap();
        let lamps: Vec<Lamps> = (0..2000).map(|t| c.step(Instant(t), &d)).collect();
        assert!(longest_waits(&lamps, &vec![d; 2000])[1] <= bound(method, &bounded), "{method}");
    }
}
