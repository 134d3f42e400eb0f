//! `sotl-sumo`: SUMO co-simulation of the project's controllers (`sim-host/sumo/README.md`).

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use clap::{Parser, Subcommand};
use sotl_sumo::controller_link::BusChoice;
use sotl_sumo::cosim::{self, ControllerChoice, RunConfig};
use sotl_sumo::cpu_time;
use sotl_sumo::figures;
use sotl_sumo::network::Network;
use sotl_sumo::one_way_grid::OneWayGrid;
use sotl_sumo::results::{self, Row};
use sotl_sumo::stepping::Backend;
use sotl_sumo::sumo_home::SumoHome;
use sotl_sumo::two_way_grid::TwoWayGrid;

#[derive(Parser)]
#[command(
    name = "sotl-sumo",
    about = "Drive every signal of a SUMO network with sotl's controllers, and compare with SUMO's own"
)]
struct Cli {
    /// Python of the virtual environment holding SUMO (default: the repository's .venv).
    #[arg(long, global = true)]
    python: Option<PathBuf>,
    #[command(subcommand)]
    command: Command,
}

#[derive(clap::Args, Clone)]
struct Window {
    /// SUMO network (.net.xml).
    #[arg(long)]
    net: PathBuf,
    /// SUMO demand (.rou.xml).
    #[arg(long)]
    routes: PathBuf,
    /// Simulated start, s.
    #[arg(long, default_value_t = 0)]
    begin: u32,
    /// Simulated end, s.
    #[arg(long, default_value_t = 3600)]
    end: u32,
    /// Step length in seconds: 1 or 0.1 (the controllers' tick).
    #[arg(long, default_value = "1")]
    step: String,
    /// How the project's controllers are reached: direct (in-process calls) or virtual (the
    /// in-process virtual CAN bus, SiteDetectors and SiteLampState frames).
    #[arg(long, default_value = "direct")]
    bus: String,
    /// How SUMO runs: tcp (a sumo process driven over TraCI) or libsumo (SUMO in this process,
    /// one run after the other; needs a build with --features libsumo).
    #[arg(long, default_value = "tcp")]
    backend: String,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
}

#[derive(Subcommand)]
enum Command {
    /// Generate the paper's one-way grid and its demand.
    Grid {
        /// Streets each way.
        #[arg(long, default_value_t = 10)]
        size: u8,
        /// Block length, m.
        #[arg(long, default_value_t = 127.5)]
        block: f64,
        /// Vehicles per hour entering each street.
        #[arg(long, default_value_t = 300.0)]
        veh_per_hour: f64,
        /// Demand start, s.
        #[arg(long, default_value_t = 0)]
        begin: u32,
        /// Demand end, s.
        #[arg(long, default_value_t = 3600)]
        end: u32,
        /// Output folder: writes grid<size>.net.xml and grid<size>.rou.xml.
        #[arg(long)]
        out: PathBuf,
    },
    /// Generate a two-way grid with left-turn lanes (four groups per light) and its demand.
    TwoWayGrid {
        /// Crossings each way.
        #[arg(long, default_value_t = 3)]
        size: u8,
        /// Block length, m.
        #[arg(long, default_value_t = 200.0)]
        block: f64,
        /// Vehicles per hour entering at each fringe edge.
        #[arg(long, default_value_t = 300.0)]
        veh_per_hour: f64,
        /// Demand start, s.
        #[arg(long, default_value_t = 0)]
        begin: u32,
        /// Demand end, s.
        #[arg(long, default_value_t = 3600)]
        end: u32,
        /// Output folder: writes twoway<size>.net.xml and twoway<size>.rou.xml.
        #[arg(long)]
        out: PathBuf,
    },
    /// Build, validate and write the site file of every light of a network.
    Sites {
        /// SUMO network.
        #[arg(long)]
        net: PathBuf,
        /// Step length in seconds (the sites' tick).
        #[arg(long, default_value = "1")]
        step: String,
        /// Output folder for <light>.toml.
        #[arg(long)]
        out: PathBuf,
    },
    /// One run.
    Run {
        #[command(flatten)]
        window: Window,
        /// A project method (marching, optim, no-corr, sotl-request, sotl-phase, sotl-platoon,
        /// cut-off, sotl-2012, max-pressure, actuated) or one of SUMO's own: sumo:static, sumo:actuated, sumo:delay_based,
        /// sumo:sotl_request, sumo:sotl_phase, sumo:sotl_platoon, sumo:sotl_wave, sumo:sotl_marching.
        #[arg(long)]
        method: String,
        /// SUMO's seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Write every light's hi-resolution event log as ATSPM CSV (FILE, FILE's stem with
        /// .detectors.csv, .annotations.csv and .lights.csv beside it); project methods only.
        #[arg(long, value_name = "FILE")]
        event_log: Option<PathBuf>,
    },
    /// A Markdown table of a results.csv: per controller, the seeds' means.
    Summary {
        /// The results.csv of a comparison.
        results: PathBuf,
    },
    /// Every controller on the same seeds; writes results.csv.
    Compare {
        #[command(flatten)]
        window: Window,
        /// Project methods, comma-separated.
        #[arg(long, value_delimiter = ',', default_value = "sotl-platoon,sotl-request,cut-off,marching")]
        methods: Vec<String>,
        /// SUMO's own controllers, comma-separated: static, actuated, delay_based, sotl_request,
        /// sotl_phase, sotl_platoon, sotl_wave, sotl_marching (empty: none).
        #[arg(long, value_delimiter = ',', default_value = "static,actuated")]
        sumo_types: Vec<String>,
        /// Seeds 1..=N.
        #[arg(long, default_value_t = 3)]
        seeds: u64,
        /// The network's name in results.csv (default: the file name without .net.xml);
        /// `<base>@<demand>` marks one demand of a sweep, drawn against demand.
        #[arg(long)]
        name: Option<String>,
    },
    /// The figures of one or more results.csv files (PNG and SVG): time loss per controller on
    /// each network, and against demand for networks named `<base>@<demand>`.
    Figures {
        /// results.csv files.
        #[arg(required = true)]
        results: Vec<PathBuf>,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
    },
    /// Benchmark (not a test): simulation steps per second with the project's controllers
    /// against SUMO's own controllers, on the same network, seed and backend.
    Bench {
        #[command(flatten)]
        window: Window,
        /// Controllers to time, comma-separated.
        #[arg(long, value_delimiter = ',', default_value = "sotl-platoon,sumo:static,sumo:actuated")]
        controllers: Vec<String>,
    },
}

fn step_ms(step: &str) -> anyhow::Result<u32> {
    match step {
        "1" | "1.0" => Ok(1000),
        "0.1" => Ok(100),
        other => bail!("--step {other}: 1 or 0.1"),
    }
}

fn network_name(net: &Path) -> String {
    let name = net.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    name.strip_suffix(".net.xml").unwrap_or(&name).to_owned()
}

fn config(w: &Window, controller: ControllerChoice, seed: u64, out: PathBuf) -> anyhow::Result<RunConfig> {
    Ok(RunConfig {
        net: w.net.clone(),
        routes: w.routes.clone(),
        controller,
        seed,
        begin: w.begin,
        end: w.end,
        step_ms: step_ms(&w.step)?,
        bus: BusChoice::parse(&w.bus)?,
        backend: Backend::parse(&w.backend)?,
        out,
        progress: true,
        event_log: None,
    })
}

fn main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    if let Command::Figures { results, out } = &cli.command {
        let mut bars = Vec::new();
        for path in results {
            let csv = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
            bars.extend(figures::read(&csv).with_context(|| path.display().to_string())?);
        }
        for f in figures::draw_all(out, &bars)? {
            println!("{}", f.display());
        }
        return Ok(());
    }
    if let Command::Summary { results } = &cli.command {
        let csv =
            std::fs::read_to_string(results).with_context(|| format!("reading {}", results.display()))?;
        let table = results::summary(&csv).with_context(|| results.display().to_string())?;
        print!("{table}");
        return Ok(());
    }
    let python = cli.python.unwrap_or_else(SumoHome::default_python);
    let sumo = SumoHome::locate(&python)?;
    match cli.command {
        Command::Grid { size, block, veh_per_hour, begin, end, out } => {
            std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
            let grid = OneWayGrid { size, block, ..OneWayGrid::PAPER };
            let net = out.join(format!("grid{size}.net.xml"));
            grid.generate(&sumo, &net)?;
            let routes = out.join(format!("grid{size}.rou.xml"));
            std::fs::write(&routes, grid.demand(veh_per_hour, begin, end))
                .with_context(|| format!("writing {}", routes.display()))?;
            println!("{}\n{}", net.display(), routes.display());
        }
        Command::TwoWayGrid { size, block, veh_per_hour, begin, end, out } => {
            std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
            let grid = TwoWayGrid { size, block, ..TwoWayGrid::DEFAULT };
            let net = out.join(format!("twoway{size}.net.xml"));
            grid.generate(&sumo, &net)?;
            let text = std::fs::read_to_string(&net).with_context(|| format!("reading {}", net.display()))?;
            let demand = TwoWayGrid::demand(&text, veh_per_hour, begin, end)
                .with_context(|| format!("demand for {}", net.display()))?;
            let routes = out.join(format!("twoway{size}.rou.xml"));
            std::fs::write(&routes, demand).with_context(|| format!("writing {}", routes.display()))?;
            println!("{}\n{}", net.display(), routes.display());
        }
        Command::Sites { net, step, out } => {
            std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
            let network = Network::read(&net)?;
            let lights = cosim::inspect(&sumo, &net, &out.join("inspect.log"))?;
            let ms = step_ms(&step)?;
            let params = cosim::field_params(ms)?;
            let sites = cosim::build_sites(&lights, &network, ms, &params, None, &out)?;
            for cosim::BuiltSite { site, loops, .. } in &sites {
                let links: usize = site.groups.iter().map(|g| g.signals.len()).sum();
                println!(
                    "{}: valid: {} groups over {links} links, {} phases, {} loops, {} forbidden pairs, {} unserved links",
                    site.light,
                    site.groups.len(),
                    site.phases.len(),
                    loops.len(),
                    site.forbidden_pairs().count(),
                    site.unserved.len()
                );
            }
        }
        Command::Run { window, method, seed, event_log } => {
            let controller = ControllerChoice::parse(&method)?;
            let cfg = RunConfig { event_log, ..config(&window, controller, seed, window.out.clone())? };
            let report = cosim::run(&sumo, &cfg)?;
            let row = Row {
                network: network_name(&window.net),
                controller: controller.name(),
                seed,
                metrics: report.metrics,
            };
            let csv = results::to_csv(&[row]);
            let path = window.out.join("results.csv");
            std::fs::write(&path, &csv).with_context(|| format!("writing {}", path.display()))?;
            print!("{csv}");
            eprintln!(
                "{} steps in {:.1} s: {:.0} steps/s; {} lights, {} states pushed (digest {:016x}), {} checked by the site monitor, no conflict",
                report.steps,
                report.wall.as_secs_f64(),
                report.steps_per_second(),
                report.lights,
                report.pushed,
                report.digest,
                report.checked
            );
            if let Some(log) = &cfg.event_log {
                eprintln!("event log: {} events in {}", report.events, log.display());
            }
        }
        Command::Summary { .. } | Command::Figures { .. } => {}
        Command::Bench { window, controllers } => {
            println!(
                "| network | controller | backend | steps | steps per wall second of stepping | steps per CPU second of stepping (SUMO and sotl-sumo) | CPU s (SUMO and sotl-sumo, whole run) |"
            );
            println!("|---|---|---|---|---|---|---|");
            for c in &controllers {
                let c = ControllerChoice::parse(c)?;
                let out = window.out.join(cosim::file_safe(&c.name()));
                let mut cfg = config(&window, c, 1, out)?;
                cfg.progress = false;
                let before = cpu_time::of_process(None, true);
                let report = cosim::run(&sumo, &cfg)?;
                let cpu = cpu_time::of_process(None, true).saturating_sub(before).as_secs_f64();
                println!(
                    "| {} | {} | {} | {} | {:.0} | {:.0} | {cpu:.2} |",
                    network_name(&window.net),
                    c.name(),
                    cfg.backend.name(),
                    report.steps,
                    report.steps_per_second(),
                    report.steps_per_cpu_second()
                );
            }
        }
        Command::Compare { window, methods, sumo_types, seeds, name } => {
            let mut controllers = Vec::new();
            for m in &methods {
                controllers.push(ControllerChoice::parse(m)?);
            }
            for t in sumo_types.iter().filter(|t| !t.is_empty()) {
                controllers.push(ControllerChoice::parse(&format!("sumo:{t}"))?);
            }
            let mut rows = Vec::new();
            for seed in 1..=seeds {
                for &c in &controllers {
                    let out = window.out.join(format!("{}-seed{seed}", cosim::file_safe(&c.name())));
                    let report = cosim::run(&sumo, &config(&window, c, seed, out)?)?;
                    eprintln!(
                        "{} seed {seed}: {} trips, mean time loss {:.1} s, {:.0} steps/s, {} states checked by the site monitor, no conflict",
                        c.name(),
                        report.metrics.trips,
                        report.metrics.mean_time_loss,
                        report.steps_per_second(),
                        report.checked
                    );
                    rows.push(Row {
                        network: name.clone().unwrap_or_else(|| network_name(&window.net)),
                        controller: c.name(),
                        seed,
                        metrics: report.metrics,
                    });
                }
            }
            let path = window.out.join("results.csv");
            let csv = results::to_csv(&rows);
            std::fs::write(&path, &csv).with_context(|| format!("writing {}", path.display()))?;
            let bars = figures::read(&csv).with_context(|| path.display().to_string())?;
            figures::draw_all(&window.out.join("figures"), &bars)?;
            print!("{csv}");
        }
    }
    Ok(())
}
