//! The paper's crossing is the two-phase site: on `firmware/sites/paper.toml` the phase
//! controller shows exactly the lamps of the two-group `Controller`, tick for tick, for every
//! method, random demand, random no-corr seeds, optim positions and start ticks, across resets
//! (the paper's reset experiment) and fail-safe rejoins, and for fixed-time plans of any offset
//! (the paper's "faulty" intersections).

mod support;

use proptest::prelude::*;
use sotl_firmware::FixedRng;
use sotl_firmware::methods::fixed_time::FixedTimePlan;
use sotl_firmware::phase_control::{PhaseCycle, PhaseProgram};
use sotl_firmware::site::{GroupId, Indication, Intersection};
use sotl_firmware::{
    ApproachDemand, Aspect, Controller, Demand, Instant, Method, Params, PhaseController, Site, SiteDemand,
    Ticks,
};
use support::strategies::{arb_approach, arb_method};

fn paper_site() -> (Intersection, GroupId, GroupId) {
    let file = sotl_site_file::read_str(include_str!("../sites/paper.toml")).unwrap();
    let (a, b) = (file.group("A").unwrap(), file.group("B").unwrap());
    (file.intersection, a, b)
}

/// The paper's profile with the demand-method parameters drawn at random: the paper site's
/// one-tick yellow and no all-red are the timing both controllers must share.
fn arb_paper_params() -> impl Strategy<Value = Params> {
    (2u32..200, 0u32..200, 0u32..40, 1u16..8, 0u16..6, 1u16..6, 0u32..30, prop::option::of(1u32..120))
        .prop_map(|(period, theta, phi_min, omega, mu, lambda, cutoff, max)| Params {
            period: Ticks(period),
            theta,
            phi_min: Ticks(phi_min),
            omega,
            mu,
            lambda,
            cutoff_min_green: Ticks(cutoff),
            max_green: max.map(|m| Ticks(m.max(phi_min).max(cutoff))),
            ..Params::PAPER
        })
}

fn aspect(indication: Option<Indication>) -> Aspect {
    match indication {
        Some(Indication::Green) => Aspect::Green,
        Some(Indication::Yellow) => Aspect::Yellow,
        Some(Indication::Red) => Aspect::Red,
        other => panic!("the paper site shows only red, green and yellow, not {other:?}"),
    }
}

/// What happens to both controllers before a tick's step.
#[derive(Clone, Copy, Debug)]
enum Event {
    Step,
    Reset,
    Rejoin,
}

fn arb_event() -> impl Strategy<Value = Event> {
    prop_oneof![200 => Just(Event::Step), 1 => Just(Event::Reset), 1 => Just(Event::Rejoin)]
}

/// How both controllers are built.
#[derive(Clone, Copy, Debug)]
enum Build {
    /// `new`, with an optim position and a no-corr seed.
    New { position: Site, seed: u32 },
    /// `fixed_time` with a plan of this offset.
    FixedTime { offset: u32 },
}

/// Runs both controllers on `script` and returns the first tick where they differ.
fn first_difference(
    method: Method,
    params: Params,
    build: Build,
    start: u32,
    script: &[(ApproachDemand, ApproachDemand, Event)],
) -> Option<String> {
    let (site, a, b) = paper_site();
    let (mut two, mut phases): (Controller, PhaseController) = match build {
        Build::New { position, seed } => (
            Controller::new(method, params, position, Instant(start), &mut FixedRng(seed)).unwrap(),
            PhaseController::new(method, params, &site, position, Instant(start), &mut FixedRng(seed))
                .unwrap(),
        ),
        Build::FixedTime { offset } => {
            let plan = FixedTimePlan::new(&params, Ticks(offset), Instant::ZERO);
            let program: PhaseProgram = PhaseProgram::from_site(&site).unwrap();
            let splits = [params.period, params.period];
            let cycle = PhaseCycle::new(&program, &splits, Ticks(offset), Instant::ZERO).unwrap();
            (
                Controller::fixed_time(method, params, plan, Instant(start)).unwrap(),
                PhaseController::fixed_time(method, params, &site, cycle, Instant(start)).unwrap(),
            )
        }
    };
    for (t, (da, db, event)) in script.iter().enumerate() {
        let now = Instant(start + t as u32);
        match event {
            Event::Step => {}
            Event::Reset => {
                two.reset(now);
                phases.reset(now);
            }
            Event::Rejoin => {
                two.rejoin(now);
                phases.rejoin(now);
            }
        }
        let old = two.step(now, &Demand::new(*da, *db));
        let new = phases.step(now, &SiteDemand::NONE.with_group(a, *da).with_group(b, *db));
        let new = (aspect(new.get(a)), aspect(new.get(b)));
        if (old.a, old.b) != new {
            return Some(format!("tick {t} ({event:?}): two-group {:?}, phases {new:?}", (old.a, old.b)));
        }
    }
    None
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 384, ..ProptestConfig::default() })]

    #[test]
    fn the_phase_controller_on_the_paper_site_shows_the_two_group_lamps_tick_for_tick(
        method in arb_method(),
        params in arb_paper_params(),
        x in -80i16..=80, y in -80i16..=80, seed in any::<u32>(),
        start in 0u32..1000,
        script in prop::collection::vec((arb_approach(), arb_approach(), arb_event()), 1..700),
    ) {
        let build = Build::New { position: Site { x, y, r: 80 }, seed };
        let diff = first_difference(method, params, build, start, &script);
        prop_assert!(diff.is_none(), "{method} {params:?}: {}", diff.unwrap_or_default());
    }

    #[test]
    fn a_fixed_time_plan_of_any_offset_matches_on_the_paper_site(
        method in arb_method(),
        params in arb_paper_params(),
        offset in 0u32..1000,
        start in 0u32..1000,
        script in prop::collection::vec((arb_approach(), arb_approach(), arb_event()), 1..500),
    ) {
        let diff = first_difference(method, params, Build::FixedTime { offset }, start, &script);
        prop_assert!(diff.is_none(), "{method} offset {offset} {params:?}: {}", diff.unwrap_or_default());
    }
}

#[test]
fn every_method_matches_for_a_long_run_of_the_papers_profile() {
    // Ten thousand ticks of a demand that changes every tick (spillback and downstream queues
    // included), for each method in its own profile and a few seeds.
    let script: Vec<(ApproachDemand, ApproachDemand, Event)> = (0u32..10_000)
        .map(|t| {
            let n = |k: u32| u16::try_from((t.wrapping_mul(2_654_435_761) >> k) % 9).unwrap();
            (
                ApproachDemand {
                    approaching: n(3),
                    near: n(7) % 5,
                    stopped: n(11) % 5,
                    exit_stopped: u16::from(n(5) > 6),
                    downstream: n(23),
                },
                ApproachDemand {
                    approaching: n(13),
                    near: n(17) % 5,
                    stopped: n(19) % 5,
                    exit_stopped: u16::from(n(9) > 5),
                    downstream: n(29),
                },
                if t % 3001 == 3000 { Event::Reset } else { Event::Step },
            )
        })
        .collect();
    for method in Method::ALL {
        for seed in [0, 1 << 31, u32::MAX] {
            let build = Build::New { position: Site { x: 13, y: -40, r: 80 }, seed };
            let diff = first_difference(method, Params::for_method(method), build, 7, &script);
            assert!(diff.is_none(), "{method} seed {seed}: {}", diff.unwrap_or_default());
        }
    }
}
