//! The conflict monitor and the lamp-sequence rule set are separate implementations; over the
//! same random lamp sequences they must agree on the rules both check.
//!
//! Both check: two conflicting groups permissive at once (the monitor with `conflict_trip` of
//! one tick), and a green or yellow that turns red without a yellow of at least the minimum
//! (the monitor's short yellow; the rule set's green → red order and short yellow). Given
//! matching thresholds, the monitor trips on exactly the first tick on which the rule set reports
//! one of those.
//!
//! Only the monitor checks what needs lamp currents (a dark head, several lamps lit: the rule
//! set sees aspects, not readings) and tolerates a conflict shorter than `conflict_trip` (a
//! filter for a real cabinet's read-back glitches). Only the rule set checks the order rules that
//! are no immediate hazard (red → yellow, yellow → green), a yellow longer than configured, the
//! minimum green, the all-red and intergreen clearances and how a flash is left: the monitor has
//! no flash notion (it reads flashing red as red, and once tripped it latches), so the sequences
//! here show no flash. They start from all-red, so the rule set sees every run whole, as the
//! monitor (which has no partial-run leniency) does.

use proptest::prelude::*;
use sotl_firmware::Aspect::{Green as G, Red as R, Yellow as Y};
use sotl_firmware::lamp_sequence::AspectId;
use sotl_firmware::lamp_sequence::{LampRules, SequenceTiming};
use sotl_firmware::safety::{ConflictMonitor, LampReading, MonitorConfig};
use sotl_firmware::{Aspect, Lamps, Ticks};

/// The first tick the monitor trips on.
fn monitor_trip(config: MonitorConfig, seq: &[Lamps]) -> Option<usize> {
    let mut monitor = ConflictMonitor::new(config);
    seq.iter().position(|l| monitor.observe(l.map(LampReading::of)).is_some())
}

/// The first tick the rule set reports a rule the monitor also checks.
fn rules_first_monitored(config: MonitorConfig, seq: &[Lamps]) -> Option<usize> {
    let mut rules = LampRules::two_groups(&SequenceTiming::of_monitor(&config, Ticks::ZERO));
    seq.iter().position(|l| {
        let mut monitored = false;
        rules.observe_each([AspectId::from(l.a), AspectId::from(l.b)], |v| monitored |= v.is_monitored());
        monitored
    })
}

fn arb_aspect() -> impl Strategy<Value = Aspect> {
    prop::sample::select(vec![R, Y, G])
}

/// Lamp sequences that mostly keep runs going (so yellows of every length occur), from all-red.
fn arb_sequence() -> impl Strategy<Value = Vec<Lamps>> {
    prop::collection::vec((arb_aspect(), arb_aspect(), 1usize..6), 1..80).prop_map(|runs| {
        let mut seq = vec![Lamps::splat(R)];
        for (a, b, len) in runs {
            seq.extend(std::iter::repeat_n(Lamps::new(a, b), len));
        }
        seq
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn the_monitor_trips_exactly_when_the_rule_set_reports_a_monitored_rule(
        min_yellow in 1u32..5,
        seq in arb_sequence(),
    ) {
        let config = MonitorConfig { conflict_trip: Ticks(1), min_yellow: Ticks(min_yellow), dark_trip: Ticks(1) };
        prop_assert_eq!(monitor_trip(config, &seq), rules_first_monitored(config, &seq), "{:?}", seq);
    }
}

#[test]
fn both_see_a_green_straight_to_red_and_a_short_yellow_on_the_same_tick() {
    let config = MonitorConfig { min_yellow: Ticks(2), ..MonitorConfig::PAPER };
    let to_red = [Lamps::splat(R), Lamps::new(G, R), Lamps::new(R, R)];
    assert_eq!(monitor_trip(config, &to_red), Some(2));
    assert_eq!(rules_first_monitored(config, &to_red), Some(2));
    let short = [Lamps::splat(R), Lamps::new(G, R), Lamps::new(Y, R), Lamps::new(R, R)];
    assert_eq!(monitor_trip(config, &short), Some(3));
    assert_eq!(rules_first_monitored(config, &short), Some(3));
    let red_to_yellow = [Lamps::splat(R), Lamps::new(R, Y), Lamps::new(R, Y), Lamps::new(R, R)];
    assert_eq!(monitor_trip(config, &red_to_yellow), None, "an order rule only the rule set checks");
    assert_eq!(rules_first_monitored(config, &red_to_yellow), None);
}
