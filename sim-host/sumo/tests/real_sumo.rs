//! Against a real `sumo` from the project's virtual environment (`tools/python-env.sh`): the
//! TraCI client, the sites built from real networks, and a short co-simulation. Each test says
//! loudly that it was skipped when `.venv` has no SUMO.

mod common;

use std::path::{Path, PathBuf};

use sotl_firmware::Method;
use sotl_sumo::controller_link::BusChoice;
use sotl_sumo::cosim::{self, ControllerChoice, RunConfig};
use sotl_sumo::error::SumoError;
use sotl_sumo::loop_layout;
use sotl_sumo::network::Network;
use sotl_sumo::one_way_grid::OneWayGrid;
use sotl_sumo::own_program::SumoType;
use sotl_sumo::site_from_program::LightSite;
use sotl_sumo::stepping::Backend;
use sotl_sumo::sumo_home::SumoHome;

use common::{scratch, sumo};
use sotl_sumo::sumo_process::SumoProcess;
use sotl_sumo::traci::TraciError;
use sotl_sumo::traci::quiet_lanes::{self, QuietLanes, WatchedLane};
use sotl_sumo::traci::step_presence::{LoopGets, LoopRead};
use sotl_sumo::two_way_grid::TwoWayGrid;

fn small_grid(sumo: &SumoHome, dir: &Path) -> (PathBuf, PathBuf) {
    let grid = OneWayGrid { size: 3, ..OneWayGrid::PAPER };
    let net = dir.join("grid3.net.xml");
    grid.generate(sumo, &net).unwrap_or_else(|e| panic!("{e}"));
    let routes = dir.join("grid3.rou.xml");
    std::fs::write(&routes, grid.demand(600.0, 0, 300)).unwrap_or_else(|e| panic!("{e}"));
    (net, routes)
}

/// SUMO on the small grid with one loop, `probe`, at the stop line of the east-bound lane into
/// `B1`.
fn probe_sumo(sumo: &SumoHome, dir: &Path) -> SumoProcess {
    let (net, routes) = small_grid(sumo, dir);
    let network = Network::read(&net).unwrap_or_else(|e| panic!("{e}"));
    let loops = [loop_layout::LoopSpec {
        id: "probe".into(),
        group: 0,
        lane: "A1B1_0".into(),
        lane_number: 1,
        kind: loop_layout::LoopKind::Stop,
        distance: 2.5,
        pos: network.lanes["A1B1_0"].length - 2.5,
    }];
    let add = dir.join("probe.add.xml");
    std::fs::write(&add, loop_layout::additional_file(&loops)).unwrap_or_else(|e| panic!("{e}"));
    let args: Vec<String> = [
        "-n",
        &net.to_string_lossy(),
        "-r",
        &routes.to_string_lossy(),
        "-a",
        &add.to_string_lossy(),
        "--no-step-log",
        "true",
        "--seed",
        "1",
    ]
    .iter()
    .map(|s| (*s).to_owned())
    .collect();
    SumoProcess::start(sumo, &args, &dir.join("sumo.log")).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn the_traci_client_reads_and_sets_a_real_sumos_lights_and_loops() {
    let Some(sumo) = sumo("the_traci_client_reads_and_sets_a_real_sumos_lights_and_loops") else { return };
    let dir = scratch("traci");
    let mut process = probe_sumo(&sumo, &dir);
    let mut client = process.connect().unwrap_or_else(|e| panic!("{e}"));

    let version = client.version().unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((version.api, version.text.as_str()), (22, "SUMO 1.28.0"));
    let ids = client.traffic_light_ids().unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(ids.len(), 9, "{ids:?}");
    let links = client.controlled_links("B1").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(links.len(), 4);
    assert_eq!(links[2][0].incoming, "A1B1_0");
    assert_eq!(client.current_program("B1").unwrap_or_default(), "0");
    let programs = client.programs("B1").unwrap_or_else(|e| panic!("{e}"));
    let states: Vec<&str> = programs[0].phases.iter().map(|p| p.state.as_str()).collect();
    assert_eq!(states, ["GGrr", "yyrr", "rrrr", "rrGG", "rryy", "rrrr"]);

    client.subscribe_loops(&["probe".to_owned()], &[0x10, 0x13]).unwrap_or_else(|e| panic!("{e}"));
    let results = client.set_states_and_step(&[("B1", "rrGG")]).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(results.len(), 1, "one subscribed loop, one result per step");
    assert_eq!(client.state("B1").unwrap_or_default(), "rrGG");
    let mut seen = 0;
    for _ in 0..120 {
        let results = client.set_states_and_step(&[]).unwrap_or_else(|e| panic!("{e}"));
        let reading = sotl_sumo::traci::induction_loop::LoopReading::from_subscription(&results[0])
            .unwrap_or_else(|e| panic!("{e}"));
        seen += reading.vehicles;
    }
    assert!(seen > 0, "cars pass the east-bound stop line while it is green");
    let polled = client.loop_reading("probe");
    assert!(polled.is_ok(), "{polled:?}");

    // Refusals carry SUMO's message.
    let wrong = client.set_states_and_step(&[("no-such-light", "rrrr")]);
    assert!(
        matches!(wrong, Err(TraciError::Refused { command: 0xC2, ref message, .. }) if !message.is_empty()),
        "{wrong:?}"
    );
    let unknown = client.controlled_links("no-such-light");
    // The connection stays usable after a refusal (the whole reply was read).
    assert!(client.version().is_ok());
    assert!(
        matches!(unknown, Err(TraciError::Refused { command: 0xA2, ref message, .. }) if message.contains("no-such-light")),
        "{unknown:?}"
    );
    client.close().unwrap_or_else(|e| panic!("{e}"));
    process.wait().unwrap_or_else(|e| panic!("{e}"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_loop_gets_after_a_step_read_that_step_as_a_subscription_does() {
    let Some(sumo) = sumo("the_loop_gets_after_a_step_read_that_step_as_a_subscription_does") else { return };
    const STEPS: usize = 150;
    // One run reads the probe by subscription (its results come with each step's reply)…
    let dir = scratch("subscribed");
    let mut process = probe_sumo(&sumo, &dir);
    let mut client = process.connect().unwrap_or_else(|e| panic!("{e}"));
    client.subscribe_loops(&["probe".to_owned()], &[0x10]).unwrap_or_else(|e| panic!("{e}"));
    let mut subscribed = Vec::with_capacity(STEPS);
    for _ in 0..STEPS {
        let results = client.set_states_and_step(&[("B1", "rrGG")]).unwrap_or_else(|e| panic!("{e}"));
        let bit = sotl_sumo::traci::induction_loop::presence_from_subscription(&results[0])
            .unwrap_or_else(|e| panic!("{e}"));
        subscribed.push(bit);
    }
    client.close().unwrap_or_else(|e| panic!("{e}"));
    process.wait().unwrap_or_else(|e| panic!("{e}"));
    // …the other, on the same seed, by the gets sent after each step's message.
    let dir2 = scratch("gets");
    let mut process = probe_sumo(&sumo, &dir2);
    let mut client = process.connect().unwrap_or_else(|e| panic!("{e}"));
    let gets = LoopGets::new(&["probe".to_owned()], &[LoopRead::Presence]).unwrap_or_else(|e| panic!("{e}"));
    let mut read = Vec::with_capacity(STEPS);
    let mut bit = [false];
    for _ in 0..STEPS {
        let states = [("B1", b"rrGG".as_slice())];
        client
            .set_states_and_step_presence(states.into_iter(), &gets, &mut bit)
            .unwrap_or_else(|e| panic!("{e}"));
        read.push(bit[0]);
    }
    client.close().unwrap_or_else(|e| panic!("{e}"));
    process.wait().unwrap_or_else(|e| panic!("{e}"));
    assert!(subscribed.iter().filter(|b| **b).count() > 3, "cars cross the probe while B1 shows green");
    assert_eq!(read, subscribed, "the same bit in the same step, not a step late");
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&dir2);
}

fn sites_of(sumo: &SumoHome, net: &Path, dir: &Path) -> Vec<(LightSite, Vec<loop_layout::LoopSpec>)> {
    let network = Network::read(net).unwrap_or_else(|e| panic!("{e}"));
    let lights = cosim::inspect(sumo, net, &dir.join("inspect.log"))
        .unwrap_or_else(|e| panic!("{}: {e}", net.display()));
    let params = cosim::field_params(1000).unwrap_or_else(|e| panic!("{e}"));
    cosim::build_sites(&lights, &network, 1000, &params, None, dir)
        .unwrap_or_else(|e| panic!("{}: {e}", net.display()))
        .into_iter()
        .map(|b| (b.site, b.loops))
        .collect()
}

/// A SUMO with loops declared, each loop's id, what is read of it and its place.
type LoopsSumo = (SumoProcess, Vec<String>, Vec<LoopRead>, Vec<loop_layout::LoopSpec>);

/// SUMO on RESCO's grid4x4 (seed 1, its own static programs) with every approach and exit
/// loop of `method`'s layout declared; with each loop's id, what the co-simulation reads of it
/// and its place.
fn grid4x4_loops_sumo(sumo: &SumoHome, dir: &Path, method: Method) -> Option<LoopsSumo> {
    let nets = sumo.sumo_rl_nets().ok()?.join("RESCO/grid4x4");
    let (net, routes) = (nets.join("grid4x4.net.xml"), nets.join("grid4x4_1.rou.xml"));
    let network = Network::read(&net).unwrap_or_else(|e| panic!("{e}"));
    let lights = cosim::inspect(sumo, &net, &dir.join("inspect.log")).unwrap_or_else(|e| panic!("{e}"));
    let params = cosim::field_params(1000).unwrap_or_else(|e| panic!("{e}"));
    let sites = cosim::build_sites(&lights, &network, 1000, &params, Some(method), dir)
        .unwrap_or_else(|e| panic!("{e}"));
    let loops: Vec<loop_layout::LoopSpec> = sites.iter().flat_map(|b| b.loops.iter().cloned()).collect();
    let add = dir.join("loops.add.xml");
    std::fs::write(&add, loop_layout::additional_file(&loops)).unwrap_or_else(|e| panic!("{e}"));
    let (mut ids, mut reads, mut specs) = (Vec::new(), Vec::new(), Vec::new());
    for l in &loops {
        if !ids.contains(&l.id) {
            ids.push(l.id.clone());
            specs.push(l.clone());
            reads.push(if l.kind == loop_layout::LoopKind::Exit {
                LoopRead::Standing
            } else {
                LoopRead::Presence
            });
        }
    }
    let args: Vec<String> =
        ["-n", &net.to_string_lossy(), "-r", &routes.to_string_lossy(), "-a", &add.to_string_lossy()]
            .iter()
            .map(|s| (*s).to_owned())
            .chain(["--no-step-log", "true", "--seed", "1"].map(str::to_owned))
            .collect();
    Some((
        SumoProcess::start(sumo, &args, &dir.join("sumo.log")).unwrap_or_else(|e| panic!("{e}")),
        ids,
        reads,
        specs,
    ))
}

#[test]
fn reading_only_the_loops_of_lanes_not_known_empty_reads_every_loop_as_reading_them_all() {
    let test = "reading_only_the_loops_of_lanes_not_known_empty_reads_every_loop_as_reading_them_all";
    let Some(sumo) = sumo(test) else { return };
    // sotl-2012 has an exit loop on every outgoing lane, max-pressure on those leaving the
    // network.
    for (method, exits) in [(Method::Sotl2012, 192), (Method::MaxPressure, 48)] {
        if !quiet_loops_read_as_all_loops(&sumo, test, method, exits) {
            return;
        }
    }
}

/// Runs 3 600 steps of grid4x4 with `method`'s loops (`exits` exit loops watched), checking every
/// step's bits read by [`QuietLanes`] against reading every loop; false when skipped.
fn quiet_loops_read_as_all_loops(sumo: &SumoHome, test: &str, method: Method, exits: usize) -> bool {
    const STEPS: usize = 3600;
    let dir = scratch(&format!("quiet-{method}"));
    let Some((mut process, ids, reads, specs)) = grid4x4_loops_sumo(sumo, &dir, method) else {
        eprintln!("\n*** SKIPPED {test}: no sumo-rl networks ***\n");
        return false;
    };
    let nets = sumo.sumo_rl_nets().unwrap_or_else(|e| panic!("{e}"));
    let network =
        Network::read(&nets.join("RESCO/grid4x4/grid4x4.net.xml")).unwrap_or_else(|e| panic!("{e}"));
    // The approach and exit loops by lane.
    let mut watched: Vec<WatchedLane> = Vec::new();
    let mut exit_loops = 0;
    for (k, ((id, read), spec)) in ids.iter().zip(&reads).zip(&specs).enumerate() {
        let lane_id = spec.lane.as_str();
        let Ok(lane) = network.lane(lane_id) else { continue };
        if !quiet_lanes::is_long(lane.length, lane.speed, 1000)
            || (*read == LoopRead::Standing && !quiet_lanes::clear_of_leavers(lane.length, spec.pos))
        {
            continue;
        }
        exit_loops += usize::from(*read == LoopRead::Standing);
        if !watched.iter().any(|w| w.lane == lane_id) {
            watched.push(WatchedLane { lane: lane_id.to_owned(), ..WatchedLane::default() });
        }
        let w = watched.iter_mut().find(|w| w.lane == lane_id).unwrap_or_else(|| panic!("{lane_id}"));
        if id.ends_with(".entry") || id.ends_with(".exit") {
            w.start_loops.push(k);
        } else {
            w.loops.push(k);
        }
    }
    assert_eq!(exit_loops, exits, "{method}: every exit loop of grid4x4 is watched");
    let lanes = watched.len();
    assert!(lanes >= 192, "{method}: every approach lane of grid4x4 is long");
    let watched = quiet_lanes::with_edge_mates(watched, network.lanes.keys().map(String::as_str));
    assert_eq!(watched.len(), lanes, "{method}: and every lane of their edges is one");
    let gets = LoopGets::new(&ids, &reads).unwrap_or_else(|e| panic!("{e}"));
    let mut quiet = QuietLanes::new(watched, ids.len()).unwrap_or_else(|e| panic!("{e}"));
    let mut client = process.connect().unwrap_or_else(|e| panic!("{e}"));
    let (mut presence, mut all) = (vec![false; ids.len()], vec![false; ids.len()]);
    let (mut skipped, mut on, mut exits_over) = (0usize, 0usize, 0usize);
    let counts = LoopGets::new(&ids, &vec![LoopRead::Presence; ids.len()]).unwrap_or_else(|e| panic!("{e}"));
    let mut over = vec![false; ids.len()];
    for step in 0..STEPS {
        client
            .set_states_and_step_quiet(std::iter::empty(), &gets, &mut quiet, &mut presence)
            .unwrap_or_else(|e| panic!("step {step}: {e}"));
        client.read_presence(&gets, &mut all).unwrap_or_else(|e| panic!("step {step}: {e}"));
        assert_eq!(presence, all, "{method}, step {step}: every loop's bit as when every loop is read");
        // Stronger, for the exit loops whose bit is a standing vehicle: no vehicle at all was
        // over a loop not read.
        client.read_presence(&counts, &mut over).unwrap_or_else(|e| panic!("step {step}: {e}"));
        for (k, (w, o)) in quiet.wanted().iter().zip(&over).enumerate() {
            assert!(*w || !*o, "{method}, step {step}: {} not read but a vehicle was over it", ids[k]);
        }
        exits_over += over.iter().zip(&reads).filter(|(o, r)| **o && **r == LoopRead::Standing).count();
        skipped += quiet.wanted().iter().filter(|w| !**w).count();
        on += all.iter().filter(|b| **b).count();
    }
    client.close().unwrap_or_else(|e| panic!("{e}"));
    process.wait().unwrap_or_else(|e| panic!("{e}"));
    eprintln!("{method}: {skipped} of {} loop reads skipped; {on} bits set", STEPS * ids.len());
    eprintln!("{method}: a vehicle over an exit loop {exits_over} times");
    assert!(on > 10_000, "{method}: vehicles cross the loops: {on} bits set");
    assert!(exits_over > 1_000, "{method}: vehicles cross the exit loops: {exits_over} times");
    assert!(
        skipped > STEPS * (768 + exits) / 2,
        "{method}: most loops are on empty lanes: {skipped} reads skipped"
    );
    let _ = std::fs::remove_dir_all(&dir);
    true
}

#[test]
fn every_light_of_the_generated_grids_is_a_valid_site() {
    let Some(sumo) = sumo("every_light_of_the_generated_grids_is_a_valid_site") else { return };
    let dir = scratch("grids");
    for size in [3u8, 10] {
        let net = dir.join(format!("grid{size}.net.xml"));
        OneWayGrid { size, ..OneWayGrid::PAPER }.generate(&sumo, &net).unwrap_or_else(|e| panic!("{e}"));
        let sites = sites_of(&sumo, &net, &dir.join(format!("sites{size}")));
        let interior = usize::from(size) * usize::from(size);
        assert_eq!(sites.len(), interior);
        for (site, loops) in &sites {
            assert_eq!((site.groups.len(), site.phases.len(), loops.len()), (2, 2, 8), "{}", site.light);
            assert_eq!(
                site.intergreens.get(&(0, 1)),
                Some(&6000),
                "4 s yellow + 2 s all-red at {}",
                site.light
            );
            let text = std::fs::read_to_string(dir.join(format!("sites{size}/{}.toml", site.light)))
                .unwrap_or_default();
            assert!(sotl_sumo::site_toml::validate(&site.light, &text).is_ok(), "the written file validates");
        }
    }
    let net = dir.join("twoway3.net.xml");
    TwoWayGrid::DEFAULT.generate(&sumo, &net).unwrap_or_else(|e| panic!("{e}"));
    let sites = sites_of(&sumo, &net, &dir.join("twoway"));
    assert_eq!(sites.len(), 9);
    for (site, _) in &sites {
        assert_eq!(
            (site.groups.len(), site.phases.len()),
            (4, 4),
            "through and left turn each way at {}",
            site.light
        );
        for (&(from, to), &ms) in &site.intergreens {
            assert!(
                ms <= 6000,
                "{}: {} to {} after {ms} ms: a clearance, not the left turns' green",
                site.light,
                from,
                to
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn every_light_of_the_resco_networks_is_a_valid_site() {
    let Some(sumo) = sumo("every_light_of_the_resco_networks_is_a_valid_site") else { return };
    let nets = match sumo.sumo_rl_nets() {
        Ok(n) => n.join("RESCO"),
        Err(e) => {
            eprintln!("\n*** SKIPPED every_light_of_the_resco_networks_is_a_valid_site: {e} ***\n");
            return;
        }
    };
    let dir = scratch("resco");
    let mut most_groups = 0;
    let mut lights = 0;
    for name in [
        "grid4x4",
        "arterial4x4",
        "cologne1",
        "cologne3",
        "cologne8",
        "ingolstadt1",
        "ingolstadt7",
        "ingolstadt21",
    ] {
        let net = nets.join(name).join(format!("{name}.net.xml"));
        let sites = sites_of(&sumo, &net, &dir.join(name));
        assert!(!sites.is_empty(), "{name} has lights");
        lights += sites.len();
        most_groups = most_groups.max(sites.iter().map(|(s, _)| s.groups.len()).max().unwrap_or(0));
    }
    assert_eq!(lights, 16 + 16 + 1 + 3 + 8 + 1 + 7 + 21);
    assert_eq!(most_groups, 12, "grid4x4's lights: 12 groups over 36 links");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_short_co_simulation_pushes_only_states_the_monitor_accepts() {
    let Some(sumo) = sumo("a_short_co_simulation_pushes_only_states_the_monitor_accepts") else { return };
    let dir = scratch("cosim");
    let (net, routes) = small_grid(&sumo, &dir);
    let cfg = |controller, out: &str| RunConfig {
        net: net.clone(),
        routes: routes.clone(),
        controller,
        seed: 7,
        begin: 0,
        end: 300,
        step_ms: 1000,
        bus: BusChoice::Direct,
        backend: Backend::Tcp,
        out: dir.join(out),
        progress: false,
        event_log: None,
    };
    let ours = cosim::run(&sumo, &cfg(ControllerChoice::Project(Method::SotlPlatoon), "platoon"))
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((ours.lights, ours.steps, ours.checked), (9, 300, 9 * 300));
    assert!(ours.pushed > 9, "lights changed: {} pushes", ours.pushed);
    assert!(ours.metrics.trips > 0 && ours.metrics.mean_travel_time > 0.0, "{:?}", ours.metrics);
    let again = cosim::run(&sumo, &cfg(ControllerChoice::Project(Method::SotlPlatoon), "platoon-again"))
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(again.metrics, ours.metrics, "same seed, same run");
    let bus = cosim::run(
        &sumo,
        &RunConfig {
            bus: BusChoice::Virtual,
            ..cfg(ControllerChoice::Project(Method::SotlPlatoon), "virtual")
        },
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        (bus.digest, bus.pushed),
        (ours.digest, ours.pushed),
        "the virtual bus pushes the same states"
    );
    assert_eq!(bus.metrics, ours.metrics, "and SUMO measures the same run");
    let fixed = cosim::run(&sumo, &cfg(ControllerChoice::Sumo(SumoType::Static), "static"))
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(fixed.pushed, 0);
    assert!(fixed.metrics.trips > 0);
    for kind in [SumoType::Actuated, SumoType::DelayBased, SumoType::SotlPlatoon] {
        let own = cosim::run(&sumo, &cfg(ControllerChoice::Sumo(kind), kind.name()))
            .unwrap_or_else(|e| panic!("{e}"));
        assert!(own.metrics.trips > 0, "{}", kind.name());
        assert_ne!(own.metrics, fixed.metrics, "{} is not run as the static program", kind.name());
        let log = std::fs::read_to_string(dir.join(kind.name()).join("sumo.log")).unwrap_or_default();
        assert!(!log.contains("Error"), "{}: {log}", kind.name());
    }
    let bad = cosim::run(
        &sumo,
        &RunConfig { step_ms: 500, ..cfg(ControllerChoice::Sumo(SumoType::Static), "bad") },
    );
    assert!(matches!(bad, Err(SumoError::Step(500))));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_multi_group_grid_runs_under_the_phase_controller_and_the_virtual_bus_equals_direct() {
    let Some(sumo) =
        sumo("a_multi_group_grid_runs_under_the_phase_controller_and_the_virtual_bus_equals_direct")
    else {
        return;
    };
    let dir = scratch("twoway");
    let net = dir.join("twoway3.net.xml");
    TwoWayGrid::DEFAULT.generate(&sumo, &net).unwrap_or_else(|e| panic!("{e}"));
    let text = std::fs::read_to_string(&net).unwrap_or_default();
    let routes = dir.join("twoway3.rou.xml");
    std::fs::write(&routes, TwoWayGrid::demand(&text, 400.0, 0, 200).unwrap_or_else(|e| panic!("{e}")))
        .unwrap_or_else(|e| panic!("{e}"));
    for method in
        [Method::SotlPlatoon, Method::CutOff, Method::Marching, Method::Sotl2012, Method::MaxPressure]
    {
        let cfg = |bus, out: &str| RunConfig {
            net: net.clone(),
            routes: routes.clone(),
            controller: ControllerChoice::Project(method),
            seed: 3,
            begin: 0,
            end: 200,
            step_ms: 1000,
            bus,
            backend: Backend::Tcp,
            out: dir.join(out),
            progress: false,
            event_log: None,
        };
        let direct = cosim::run(&sumo, &cfg(BusChoice::Direct, &format!("{method}-direct")))
            .unwrap_or_else(|e| panic!("{method}: {e}"));
        assert_eq!((direct.lights, direct.checked), (9, 9 * 200), "{method}");
        assert!(direct.pushed > 9 && direct.metrics.trips > 0, "{method}: {direct:?}");
        let bus = cosim::run(&sumo, &cfg(BusChoice::Virtual, &format!("{method}-virtual")))
            .unwrap_or_else(|e| panic!("{method}: {e}"));
        assert_eq!(
            (bus.digest, bus.metrics),
            (direct.digest, direct.metrics),
            "{method}: virtual bus = direct"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
