//! The site monitor on a small site built in code: two conflicting vehicle groups and a
//! pedestrian group, 100 ms ticks. The shipped four-phase site's scripted tests and the
//! property test against the lamp-sequence rule set are in `firmware/site-file/tests/`.

use crate::safety::{
    LampReading, MonitorProfile, MonitorProgram, MonitorTiming, ProgramMismatch, SiteMonitor,
    SiteMonitorFault,
};
use crate::site::{Centimetres, GroupSet, Phase};
use crate::site::{
    Conflict, GroupId, Intersection, Millis, PedestrianTiming, SafetyProgram, SignalGroup, TickLength,
};
use crate::time::Ticks;

const A: GroupId = GroupId(0);
const B: GroupId = GroupId(1);
const WALK: GroupId = GroupId(2);

const R: LampReading = LampReading { red: true, yellow: false, green: false };
const Y: LampReading = LampReading { red: false, yellow: true, green: false };
const G: LampReading = LampReading { red: false, yellow: false, green: true };
const DARK: LampReading = LampReading { red: false, yellow: false, green: false };

/// A (yellow 3 s, red 2 s) and B (yellow 3.5 s, red 1.5 s) forbidden; the walker forbidden
/// with B, permissive with A.
fn site() -> SafetyProgram<8> {
    let mut site: Intersection<8, 4, 8> = Intersection::new(TickLength::FIELD);
    site.add_group(SignalGroup::vehicle(Millis(3000), Millis(2000))).unwrap();
    site.add_group(SignalGroup::vehicle(Millis(3500), Millis(1500))).unwrap();
    site.add_group(SignalGroup::pedestrian(PedestrianTiming {
        walk: Millis(7000),
        flashing_dont_walk: Millis(10_000),
        red_clearance: Millis(2000),
        crossing_length: Centimetres(1000),
    }))
    .unwrap();
    site.set_conflict_pair(A, B, Conflict::Forbidden).unwrap();
    site.set_conflict_pair(WALK, B, Conflict::Forbidden).unwrap();
    site.set_conflict_pair(WALK, A, Conflict::Permissive).unwrap();
    site.fill_intergreens_from_clearances().unwrap();
    let set = |groups: &[GroupId]| groups.iter().fold(GroupSet::EMPTY, |s, g| s.with(*g).unwrap());
    for groups in [&[A, WALK][..], &[B]] {
        site.add_phase(Phase { groups: set(groups), min_green: Millis(5000), max_green: None }).unwrap();
    }
    site.safety_program().unwrap()
}

fn monitor(profile: MonitorProfile) -> SiteMonitor<8> {
    let site = site();
    SiteMonitor::start(MonitorProgram::from_site(&site).unwrap(), profile, &site).unwrap()
}

/// Feeds `ticks` (readings of A, B, WALK); the tick index and fault of the trip.
fn trip(m: &mut SiteMonitor<8>, ticks: &[[LampReading; 3]]) -> Option<(usize, SiteMonitorFault)> {
    ticks.iter().enumerate().find_map(|(t, r)| m.observe(r).map(|f| (t, f)))
}

fn repeat(reading: [LampReading; 3], n: usize) -> Vec<[LampReading; 3]> {
    vec![reading; n]
}

#[test]
fn a_correct_change_from_a_to_b_never_trips() {
    let mut m = monitor(MonitorProfile::Field);
    let mut ticks = repeat([G, R, G], 20);
    ticks.extend(repeat([Y, R, Y], 30));
    ticks.extend(repeat([R, R, Y], 70));
    ticks.extend(repeat([R, R, R], 20));
    // The walker's green (walk) ended 120 ticks ago, A's 70 + 50 ago: B may start.
    ticks.extend(repeat([R, G, R], 10));
    assert_eq!(trip(&mut m, &ticks), None);
}

#[test]
fn the_field_profile_tolerates_two_conflict_ticks_and_trips_on_the_third() {
    let mut m = monitor(MonitorProfile::Field);
    assert_eq!(m.timing(), MonitorTiming { trip: Ticks(3), forget: Ticks(5) });
    let mut ticks = repeat([G, R, R], 5);
    ticks.extend(repeat([G, Y, R], 2));
    ticks.extend(repeat([G, R, R], 10));
    assert_eq!(trip(&mut m, &ticks), None);
    let mut m = monitor(MonitorProfile::Field);
    let ticks = [[G, R, R], [G, G, R], [G, G, R], [G, G, R]];
    assert_eq!(trip(&mut m, &ticks), Some((3, SiteMonitorFault::Conflict { a: A, b: B })));
}

#[test]
fn the_paper_profile_trips_on_the_first_conflict_tick() {
    let mut m = monitor(MonitorProfile::Paper);
    let ticks = [[R, R, G], [R, G, G]];
    assert_eq!(trip(&mut m, &ticks), Some((1, SiteMonitorFault::Conflict { a: B, b: WALK })));
}

#[test]
fn a_red_yellow_is_multiple_indications_unless_programmed() {
    let red_yellow = LampReading { red: true, yellow: true, green: false };
    let mut m = monitor(MonitorProfile::Paper);
    assert_eq!(
        trip(&mut m, &[[R, R, R], [R, red_yellow, R]]),
        Some((1, SiteMonitorFault::MultipleIndications { group: B }))
    );
    let site = site();
    let mut program = MonitorProgram::from_site(&site).unwrap();
    assert!(program.allow_red_yellow(B));
    let mut m = SiteMonitor::start(program, MonitorProfile::Paper, &site).unwrap();
    let mut ticks = repeat([R, R, R], 60);
    ticks.extend(repeat([R, red_yellow, R], 2));
    ticks.push([R, G, R]);
    assert_eq!(trip(&mut m, &ticks), None, "red-yellow is a stop aspect, not a conflict");
}

#[test]
fn a_missing_reading_is_a_dead_channel() {
    let mut m = monitor(MonitorProfile::Paper);
    assert_eq!(m.observe(&[R, R]), Some(SiteMonitorFault::RedFail { group: WALK }));
    let mut m = monitor(MonitorProfile::Field);
    let ticks = [[R, R, R], [R, DARK, R], [R, DARK, R], [R, DARK, R]];
    assert_eq!(trip(&mut m, &ticks), Some((3, SiteMonitorFault::RedFail { group: B })));
}

#[test]
fn a_latched_fault_stays_until_the_manual_reset() {
    let mut m = monitor(MonitorProfile::Paper);
    let fault = SiteMonitorFault::Conflict { a: A, b: B };
    assert_eq!(m.observe(&[G, G, R]), Some(fault));
    for _ in 0..100 {
        assert_eq!(m.observe(&[R, R, R]), Some(fault));
    }
    m.latch(SiteMonitorFault::RedFail { group: A });
    assert_eq!(m.tripped(), Some(fault), "a second latch keeps the first fault");
    m.manual_reset();
    assert_eq!(m.observe(&[R, R, R]), None);
}

#[test]
fn a_tripped_monitor_restarted_in_place_is_the_one_start_builds_and_a_wrong_card_leaves_it_tripped() {
    let site = site();
    let card = MonitorProgram::from_site(&site).unwrap();
    let mut m = monitor(MonitorProfile::Paper);
    let fault = SiteMonitorFault::Conflict { a: A, b: B };
    assert_eq!(m.observe(&[G, G, R]), Some(fault));
    let other_tick = MonitorProgram::<8>::new(TickLength::PAPER, 3).unwrap();
    assert!(m.restart(&other_tick, MonitorProfile::Paper, &site).is_err());
    assert_eq!(m.tripped(), Some(fault), "a refused card changes nothing");
    m.restart(&card, MonitorProfile::Field, &site).unwrap();
    assert_eq!(m, monitor(MonitorProfile::Field));
}

#[test]
fn a_program_for_another_tick_or_group_count_is_refused() {
    let site = site();
    let other_tick = MonitorProgram::<8>::new(TickLength::PAPER, 3).unwrap();
    assert_eq!(
        SiteMonitor::start(other_tick, MonitorProfile::Paper, &site).err(),
        Some(ProgramMismatch::TickLength { monitor_ms: 1000, site_ms: 100 })
    );
    let two = MonitorProgram::<8>::new(TickLength::FIELD, 2).unwrap();
    assert_eq!(
        SiteMonitor::start(two, MonitorProfile::Field, &site).err(),
        Some(ProgramMismatch::GroupCount { monitor: 2, site: 3 })
    );
}

#[test]
fn the_monitor_of_32_groups_fits_a_board() {
    let size = core::mem::size_of::<SiteMonitor<32>>();
    println!(
        "SiteMonitor<32>: {size} bytes, MonitorProgram<32>: {}",
        core::mem::size_of::<MonitorProgram<32>>()
    );
    assert!(size <= 4096, "{size} bytes");
}

#[test]
fn counters_saturate_instead_of_wrapping() {
    // A yellow of 65 546 ticks and a clearance of 65 556 overflow 16-bit counters (wrapped,
    // they would read 10 and 20, below the minimums 30 and 50): they must read as long.
    let mut m = monitor(MonitorProfile::Paper);
    let mut ticks = vec![[G, R, R]];
    ticks.extend(repeat([Y, R, R], 65_546));
    ticks.extend(repeat([R, R, R], 10));
    ticks.push([R, G, R]);
    assert_eq!(trip(&mut m, &ticks), None);
}
