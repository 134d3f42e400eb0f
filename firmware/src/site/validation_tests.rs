//! One test per [`SiteError`] that [`Intersection::validate`] finds, each on a small site broken
//! in exactly one way.

use super::*;
use crate::time::Ticks;

type Small = Intersection<8, 4, 8>;

const A: GroupId = GroupId(0);
const B: GroupId = GroupId(1);
const WALK: GroupId = GroupId(2);

fn walker() -> PedestrianTiming {
    PedestrianTiming {
        walk: Millis(7000),
        flashing_dont_walk: Millis(10_000),
        red_clearance: Millis(2000),
        crossing_length: Centimetres(1000),
    }
}

/// Two conflicting vehicle groups and a pedestrian group crossing B, one phase each for A and
/// B (the walker with A), a stop-line loop per group and a push button.
fn valid() -> Small {
    let mut site = Small::new(TickLength::FIELD);
    site.set_min_intergreen(Millis(4000));
    site.add_group(SignalGroup::vehicle(Millis(3000), Millis(2000))).unwrap();
    site.add_group(SignalGroup::vehicle(Millis(3500), Millis(1500))).unwrap();
    site.add_group(SignalGroup::pedestrian(walker())).unwrap();
    site.set_conflict_pair(A, B, Conflict::Forbidden).unwrap();
    site.set_conflict_pair(WALK, B, Conflict::Forbidden).unwrap();
    site.set_conflict_pair(WALK, A, Conflict::Permissive).unwrap();
    site.fill_intergreens_from_clearances().unwrap();
    let set = |groups: &[GroupId]| groups.iter().fold(GroupSet::EMPTY, |s, g| s.with(*g).unwrap());
    let phase = |groups: &[GroupId]| Phase {
        groups: set(groups),
        min_green: Millis(5000),
        max_green: Some(Millis(40_000)),
    };
    site.add_phase(phase(&[A, WALK])).unwrap();
    site.add_phase(phase(&[B])).unwrap();
    site.add_detector(Detector { kind: DetectorKind::StopLine, group: A, lane: 1 }).unwrap();
    let advance = DetectorKind::Advance { distance: Centimetres(4000) };
    site.add_detector(Detector { kind: advance, group: B, lane: 1 }).unwrap();
    site.add_detector(Detector { kind: DetectorKind::PushButton, group: WALK, lane: 0 }).unwrap();
    site
}

fn vehicle_timing(site: &mut Small, id: GroupId) -> &mut VehicleTiming {
    match &mut site_groups(site)[id.index()].kind {
        GroupKind::Vehicle(v) => v,
        GroupKind::Pedestrian(_) => unreachable!("not a vehicle group"),
    }
}

fn site_groups(site: &mut Small) -> &mut [SignalGroup] {
    site.groups_mut_for_tests()
}

fn pedestrian_timing(site: &mut Small) -> &mut PedestrianTiming {
    match &mut site_groups(site)[WALK.index()].kind {
        GroupKind::Pedestrian(p) => p,
        GroupKind::Vehicle(_) => unreachable!("not a pedestrian group"),
    }
}

fn phase(site: &mut Small, index: usize) -> &mut Phase {
    &mut site.phases_mut_for_tests()[index]
}

#[test]
fn the_valid_site_validates_and_gives_its_safety_program_in_ticks() {
    let site = valid();
    assert_eq!(site.validate(), Ok(()));
    let program = site.safety_program().unwrap();
    assert_eq!(program.conflict(A, B), Some(Conflict::Forbidden));
    assert_eq!(program.conflict(WALK, A), Some(Conflict::Permissive));
    assert_eq!(program.intergreen(A, B), Some(Ticks(50)), "yellow 3 s + red clearance 2 s at 100 ms");
    assert_eq!(program.intergreen(WALK, B), Some(Ticks(120)), "flashing don't-walk 10 s + 2 s");
    assert_eq!(program.intergreen(WALK, A), Some(Ticks(0)), "a permissive pair needs none");
    assert_eq!(program.groups[1].clearance, Ticks(35));
    assert!(program.groups[2].pedestrian);
    assert_eq!(program.groups[2].walk, Ticks(70));
}

#[test]
fn default_capacities_fit_a_board() {
    let size = core::mem::size_of::<Intersection>();
    assert_eq!((Intersection::<32, 16, 64>::new(TickLength::FIELD)).groups().len(), 0);
    println!("size_of::<Intersection>() = {size}");
    assert!(size <= 5 * 1024, "an Intersection with default capacities takes {size} bytes");
    assert!(core::mem::size_of::<SiteError>() <= 4, "errors stay small");
}

#[test]
fn a_site_without_groups_is_refused() {
    assert_eq!(Small::new(TickLength::FIELD).validate(), Err(SiteError::NoGroups));
}

#[test]
fn a_time_off_the_tick_names_the_time() {
    let mut site = valid();
    vehicle_timing(&mut site, B).yellow = Millis(3550);
    assert_eq!(site.validate(), Err(SiteError::TimeNotOnTick(TimeItem::Yellow(B))));
    let mut site = valid();
    site.set_tick(TickLength::PAPER);
    assert_eq!(site.validate(), Err(SiteError::TimeNotOnTick(TimeItem::Yellow(B))));
    let mut site = valid();
    phase(&mut site, 1).max_green = Some(Millis(40_050));
    assert_eq!(site.validate(), Err(SiteError::TimeNotOnTick(TimeItem::MaxGreen(PhaseId(1)))));
    let mut site = valid();
    site.set_intergreen(A, B, Millis(5050)).unwrap();
    assert_eq!(site.validate(), Err(SiteError::TimeNotOnTick(TimeItem::Intergreen(A, B))));
}

#[test]
fn a_zero_yellow_is_refused() {
    let mut site = valid();
    vehicle_timing(&mut site, A).yellow = Millis::ZERO;
    assert_eq!(site.validate(), Err(SiteError::ZeroYellow(A)));
}

#[test]
fn pedestrian_times_below_the_minimums_are_refused() {
    let mut site = valid();
    pedestrian_timing(&mut site).walk = Millis(6000);
    assert_eq!(site.validate(), Err(SiteError::WalkTooShort(WALK)));
    let mut site = valid();
    pedestrian_timing(&mut site).crossing_length = Centimetres(1200); // 11.2 s at 1.07 m/s
    assert_eq!(site.validate(), Err(SiteError::PedestrianClearanceTooShort(WALK)));
}

#[test]
fn an_unsuited_flash_mode_is_refused() {
    let mut site = valid();
    site_groups(&mut site)[WALK.index()].flash = FlashMode::Yellow;
    assert_eq!(site.validate(), Err(SiteError::FlashModeUnsuited(WALK)));
}

#[test]
fn a_self_conflict_and_an_asymmetric_matrix_are_refused() {
    let mut site = valid();
    site.set_conflict(B, B, Conflict::Forbidden).unwrap();
    assert_eq!(site.validate(), Err(SiteError::SelfConflict(B)));
    let mut site = valid();
    site.set_conflict(B, A, Conflict::Permissive).unwrap();
    assert_eq!(site.validate(), Err(SiteError::AsymmetricConflict { a: A, b: B }));
}

#[test]
fn intergreens_are_required_for_forbidden_pairs_only_and_never_short() {
    let mut site = valid();
    site.clear_intergreen_for_tests(B, WALK);
    assert_eq!(site.validate(), Err(SiteError::IntergreenMissing { from: B, to: WALK }));
    let mut site = valid();
    site.set_intergreen(B, A, Millis(3000)).unwrap();
    assert_eq!(site.validate(), Err(SiteError::IntergreenBelowClearance { from: B, to: A }));
    let mut site = valid();
    site.set_intergreen(B, A, Millis(3500)).unwrap();
    assert_eq!(site.validate(), Err(SiteError::IntergreenBelowMinimum { from: B, to: A }));
    let mut site = valid();
    site.set_conflict_pair(A, WALK, Conflict::None).unwrap();
    site.set_intergreen(A, WALK, Millis(4000)).unwrap();
    assert_eq!(site.validate(), Err(SiteError::IntergreenWithoutConflict { from: A, to: WALK }));
}

#[test]
fn phases_must_be_non_empty_known_timed_and_free_of_forbidden_pairs() {
    let mut site = valid();
    phase(&mut site, 0).groups = GroupSet::EMPTY;
    assert_eq!(site.validate(), Err(SiteError::EmptyPhase(PhaseId(0))));
    let mut site = valid();
    phase(&mut site, 1).groups = GroupSet::from_bits(0b1_0010);
    assert_eq!(
        site.validate(),
        Err(SiteError::PhaseHasUnknownGroup { phase: PhaseId(1), group: GroupId(4) })
    );
    let mut site = valid();
    phase(&mut site, 1).min_green = Millis::ZERO;
    assert_eq!(site.validate(), Err(SiteError::ZeroMinGreen(PhaseId(1))));
    let mut site = valid();
    phase(&mut site, 1).max_green = Some(Millis(4000));
    assert_eq!(site.validate(), Err(SiteError::MaxGreenBelowMinGreen(PhaseId(1))));
    let mut site = valid();
    phase(&mut site, 0).groups = GroupSet::from_bits(0b011);
    assert_eq!(site.validate(), Err(SiteError::PhaseHoldsForbiddenPair { phase: PhaseId(0), a: A, b: B }));
}

#[test]
fn a_permissive_pair_may_share_a_phase() {
    let site = valid();
    assert!(site.phases()[0].groups.contains(A) && site.phases()[0].groups.contains(WALK));
    assert_eq!(site.conflict(A, WALK), Some(Conflict::Permissive));
    assert_eq!(site.validate(), Ok(()));
}

#[test]
fn a_group_in_no_phase_is_refused() {
    let mut site = valid();
    phase(&mut site, 0).groups = GroupSet::EMPTY.with(A).unwrap();
    assert_eq!(site.validate(), Err(SiteError::GroupInNoPhase(WALK)));
}

#[test]
fn loops_must_point_at_a_group_of_their_kind() {
    let mut site = valid();
    site.detectors_mut_for_tests()[1].group = GroupId(5);
    assert_eq!(site.validate(), Err(SiteError::LoopWithoutGroup(LoopId(1))));
    let mut site = valid();
    site.detectors_mut_for_tests()[2].group = A;
    assert_eq!(site.validate(), Err(SiteError::PushButtonOnVehicleGroup(LoopId(2))));
    let mut site = valid();
    site.detectors_mut_for_tests()[0].group = WALK;
    assert_eq!(site.validate(), Err(SiteError::VehicleLoopOnPedestrianGroup(LoopId(0))));
}

#[test]
fn every_error_names_what_is_wrong() {
    let e = SiteError::PhaseHoldsForbiddenPair { phase: PhaseId(0), a: A, b: B };
    assert_eq!(e.to_string(), "phase 0 holds group 0 and group 1, which may never be green together");
    let e = SiteError::TimeNotOnTick(TimeItem::Intergreen(A, B));
    assert_eq!(e.to_string(), "the intergreen from group 0 to group 1 is not a whole number of ticks");
}

mod random_sites {
    use super::*;
    use proptest::collection::vec;
    use proptest::prelude::*;

    type Random = Intersection<8, 16, 8>;

    /// A random site of `n` vehicle groups: conflicts from `cells` (made symmetric unless
    /// `asymmetric`), clearance intergreens if `fill`, a few explicit intergreens, a phase per
    /// group and more phases from random bit masks.
    fn random_site(
        n: usize,
        cells: &[u8],
        asymmetric: bool,
        fill: bool,
        extra: &[(usize, usize, u32)],
        masks: &[u8],
    ) -> Random {
        let mut site = Random::new(TickLength::FIELD);
        site.set_min_intergreen(Millis(3000));
        for i in 0..n {
            let yellow = Millis(3000 + 100 * (i as u32 % 4));
            site.add_group(SignalGroup::vehicle(yellow, Millis(1000))).unwrap();
        }
        let relation =
            |c: u8| [Conflict::None, Conflict::Permissive, Conflict::Forbidden][usize::from(c % 3)];
        for i in 0..n {
            for j in i + 1..n {
                let c = relation(cells[i * 8 + j]);
                site.set_conflict_pair(GroupId(i as u8), GroupId(j as u8), c).unwrap();
            }
        }
        if asymmetric {
            site.set_conflict(GroupId(1), GroupId(0), relation(cells[63])).unwrap();
        }
        if fill {
            site.fill_intergreens_from_clearances().unwrap();
        }
        for &(i, j, t) in extra {
            let _ = site.set_intergreen(GroupId((i % n) as u8), GroupId((j % n) as u8), Millis(t * 50));
        }
        let singles = (0..n).map(|i| 1u8 << i);
        for mask in singles.chain(masks.iter().copied()) {
            let groups = GroupSet::from_bits(u64::from(mask) & ((1 << n) - 1));
            site.add_phase(Phase { groups, min_green: Millis(5000), max_green: None }).unwrap();
        }
        site
    }

    proptest! {
        #[test]
        fn a_site_that_validates_keeps_every_rule_of_the_model(
            n in 2usize..8,
            cells in vec(any::<u8>(), 64),
            asymmetric in any::<bool>(),
            fill in any::<bool>(),
            extra in vec((0usize..8, 0usize..8, 0u32..200), 0..2),
            masks in vec(any::<u8>(), 0..3),
        ) {
            let site = random_site(n, &cells, asymmetric, fill, &extra, &masks);
            let Ok(program) = site.safety_program() else { return Ok(()) };
            let ids = || (0..n).map(|i| GroupId(i as u8));
            for a in ids() {
                prop_assert!(site.phases().iter().any(|p| p.groups.contains(a)), "{a} is served");
                for b in ids() {
                    prop_assert_eq!(program.conflict(a, b), program.conflict(b, a));
                    if program.conflict(a, b) == Some(Conflict::Forbidden) {
                        let ig = program.intergreen(a, b).unwrap();
                        prop_assert!(ig >= program.groups[a.index()].clearance, "{a} -> {b} covers the yellow");
                        prop_assert!(ig >= Ticks(30), "{a} -> {b} is at least the minimum");
                        for phase in site.phases() {
                            prop_assert!(!(phase.groups.contains(a) && phase.groups.contains(b)));
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn the_random_sites_include_valid_ones() {
        // The property above is not vacuous: a symmetric, filled site with one phase per group
        // validates.
        let cells = [2u8; 64];
        let site = random_site(4, &cells, false, true, &[], &[]);
        assert_eq!(site.validate(), Ok(()));
    }
}
