//! Unit tests of the phase timing on small sites built in code.

use crate::FixedRng;
use crate::phase_control::{PhaseController, PhaseProgram, PhaseState, PhaseTiming, SiteDemand};
use crate::site::{
    Conflict, GroupId, GroupKind, GroupSet, Indication, Intersection, Millis, Phase, PhaseId, SignalGroup,
    TickLength,
};
use crate::time::Ticks;

type Small = Intersection<4, 4, 4>;

fn set(groups: &[u8]) -> GroupSet {
    GroupSet::from_bits(groups.iter().fold(0, |b, g| b | 1 << g))
}

/// Four vehicle groups, 0–2, 1–2 and 1–3 forbidden; tick 1 s, yellow 3 s, red clearance 2 s:
/// intergreens of 5 ticks. Phases {0, 1}, {2, 3} and {0, 3}: group 0 is an overlap of the
/// first and the last.
fn site(red_yellow: Option<u32>) -> Small {
    let mut s = Small::new(TickLength::PAPER);
    for _ in 0..4 {
        let mut g = SignalGroup::vehicle(Millis(3000), Millis(2000));
        if let GroupKind::Vehicle(v) = &mut g.kind {
            v.red_yellow = red_yellow.map(Millis);
        }
        s.add_group(g).unwrap();
    }
    for (a, b) in [(0, 2), (1, 2), (1, 3)] {
        s.set_conflict_pair(GroupId(a), GroupId(b), Conflict::Forbidden).unwrap();
    }
    s.fill_intergreens_from_clearances().unwrap();
    for groups in [&[0, 1][..], &[2, 3], &[0, 3]] {
        s.add_phase(Phase { groups: set(groups), min_green: Millis(4000), max_green: None }).unwrap();
    }
    s
}

fn timing(red_yellow: Option<u32>) -> PhaseTiming<4, 4> {
    PhaseTiming::green(PhaseProgram::from_site(&site(red_yellow)).unwrap(), PhaseId(0), Ticks::ZERO)
}

fn shown(t: &PhaseTiming<4, 4>) -> [Indication; 4] {
    let l = t.lamps();
    [0, 1, 2, 3].map(|g| l.get(GroupId(g)).unwrap())
}

#[test]
fn a_change_is_refused_before_the_minimum_green_and_to_the_green_phase_itself() {
    let mut t = timing(None);
    for _ in 0..3 {
        t.advance();
        assert!(!t.change_to(PhaseId(1)), "minimum green is 4 ticks");
    }
    t.advance();
    assert!(!t.change_to(PhaseId(0)));
    assert!(!t.change_to(PhaseId(7)), "a phase the site does not have");
    assert!(t.change_to(PhaseId(1)));
    assert_eq!(shown(&t), [Indication::Yellow, Indication::Yellow, Indication::Red, Indication::Red]);
    assert!(!t.change_to(PhaseId(2)), "a change under way is never redirected");
}

#[test]
fn entering_groups_wait_for_every_intergreen_and_the_phase_rests_when_all_are_green() {
    let mut t = timing(None);
    for _ in 0..4 {
        t.advance();
    }
    assert!(t.change_to(PhaseId(1)));
    let mut began = Vec::new();
    for tick in 1..=6 {
        if t.advance() {
            began.push(tick);
        }
        let s = shown(&t);
        let yellow = if tick < 3 { Indication::Yellow } else { Indication::Red };
        assert_eq!(s[0], yellow, "tick {tick}: a yellow of exactly 3");
        let green = if tick >= 5 { Indication::Green } else { Indication::Red };
        assert_eq!([s[2], s[3]], [green, green], "tick {tick}: intergreen 5 from 0 and 1");
    }
    assert_eq!(began, [5]);
    assert_eq!(t.state(), PhaseState::Green { phase: PhaseId(1), elapsed: Ticks(1) });
}

#[test]
fn a_group_in_both_phases_stays_green_across_the_change() {
    let mut t = timing(None);
    for _ in 0..4 {
        t.advance();
    }
    assert!(t.change_to(PhaseId(2)));
    assert_eq!(shown(&t)[0], Indication::Green, "the overlap keeps its green");
    assert_eq!(shown(&t)[1], Indication::Yellow);
    for _ in 0..5 {
        t.advance();
        assert_eq!(shown(&t)[0], Indication::Green);
    }
    assert_eq!(shown(&t)[3], Indication::Green, "3 waits for 1's intergreen of 5");
    assert_eq!(t.resting(), Some((PhaseId(2), Ticks::ZERO)));
}

#[test]
fn red_yellow_is_shown_inside_the_intergreen_so_the_green_starts_on_time() {
    let mut t = timing(Some(2000));
    for _ in 0..4 {
        t.advance();
    }
    assert!(t.change_to(PhaseId(1)));
    let mut groups_2 = Vec::new();
    for _ in 0..6 {
        t.advance();
        groups_2.push(shown(&t)[2]);
    }
    use Indication::*;
    // The yellow of 0 and 1 ends on tick 3; red-yellow on ticks 3 and 4; green on tick 5.
    assert_eq!(groups_2, [Red, Red, RedYellow, RedYellow, Green, Green]);
}

#[test]
fn a_joining_timing_holds_every_group_red_for_its_hold() {
    let program = PhaseProgram::from_site(&site(None)).unwrap();
    let mut t: PhaseTiming<4, 4> = PhaseTiming::all_stop(program, PhaseId(1), Ticks(3));
    let mut began = Vec::new();
    for tick in 1..=4 {
        if t.advance() {
            began.push(tick);
        }
    }
    assert_eq!(began, [3]);
}

#[test]
fn a_pedestrian_group_ends_its_walk_only_after_the_whole_walk() {
    let mut s = Intersection::<2, 2, 2>::new(TickLength::PAPER);
    let car = s.add_group(SignalGroup::vehicle(Millis(3000), Millis(1000))).unwrap();
    let walker = s
        .add_group(SignalGroup::pedestrian(crate::site::PedestrianTiming {
            walk: Millis(8000),
            flashing_dont_walk: Millis(10_000),
            red_clearance: Millis(2000),
            crossing_length: crate::site::Centimetres(1000),
        }))
        .unwrap();
    s.set_conflict_pair(car, walker, Conflict::Forbidden).unwrap();
    s.fill_intergreens_from_clearances().unwrap();
    s.add_phase(Phase { groups: set(&[1]), min_green: Millis(2000), max_green: None }).unwrap();
    s.add_phase(Phase { groups: set(&[0]), min_green: Millis(2000), max_green: None }).unwrap();
    let mut t: PhaseTiming<2, 2> =
        PhaseTiming::green(PhaseProgram::from_site(&s).unwrap(), PhaseId(0), Ticks::ZERO);
    for tick in 1..=8 {
        t.advance();
        assert_eq!(t.change_to(PhaseId(1)), tick == 8, "tick {tick}: the walk is 8 ticks");
    }
    assert_eq!(t.lamps().get(walker), Some(Indication::FlashingDontWalk));
    let mut green = None;
    for tick in 9..30 {
        t.advance();
        if green.is_none() && t.lamps().get(car) == Some(Indication::Green) {
            green = Some(tick);
        }
    }
    assert_eq!(green, Some(8 + 12), "flashing don't-walk 10 + red clearance 2");
}

#[test]
fn default_capacities_fit_a_board() {
    let controller = core::mem::size_of::<PhaseController>();
    let timing = core::mem::size_of::<PhaseTiming>();
    let demand = core::mem::size_of::<SiteDemand>();
    println!("size_of: PhaseController {controller}, PhaseTiming {timing}, SiteDemand {demand}");
    // 4 KiB of timing and program, plus the compared methods' per-phase red clocks (bounded
    // service), the event log's termination reason and the program's masks of the groups that
    // can hold each group's start (one `u64` per group, so a start is not checked against every
    // group), the compared methods' per-phase readings table (rewritten in place each
    // tick, so no such table is built on the stack while they decide) and the demand it was
    // last filled from (a tick with the same demand rewrites only its red clocks), and each
    // group's longest intergreen (a start is not checked against a group stopped that long):
    // about a third of the STM32F405 site controller's 16 KiB RAM budget.
    assert!(
        controller <= 5 * 1024 + 512,
        "a PhaseController with default capacities takes {controller} bytes"
    );
    // Five zone counts of two bytes per group (approach, near, queue, exit, downstream).
    assert!(demand <= 32 * 10 + 16, "a SiteDemand takes {demand} bytes");
}

#[test]
fn a_cycle_refuses_a_split_too_short_for_its_green_and_change_and_a_wrong_count() {
    use crate::phase_control::{CycleError, PhaseCycle};
    use crate::time::Instant;
    let program: PhaseProgram<4, 4> = PhaseProgram::from_site(&site(None)).unwrap();
    // Phase 0 needs its minimum green of 4 and the change 0 → 1 of 5.
    assert_eq!(program.transition(PhaseId(0), PhaseId(1)), Ticks(5));
    let splits = [Ticks(8), Ticks(20), Ticks(20)];
    assert_eq!(
        PhaseCycle::new(&program, &splits, Ticks::ZERO, Instant::ZERO),
        Err(CycleError::SplitTooShort(PhaseId(0)))
    );
    let splits = [Ticks(9), Ticks(20), Ticks(20)];
    let cycle = PhaseCycle::new(&program, &splits, Ticks(50), Instant::ZERO).unwrap();
    assert_eq!((cycle.cycle(), cycle.offset(), cycle.green_of(PhaseId(0))), (Ticks(49), Ticks(1), Ticks(4)));
    assert_eq!(
        PhaseCycle::new(&program, &splits[..2], Ticks::ZERO, Instant::ZERO),
        Err(CycleError::SplitCount)
    );
}

#[test]
fn a_site_that_does_not_validate_is_refused_with_its_error() {
    use crate::Params;
    use crate::method::Method;
    use crate::phase_control::PhaseControllerError;
    use crate::site::SiteError;
    use crate::time::Instant;
    let mut broken = site(None);
    broken.add_phase(Phase { groups: set(&[0, 2]), min_green: Millis(4000), max_green: None }).unwrap();
    let mut rng = FixedRng(0);
    let c = PhaseController::<4, 4>::new(
        Method::Marching,
        Params::PAPER,
        &broken,
        Default::default(),
        Instant(0),
        &mut rng,
    );
    assert_eq!(
        c.err(),
        Some(PhaseControllerError::Site(SiteError::PhaseHoldsForbiddenPair {
            phase: PhaseId(3),
            a: GroupId(0),
            b: GroupId(2)
        }))
    );
    let bad = Params { omega: 0, ..Params::PAPER };
    let c = PhaseController::<4, 4>::new(
        Method::SotlPlatoon,
        bad,
        &site(None),
        Default::default(),
        Instant(0),
        &mut rng,
    );
    assert!(matches!(c, Err(PhaseControllerError::Params(_))));
}

/// A main street (group 0), its parallel crosswalk (group 2, walk 7 s,
/// flashing don't-walk 6 s, red clearance 2 s) and a side street (group 1) that conflicts
/// with both; tick 1 s, yellow 3 s, red clearance 2 s. Phases {0, 2} and {1}.
fn crossing() -> Intersection<3, 2, 2> {
    crossing_on(TickLength::PAPER)
}

/// [`crossing`] counted in ticks of `tick`.
fn crossing_on(tick: TickLength) -> Intersection<3, 2, 2> {
    let mut s = Intersection::<3, 2, 2>::new(tick);
    let main = s.add_group(SignalGroup::vehicle(Millis(3000), Millis(2000))).unwrap();
    let side = s.add_group(SignalGroup::vehicle(Millis(3000), Millis(2000))).unwrap();
    let walk = s
        .add_group(SignalGroup::pedestrian(crate::site::PedestrianTiming {
            walk: Millis(7000),
            flashing_dont_walk: Millis(6000),
            red_clearance: Millis(2000),
            crossing_length: crate::site::Centimetres(600),
        }))
        .unwrap();
    s.set_conflict_pair(main, side, Conflict::Forbidden).unwrap();
    s.set_conflict_pair(side, walk, Conflict::Forbidden).unwrap();
    s.fill_intergreens_from_clearances().unwrap();
    s.add_phase(Phase { groups: set(&[0, 2]), min_green: Millis(4000), max_green: None }).unwrap();
    s.add_phase(Phase { groups: set(&[1]), min_green: Millis(4000), max_green: None }).unwrap();
    s
}

#[test]
fn a_reset_clears_every_group_through_its_own_clearance_and_holds_every_intergreen() {
    use crate::method::Method;
    use crate::time::Instant;
    use crate::{ApproachDemand, Params};
    use Indication::*;
    let site = crossing();
    let program: PhaseProgram<3, 2> = PhaseProgram::from_site(&site).unwrap();
    let cars = ApproachDemand { approaching: 12, near: 2, stopped: 3, exit_stopped: 0, downstream: 0 };
    let demand = (0..3).fold(SiteDemand::NONE, |d, g| d.with_group(GroupId(g), cars)).with_call(GroupId(2));
    let clearance = |shown: Indication| match shown {
        Yellow => Some(3),
        FlashingDontWalk => Some(6),
        _ => None,
    };
    for method in Method::ALL {
        // Resets on every tick of two cycles, in every state, and a second reset during the
        // clearance of every other one.
        for reset_at in 1..60u32 {
            let mut c = PhaseController::<3, 2>::new(
                method,
                Params::PAPER,
                &site,
                Default::default(),
                Instant(0),
                &mut FixedRng(0),
            )
            .unwrap();
            let mut before = c.lamps();
            let mut go_ended: [Option<u32>; 3] = [None; 3];
            let mut clearing_since: [u32; 3] = [0; 3];
            let mut took_over = None;
            for t in 0..reset_at + 60 {
                if t == reset_at || (reset_at % 2 == 0 && t == reset_at + 2) {
                    c.reset(Instant(t));
                }
                let lamps = c.step(Instant(t), &demand);
                if t > reset_at && took_over.is_none() && !c.is_clearing() {
                    took_over = Some(t);
                }
                for g in 0..3u8 {
                    let id = GroupId(g);
                    let (was, now) = (before.get(id).unwrap(), lamps.get(id).unwrap());
                    let context =
                        format!("{method}, reset at {reset_at}, tick {t}, group {g}: {was:?} -> {now:?}");
                    assert!(site.group(id).unwrap().may_follow(was, now), "{context}");
                    if was != now && clearance(now).is_some() {
                        clearing_since[usize::from(g)] = t;
                    }
                    if let Some(ticks) = clearance(was)
                        && was != now
                    {
                        assert_eq!(t - clearing_since[usize::from(g)], ticks, "{context}: a whole clearance");
                    }
                    let go = |i: Indication| matches!(i, Green | Walk);
                    if go(was) && !go(now) {
                        go_ended[usize::from(g)] = Some(t);
                    }
                    if go(now) && !go(was) {
                        for (i, ended) in go_ended.iter().enumerate() {
                            let intergreen = program.intergreen(GroupId(i as u8), id).get();
                            if let Some(ended) = ended {
                                assert!(
                                    t - ended >= intergreen,
                                    "{context}: intergreen {intergreen} from {i}"
                                );
                            }
                        }
                    }
                }
                before = lamps;
            }
            assert!(took_over.is_some(), "{method}, reset at {reset_at}: the rule takes over again");
        }
    }
}

#[test]
fn a_clearance_lets_a_red_yellow_run_into_its_green_and_then_clears_it() {
    use Indication::*;
    let mut t = timing(Some(2000));
    for _ in 0..4 {
        t.advance();
    }
    assert!(t.change_to(PhaseId(1)));
    for _ in 0..3 {
        t.advance();
    }
    assert_eq!(shown(&t)[2], RedYellow, "the change under way has started group 2");
    let mut group_2 = Vec::new();
    let mut ticks = 0;
    while !t.clear() {
        group_2.push(shown(&t)[2]);
        ticks += 1;
        assert!(ticks < 20, "the clearance ends");
    }
    // Red-yellow runs out (1 more tick), green for one tick, yellow 3, then red until its
    // intergreen of 5 has passed since its green ended.
    assert_eq!(group_2, [RedYellow, Green, Yellow, Yellow, Yellow, Red, Red]);
    assert!(t.signals().iter().all(|s| s.stage() == crate::phase_control::Stage::Stop));
}

#[test]
fn a_controller_rebuilt_in_place_over_a_used_one_is_the_one_new_builds() {
    use crate::method::Method;
    use crate::time::Instant;
    use crate::{ApproachDemand, Params};
    let site = crossing();
    let cars = ApproachDemand { approaching: 12, near: 2, stopped: 3, exit_stopped: 0, downstream: 0 };
    let demand = (0..3).fold(SiteDemand::NONE, |d, g| d.with_group(GroupId(g), cars)).with_call(GroupId(2));
    let new = |method| {
        PhaseController::<3, 2>::new(
            method,
            Params::PAPER,
            &site,
            Default::default(),
            Instant(7),
            &mut FixedRng(9),
        )
        .unwrap()
    };
    for (used, method) in Method::ALL.iter().zip(Method::ALL.iter().cycle().skip(1)) {
        let mut c = PhaseController::<3, 2>::new(
            *used,
            Params::PAPER,
            &site,
            Default::default(),
            Instant(0),
            &mut FixedRng(0),
        )
        .unwrap();
        for t in 0..40 {
            if t == 23 {
                c.reset(Instant(t));
            }
            c.step(Instant(t), &demand);
        }
        c.init(*method, Params::PAPER, &site, Default::default(), Instant(7), &mut FixedRng(9)).unwrap();
        assert_eq!(c, new(*method), "{method} rebuilt over a used {used}");
    }
}

#[test]
fn a_program_filled_in_place_is_from_sites_and_a_refused_site_writes_nothing() {
    let mut program = PhaseProgram::<3, 2>::EMPTY;
    program.fill_from_site(&crossing()).unwrap();
    let filled = PhaseProgram::from_site(&crossing()).unwrap();
    assert_eq!(program, filled);
    // Yellows of 3 s are off a 2 s tick: the site is refused before anything is written.
    let off_tick = crossing_on(TickLength::from_millis(2000).unwrap());
    assert!(program.fill_from_site(&off_tick).is_err());
    assert_eq!(program, filled);
}
