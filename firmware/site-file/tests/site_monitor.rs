//! The site monitor on the shipped four-phase site (100 ms ticks): each trip rule with a
//! scripted lamp sequence, each program mismatch refused, and a property test that the monitor
//! and the lamp-sequence rule set, configured from the same site, agree on the rules both
//! check. The two implementations stay apart; only this test uses both.

use std::path::Path;

use proptest::prelude::*;
use sotl_firmware::Ticks;
use sotl_firmware::lamp_sequence::{AspectId, AspectTable, Conflicts, LampRules, Violation};
use sotl_firmware::safety::{
    LampReading, MonitorProfile, MonitorProgram, ProgramMismatch, SiteMonitor, SiteMonitorFault,
    check_program,
};
use sotl_firmware::signal::Aspect;
use sotl_firmware::site::{Conflict, GroupId, SafetyProgram};
use sotl_site_file::{SiteFile, read_path};

const R: LampReading = LampReading { red: true, yellow: false, green: false };
const Y: LampReading = LampReading { red: false, yellow: true, green: false };
const G: LampReading = LampReading { red: false, yellow: false, green: true };
const DARK: LampReading = LampReading { red: false, yellow: false, green: false };

fn shipped(name: &str) -> SiteFile {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../sites").join(name);
    read_path(&path).unwrap_or_else(|e| panic!("{e}"))
}

struct FourPhase {
    site: SiteFile,
    program: SafetyProgram,
}

impl FourPhase {
    fn load() -> FourPhase {
        let site = shipped("four-phase.toml");
        let program = site.intersection.safety_program().unwrap();
        FourPhase { site, program }
    }

    fn g(&self, name: &str) -> GroupId {
        self.site.group(name).unwrap()
    }

    fn groups(&self) -> usize {
        self.program.groups.len()
    }

    fn monitor(&self, profile: MonitorProfile) -> SiteMonitor {
        SiteMonitor::start(MonitorProgram::from_site(&self.program).unwrap(), profile, &self.program).unwrap()
    }

    /// Every group red except `green`.
    fn showing(&self, green: &[&str]) -> Vec<LampReading> {
        let mut tick = vec![R; self.groups()];
        for name in green {
            tick[self.g(name).index()] = G;
        }
        tick
    }

    /// The lamps of phase `from`'s groups ending and phase `to`'s starting, NEMA style: each
    /// ending group's yellow (or flashing don't-walk) for its clearance, then red, and `to`'s
    /// green `short` ticks before the longest intergreen from an ending group to a starting one
    /// has run out (`short` = 0: a correct change); then `to` green for `hold` ticks.
    fn change(&self, from: &[&str], to: &[&str], short: u32, hold: usize) -> Vec<Vec<LampReading>> {
        let intergreen = from
            .iter()
            .flat_map(|f| to.iter().map(move |t| (*f, *t)))
            .map(|(f, t)| self.program.intergreen(self.g(f), self.g(t)).unwrap().get())
            .max()
            .unwrap();
        let mut ticks = Vec::new();
        for k in 0..intergreen - short {
            let mut tick = vec![R; self.groups()];
            for name in from {
                let g = self.g(name);
                if k < self.program.groups[g.index()].clearance.get() {
                    tick[g.index()] = Y;
                }
            }
            ticks.push(tick);
        }
        ticks.extend(std::iter::repeat_n(self.showing(to), hold));
        ticks
    }
}

const PHASES: [&[&str]; 4] =
    [&["N_L", "S_L"], &["N_T", "S_T", "P_E", "P_W"], &["E_L", "W_L"], &["E_T", "W_T", "P_N", "P_S"]];

/// Feeds `ticks`; the index and fault of the trip.
fn trip(m: &mut SiteMonitor, ticks: &[Vec<LampReading>]) -> Option<(usize, SiteMonitorFault)> {
    ticks.iter().enumerate().find_map(|(t, r)| m.observe(r).map(|f| (t, f)))
}

/// Phase 2 (the north-south throughs and the east and west crosswalks) green for `n` ticks.
fn phase_two(s: &FourPhase, n: usize) -> Vec<Vec<LampReading>> {
    vec![s.showing(PHASES[1]); n]
}

/// Phase 2 with E_T's green lit on the ticks where `pattern` is true.
fn e_t_green_on(s: &FourPhase, pattern: &[bool]) -> Vec<Vec<LampReading>> {
    pattern
        .iter()
        .map(|on| {
            let mut tick = s.showing(PHASES[1]);
            if *on {
                tick[s.g("E_T").index()] = G;
            }
            tick
        })
        .collect()
}

#[test]
fn two_cycles_of_the_four_phases_with_the_sites_clearances_never_trip() {
    let s = FourPhase::load();
    let mut m = s.monitor(MonitorProfile::Field);
    let mut ticks = vec![s.showing(PHASES[0]); 50];
    for step in 0..8 {
        ticks.extend(s.change(PHASES[step % 4], PHASES[(step + 1) % 4], 0, 100));
    }
    assert!(ticks.len() > 1500);
    assert_eq!(trip(&mut m, &ticks), None);
}

#[test]
fn a_conflict_of_200_ms_does_not_trip() {
    let s = FourPhase::load();
    let mut m = s.monitor(MonitorProfile::Field);
    let mut ticks = phase_two(&s, 20);
    ticks.extend(e_t_green_on(&s, &[true, true]));
    ticks.extend(phase_two(&s, 50));
    assert_eq!(trip(&mut m, &ticks), None);
}

#[test]
fn a_conflict_of_300_ms_held_trips_by_500_ms() {
    let s = FourPhase::load();
    let mut m = s.monitor(MonitorProfile::Field);
    let mut ticks = phase_two(&s, 20);
    ticks.extend(e_t_green_on(&s, &[true; 10]));
    let (at, fault) = trip(&mut m, &ticks).unwrap();
    assert_eq!(fault, SiteMonitorFault::Conflict { a: s.g("N_T"), b: s.g("E_T") });
    assert_eq!(at - 20, 2, "the third 100 ms tick of conflict: 300 ms");
    assert!((at - 20 + 1) * 100 <= 500);
}

#[test]
fn a_chattering_conflict_100_ms_on_100_ms_off_trips() {
    let s = FourPhase::load();
    let mut m = s.monitor(MonitorProfile::Field);
    let mut ticks = phase_two(&s, 20);
    let chatter: Vec<bool> = (0..20).map(|k| k % 2 == 0).collect();
    ticks.extend(e_t_green_on(&s, &chatter));
    let (at, fault) = trip(&mut m, &ticks).unwrap();
    assert_eq!(fault, SiteMonitorFault::Conflict { a: s.g("N_T"), b: s.g("E_T") });
    assert_eq!(at - 20, 4, "the third conflict tick, 500 ms after the first began");
}

#[test]
fn a_permissive_pair_never_trips() {
    let s = FourPhase::load();
    assert_eq!(s.program.conflict(s.g("N_T"), s.g("P_W")), Some(Conflict::Permissive));
    let mut m = s.monitor(MonitorProfile::Field);
    // A minute of N_T green with the crosswalk its right turn crosses showing walk, then its
    // flashing don't-walk.
    let mut ticks = vec![s.showing(&["N_T", "P_W"]); 600];
    let mut clearing = s.showing(&["N_T"]);
    clearing[s.g("P_W").index()] = Y;
    ticks.extend(vec![clearing; 125]);
    assert_eq!(trip(&mut m, &ticks), None);
}

#[test]
fn a_short_yellow_trips() {
    let s = FourPhase::load();
    let mut m = s.monitor(MonitorProfile::Field);
    let mut ticks = phase_two(&s, 50);
    let mut yellow = s.showing(&["P_E", "P_W"]);
    yellow[s.g("N_T").index()] = Y;
    yellow[s.g("S_T").index()] = Y;
    ticks.extend(vec![yellow; 20]);
    ticks.push(s.showing(&["P_E", "P_W"]));
    let (at, fault) = trip(&mut m, &ticks).unwrap();
    assert_eq!(at, 70);
    assert_eq!(fault, SiteMonitorFault::ShortYellow { group: s.g("N_T"), yellow: Ticks(20), min: Ticks(40) });
}

#[test]
fn a_green_straight_to_red_trips_but_a_full_yellow_does_not() {
    let s = FourPhase::load();
    let mut m = s.monitor(MonitorProfile::Field);
    let mut ticks = phase_two(&s, 50);
    ticks.push(s.showing(&["N_T", "S_T"]));
    let (at, fault) = trip(&mut m, &ticks).unwrap();
    assert_eq!(
        (at, fault),
        (50, SiteMonitorFault::ShortYellow { group: s.g("P_E"), yellow: Ticks(0), min: Ticks(125) })
    );
    let mut m = s.monitor(MonitorProfile::Field);
    let ticks = [phase_two(&s, 50), s.change(PHASES[1], PHASES[2], 0, 10)].concat();
    assert_eq!(trip(&mut m, &ticks), None);
}

#[test]
fn a_shortened_intergreen_trips_naming_the_pair() {
    let s = FourPhase::load();
    let mut m = s.monitor(MonitorProfile::Field);
    // Phase 2 to phase 3: the east crosswalk's 12.5 s flashing don't-walk and 3 s red clearance
    // hold E_L's green for 155 ticks; one tick short trips.
    let ticks = [phase_two(&s, 50), s.change(PHASES[1], PHASES[2], 1, 10)].concat();
    let (at, fault) = trip(&mut m, &ticks).unwrap();
    assert_eq!(at, 50 + 154 + 2, "judged on the third tick of E_L's green, 300 ms");
    assert_eq!(
        fault,
        SiteMonitorFault::ShortClearance {
            from: s.g("P_E"),
            to: s.g("E_L"),
            clearance: Ticks(154),
            min: Ticks(155)
        }
    );
    // Phase 1 to phase 2 is vehicles only: S_L's 3.5 s yellow and 1.5 s red before N_T, 50 ticks.
    let mut m = s.monitor(MonitorProfile::Field);
    let ticks = [vec![s.showing(PHASES[0]); 50], s.change(PHASES[0], PHASES[1], 5, 10)].concat();
    assert_eq!(
        trip(&mut m, &ticks).map(|(_, f)| f),
        Some(SiteMonitorFault::ShortClearance {
            from: s.g("S_L"),
            to: s.g("N_T"),
            clearance: Ticks(45),
            min: Ticks(50)
        })
    );
}

#[test]
fn a_green_started_in_the_last_200_ms_of_a_conflicting_yellow_trips_on_its_clearance() {
    let s = FourPhase::load();
    let mut m = s.monitor(MonitorProfile::Field);
    let throughs = ["N_T", "S_T"];
    let mut ticks = vec![s.showing(PHASES[0]); 50];
    for k in 0..35 {
        let mut tick = s.showing(if k < 33 { &[] } else { &throughs });
        for name in PHASES[0] {
            tick[s.g(name).index()] = Y;
        }
        ticks.push(tick);
    }
    ticks.extend(vec![s.showing(&throughs); 10]);
    // The overlap is a conflict of 200 ms, tolerated; N_T's green came 33 ticks after S_L's
    // ended, not 50.
    assert_eq!(
        trip(&mut m, &ticks),
        Some((
            85,
            SiteMonitorFault::ShortClearance {
                from: s.g("S_L"),
                to: s.g("N_T"),
                clearance: Ticks(33),
                min: Ticks(50)
            }
        ))
    );
}

#[test]
fn a_dead_red_trips_with_the_ts2_timing() {
    let s = FourPhase::load();
    let dark_e_t = |n: usize| {
        let mut tick = s.showing(PHASES[1]);
        tick[s.g("E_T").index()] = DARK;
        vec![tick; n]
    };
    let mut m = s.monitor(MonitorProfile::Field);
    let ticks = [phase_two(&s, 20), dark_e_t(2), phase_two(&s, 20)].concat();
    assert_eq!(trip(&mut m, &ticks), None, "a 200 ms lamp flicker");
    let mut m = s.monitor(MonitorProfile::Field);
    let ticks = [phase_two(&s, 20), dark_e_t(10)].concat();
    assert_eq!(trip(&mut m, &ticks), Some((22, SiteMonitorFault::RedFail { group: s.g("E_T") })));
}

#[test]
fn the_latch_survives_everything_but_a_manual_reset() {
    let s = FourPhase::load();
    let mut m = s.monitor(MonitorProfile::Field);
    let ticks = [phase_two(&s, 20), e_t_green_on(&s, &[true; 3])].concat();
    let fault = SiteMonitorFault::Conflict { a: s.g("N_T"), b: s.g("E_T") };
    assert_eq!(trip(&mut m, &ticks).map(|(_, f)| f), Some(fault));
    // Correct cycles, all red, all dark, a latch of another fault: still the first fault.
    let mut after = vec![s.showing(&[]); 100];
    for step in 0..4 {
        after.extend(s.change(PHASES[step], PHASES[(step + 1) % 4], 0, 100));
    }
    after.extend(vec![vec![DARK; s.groups()]; 100]);
    for tick in &after {
        assert_eq!(m.observe(tick), Some(fault));
    }
    m.latch(SiteMonitorFault::RedFail { group: s.g("P_N") });
    assert_eq!(m.tripped(), Some(fault));
    m.manual_reset();
    assert_eq!(m.tripped(), None);
    assert_eq!(trip(&mut m, &phase_two(&s, 100)), None);
}

// --- Program mismatches: a wrong monitor card refuses to start. ---

fn refused(s: &FourPhase, program: MonitorProgram) -> ProgramMismatch {
    let err = SiteMonitor::start(program, MonitorProfile::Field, &s.program).unwrap_err();
    assert_eq!(check_program(&program, &s.program), Err(err));
    err
}

#[test]
fn the_program_from_the_site_is_accepted() {
    let s = FourPhase::load();
    let program = MonitorProgram::from_site(&s.program).unwrap();
    assert_eq!(check_program(&program, &s.program), Ok(()));
}

#[test]
fn a_monitor_permitting_a_pair_the_site_forbids_is_refused() {
    let s = FourPhase::load();
    let mut program = MonitorProgram::from_site(&s.program).unwrap();
    assert!(program.permit(s.g("E_L"), s.g("N_T")));
    assert_eq!(refused(&s, program), ProgramMismatch::PermitsForbiddenPair { a: s.g("N_T"), b: s.g("E_L") });
}

#[test]
fn a_monitor_forbidding_a_permissive_pair_is_refused() {
    let s = FourPhase::load();
    let mut program = MonitorProgram::from_site(&s.program).unwrap();
    assert!(program.forbid(s.g("N_T"), s.g("P_W")));
    assert_eq!(refused(&s, program), ProgramMismatch::ForbidsAllowedPair { a: s.g("N_T"), b: s.g("P_W") });
}

#[test]
fn a_monitor_minimum_clearance_above_the_sites_intergreen_is_refused() {
    let s = FourPhase::load();
    let mut program = MonitorProgram::from_site(&s.program).unwrap();
    assert!(program.set_min_clearance(s.g("N_T"), s.g("E_T"), Ticks(56)));
    assert_eq!(
        refused(&s, program),
        ProgramMismatch::ClearanceAboveIntergreen {
            from: s.g("N_T"),
            to: s.g("E_T"),
            monitor: Ticks(56),
            site: Ticks(55)
        }
    );
}

#[test]
fn a_monitor_minimum_yellow_above_the_sites_yellow_is_refused() {
    let s = FourPhase::load();
    let mut program = MonitorProgram::from_site(&s.program).unwrap();
    assert!(program.set_min_yellow(s.g("W_L"), Ticks(36)));
    assert_eq!(
        refused(&s, program),
        ProgramMismatch::MinYellowAboveSite { group: s.g("W_L"), monitor: Ticks(36), site: Ticks(35) }
    );
}

#[test]
fn a_monitor_programmed_for_another_site_is_refused() {
    let s = FourPhase::load();
    let two_phase = shipped("two-way-two-phase.toml").intersection.safety_program().unwrap();
    let program = MonitorProgram::from_site(&two_phase).unwrap();
    assert_eq!(refused(&s, program), ProgramMismatch::GroupCount { monitor: 4, site: 12 });
    let paper = shipped("paper.toml").intersection.safety_program().unwrap();
    let program = MonitorProgram::from_site(&paper).unwrap();
    assert_eq!(refused(&s, program), ProgramMismatch::TickLength { monitor_ms: 1000, site_ms: 100 });
}

#[test]
fn a_monitor_not_programmed_for_the_sites_red_yellow_is_refused() {
    let site = shipped("two-way-two-phase.toml");
    let program = site.intersection.safety_program().unwrap();
    let fresh = MonitorProgram::from_site(&program).unwrap();
    let mut card = MonitorProgram::new(program.tick, 4).unwrap();
    for i in 0..4u8 {
        for j in 0..4u8 {
            if fresh.forbids(GroupId(i), GroupId(j)) {
                card.forbid(GroupId(i), GroupId(j));
            }
        }
    }
    let n = site.group("N").unwrap();
    assert_eq!(check_program(&card, &program), Err(ProgramMismatch::RedYellowNotProgrammed { group: n }));
}

#[test]
fn the_paper_site_runs_the_paper_profile_but_not_ts2() {
    let paper = shipped("paper.toml").intersection.safety_program().unwrap();
    let program = MonitorProgram::from_site(&paper).unwrap();
    assert!(SiteMonitor::start(program, MonitorProfile::Paper, &paper).is_ok());
    assert!(matches!(
        SiteMonitor::start(program, MonitorProfile::Field, &paper),
        Err(ProgramMismatch::NoTs2Timing(_))
    ));
}

// --- The monitor and the lamp-sequence rule set agree. ---

/// One scripted change: group `pool[slot % pool.len()]` shows `aspect` (0 red, 1 yellow,
/// 2 green), or takes the next aspect of its sequence when `aspect` is 3; then every group holds
/// for `hold` ticks.
#[derive(Clone, Debug)]
struct Change {
    slot: usize,
    aspect: u8,
    hold: u32,
}

fn changes() -> impl Strategy<Value = (Vec<usize>, Vec<Change>)> {
    let pool = proptest::collection::vec(0usize..12, 1..=4);
    let change = (0usize..4, 0u8..6, prop_oneof![1u32..8, 20u32..170])
        .prop_map(|(slot, aspect, hold)| Change { slot, aspect: aspect.min(3), hold });
    (pool, proptest::collection::vec(change, 1..30))
}

fn lamps(aspect: Aspect) -> LampReading {
    LampReading::of(aspect)
}

fn rules_of(program: &SafetyProgram) -> LampRules<12> {
    let heads: [AspectTable; 12] =
        std::array::from_fn(|g| AspectTable::vehicle(program.groups[g].clearance, Ticks::ZERO));
    let mut conflicts = Conflicts::<12>::none();
    for i in 0..12u8 {
        for j in (i + 1)..12u8 {
            if program.conflict(GroupId(i), GroupId(j)) == Some(Conflict::Forbidden) {
                conflicts =
                    conflicts.with_pair(usize::from(i), usize::from(j), Ticks::ZERO, Ticks::ZERO).unwrap();
            }
        }
    }
    LampRules::new(heads, conflicts, Ticks::ZERO)
}

/// True when `fault` is one of the rule set's `violations`.
fn reported(fault: SiteMonitorFault, violations: &[Violation]) -> bool {
    violations.iter().any(|v| match (fault, *v) {
        (SiteMonitorFault::Conflict { a, b }, Violation::Conflict { first, second }) => {
            (a.0, b.0) == (first, second)
        }
        (SiteMonitorFault::ShortYellow { group, .. }, Violation::TooShort { group: g, .. })
        | (SiteMonitorFault::ShortYellow { group, .. }, Violation::WrongOrder { group: g, .. }) => {
            group.0 == g
        }
        _ => false,
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// Any order of the four phases (a phase without demand skipped), with any green length,
    /// changed with the site's clearances, never trips the monitor in the field profile.
    #[test]
    fn correct_changes_in_any_phase_order_never_trip(
        order in proptest::collection::vec((1usize..4, 1usize..300), 1..12),
    ) {
        let s = FourPhase::load();
        let mut m = s.monitor(MonitorProfile::Field);
        let mut phase = 0;
        let mut ticks = vec![s.showing(PHASES[phase]); 20];
        for (skip, hold) in order {
            let next = (phase + skip) % 4;
            ticks.extend(s.change(PHASES[phase], PHASES[next], 0, hold));
            phase = next;
        }
        prop_assert_eq!(trip(&mut m, &ticks), None);
    }

    /// In the paper profile (every fault trips on its first tick) and with the clearance rule
    /// off (minimum clearances 0, which the program check allows), the site monitor trips on
    /// exactly the first tick on which the rule set reports a monitored violation (a conflict,
    /// a green or yellow ending in red too early), and its fault is one of those reported.
    #[test]
    fn the_site_monitor_and_the_lamp_sequence_rules_agree((pool, script) in changes()) {
        let s = FourPhase::load();
        let mut program = MonitorProgram::from_site(&s.program).unwrap();
        for i in 0..12u8 {
            for j in 0..12u8 {
                program.set_min_clearance(GroupId(i), GroupId(j), Ticks::ZERO);
            }
        }
        let mut monitor = SiteMonitor::start(program, MonitorProfile::Paper, &s.program).unwrap();
        let mut rules = rules_of(&s.program);
        let mut shown = [Aspect::Red; 12];
        let mut tick = 0usize;
        for change in &script {
            let g = pool[change.slot % pool.len()];
            shown[g] = match change.aspect {
                0 => Aspect::Red,
                1 => Aspect::Yellow,
                2 => Aspect::Green,
                _ => match shown[g] { Aspect::Green => Aspect::Yellow, Aspect::Yellow => Aspect::Red, _ => Aspect::Green },
            };
            for _ in 0..change.hold {
                let mut violations = Vec::new();
                rules.observe_each(shown.map(AspectId::from), |v| if v.is_monitored() { violations.push(v) });
                let fault = monitor.observe(&shown.map(lamps));
                prop_assert_eq!(fault.is_some(), !violations.is_empty(), "tick {}: {:?} vs {:?}", tick, fault, violations);
                if let Some(fault) = fault {
                    prop_assert!(reported(fault, &violations), "tick {}: {:?} not in {:?}", tick, fault, violations);
                    return Ok(());
                }
                tick += 1;
            }
        }
    }
}
