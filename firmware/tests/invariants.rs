//! Property tests over random detector input for every method: the lamp sequence is always safe.

mod timeline;

use proptest::prelude::*;
use sotl_firmware::{
    ApproachDemand, Aspect, Controller, Demand, Group, Instant, Lamps, Method, Params, Site, Ticks,
};
use timeline::Fixed;

fn arb_params() -> impl Strategy<Value = Params> {
    (1u32..6, 0u32..4, 0u32..400, 0u32..40, 1u16..8, 0u16..6, 1u16..6, 0u32..30).prop_flat_map(
        |(yellow, all_red, theta, phi_min, omega, mu, lambda, cutoff)| {
            ((yellow + all_red + 1)..200).prop_map(move |period| Params {
                period: Ticks(period),
                theta,
                phi_min: Ticks(phi_min),
                omega,
                mu,
                lambda,
                cutoff_min_green: Ticks(cutoff),
                yellow: Ticks(yellow),
                all_red: Ticks(all_red),
                max_green: None,
            })
        },
    )
}

fn arb_approach() -> impl Strategy<Value = ApproachDemand> {
    prop_oneof![
        4 => (0u16..20, 0u16..6, 0u16..8).prop_map(|(approaching, near, stopped)| ApproachDemand { approaching, near, stopped }),
        1 => any::<(u16, u16, u16)>().prop_map(|(approaching, near, stopped)| ApproachDemand { approaching, near, stopped }),
    ]
}

fn arb_method() -> impl Strategy<Value = Method> {
    prop::sample::select(Method::ALL.to_vec())
}

/// Checks the safety rules on a lamp timeline; returns a description of the first violation.
///
/// The runs the timeline opens with may be partial (a fixed-time plan joined mid-cycle), so the
/// first green, yellow and all-red are not held to their durations.
fn check(lamps: &[Lamps], params: &Params, min_green: u32) -> Result<(), String> {
    let first = lamps.first().copied().unwrap_or(Lamps::splat(Aspect::Red));
    let run_of = |a: Aspect, want: Aspect| u32::from(a == want);
    let mut green_run = [run_of(first.a, Aspect::Green), run_of(first.b, Aspect::Green)];
    let mut yellow_run = [run_of(first.a, Aspect::Yellow), run_of(first.b, Aspect::Yellow)];
    let mut partial_green = [first.a == Aspect::Green, first.b == Aspect::Green];
    let mut partial_yellow = [first.a == Aspect::Yellow, first.b == Aspect::Yellow];
    // Ticks of all-red since the last yellow ended; "unknown" (MAX) at the start.
    let mut all_red_run = u32::MAX;
    for (t, pair) in lamps.windows(2).enumerate() {
        let (prev, now) = (pair[0], pair[1]);
        let t = t + 1;
        if now.a.is_permissive() && now.b.is_permissive() {
            return Err(format!("tick {t}: both groups permissive {now:?}"));
        }
        let yellow_ended =
            Group::ALL.iter().any(|&g| *prev.get(g) == Aspect::Yellow && *now.get(g) == Aspect::Red);
        let all_red = now.a == Aspect::Red && now.b == Aspect::Red;
        if yellow_ended {
            all_red_run = u32::from(all_red);
        } else if all_red && all_red_run != u32::MAX {
            all_red_run += 1;
        }
        for (i, g) in Group::ALL.into_iter().enumerate() {
            let (p, n) = (*prev.get(g), *now.get(g));
            match (p, n) {
                (Aspect::Green, Aspect::Red) => return Err(format!("tick {t}: {g:?} green straight to red")),
                (Aspect::Yellow, Aspect::Green) => {
                    return Err(format!("tick {t}: {g:?} yellow back to green"));
                }
                (Aspect::Red, Aspect::Yellow) => return Err(format!("tick {t}: {g:?} red to yellow")),
                (Aspect::Green, Aspect::Yellow) => {
                    if !partial_green[i] && green_run[i] < min_green {
                        return Err(format!("tick {t}: {g:?} green lasted {} < {min_green}", green_run[i]));
                    }
                    partial_green[i] = false;
                }
                (Aspect::Yellow, Aspect::Red) => {
                    if !partial_yellow[i] && yellow_run[i] != params.yellow.get() {
                        return Err(format!(
                            "tick {t}: {g:?} yellow lasted {} != {}",
                            yellow_run[i],
                            params.yellow.get()
                        ));
                    }
                    partial_yellow[i] = false;
                }
                (Aspect::Red, Aspect::Green)
                    if all_red_run != u32::MAX && all_red_run < params.all_red.get() =>
                {
                    return Err(format!("tick {t}: all-red {all_red_run} < {}", params.all_red.get()));
                }
                _ => {}
            }
            green_run[i] = if n == Aspect::Green { green_run[i] + 1 } else { 0 };
            yellow_run[i] = if n == Aspect::Yellow { yellow_run[i] + 1 } else { 0 };
        }
    }
    Ok(())
}

fn min_green_of(method: Method, params: &Params) -> u32 {
    match method {
        Method::SotlPhase | Method::SotlPlatoon => params.phi_min.get().max(1),
        Method::CutOff => params.cutoff_min_green.get().max(1),
        // Fixed-time greens last p - yellow - all-red, except the partial first one.
        Method::Marching | Method::Optim | Method::NoCorr => params.fixed_green().get(),
        Method::SotlRequest => 1,
    }
}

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
        let mut c = Controller::new(method, params, site, Instant(start), &mut Fixed(seed)).unwrap();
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
    fn reset_at_any_time_keeps_the_sequence_after_it_safe(
        method in arb_method(),
        params in arb_params(),
        reset_at in 0usize..300,
        script in prop::collection::vec((arb_approach(), arb_approach()), 300..600),
    ) {
        let mut c = Controller::new(method, params, Site::default(), Instant(0), &mut Fixed(7)).unwrap();
        let mut after = Vec::new();
        for (t, (a, b)) in script.iter().enumerate() {
            if t == reset_at {
                c.reset(Instant(t as u32));
            }
            let l = c.step(Instant(t as u32), &Demand::new(*a, *b));
            if t >= reset_at {
                after.push(l);
            }
        }
        prop_assert_eq!(after[0], Lamps::new(
            if method.is_fixed_time() { after[0].a } else { Aspect::Green },
            if method.is_fixed_time() { after[0].b } else { Aspect::Red }));
        if let Err(e) = check(&after, &params, min_green_of(method, &params)) {
            prop_assert!(false, "{method} after reset: {e}");
        }
    }

    #[test]
    fn counters_saturate_instead_of_overflowing(method in arb_method(), ticks in 1u32..3000) {
        // θ unreachable and huge demand: κ must saturate, never wrap or panic.
        let params = Params { theta: u32::MAX, ..Params::PAPER };
        let mut c = Controller::new(method, params, Site::default(), Instant(u32::MAX - 10), &mut Fixed(u32::MAX)).unwrap();
        let max = ApproachDemand { approaching: u16::MAX, near: u16::MAX, stopped: u16::MAX };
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
        let c = Controller::new(method, params, Site::default(), Instant(0), &mut Fixed(seed)).unwrap();
        let monitor = MonitorConfig { min_yellow: params.yellow, ..MonitorConfig::PAPER };
        let startup = StartupSequence { flash: Ticks(flash), all_red: Ticks(all_red) };
        let mut s = Supervisor::new(c, monitor, startup, MonitorSource::Commanded).unwrap();
        let lamps: Vec<Lamps> = script
            .iter()
            .enumerate()
            .map(|(t, (a, b))| s.step(Instant(t as u32), &Demand::new(*a, *b)))
            .collect();
        let after_flash: Vec<Lamps> = lamps.iter().skip(flash as usize).copied().collect();
        if let Err(e) = check(&after_flash, &params, 1) {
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
    let p2 = Params { all_red: Ticks(2), ..p };
    assert!(check(&[l(G, R), l(Y, R), l(R, R), l(R, G)], &p2, 1).is_err(), "all-red of 1 < 2");
    assert!(check(&[l(G, R), l(Y, R), l(R, G)], &p2, 1).is_err(), "no all-red at all");
    assert!(check(&[l(G, R), l(Y, R), l(R, R), l(R, R), l(R, G)], &p2, 1).is_ok());
}
