//! The site node on the shipped sites, driven as the master drives it: a sync and this node's
//! detector pages every tick, its lamp pages back. Every lamp state it hands out is judged by
//! the site's lamp-sequence rule set, the lamp pages carry the lamps it hands out, and the
//! node's lamps are those of the site supervisor stepped directly on the same samples.

use std::path::Path;

use proptest::prelude::*;
use sotl_firmware::detector::{SiteLoops, SiteLoopsConfig};
use sotl_firmware::lamp_sequence::{LampRules, site_shown};
use sotl_firmware::safety::supervisor::MonitorSource;
use sotl_firmware::safety::{
    MonitorProfile, MonitorProgram, SiteSupervisor, SiteSupervisorError, SiteSupervisorMode, StartupSequence,
};
use sotl_firmware::site::{Centimetres, Indication, Intersection, TickLength};
use sotl_firmware::{ApproachDemand, Instant, Method, Params, PhaseController, Site, Ticks};
use sotl_firmware_node::clock::Millis;
use sotl_firmware_node::node::LocalStart;
use sotl_firmware_node::rng::SplitMix64;
use sotl_firmware_node::site_node::site_wire::indication_of;
use sotl_firmware_node::site_node::{SiteDetectorSource, SiteNode, SiteNodeConfig, SiteNodeError};
use sotl_protocol::frames::site_detectors::{self, DETECTORS_PER_PAGE};
use sotl_protocol::frames::{site_lamp_state, status, sync};
use sotl_protocol::{AliveCounter, FaultFlags, Message, Mode, NodeId, Page, TickEcho};
use sotl_site_file::{SiteFile, read_path};

fn shipped(name: &str) -> SiteFile {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../sites").join(name);
    read_path(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn card(site: &Intersection) -> MonitorProgram {
    MonitorProgram::from_site(&site.safety_program().unwrap()).unwrap()
}

const NODE: u8 = 9;

fn config(site: &Intersection, method: Method) -> SiteNodeConfig {
    let k = 1000 / site.tick().millis();
    let p = Params::PAPER;
    SiteNodeConfig {
        node: NodeId::new(NODE).unwrap(),
        method,
        params: Params {
            period: Ticks(p.period.get() * k),
            theta: p.theta * k,
            phi_min: Ticks(p.phi_min.get() * k),
            cutoff_min_green: Ticks(p.cutoff_min_green.get() * k),
            yellow: Ticks(p.yellow.get() * k),
            all_red: Ticks(p.all_red.get() * k),
            max_green: Some(Ticks(60 * k)),
            ..p
        },
        position: Site::default(),
        profile: if site.tick() == TickLength::PAPER { MonitorProfile::Paper } else { MonitorProfile::Field },
        source: MonitorSource::Commanded,
        startup: StartupSequence { flash: Ticks(2 * k), all_red: Ticks(k) },
        loops: SiteLoopsConfig {
            standing: Ticks(2 * k),
            zone_clearance: Ticks(10 * k),
            vehicle_spacing: Centimetres(750),
            recall: ApproachDemand { approaching: 5, near: 0, stopped: 3, ..ApproachDemand::NONE },
        },
        seed: 7,
        detectors: SiteDetectorSource::Frames,
        local_start: LocalStart::AfterSyncLoss,
        sync_timeout_ms: 1000,
        detector_timeout_ms: 50,
        heartbeat_ticks: 10,
    }
}

/// The master's side of the bus for one node: syncs and detector pages with their counters.
struct Master {
    sync_counter: AliveCounter,
    detector_counter: AliveCounter,
    detectors: usize,
}

impl Master {
    fn new(detectors: usize) -> Master {
        Master { sync_counter: AliveCounter::ZERO, detector_counter: AliveCounter::ZERO, detectors }
    }

    fn sync(&mut self, tick: u32) -> sync::Repr {
        self.sync_counter = self.sync_counter.next();
        sync::Repr { counter: self.sync_counter, tick, period_ms: 100, ..Default::default() }
    }

    fn pages(&mut self, tick: u32, presence: u64, fault: u64) -> Vec<site_detectors::Repr> {
        let pages = Page::count_for(self.detectors, DETECTORS_PER_PAGE).unwrap();
        (0..pages)
            .map(|p| {
                self.detector_counter = self.detector_counter.next();
                let shift = u32::from(p) * 16;
                site_detectors::Repr {
                    node: NodeId::new(NODE).unwrap(),
                    counter: self.detector_counter,
                    page: Page::new(p).unwrap(),
                    last: p + 1 == pages,
                    card_fault: false,
                    presence: (presence >> shift) as u16,
                    fault: (fault >> shift) as u16,
                    tick: TickEcho::of(tick),
                }
            })
            .collect()
    }
}

/// What one tick of the node gave back.
struct Answer {
    lamps: Vec<Indication>,
    pages: Vec<site_lamp_state::Repr>,
    statuses: Vec<status::Repr>,
}

fn drain(node: &mut SiteNode) -> Answer {
    let mut answer = Answer { lamps: Vec::new(), pages: Vec::new(), statuses: Vec::new() };
    while let Some(l) = node.poll_lamps() {
        answer.lamps = l.as_slice().to_vec();
    }
    while let Some(f) = node.poll_transmit() {
        match Message::parse(&f).unwrap() {
            Message::SiteLampState(p) => answer.pages.push(p),
            Message::Status(s) => answer.statuses.push(s),
            _ => {}
        }
    }
    answer
}

/// Random presence on every detector, one tick's sample per entry.
fn samples(seed: u64, ticks: usize, detectors: usize) -> Vec<u64> {
    let mut rng = SplitMix64::new(seed);
    let mask = if detectors >= 64 { u64::MAX } else { (1u64 << detectors) - 1 };
    (0..ticks)
        .map(|_| {
            use rand_core::TryRng;
            let a = rng.try_next_u64().unwrap();
            let b = rng.try_next_u64().unwrap();
            // About one detector in four occupied.
            a & b & mask
        })
        .collect()
}

fn run_node(file: &SiteFile, method: Method, presence: &[u64]) -> Vec<Vec<Indication>> {
    let site = &file.intersection;
    let mut node: SiteNode = SiteNode::new(&config(site, method), site, card(site)).unwrap();
    let mut master = Master::new(site.detectors().len());
    let mut rules = LampRules::<32>::for_site(site);
    let mut shown = Vec::new();
    for (t, bits) in presence.iter().enumerate() {
        let t = t as u32;
        let now = Millis::new(100 * t);
        node.handle_message(now, Message::Sync(master.sync(t)));
        for page in master.pages(t, *bits, 0) {
            node.handle_frame(now, &page.emit());
        }
        let answer = drain(&mut node);
        assert!(!answer.lamps.is_empty(), "tick {t} stepped");
        rules.observe(site_shown(&answer.lamps)).unwrap_or_else(|v| panic!("{method}, tick {t}: {v}"));
        let from_pages: Vec<Indication> =
            answer.pages.iter().flat_map(|p| p.aspects.map(indication_of)).take(answer.lamps.len()).collect();
        assert_eq!(from_pages, answer.lamps, "tick {t}: the lamp pages carry the lamps handed out");
        assert_eq!(answer.pages.len(), answer.lamps.len().div_ceil(8));
        assert!(answer.pages.iter().all(|p| p.tick.matches(t)));
        assert!(answer.pages.last().unwrap().last);
        shown.push(answer.lamps);
    }
    assert_eq!(node.stats().dropped(), 0);
    assert_eq!(node.supervisor().fault(), None);
    shown
}

/// The same samples through the site supervisor and the loop front end, stepped directly.
fn run_direct(file: &SiteFile, method: Method, presence: &[u64]) -> Vec<Vec<Indication>> {
    let site = &file.intersection;
    let c = config(site, method);
    let mut rng = SplitMix64::new(c.seed);
    let controller = PhaseController::new(method, c.params, site, c.position, Instant(0), &mut rng).unwrap();
    let mut s = SiteSupervisor::new(controller, site, card(site), c.profile, c.startup, c.source).unwrap();
    let mut loops: SiteLoops = SiteLoops::new(site, c.loops);
    presence
        .iter()
        .enumerate()
        .map(|(t, bits)| s.step(Instant(t as u32), &loops.sample(*bits, 0, false)).as_slice().to_vec())
        .collect()
}

#[test]
fn the_four_phase_node_answers_every_tick_with_its_lamp_pages_and_they_match_a_direct_run() {
    let file = shipped("four-phase.toml");
    let presence = samples(1, 1200, file.intersection.detectors().len());
    for method in Method::ALL {
        let over_bus = run_node(&file, method, &presence);
        assert_eq!(over_bus, run_direct(&file, method, &presence), "{method}");
        assert!(over_bus.iter().any(|l| l.contains(&Indication::Walk)), "{method}: a walk is served");
    }
}

#[test]
fn every_shipped_site_runs_on_the_node_with_every_lamp_judged() {
    for name in ["paper.toml", "two-way-two-phase.toml", "nema-eight-phase.toml"] {
        let file = shipped(name);
        let presence = samples(2, 600, file.intersection.detectors().len());
        for method in [Method::SotlPlatoon, Method::CutOff, Method::NoCorr] {
            assert_eq!(
                run_node(&file, method, &presence),
                run_direct(&file, method, &presence),
                "{name} {method}"
            );
        }
    }
}

#[test]
fn a_monitor_card_of_another_site_refuses_to_start_the_node() {
    let four = shipped("four-phase.toml").intersection;
    let nema = shipped("nema-eight-phase.toml").intersection;
    let refused = SiteNode::<32, 16, 64>::new(&config(&four, Method::SotlPhase), &four, card(&nema));
    assert!(matches!(refused, Err(SiteNodeError::Supervisor(SiteSupervisorError::MonitorCard(_)))));
}

#[test]
fn a_node_built_in_place_answers_every_tick_as_the_node_new_builds() {
    let file = shipped("four-phase.toml");
    let site = &file.intersection;
    for method in [Method::NoCorr, Method::SotlPhase] {
        let mut by_value: SiteNode = SiteNode::new(&config(site, method), site, card(site)).unwrap();
        // A slot as a board's static is: uninitialised storage the node is built in.
        let mut slot = Box::new(std::mem::MaybeUninit::<SiteNode>::uninit());
        let in_place = SiteNode::new_in(&mut slot, &config(site, method), site, card(site)).unwrap();
        let (mut a, mut b) = (Master::new(site.detectors().len()), Master::new(site.detectors().len()));
        for (t, bits) in samples(7, 600, site.detectors().len()).into_iter().enumerate() {
            let t = t as u32;
            let now = Millis::new(100 * t);
            for (node, master) in [(&mut by_value, &mut a), (&mut *in_place, &mut b)] {
                node.handle_message(now, Message::Sync(master.sync(t)));
                for page in master.pages(t, bits, 0) {
                    node.handle_frame(now, &page.emit());
                }
            }
            let (x, y) = (drain(&mut by_value), drain(in_place));
            assert!(!x.lamps.is_empty(), "{method}, tick {t} stepped");
            assert_eq!(x.lamps, y.lamps, "{method}, tick {t}: lamps");
            assert_eq!(x.pages, y.pages, "{method}, tick {t}: lamp pages");
            assert_eq!(x.statuses, y.statuses, "{method}, tick {t}: status frames");
        }
    }
}

#[test]
fn a_site_with_more_detectors_than_the_node_holds_is_refused_in_place_too() {
    let site = shipped("four-phase.toml").intersection;
    let mut slot = std::mem::MaybeUninit::<SiteNode<32, 16, 8>>::uninit();
    let refused = SiteNode::new_in(&mut slot, &config(&site, Method::SotlPhase), &site, card(&site));
    assert!(matches!(refused, Err(SiteNodeError::TooLargeForTheBus)));
}

#[test]
fn a_tick_whose_last_page_is_lost_steps_at_its_timeout_on_recall_and_says_so() {
    let file = shipped("four-phase.toml");
    let site = &file.intersection;
    let mut node: SiteNode = SiteNode::new(&config(site, Method::SotlPhase), site, card(site)).unwrap();
    let mut master = Master::new(site.detectors().len());
    for t in 0..9 {
        let now = Millis::new(100 * t);
        node.handle_message(now, Message::Sync(master.sync(t)));
        let pages = master.pages(t, 0, 0);
        assert_eq!(pages.len(), 2, "32 detectors, two pages");
        // Tick 5's second page is lost.
        for page in pages.iter().take(if t == 5 { 1 } else { 2 }) {
            node.handle_frame(now, &page.emit());
        }
        if t == 5 {
            assert!(drain(&mut node).lamps.is_empty(), "tick 5 waits for its last page");
            let deadline = node.poll_timeout().unwrap();
            node.handle_timeout(deadline);
            let late = drain(&mut node);
            assert!(!late.lamps.is_empty(), "tick 5 steps at its timeout");
            assert!(node.status().faults.contains(FaultFlags::DETECTOR_FRAMES_MISSING));
        } else {
            drain(&mut node);
        }
    }
    assert!(!node.status().faults.contains(FaultFlags::DETECTOR_FRAMES_MISSING), "the pages came back");
    assert_eq!(node.status().mode, Mode::Startup, "2 s flash and 3 s all-red: still starting");
}

#[test]
fn a_flash_order_flashes_and_the_node_comes_back_through_the_all_red() {
    let file = shipped("two-way-two-phase.toml");
    let site = &file.intersection;
    let mut node: SiteNode = SiteNode::new(&config(site, Method::SotlPhase), site, card(site)).unwrap();
    let mut master = Master::new(site.detectors().len());
    let mut rules = LampRules::<32>::for_site(site);
    for t in 0..900u32 {
        let now = Millis::new(100 * t);
        let mut s = master.sync(t);
        s.flash = (400..420).contains(&t);
        node.handle_message(now, Message::Sync(s));
        for page in master.pages(t, 0b1010_1010, 0) {
            node.handle_frame(now, &page.emit());
        }
        let answer = drain(&mut node);
        rules.observe(site_shown(&answer.lamps)).unwrap_or_else(|v| panic!("tick {t}: {v}"));
        if (400..420).contains(&t) {
            assert!(answer.lamps.iter().all(|i| matches!(
                i,
                Indication::FlashingRed | Indication::FlashingYellow | Indication::Dark
            )));
        }
    }
    assert_eq!(node.supervisor().mode(), SiteSupervisorMode::Running);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, failure_persistence: None, ..ProptestConfig::default() })]

    /// Random presence, lost and repeated pages and random faults never make the node hand out
    /// lamps the rule set refuses, and never trip its monitor.
    #[test]
    fn random_pages_faults_and_losses_never_break_the_lamp_sequence(
        seed in any::<u64>(),
        method in 0usize..7,
        losses in proptest::collection::vec((0u32..600, 0u8..3), 0..20),
    ) {
        let file = shipped("four-phase.toml");
        let site = &file.intersection;
        let method = Method::ALL[method];
        let mut node: SiteNode = SiteNode::new(&config(site, method), site, card(site)).unwrap();
        let mut master = Master::new(site.detectors().len());
        let mut rules = LampRules::<32>::for_site(site);
        let presence = samples(seed, 600, site.detectors().len());
        for (t, bits) in presence.iter().enumerate() {
            let t = t as u32;
            let now = Millis::new(100 * t);
            node.handle_message(now, Message::Sync(master.sync(t)));
            let fault = if t % 97 < 5 { 1u64 << (seed % 32) } else { 0 };
            let mut pages = master.pages(t, *bits, fault);
            for (at, what) in &losses {
                if *at == t {
                    match what {
                        0 if !pages.is_empty() => { pages.remove(0); }
                        1 if !pages.is_empty() => { let p = pages[0]; pages.push(p); }
                        _ => pages.clear(),
                    }
                }
            }
            for page in pages {
                node.handle_frame(now, &page.emit());
            }
            if let Some(deadline) = node.poll_timeout()
                && deadline.since(now) <= 100
            {
                node.handle_timeout(deadline);
            }
            while let Some(l) = node.poll_lamps() {
                let shown = l.as_slice().to_vec();
                prop_assert!(rules.observe(site_shown(&shown)).is_ok(), "{method}, tick {t}: {:?}", rules.observe(site_shown(&shown)));
            }
            while node.poll_transmit().is_some() {}
        }
        prop_assert_eq!(node.supervisor().fault(), None);
    }
}

#[test]
fn the_four_phase_hil_scenarios_pass_on_the_native_node() {
    use sotl_firmware_node::site_scenarios::{SiteNames, run_all};
    let file = shipped("four-phase.toml");
    let groups: Vec<&str> = file.group_names.iter().map(String::as_str).collect();
    let detectors: Vec<&str> = file.loop_names.iter().map(String::as_str).collect();
    let mut verdicts = Vec::new();
    run_all(&file.intersection, &SiteNames { groups: &groups, detectors: &detectors }, |v| verdicts.push(v));
    for v in &verdicts {
        println!("site-hil\t{}\t{}\t{}", v.name, if v.passed { "pass" } else { "FAIL" }, v.tick);
    }
    assert_eq!(verdicts.len(), 4);
    assert!(verdicts.iter().all(|v| v.passed), "{verdicts:?}");
}

#[test]
fn a_site_node_sized_to_the_largest_shipped_site_fits_a_board() {
    use sotl_firmware::site::Intersection;
    // nema-eight-phase: 13 groups, 8 phases, 33 detectors; four-phase: 12, 4, 32.
    let largest = std::mem::size_of::<SiteNode<13, 8, 33>>() + std::mem::size_of::<Intersection<13, 8, 33>>();
    let four = std::mem::size_of::<SiteNode<12, 4, 32>>() + std::mem::size_of::<Intersection<12, 4, 32>>();
    println!("site node and site: nema-eight-phase {largest} B, four-phase {four} B (64-bit host)");
    assert!(largest < 8 * 1024, "{largest} B: more than half the board's RAM budget");
}
