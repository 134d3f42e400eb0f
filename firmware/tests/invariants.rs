//! Property tests over random detector input for every method: the lamp sequence is always safe.

mod support;

use proptest::prelude::*;
use sotl_firmware::FixedRng;
use sotl_firmware::{
    ApproachDemand, Aspect, Controller, Demand, Instant, Lamps, Method, Params, Site, Ticks,
};
use support::lamp_sequence::{check, min_green_of};
use support::strategies::{arb_approach, arb_method, arb_params};

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn every_method_keeps_a_safe_lamp_sequence(
        method in arb_method(),
        params in arb_params(),
        x in -80i16..=80, y in -80i16..=80, seed in any::<u32>(),
        start in 0u32..1000,
        script in prop::collection::vec((arb_approach(), arb_approach()), 1..600),
    ) {
        let site = Site { x, y, r: 80 };
        let mut c = Controller::new(method, params, site, Instant(start), &mut FixedRng(seed)).unwrap();
        let lamps: Vec<Lamps> = script
            .iter()
            .enumerate()
            .map(|(t, (a, b))| c.step(Instant(start + t as u32), &Demand::new(*a, *b)))
            .collect();
        if let Err(e) = check(&lamps, &params, min_green_of(method, &params)) {
            prop_assert!(false, "{method} {params:?}: {e}");
        }
    }

    #[test]
    fn a_reset_at_any_time_keeps_the_whole_sequence_safe_and_restarts_after_the_clearance(
        method in arb_method(),
        params in arb_params(),
        reset_at in 0usize..300,
        script in prop::collection::vec((arb_approach(), arb_approach()), 300..600),
    ) {
        let mut c = Controller::new(method, params, Site::default(), Instant(0), &mut FixedRng(7)).unwrap();
        let mut lamps = Vec::new();
        let mut rejoined_at = None;
        for (t, (a, b)) in script.iter().enumerate() {
            if t == reset_at {
                c.reset(Instant(t as u32));
            }
            lamps.push(c.step(Instant(t as u32), &Demand::new(*a, *b)));
            if t >= reset_at && rejoined_at.is_none() && !c.is_clearing() {
                rejoined_at = Some(t);
            }
        }
        // A reset may cut a green short (a minimum green of one tick), never its yellow or the
        // all-red after it.
        if let Err(e) = check(&lamps, &params, 1) {
            prop_assert!(false, "{method} reset on tick {reset_at}: {e}");
        }
        let clearance = (params.yellow.get() + params.all_red.get().max(1)) as usize;
        match rejoined_at {
            Some(rejoined) => {
                prop_assert!(rejoined <= reset_at + clearance, "{method}: rejoined on {rejoined}");
                if !method.is_fixed_time() {
                    prop_assert_eq!(lamps[rejoined], Lamps::new(Aspect::Green, Aspect::Red));
                }
            }
            // A reset near the script's end: its clearance may outlast the run.
            None => prop_assert!(
                reset_at + clearance >= script.len(),
                "{method}: reset on tick {reset_at}, never rejoined in {} ticks",
                script.len()
            ),
        }
    }

    #[test]
    fn counters_saturate_instead_of_overflowing(method in arb_method(), ticks in 1u32..3000) {
        // θ unreachable and huge demand: κ must saturate, never wrap or panic.
        let params = Params { theta: u32::MAX, ..Params::PAPER };
        let mut c = Controller::new(method, params, Site::default(), Instant(u32::MAX - 10), &mut FixedRng(u32::MAX)).unwrap();
        let max = ApproachDemand { approaching: u16::MAX, near: u16::MAX, stopped: u16::MAX, exit_stopped: 0, downstream: 0 };
        let mut last_kappa = 0;
        for t in 0..ticks {
            c.step(Instant((u32::MAX - 10).wrapping_add(t)), &Demand::new(max, max));
            prop_assert!(c.kappa() >= last_kappa || c.kappa() == 0);
            last_kappa = c.kappa();
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn start_up_hands_over_safely_and_the_monitor_never_trips(
        method in arb_method(),
        params in arb_params(),
        flash in 0u32..20, all_red in 0u32..20, seed in any::<u32>(),
        script in prop::collection::vec((arb_approach(), arb_approach()), 1..500),
    ) {
        use sotl_firmware::safety::{MonitorConfig, StartupSequence, Supervisor, SupervisorMode};
        use sotl_firmware::safety::supervisor::MonitorSource;
        let c = Controller::new(method, params, Site::default(), Instant(0), &mut FixedRng(seed)).unwrap();
        let monitor = MonitorConfig { min_yellow: params.yellow, ..MonitorConfig::PAPER };
        let startup = StartupSequence { flash: Ticks(flash), all_red: Ticks(all_red) };
        let mut s = Supervisor::new(c, monitor, startup, MonitorSource::Commanded).unwrap();
        let lamps: Vec<Lamps> = script
            .iter()
            .enumerate()
            .map(|(t, (a, b))| s.step(Instant(t as u32), &Demand::new(*a, *b)))
            .collect();
        if let Err(e) = check(&lamps, &params, 1) {
            prop_assert!(false, "{method}: {e}");
        }
        prop_assert!(!matches!(s.mode(), SupervisorMode::FailSafe(_)), "{method} tripped: {:?}", s.mode());
    }
}

#[test]
fn the_checker_rejects_unsafe_sequences() {
    use Aspect::{Green as G, Red as R, Yellow as Y};
    let p = Params::PAPER;
    let l = |a, b| Lamps::new(a, b);
    assert!(check(&[l(G, R), l(G, G)], &p, 1).is_err());
    assert!(check(&[l(G, R), l(R, R)], &p, 1).is_err());
    assert!(check(&[l(G, R), l(Y, R), l(Y, R), l(R, G)], &p, 1).is_err(), "yellow of 2 != 1");
    assert!(check(&[l(G, R), l(Y, R), l(R, G), l(R, G), l(R, Y)], &p, 5).is_err(), "green of 2 < 5");
    assert!(check(&[l(G, R), l(Y, R), l(R, G), l(R, G), l(R, Y)], &p, 2).is_ok());
    assert!(check(&[l(Y, R), l(Y, R), l(R, G)], &p, 1).is_ok(), "a partial first yellow is allowed");
    let f = Aspect::FlashingRed;
    assert!(
        check(&[l(f, f), l(R, R), l(R, G), l(f, f), l(f, f)], &p, 5).is_ok(),
        "start-up, then a fault cut"
    );
    assert!(check(&[l(G, R), l(f, f), l(G, R)], &p, 1).is_err(), "the fail-safe must latch");
    assert!(check(&[l(G, R), l(G, f)], &p, 1).is_err(), "half flashing is not the fail-safe");
    let p2 = Params { all_red: Ticks(2), ..p };
    assert!(check(&[l(G, R), l(Y, R), l(R, R), l(R, G)], &p2, 1).is_err(), "all-red of 1 < 2");
    assert!(check(&[l(G, R), l(Y, R), l(R, G)], &p2, 1).is_err(), "no all-red at all");
    assert!(check(&[l(G, R), l(Y, R), l(R, R), l(R, R), l(R, G)], &p2, 1).is_ok());
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    /// A node re-steps a tick or jumps when the master's sync tick is not the one it expected
    /// (back from local mode, a repeated or skipped sync): the lamps still keep the sequence.
    #[test]
    fn fixed_time_plans_keep_the_lamp_sequence_when_ticks_repeat_or_jump(
        method in prop::sample::select(vec![Method::Marching, Method::Optim, Method::NoCorr]),
        params in arb_params(),
        seed in any::<u32>(),
        steps in prop::collection::vec(prop::sample::select(vec![1i64, 1, 1, 1, 1, 1, 0, 2, -1]), 1..800),
    ) {
        let mut c = Controller::new(method, params, Site::default(), Instant(0), &mut FixedRng(seed)).unwrap();
        let mut now = 1000i64;
        let lamps: Vec<Lamps> = steps
            .iter()
            .map(|d| {
                now += d;
                c.step(Instant(now as u32), &Demand::default())
            })
            .collect();
        if let Err(e) = support::lamp_sequence::check_rules(&lamps, &params, 1) {
            prop_assert!(false, "{method} {params:?}: {e}");
        }
    }
}
