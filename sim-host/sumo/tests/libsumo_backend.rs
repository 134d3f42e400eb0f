//! The libsumo backend (SUMO in this process) against the TCP backend (a `sumo` process over
//! TraCI), on the real SUMO of the project's virtual environment (`tools/python-env.sh`): the
//! same run, state for state (the pushed-state digest), in SUMO's outputs (results.csv, its
//! trip file) and in the event log, on RESCO's grid4x4 and on a generated grid, for several
//! methods and for SUMO's own actuated. Built with `--features libsumo` only; each test says
//! loudly that it was skipped when `.venv` has no SUMO.
//!
//! libsumo holds one simulation per process, so the tests take turns ([`LIBSUMO`]).

mod common;

use std::path::{Path, PathBuf};
use std::sync::Mutex;

use sotl_firmware::Method;
use sotl_sumo::controller_link::BusChoice;
use sotl_sumo::cosim::{self, ControllerChoice, RunConfig, RunReport};
use sotl_sumo::error::SumoError;
use sotl_sumo::libsumo::session::Session;
use sotl_sumo::libsumo_error::LibsumoError;
use sotl_sumo::own_program::SumoType;
use sotl_sumo::results::{self, Row};
use sotl_sumo::stepping::Backend;
use sotl_sumo::sumo_home::SumoHome;

use common::{scratch, sumo};
use sotl_sumo::two_way_grid::TwoWayGrid;

/// One libsumo simulation per process: the tests run one at a time.
static LIBSUMO: Mutex<()> = Mutex::new(());

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// SUMO's trip file without its header comment (which names the program, its options and the
/// time of the run).
fn trips(dir: &Path) -> String {
    let text = read(&dir.join("tripinfo.xml"));
    text.split_once("-->").map_or(text.clone(), |(_, body)| body.to_owned())
}

/// `cfg` run on both backends, each in its own folder: the reports, and the two folders.
fn both(sumo: &SumoHome, cfg: &RunConfig) -> [(RunReport, PathBuf); 2] {
    [Backend::Tcp, Backend::Libsumo].map(|backend| {
        let out = cfg.out.join(backend.name());
        let event_log = cfg.event_log.as_ref().map(|_| out.join("log.csv"));
        let cfg = RunConfig { backend, out: out.clone(), event_log, ..cfg.clone() };
        let report = cosim::run(sumo, &cfg)
            .unwrap_or_else(|e| panic!("{} on {}: {e}", cfg.controller.name(), backend.name()));
        (report, out)
    })
}

/// Asserts that the two backends ran `cfg` alike: digest, counts, results.csv, trip file, and
/// the event log when `cfg` has one.
fn assert_same_run(sumo: &SumoHome, network: &str, cfg: &RunConfig) {
    let [(tcp, tcp_dir), (lib, lib_dir)] = both(sumo, cfg);
    let what = format!("{network} {}", cfg.controller.name());
    assert_eq!(
        (lib.digest, lib.pushed, lib.checked, lib.steps, lib.events),
        (tcp.digest, tcp.pushed, tcp.checked, tcp.steps, tcp.events),
        "{what}: libsumo pushed other states"
    );
    let row = |report: &RunReport| {
        results::to_csv(&[Row {
            network: network.to_owned(),
            controller: cfg.controller.name(),
            seed: cfg.seed,
            metrics: report.metrics,
        }])
    };
    assert_eq!(row(&lib), row(&tcp), "{what}: libsumo's results.csv differs");
    assert_eq!(lib.metrics, tcp.metrics, "{what}");
    assert!(tcp.metrics.trips > 0, "{what}: no finished trip");
    assert_eq!(trips(&lib_dir), trips(&tcp_dir), "{what}: libsumo's tripinfo.xml differs");
    if cfg.event_log.is_some() {
        for file in ["log.csv", "log.detectors.csv", "log.annotations.csv", "log.lights.csv"] {
            let (a, b) = (read(&lib_dir.join(file)), read(&tcp_dir.join(file)));
            assert!(a == b, "{what}: libsumo's {file} differs");
        }
        assert!(tcp.events > 0, "{what}: an empty event log");
    }
    let log = read(&lib_dir.join("sumo.log"));
    assert!(!log.contains("Error"), "{what}: {log}");
}

fn config(net: &Path, routes: &Path, controller: ControllerChoice, end: u32, out: PathBuf) -> RunConfig {
    RunConfig {
        net: net.to_owned(),
        routes: routes.to_owned(),
        controller,
        seed: 1,
        begin: 0,
        end,
        step_ms: 1000,
        bus: BusChoice::Direct,
        backend: Backend::Tcp,
        out,
        progress: false,
        event_log: None,
    }
}

#[test]
fn libsumo_runs_grid4x4_as_the_tcp_backend_does_state_for_state() {
    let Some(sumo) = sumo("libsumo_runs_grid4x4_as_the_tcp_backend_does_state_for_state") else { return };
    let _turn = LIBSUMO.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
    let grid = sumo.sumo_rl_nets().unwrap_or_else(|e| panic!("{e}")).join("RESCO/grid4x4");
    let (net, routes) = (grid.join("grid4x4.net.xml"), grid.join("grid4x4_1.rou.xml"));
    let dir = scratch("grid4x4");
    for method in [Method::SotlPlatoon, Method::Sotl2012, Method::MaxPressure, Method::Actuated] {
        let mut cfg = config(&net, &routes, ControllerChoice::Project(method), 300, dir.join(method.name()));
        if method == Method::MaxPressure {
            cfg.event_log = Some(PathBuf::from("log.csv"));
        }
        assert_same_run(&sumo, "grid4x4", &cfg);
    }
    let own = ControllerChoice::Sumo(SumoType::Actuated);
    assert_same_run(&sumo, "grid4x4", &config(&net, &routes, own, 300, dir.join("sumo-actuated")));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn libsumo_runs_a_generated_two_way_grid_as_the_tcp_backend_does() {
    let Some(sumo) = sumo("libsumo_runs_a_generated_two_way_grid_as_the_tcp_backend_does") else { return };
    let _turn = LIBSUMO.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
    let dir = scratch("twoway");
    let net = dir.join("twoway3.net.xml");
    TwoWayGrid::DEFAULT.generate(&sumo, &net).unwrap_or_else(|e| panic!("{e}"));
    let routes = dir.join("twoway3.rou.xml");
    let demand = TwoWayGrid::demand(&read(&net), 400.0, 0, 300).unwrap_or_else(|e| panic!("{e}"));
    std::fs::write(&routes, demand).unwrap_or_else(|e| panic!("{e}"));
    for method in [Method::SotlPlatoon, Method::CutOff, Method::Marching, Method::MaxPressure] {
        let mut cfg = config(&net, &routes, ControllerChoice::Project(method), 300, dir.join(method.name()));
        cfg.event_log = (method == Method::SotlPlatoon).then(|| PathBuf::from("log.csv"));
        assert_same_run(&sumo, "twoway3", &cfg);
    }
    let virtual_bus = RunConfig {
        bus: BusChoice::Virtual,
        ..config(
            &net,
            &routes,
            ControllerChoice::Project(Method::Sotl2012),
            300,
            dir.join("sotl-2012-virtual"),
        )
    };
    assert_same_run(&sumo, "twoway3", &virtual_bus);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_second_simulation_in_the_process_is_refused_until_the_first_closes() {
    let Some(sumo) = sumo("a_second_simulation_in_the_process_is_refused_until_the_first_closes") else {
        return;
    };
    let _turn = LIBSUMO.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
    let dir = scratch("busy");
    let net = dir.join("twoway2.net.xml");
    TwoWayGrid { size: 2, ..TwoWayGrid::DEFAULT }.generate(&sumo, &net).unwrap_or_else(|e| panic!("{e}"));
    let args: Vec<String> =
        ["-n", &net.to_string_lossy(), "--no-step-log", "true"].map(str::to_owned).to_vec();
    let mut first =
        Session::start(&sumo.home, &args, &dir.join("first.log")).unwrap_or_else(|e| panic!("{e}"));
    let second = Session::start(&sumo.home, &args, &dir.join("second.log"));
    assert!(matches!(second, Err(LibsumoError::Busy)), "{second:?}");
    let run = cosim::run(
        &sumo,
        &RunConfig {
            backend: Backend::Libsumo,
            ..config(&net, &net, ControllerChoice::Sumo(SumoType::Static), 10, dir.join("run"))
        },
    );
    assert!(matches!(run, Err(SumoError::Libsumo(LibsumoError::Busy))), "{run:?}");
    first.step(0.0).unwrap_or_else(|e| panic!("{e}"));
    let refused = first.set_state("no-such-light", b"rr");
    assert!(
        matches!(&refused, Err(LibsumoError::Call { message, .. }) if message.contains("no-such-light")),
        "{refused:?}"
    );
    first.close().unwrap_or_else(|e| panic!("{e}"));

    // Closed, the process starts another, and a start SUMO refuses is SUMO's message.
    let bad =
        Session::start(&sumo.home, &["-n".to_owned(), "no-such.net.xml".to_owned()], &dir.join("bad.log"));
    assert!(
        matches!(&bad, Err(LibsumoError::Call { call: "Simulation.start", message }) if !message.is_empty()),
        "{bad:?}"
    );
    let again = Session::start(&sumo.home, &args, &dir.join("again.log")).unwrap_or_else(|e| panic!("{e}"));
    again.close().unwrap_or_else(|e| panic!("{e}"));
    let _ = std::fs::remove_dir_all(&dir);
}
