//! Every method on every shipped site (`firmware/sites/*.toml`), with random demand and random
//! detector faults (a stuck loop: recall), never shows a forbidden pair green or yellow together,
//! never shortens an intergreen or a yellow, and serves every waiting group within a bound.
//!
//! The bound (no starvation), with `G_k` = the larger of phase `k`'s maximum green and its
//! longest walk, and `T` = the longest change any site can need (its longest intergreen plus
//! its longest clearance and red-yellow, plus one tick):
//! - fixed-time methods: one cycle plus the longest split;
//! - demand methods, cyclic order: `Σ_k (G_k + T) + T` (the green ends by its maximum green
//!   once a group waits, and a waiting group's phases have demand, so cyclic skipping reaches
//!   one of them within one round);
//! - demand methods, demand order: twice the cyclic bound. This one is not proved: a waiting
//!   phase's `κ` grows every tick it waits while each phase served restarts from 0, so the
//!   largest-`κ` choice comes to it, but how soon depends on how fast the others' demand
//!   grows. With this test's demand (at most four cars a tick per group) the longest wait seen
//!   on the NEMA site over 960 runs of 4 000 ticks was 0.69 of the cyclic bound.
//!
//! A phase without a maximum green (the paper's) takes `Params::max_green`, here 60 ticks: the
//! paper's methods have none, and without one sotl-platoon holds a green for ever while a stuck
//! loop reads a short platoon, and cut-off while a queue stays below `λ`.

mod support;

use proptest::prelude::*;
use sotl_firmware::FixedRng;
use sotl_firmware::site::{GroupId, Indication, Intersection, PhaseOrder};
use sotl_firmware::{ApproachDemand, Instant, Method, Params, PhaseController, Site, SiteDemand, Ticks};
use support::sites::{Judge, is_go, longest_change, shipped_sites};
use support::strategies::arb_method;

const PARAMS: Params = Params { max_green: Some(Ticks(60)), ..Params::PAPER };

/// A small deterministic generator for the demand of one run.
struct Draw(u64);

impl Draw {
    fn next(&mut self, below: u32) -> u32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        ((self.0 >> 16) % u64::from(below.max(1))) as u32
    }
}

/// The service bound of the module docs, in ticks.
fn service_bound(site: &Intersection, c: &PhaseController, method: Method) -> u32 {
    let t = longest_change(site);
    let program = c.timing().program();
    if method.is_fixed_time() {
        let splits = sotl_firmware::phase_control::PhaseCycle::paper_splits(program, &PARAMS);
        let cycle: u32 = splits.iter().map(|s| s.get()).sum();
        return cycle + splits.iter().map(|s| s.get()).max().unwrap();
    }
    let round: u32 = program
        .phases()
        .iter()
        .map(|p| {
            let walks = p.groups.iter().map(|g| program.groups()[g.index()].walk.get()).max().unwrap_or(0);
            let max = p.max_green.or(PARAMS.max_green).unwrap().get();
            max.max(walks).max(p.min_green.get()) + t
        })
        .sum::<u32>()
        + t;
    match c.order() {
        PhaseOrder::CyclicSkipping => round,
        PhaseOrder::DemandDriven => round * 2,
    }
}

/// Runs `method` on `site` for `ticks_run` ticks of random demand; returns the first problem.
fn run(
    site: &Intersection,
    method: Method,
    seed: u64,
    start: u32,
    faults: u64,
    ticks_run: u32,
) -> Result<(), String> {
    let position = Site { x: (seed % 161) as i16 - 80, y: (seed / 161 % 161) as i16 - 80, r: 80 };
    let mut c: PhaseController =
        PhaseController::new(method, PARAMS, site, position, Instant(start), &mut FixedRng(seed as u32))
            .unwrap();
    let bound = service_bound(site, &c, method);
    let n = site.groups().len();
    let mut draw = Draw(seed | 1);
    let mut judge = Judge::new(site);
    let mut waiting: Vec<Option<u32>> = vec![None; n];
    let mut shown: Vec<Indication> = c.lamps().as_slice().to_vec();
    for t in 0..ticks_run {
        let mut demand = SiteDemand::NONE;
        for g in 0..n {
            let id = GroupId(g as u8);
            let pedestrian = site.group(id).unwrap().is_pedestrian();
            let stuck = faults & (1 << g) != 0;
            if is_go(shown[g]) {
                waiting[g] = None;
            } else if waiting[g].is_none() && (stuck || draw.next(if pedestrian { 120 } else { 40 }) == 0) {
                waiting[g] = Some(t);
                if pedestrian {
                    demand = demand.with_call(id);
                }
            }
            if pedestrian {
                continue;
            }
            let counts = if stuck {
                let r = (faults >> 40) as u16 % 4 + 1;
                ApproachDemand { approaching: r, near: r, stopped: r, exit_stopped: 0, downstream: 0 }
            } else if waiting[g].is_some() {
                ApproachDemand {
                    approaching: 1 + draw.next(4) as u16,
                    near: draw.next(3) as u16,
                    stopped: 1 + draw.next(3) as u16,
                    exit_stopped: 0,
                    downstream: 0,
                }
            } else {
                ApproachDemand {
                    approaching: draw.next(2) as u16,
                    near: draw.next(2) as u16,
                    stopped: 0,
                    exit_stopped: 0,
                    downstream: 0,
                }
            };
            demand = demand.with_group(id, counts);
        }
        let lamps = c.step(Instant(start.wrapping_add(t)), &demand);
        shown = lamps.as_slice().to_vec();
        judge.observe(t, &shown)?;
        for (g, since) in waiting.iter().enumerate() {
            if let Some(since) = since
                && !is_go(shown[g])
                && t - since > bound
            {
                return Err(format!("tick {t}: group {g} waits since {since}, bound {bound}"));
            }
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, ..ProptestConfig::default() })]

    #[test]
    fn every_method_on_every_shipped_site_keeps_the_site_safe_and_serves_every_waiting_group(
        method in arb_method(),
        seed in any::<u64>(),
        start in 0u32..5000,
        faults in any::<u64>(),
        fault_rate in 0u32..3,
    ) {
        for (name, file) in shipped_sites() {
            // Up to two stuck loops on vehicle groups (recall), or none.
            let n = file.intersection.groups().len();
            let vehicles: u64 = (0..n).filter(|g| !file.intersection.groups()[*g].is_pedestrian()).fold(0, |m, g| m | 1 << g);
            let mut stuck = 0u64;
            for k in 0..fault_rate {
                let g = (faults >> (k * 8)) as usize % n;
                stuck |= (1u64 << g) & vehicles;
            }
            let stuck = stuck | (faults & (0xff << 40));
            let result = run(&file.intersection, method, seed, start, stuck, 2500);
            prop_assert!(result.is_ok(), "{name}, {method}: {}", result.unwrap_err());
        }
    }
}

#[test]
fn the_judge_catches_a_shortened_intergreen_and_yellow() {
    // The independent checks must be able to fail: feed them lamps no controller would show.
    let file = sotl_site_file::read_str(include_str!("../sites/paper.toml")).unwrap();
    let site = &file.intersection;
    let (g, y, r) = (Indication::Green, Indication::Yellow, Indication::Red);
    let mut judge = Judge::new(site);
    judge.observe(0, &[g, r]).unwrap();
    assert!(judge.observe(1, &[g, g]).is_err(), "a forbidden pair green together");
    let mut judge = Judge::new(site);
    for (t, lamps) in [[g, r], [g, r], [y, r], [r, r], [r, g]].iter().enumerate() {
        judge.observe(t as u32, lamps).unwrap();
    }
    let file = sotl_site_file::read_str(include_str!("../sites/four-phase.toml")).unwrap();
    let site = &file.intersection;
    let (nt, et) = (file.group("N_T").unwrap().index(), file.group("E_T").unwrap().index());
    let mut judge = Judge::new(site);
    let mut lamps: Vec<Indication> =
        site.groups().iter().map(|grp| if grp.is_pedestrian() { Indication::DontWalk } else { r }).collect();
    lamps[nt] = g;
    judge.observe(0, &lamps).unwrap();
    lamps[nt] = y;
    for t in 1..=40 {
        judge.observe(t, &lamps).unwrap();
    }
    lamps[nt] = r;
    judge.observe(41, &lamps).unwrap();
    lamps[et] = g;
    let short = judge.observe(50, &lamps);
    assert!(short.is_err(), "E_T green 5.0 s after N_T's green ended, intergreen 5.5 s");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 16, ..ProptestConfig::default() })]

    #[test]
    fn any_detector_input_and_any_button_keep_every_site_safe(
        method in arb_method(),
        seed in any::<u32>(),
        script in prop::collection::vec((any::<[(u16, u16, u16); 16]>(), any::<u64>()), 1..800),
    ) {
        // Counts up to u16::MAX on every group and presses on any group, vehicle groups and
        // groups the site does not have included: the counters saturate, presses on vehicle
        // groups are ignored, and the lamps keep every rule.
        for (name, file) in shipped_sites() {
            let site = &file.intersection;
            let mut c: PhaseController =
                PhaseController::new(method, PARAMS, site, Site::default(), Instant(0), &mut FixedRng(seed)).unwrap();
            let mut judge = Judge::new(site);
            for (t, (counts, calls)) in script.iter().enumerate() {
                let mut demand = SiteDemand::NONE;
                for (g, (approaching, near, stopped)) in counts.iter().enumerate() {
                    demand = demand.with_group(GroupId(g as u8), ApproachDemand { approaching: *approaching, near: *near, stopped: *stopped, exit_stopped: 0, downstream: 0 });
                }
                demand.calls = sotl_firmware::site::GroupSet::from_bits(*calls);
                let lamps = c.step(Instant(t as u32), &demand);
                let result = judge.observe(t as u32, lamps.as_slice());
                prop_assert!(result.is_ok(), "{name}, {method}: {}", result.unwrap_err());
                let vehicles = site.groups().iter().enumerate().filter(|(_, g)| !g.is_pedestrian());
                for (g, _) in vehicles {
                    prop_assert!(!c.calls().contains(GroupId(g as u8)), "a vehicle group never holds a call");
                }
            }
        }
    }
}
