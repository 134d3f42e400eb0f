//! Every site file shipped in `firmware/sites/` reads and validates, and holds what its comments
//! say.

use std::path::Path;

use sotl_firmware::Ticks;
use sotl_firmware::site::{Conflict, PhaseOrder, SiteError, TickLength, TimeItem};
use sotl_site_file::{SiteFile, read_path};

fn shipped(name: &str) -> SiteFile {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../sites").join(name);
    read_path(&path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn every_shipped_site_validates() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../sites");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|entry| entry.unwrap().file_name().into_string().unwrap())
        .filter(|name| name.ends_with(".toml"))
        .collect();
    names.sort();
    assert_eq!(names, ["four-phase.toml", "nema-eight-phase.toml", "paper.toml", "two-way-two-phase.toml"]);
    for name in names {
        let site = shipped(&name);
        assert_eq!(site.intersection.validate(), Ok(()), "{name}");
        assert!(site.intersection.safety_program().is_ok(), "{name}");
    }
}

#[test]
fn the_paper_site_is_two_conflicting_groups_with_a_one_tick_intergreen() {
    let site = shipped("paper.toml");
    let (a, b) = (site.group("A").unwrap(), site.group("B").unwrap());
    assert_eq!(site.intersection.tick(), TickLength::PAPER);
    assert_eq!(site.intersection.groups().len(), 2);
    assert_eq!(site.intersection.phases().len(), 2);
    assert_eq!(site.intersection.detectors().len(), 8);
    let program = site.intersection.safety_program().unwrap();
    assert_eq!(program.conflict(a, b), Some(Conflict::Forbidden));
    assert_eq!(program.intergreen(a, b), Some(Ticks(1)));
    assert_eq!(program.intergreen(b, a), Some(Ticks(1)));
    assert_eq!(program.groups[0].clearance, Ticks(1));
}

#[test]
fn the_two_phase_site_has_permissive_opposing_approaches_and_its_matrix_intergreens() {
    let site = shipped("two-way-two-phase.toml");
    let g = |name| site.group(name).unwrap();
    let program = site.intersection.safety_program().unwrap();
    assert_eq!(program.conflict(g("N"), g("S")), Some(Conflict::Permissive));
    assert_eq!(program.conflict(g("N"), g("E")), Some(Conflict::Forbidden));
    assert_eq!(program.intergreen(g("N"), g("E")), Some(Ticks(50)));
    assert_eq!(program.intergreen(g("E"), g("N")), Some(Ticks(60)));
    assert_eq!(program.groups[0].red_yellow, Ticks(10));
    assert_eq!(site.intersection.phases().len(), 2);
}

#[test]
fn the_four_phase_site_protects_its_lefts_and_clears_its_pedestrians() {
    let site = shipped("four-phase.toml");
    let g = |name| site.group(name).unwrap();
    let program = site.intersection.safety_program().unwrap();
    assert_eq!(site.intersection.groups().len(), 12);
    assert_eq!(site.intersection.phases().len(), 4);
    assert_eq!(site.intersection.detectors().len(), 32);
    assert_eq!(program.conflict(g("N_L"), g("S_T")), Some(Conflict::Forbidden), "a protected left");
    assert_eq!(program.conflict(g("N_T"), g("P_W")), Some(Conflict::Permissive), "right turn yields");
    assert_eq!(program.intergreen(g("N_T"), g("E_T")), Some(Ticks(55)), "yellow 4 s + red 1.5 s");
    assert_eq!(program.intergreen(g("P_N"), g("E_L")), Some(Ticks(0)), "no conflict, no intergreen");
    assert_eq!(program.intergreen(g("P_N"), g("N_T")), Some(Ticks(180)), "flashing don't-walk 15 s + 3 s");
    let buttons = site.intersection.detectors().iter().filter(|d| !d.kind.senses_vehicles()).count();
    assert_eq!(buttons, 8);
}

#[test]
fn the_four_phase_site_does_not_fit_the_paper_tick() {
    let mut site = shipped("four-phase.toml").intersection;
    site.set_tick(TickLength::PAPER);
    // N_T's red clearance of 1.5 s is not a whole number of one-second ticks.
    assert_eq!(
        site.validate(),
        Err(SiteError::TimeNotOnTick(TimeItem::RedClearance(sotl_firmware::site::GroupId(0))))
    );
}

#[test]
fn the_nema_site_serves_every_phase_in_its_dual_ring_pairs() {
    let site = shipped("nema-eight-phase.toml");
    let g = |name| site.group(name).unwrap();
    assert_eq!(site.intersection.groups().len(), 13);
    assert_eq!(site.intersection.phases().len(), 8);
    assert_eq!(site.intersection.order(), PhaseOrder::DemandDriven);
    let program = site.intersection.safety_program().unwrap();
    // Within a ring, phases conflict; across the barrier, everything conflicts.
    assert_eq!(program.conflict(g("1"), g("2")), Some(Conflict::Forbidden));
    assert_eq!(program.conflict(g("5"), g("6")), Some(Conflict::Forbidden));
    assert_eq!(program.conflict(g("2"), g("4")), Some(Conflict::Forbidden));
    assert_eq!(program.conflict(g("2"), g("6")), Some(Conflict::None));
    assert_eq!(program.conflict(g("1"), g("6")), Some(Conflict::None));
    assert_eq!(program.intergreen(g("2"), g("4")), Some(Ticks(60)), "yellow 4 s + red clearance 2 s");
    let overlap = site.phase("1+6").unwrap();
    assert!(site.intersection.phases()[overlap.index()].groups.contains(g("OLA")));
}
