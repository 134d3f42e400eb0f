//! The site supervisor on the shipped sites: the monitor card checked against the controller's
//! site at start, the flash and all-red of start-up, a red-yellow site taking over through its
//! red-yellow, a monitor trip latched in flash, and a flashing-yellow-arrow group shown as its
//! own aspect. Every tick's lamps are judged by the site's lamp-sequence rule set.

use std::path::Path;

use sotl_firmware::lamp_sequence::{LampRules, site_shown};
use sotl_firmware::safety::supervisor::MonitorSource;
use sotl_firmware::safety::{
    LampReading, MonitorProfile, MonitorProgram, SiteSupervisor, SiteSupervisorError, SiteSupervisorMode,
    StartupSequence,
};
use sotl_firmware::site::{
    Conflict, GroupId, GroupKind, GroupSet, Indication, Intersection, Millis, PermissiveDisplay, Phase,
    SignalGroup, TickLength, VehicleTiming,
};
use sotl_firmware::{
    ApproachDemand, FixedRng, Instant, Method, Params, PhaseController, Site, SiteDemand, Ticks,
};
use sotl_site_file::{SiteFile, read_path};

fn shipped(name: &str) -> SiteFile {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../sites").join(name);
    read_path(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn field_params() -> Params {
    // The paper's parameters at 10 ticks a second, as `sotl-sim run --site` scales them.
    let p = Params::PAPER;
    Params {
        period: Ticks(p.period.get() * 10),
        theta: p.theta * 10,
        phi_min: Ticks(p.phi_min.get() * 10),
        cutoff_min_green: Ticks(p.cutoff_min_green.get() * 10),
        yellow: Ticks(p.yellow.get() * 10),
        all_red: Ticks(p.all_red.get() * 10),
        max_green: Some(Ticks(600)),
        ..p
    }
}

fn controller(site: &Intersection, method: Method) -> PhaseController {
    PhaseController::new(method, field_params(), site, Site::default(), Instant(0), &mut FixedRng(0)).unwrap()
}

fn card(site: &Intersection) -> MonitorProgram {
    MonitorProgram::from_site(&site.safety_program().unwrap()).unwrap()
}

const STARTUP: StartupSequence = StartupSequence { flash: Ticks(20), all_red: Ticks(10) };

fn supervisor(site: &Intersection, method: Method, source: MonitorSource) -> SiteSupervisor {
    // TS2 timing needs a field tick; the paper site's abstract tick trips on the first.
    let profile =
        if site.tick() == TickLength::PAPER { MonitorProfile::Paper } else { MonitorProfile::Field };
    SiteSupervisor::new(controller(site, method), site, card(site), profile, STARTUP, source).unwrap()
}

/// Cars on every vehicle group, a press on every pedestrian group every 10 s.
fn busy(site: &Intersection, t: u32) -> SiteDemand {
    let mut d = SiteDemand::NONE;
    for (i, g) in site.groups().iter().enumerate() {
        let id = GroupId(i as u8);
        d = if g.is_pedestrian() {
            if t.is_multiple_of(100) { d.with_call(id) } else { d }
        } else {
            d.with_group(id, ApproachDemand { approaching: 3, near: 0, stopped: 3, ..ApproachDemand::NONE })
        };
    }
    d
}

#[test]
fn a_monitor_card_for_another_site_or_with_a_pair_left_out_refuses_to_start() {
    let four = shipped("four-phase.toml").intersection;
    let nema = shipped("nema-eight-phase.toml").intersection;
    let wrong_card = SiteSupervisor::new(
        controller(&four, Method::SotlPhase),
        &four,
        card(&nema),
        MonitorProfile::Field,
        STARTUP,
        MonitorSource::Commanded,
    );
    assert!(matches!(wrong_card, Err(SiteSupervisorError::MonitorCard(_))), "{wrong_card:?}");
    let mut jumper_cut = card(&four);
    let (n_t, e_t) = (GroupId(0), GroupId(2));
    assert!(jumper_cut.permit(n_t, e_t));
    let cut = SiteSupervisor::new(
        controller(&four, Method::SotlPhase),
        &four,
        jumper_cut,
        MonitorProfile::Field,
        STARTUP,
        MonitorSource::Commanded,
    );
    assert!(matches!(cut, Err(SiteSupervisorError::MonitorCard(_))), "{cut:?}");
    let other_site = SiteSupervisor::new(
        controller(&four, Method::SotlPhase),
        &nema,
        card(&nema),
        MonitorProfile::Field,
        STARTUP,
        MonitorSource::Commanded,
    );
    assert!(matches!(other_site, Err(SiteSupervisorError::NotTheControllersSite)), "{other_site:?}");
}

#[test]
fn start_up_flashes_each_group_in_its_mode_then_stops_every_group_before_any_green() {
    let site = shipped("four-phase.toml").intersection;
    let mut s = supervisor(&site, Method::SotlPhase, MonitorSource::Commanded);
    let first = s.step(Instant(0), &SiteDemand::NONE);
    let expected: Vec<Indication> = site.groups().iter().map(|g| g.flash.indication()).collect();
    assert_eq!(first.as_slice(), expected.as_slice());
    assert!(first.as_slice().contains(&Indication::FlashingYellow), "the main street flashes yellow");
    assert!(first.as_slice().contains(&Indication::Dark), "pedestrian heads are dark");
    for t in 1..20 {
        s.step(Instant(t), &SiteDemand::NONE);
    }
    // The all-red after a flash holds the flashing-yellow main street's intergreen (4 s yellow
    // and 1.5 s red clearance), longer than any red clearance (3 s of the crosswalks).
    assert_eq!(s.after_flash(), Ticks(55));
    for t in 20..75 {
        let lamps = s.step(Instant(t), &SiteDemand::NONE);
        assert!(
            lamps.as_slice().iter().all(|i| matches!(i, Indication::Red | Indication::DontWalk)),
            "tick {t}"
        );
    }
    let running = s.step(Instant(75), &SiteDemand::NONE);
    assert_eq!(s.mode(), SiteSupervisorMode::Running);
    assert!(running.as_slice().contains(&Indication::Green));
}

#[test]
fn a_red_yellow_site_takes_over_through_its_red_yellow_never_straight_to_green() {
    // Regression: the controller took over from the start-up's all-red with phase 0 green at
    // once, skipping the European red-yellow (it showed red, then green).
    let site = shipped("two-way-two-phase.toml").intersection;
    let GroupKind::Vehicle(VehicleTiming { red_yellow: Some(ry), .. }) = site.groups()[0].kind else {
        panic!("the two-way site's first group has a red-yellow")
    };
    let ry = site.tick().ticks(ry).unwrap().get();
    for method in [Method::SotlPhase, Method::Marching, Method::CutOff] {
        let mut s = supervisor(&site, method, MonitorSource::Commanded);
        let mut rules = LampRules::<32>::for_site(&site);
        let mut shown = Vec::new();
        for t in 0..400 {
            let lamps = s.step(Instant(t), &busy(&site, t));
            rules.observe(site_shown(lamps.as_slice())).unwrap_or_else(|v| panic!("{method}, tick {t}: {v}"));
            shown.push(lamps.as_slice().to_vec());
        }
        let first_go = shown
            .iter()
            .position(|l| {
                l.iter().any(|i| {
                    *i != Indication::Red
                        && *i != Indication::FlashingRed
                        && *i != Indication::FlashingYellow
                        && *i != Indication::Dark
                        && *i != Indication::DontWalk
                })
            })
            .unwrap();
        let g = shown[first_go].iter().position(|i| *i == Indication::RedYellow);
        assert!(g.is_some(), "{method}: the first go is a red-yellow, got {:?}", shown[first_go]);
        let g = g.unwrap();
        let run = shown[first_go..].iter().take_while(|l| l[g] == Indication::RedYellow).count() as u32;
        assert_eq!(run, ry, "{method}: the whole red-yellow");
        assert_eq!(shown[first_go + ry as usize][g], Indication::Green);
        assert_eq!(s.fault(), None);
    }
}

#[test]
fn every_method_on_every_shipped_site_runs_behind_the_supervisor_without_a_trip() {
    for name in ["paper.toml", "two-way-two-phase.toml", "four-phase.toml", "nema-eight-phase.toml"] {
        let site = shipped(name).intersection;
        let ticks_per_s = 1000 / site.tick().millis();
        for method in Method::ALL {
            let mut s = supervisor(&site, method, MonitorSource::Commanded);
            let mut rules = LampRules::<32>::for_site(&site);
            for t in 0..(300 * ticks_per_s) {
                let lamps = s.step(Instant(t), &busy(&site, t));
                rules
                    .observe(site_shown(lamps.as_slice()))
                    .unwrap_or_else(|v| panic!("{name}, {method}, tick {t}: {v}"));
            }
            assert_eq!(s.fault(), None, "{name}, {method}");
        }
    }
}

#[test]
fn an_injected_conflict_read_back_trips_the_monitor_into_a_latched_flash() {
    let file = shipped("four-phase.toml");
    let site = &file.intersection;
    let mut s = supervisor(site, Method::SotlPhase, MonitorSource::ReadBack);
    let (n_t, e_t) = (file.group("N_T").unwrap(), file.group("E_T").unwrap());
    let mut tripped_at = None;
    for t in 0..200 {
        let lamps = s.step(Instant(t), &busy(site, t));
        let mut readings: Vec<LampReading> =
            lamps.as_slice().iter().map(|i| LampReading::of_indication(*i)).collect();
        if t >= 100 {
            // A welded load switch: E_T's green lit while N_T runs its green.
            readings[e_t.index()] = LampReading { red: false, yellow: false, green: true };
        }
        if let Some(fault) = s.observe_readback(&readings) {
            tripped_at.get_or_insert((t, fault));
        }
    }
    let (t, fault) = tripped_at.expect("the monitor trips");
    // NEMA TS2: no trip at 200 ms or less, a trip by 500 ms.
    assert!((102..=104).contains(&t), "tripped at tick {t}");
    assert_eq!(fault.code(), 1, "a conflict: {fault}");
    let lamps = s.step(Instant(200), &busy(site, 200));
    assert_eq!(lamps.get(n_t), Some(Indication::FlashingYellow), "flash per the site's flash modes");
    assert!(matches!(s.mode(), SiteSupervisorMode::FailSafe(_)));
    assert!(!s.reset(Instant(201)), "a reset order never leaves the fail-safe");
    s.manual_reset();
    assert!(matches!(s.mode(), SiteSupervisorMode::StartupFlash { .. }));
}

/// A crossing with a flashing-yellow-arrow left turn: L turns left across O's through (a
/// permissive pair: L yields), X is the cross street. Phases: 0 = L protected, 1 = O with L
/// permissive, 2 = X.
fn arrow_site() -> (Intersection, GroupId, GroupId, GroupId) {
    let mut s = Intersection::new(TickLength::FIELD);
    let mut left = SignalGroup::vehicle(Millis(3000), Millis(1000));
    if let GroupKind::Vehicle(v) = &mut left.kind {
        v.permissive_display = PermissiveDisplay::FlashingYellowArrow;
    }
    let l = s.add_group(left).unwrap();
    let o = s.add_group(SignalGroup::vehicle(Millis(4000), Millis(1000))).unwrap();
    let x = s.add_group(SignalGroup::vehicle(Millis(4000), Millis(1000))).unwrap();
    s.set_conflict_pair(l, o, Conflict::Permissive).unwrap();
    s.set_conflict_pair(l, x, Conflict::Forbidden).unwrap();
    s.set_conflict_pair(o, x, Conflict::Forbidden).unwrap();
    s.fill_intergreens_from_clearances().unwrap();
    let set = |g: &[GroupId]| g.iter().fold(GroupSet::EMPTY, |s, g| s.with(*g).unwrap());
    for groups in [set(&[l]), set(&[o, l]), set(&[x])] {
        s.add_phase(Phase { groups, min_green: Millis(5000), max_green: None }).unwrap();
    }
    (s, l, o, x)
}

#[test]
fn a_flashing_yellow_arrow_is_its_own_aspect_while_its_partner_is_green_and_never_follows_a_green_arrow() {
    let (site, l, o, _) = arrow_site();
    let mut s = supervisor(&site, Method::Marching, MonitorSource::Commanded);
    let mut rules = LampRules::<32>::for_site(&site);
    let mut seen = Vec::new();
    for t in 0..3000 {
        let lamps = s.step(Instant(t), &busy(&site, t));
        rules.observe(site_shown(lamps.as_slice())).unwrap_or_else(|v| panic!("tick {t}: {v}"));
        seen.push((lamps.get(l).unwrap(), lamps.get(o).unwrap()));
    }
    assert_eq!(s.fault(), None);
    assert!(seen.iter().any(|(l, o)| *l == Indication::FlashingYellow && *o == Indication::Green));
    assert!(seen.iter().any(|(l, _)| *l == Indication::Green), "the protected arrow");
    assert!(
        seen.iter().all(|(l, o)| *l != Indication::Green || *o == Indication::Red),
        "a steady green arrow only while the through is red"
    );
    assert!(
        seen.windows(2).all(|w| !(w[0].0 == Indication::Green && w[1].0 == Indication::FlashingYellow)),
        "protected to permissive passes through the yellow"
    );
}
