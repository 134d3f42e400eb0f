//! The two-group controller's event log against its own lamp series.

use rand_core::Rng;
use rand_pcg::Pcg32;

use crate::event_log::{Event, EventCode, LampEvents, LogTime, Termination, indication_of, primary_code};
use crate::methods::optim::Site;
use crate::site::Indication;
use crate::{ApproachDemand, Controller, Demand, FixedRng, Instant, Method, Params, Ticks};

/// Runs `method` for `ticks` on random demand; returns the heads of every tick and the log.
fn run(method: Method, params: Params, ticks: u32, seed: u64) -> (Vec<[Indication; 2]>, Vec<Event>) {
    let mut c = Controller::new(method, params, Site::default(), Instant(0), &mut FixedRng(0)).unwrap();
    let mut rng = Pcg32::new(seed, 0x0a02_bdbf_7bb3_c0a7);
    let mut log = LampEvents::two_groups();
    let mut events = Vec::new();
    let mut shown = Vec::new();
    for t in 0..ticks {
        let mut approach = || {
            let approaching = (rng.next_u32() % 12) as u16;
            ApproachDemand {
                approaching,
                stopped: approaching / 2,
                near: (rng.next_u32() % 4) as u16,
                ..ApproachDemand::NONE
            }
        };
        let demand = Demand::new(approach(), approach());
        if t > 0 && t % 97 == 0 {
            c.reset(Instant(t));
        }
        let lamps =
            c.step_logged(Instant(t), &demand, LogTime(u64::from(t) * 10), &mut log, &mut |e| events.push(e));
        shown.push([indication_of(lamps.a), indication_of(lamps.b)]);
    }
    (shown, events)
}

/// Every lamp change of `shown` (each head stopped before the first tick) as `(time, phase,
/// code)`, per phase, in order.
fn expected_changes(shown: &[[Indication; 2]]) -> Vec<Vec<(u64, EventCode)>> {
    let mut out = vec![Vec::new(); 2];
    let mut before = [Indication::Red; 2];
    for (t, heads) in (0u64..).zip(shown) {
        for (g, (&b, &n)) in before.iter().zip(heads).enumerate() {
            if b != n {
                out[g].push((t * 10, primary_code(b, n).unwrap()));
            }
        }
        before = *heads;
    }
    out
}

fn logged_changes(events: &[Event]) -> Vec<Vec<(u64, EventCode)>> {
    let primary = [
        EventCode::PhaseOn,
        EventCode::PhaseBeginGreen,
        EventCode::PhaseBeginYellowClearance,
        EventCode::PhaseEndYellowClearance,
    ];
    let mut out = vec![Vec::new(); 2];
    for e in events.iter().filter(|e| primary.contains(&e.code)) {
        out[usize::from(e.parameter) - 1].push((e.at.0, e.code));
    }
    out
}

#[test]
fn every_lamp_change_of_every_method_is_logged_once_in_order() {
    let params = Params { max_green: Some(Ticks(30)), ..Params::PAPER };
    for method in Method::ALL {
        let (shown, events) = run(method, params, 2_000, 7);
        let expected = expected_changes(&shown);
        assert!(expected[0].len() > 50, "{method}: the run must change its lamps");
        assert_eq!(logged_changes(&events), expected, "{method}");
        assert!(events.windows(2).all(|w| w[0].at <= w[1].at), "{method}: out of order");
    }
}

#[test]
fn every_green_end_has_one_counted_termination_then_green_termination_then_yellow() {
    let params = Params { max_green: Some(Ticks(30)), ..Params::PAPER };
    for method in Method::ALL {
        let (_, events) = run(method, params, 2_000, 11);
        let greens_ended = events.iter().filter(|e| e.code == EventCode::PhaseGreenTermination).count();
        let counted: Vec<&Event> = events
            .iter()
            .filter(|e| {
                matches!(e.code, EventCode::PhaseGapOut | EventCode::PhaseMaxOut | EventCode::PhaseForceOff)
            })
            .collect();
        assert_eq!(counted.len(), greens_ended, "{method}");
        assert!(counted.iter().all(|e| e.reason.is_some_and(|r| r.standard_code() == e.code)), "{method}");
        for (i, e) in events.iter().enumerate().filter(|(_, e)| e.code == EventCode::PhaseGreenTermination) {
            let (before, after) = (events[i - 1], events[i + 1]);
            assert!(before.code.is_termination() && before.parameter == e.parameter && before.at == e.at);
            assert_eq!(
                (after.code, after.parameter, after.at),
                (EventCode::PhaseBeginYellowClearance, e.parameter, e.at)
            );
        }
        let reasons: Vec<Termination> = counted.iter().filter_map(|e| e.reason).collect();
        match method {
            Method::Marching | Method::Optim | Method::NoCorr => {
                assert!(
                    reasons.iter().all(|r| matches!(r, Termination::Plan | Termination::Reset)),
                    "{method}"
                );
            }
            Method::CutOff => assert!(reasons.contains(&Termination::CutOff)),
            Method::SotlRequest | Method::SotlPhase => assert!(reasons.contains(&Termination::Threshold)),
            Method::SotlPlatoon => assert!(reasons.contains(&Termination::PlatoonPassed), "{reasons:?}"),
            // Their own rule, or a maximum green / red (actuated under this steady demand is
            // extended by every actuation until it maxes out).
            Method::Sotl2012 | Method::MaxPressure | Method::Actuated => {
                assert!(
                    reasons.iter().all(|r| matches!(
                        r,
                        Termination::MethodRule | Termination::MaxGreen | Termination::Reset
                    )),
                    "{method}: {reasons:?}"
                );
                assert!(
                    reasons.iter().any(|r| matches!(r, Termination::MethodRule | Termination::MaxGreen)),
                    "{method}: {reasons:?}"
                );
            }
        }
        assert!(reasons.contains(&Termination::Reset), "{method}: the resets every 97 ticks");
        assert!(events.iter().all(|e| e.reason.is_none() || e.code.is_termination()));
    }
}

#[test]
fn the_papers_crossing_logs_its_red_at_the_end_of_yellow_and_clears_it_at_the_next_green() {
    // sotl-request, ten cars at B's red: κ reaches θ = 41 on the fifth tick (see the crate docs).
    let mut c =
        Controller::new(Method::SotlRequest, Params::PAPER, Site::default(), Instant(0), &mut FixedRng(0))
            .unwrap();
    let demand =
        Demand::new(ApproachDemand::default(), ApproachDemand { approaching: 10, ..Default::default() });
    let mut log = LampEvents::two_groups();
    let mut events = Vec::new();
    for t in 0..6 {
        c.step_logged(Instant(t), &demand, LogTime(u64::from(t) * 10), &mut log, &mut |e| events.push(e));
    }
    let got: Vec<(u64, u8, u8)> = events.iter().map(|e| (e.at.0, e.code.number(), e.parameter)).collect();
    assert_eq!(
        got,
        [(0, 1, 1), (40, 4, 1), (40, 7, 1), (40, 8, 1), (50, 9, 1), (50, 10, 1), (50, 11, 1), (50, 1, 2)]
    );
    assert_eq!(events[1].reason, Some(Termination::Threshold));
}
