//! `sotl-sim`: run, sweep and benchmark the grid of Gershenson's *Self-Organizing Traffic Lights*.
//!
//! Every default is the paper's; nothing needs to be installed or configured.

use std::fs::File;
use std::io::BufWriter;
use std::path::PathBuf;
use std::time::Instant as WallClock;

#[path = "cli/bench_command.rs"]
mod bench_command;
#[path = "cli/pictures.rs"]
mod pictures;
#[path = "cli/run_command.rs"]
mod run_command;
#[path = "cli/sweep_command.rs"]
mod sweep_command;

use sweep_command::sweep_spec;

use anyhow::{Context, Result, bail};
use clap::{Args, Parser, Subcommand, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use sotl_firmware::{Method, Params};
use sotl_grid::paper_params;
use sotl_sim::measure::{median, process_cpu_s, thread_cpu_ns};
use sotl_sim::output::{check_dir, check_file};
use sotl_sim::site_sim::{SiteRun, SiteRunRequest};
use sotl_sim::sweep::{
    CarsRange, SweepSpec, fraction_range, run_sweep, seed_range, write_csv, write_waits_csv,
};
use sotl_sim::{
    Boundary, ConfigError, Detectors, Directions, Experiment, GridConfig, RunConfig, SCALE, local_control,
    plot, run_with, write_series,
};

#[derive(Parser, Debug)]
#[command(
    name = "sotl-sim",
    version,
    about = "Grid simulator of Gershenson (2005), self-organizing traffic lights"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

// Parsed once at start-up and matched once: the variants' sizes do not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Subcommand, Debug)]
enum Command {
    /// One run; prints the run summary.
    Run(Box<RunArgs>),
    /// The paper's sweep over the number of cars, every method; writes results.csv and plots
    /// (`--shard K/N` runs part K of N, `sweep merge` joins the parts).
    Sweep(Box<sweep_command::SweepArgs>),
    /// Car-steps per second per core, and the wall time of the full reproduction.
    Bench(BenchArgs),
    /// Redraws the plots of a sweep from its results.csv.
    Plot(PlotArgs),
    /// Loop-derived demand against the exact counts, per density: errors, missed cars, and how
    /// the rule's decisions changed (runs with --detectors loop whatever is given).
    LoopReport(LoopReportArgs),
    /// Decodes a candump -L log with the DBC (protocol/sotl.dbc) into readable lines.
    CandumpDecode(sotl_node::candump_decode::DecodeArgs),
    /// Ticks per second with the controllers direct, over the virtual bus, and over SocketCAN.
    BenchBus(sotl_sim::bus_run::BenchBusArgs),
    /// The run of `run` live in the terminal; quitting prints its summary as `run` does.
    Watch(pictures::WatchArgs),
    /// The run of `run` as an animated GIF, one frame every few ticks.
    Gif(pictures::GifArgs),
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum ExperimentArg {
    A,
    B,
}

impl From<ExperimentArg> for Experiment {
    fn from(e: ExperimentArg) -> Experiment {
        match e {
            ExperimentArg::A => Experiment::A,
            ExperimentArg::B => Experiment::B,
        }
    }
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum BoundaryArg {
    Torus,
    Open,
}

/// Options shared by `run` and `sweep`: the model and the controllers.
#[derive(Args, Debug, Clone)]
struct ModelArgs {
    /// Experiment preset: a (torus, 2 directions) or b (open, 4 directions, turning, inflow).
    #[arg(long, value_enum, default_value = "a")]
    experiment: ExperimentArg,
    /// Ticks per run.
    #[arg(long, default_value_t = 10_000)]
    ticks: u32,
    /// Ticks at the start left out of the averages.
    #[arg(long, default_value_t = 0)]
    warmup: u32,
    /// Detector front end fed to the controllers.
    #[arg(long, value_enum, default_value = "ideal")]
    detectors: Detectors,
    /// Fraction of intersections given a random fixed phase (the paper's faulty test).
    #[arg(long, default_value_t = 0.0)]
    faulty: f64,
    /// Reset every light and counter every N ticks (the paper's reset experiment).
    #[arg(long)]
    reset_every: Option<u32>,
    /// Fraction of loops faulty for the whole run: stuck on, chattering or open, a third each
    /// (needs --detectors loop).
    #[arg(long, default_value_t = 0.0)]
    loop_faults: f64,
    /// World radius r (both axes); paper 80.
    #[arg(long)]
    r: Option<u16>,
    /// World half width r_x (overrides --r).
    #[arg(long)]
    rx: Option<u16>,
    /// World half height r_y (overrides --r).
    #[arg(long)]
    ry: Option<u16>,
    /// Number of vertical roads; paper 10.
    #[arg(long)]
    vertical_roads: Option<u16>,
    /// Number of horizontal roads; paper 10.
    #[arg(long)]
    horizontal_roads: Option<u16>,
    /// Torus or open world (default: the experiment's).
    #[arg(long, value_enum)]
    boundary: Option<BoundaryArg>,
    /// 2 or 4 directions (default: the experiment's).
    #[arg(long)]
    directions: Option<u8>,
    /// Acceleration in patches/tick² (multiple of 0.001); NetLogo 0.099.
    #[arg(long)]
    acceleration: Option<f64>,
    /// Probability per tick on an intersection patch to turn (B: 0.1).
    #[arg(long)]
    p_turn: Option<f64>,
    /// Fraction of its speed a turning car keeps (0.5).
    #[arg(long)]
    turn_keep: Option<f64>,
    /// Share of traffic on vertical roads (0.5).
    #[arg(long)]
    share_vertical: Option<f64>,
    /// Share of vertical traffic going south (0.6).
    #[arg(long)]
    share_southbound: Option<f64>,
    /// Share of horizontal traffic going east (0.75).
    #[arg(long)]
    share_eastbound: Option<f64>,
    /// Gates create cars (default: on in B); `--inflow false` turns them off.
    #[arg(long)]
    inflow: Option<bool>,
    /// Controller parameters (the paper's unless given).
    #[command(flatten)]
    params: sotl_grid::param_flags::ParamFlags,
}

impl ModelArgs {
    fn experiment(&self) -> Experiment {
        self.experiment.into()
    }

    fn grid(&self) -> Result<GridConfig> {
        let mut g = self.experiment().grid();
        if let Some(r) = self.r {
            g.rx = r;
            g.ry = r;
        }
        g.rx = self.rx.unwrap_or(g.rx);
        g.ry = self.ry.unwrap_or(g.ry);
        g.vertical_roads = self.vertical_roads.unwrap_or(g.vertical_roads);
        g.horizontal_roads = self.horizontal_roads.unwrap_or(g.horizontal_roads);
        if let Some(b) = self.boundary {
            g.boundary = match b {
                BoundaryArg::Torus => Boundary::Torus,
                BoundaryArg::Open => Boundary::Open,
            };
            if g.boundary == Boundary::Torus {
                g.inflow = false;
            }
        }
        g.directions = match self.directions {
            None => g.directions,
            Some(2) => Directions::Two,
            Some(4) => Directions::Four,
            Some(n) => bail!("--directions must be 2 or 4, not {n}"),
        };
        if let Some(a) = self.acceleration {
            let milli = (a * f64::from(SCALE)).round();
            if !(1.0..=f64::from(SCALE)).contains(&milli) {
                bail!("--acceleration must be in [0.001, 1]");
            }
            g.acceleration = milli as u16;
        }
        g.p_turn = self.p_turn.unwrap_or(g.p_turn);
        g.turn_keep = self.turn_keep.unwrap_or(g.turn_keep);
        g.shares.vertical = self.share_vertical.unwrap_or(g.shares.vertical);
        g.shares.southbound = self.share_southbound.unwrap_or(g.shares.southbound);
        g.shares.eastbound = self.share_eastbound.unwrap_or(g.shares.eastbound);
        g.inflow = self.inflow.unwrap_or(g.inflow);
        Ok(g.validate()?)
    }

    /// Controller parameters for `method` on `grid`: the paper's, optim with `p = r + 3`.
    fn params(&self, method: Method, grid: &GridConfig) -> Params {
        self.params.apply(paper_params(method, grid))
    }

    fn config(&self, method: Method, cars: u32, seed: u64) -> Result<RunConfig> {
        let grid = self.grid()?;
        let cfg = RunConfig {
            grid,
            method,
            params: self.params(method, &grid),
            cars,
            ticks: self.ticks,
            seed,
            warmup: self.warmup,
            detectors: self.detectors,
            faulty: self.faulty,
            reset_every: self.reset_every,
            loop_faults: self.loop_faults,
        };
        Ok(cfg.validate()?)
    }
}

/// Which run: method, cars and seed (`run`, `watch` and `gif` take the same).
#[derive(Args, Debug, Clone)]
struct RunChoice {
    /// Control method (marching, optim, sotl-request, sotl-phase, sotl-platoon, cut-off, no-corr,
    /// sotl-2012, max-pressure, actuated).
    #[arg(long, default_value = "sotl-platoon")]
    method: String,
    /// Cars placed at the start (c_max in B).
    #[arg(long, default_value_t = 1000)]
    cars: u32,
    /// Seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

impl RunChoice {
    fn config(&self, model: &ModelArgs) -> Result<RunConfig> {
        model.config(parse_method(&self.method)?, self.cars, self.seed)
    }
}

#[derive(Args, Debug)]
struct RunArgs {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    choice: RunChoice,
    /// Write the per-tick series to this CSV file.
    #[arg(long)]
    series: Option<PathBuf>,
    /// Plot the per-tick mean speed and stopped fraction to STEM.png and STEM.svg.
    #[arg(long)]
    series_plot: Option<PathBuf>,
    /// Write the controllers' hi-resolution event log (Indiana enumerations, ATSPM's CSV layout)
    /// to FILE, with FILE's stem .detectors.csv (the detector configuration) and
    /// .annotations.csv (each green's reason) beside it. On the grid it needs --bus direct
    /// (in-process controllers); with --site, it logs the site's phase controller.
    #[arg(long, value_name = "FILE")]
    event_log: Option<PathBuf>,
    /// The controllers over CAN (`--bus`, `--candump`, `--frame-loss`, `--node-restart`, ...).
    #[command(flatten)]
    bus: sotl_sim::bus_run::BusArgs,
    /// One intersection from a site file (firmware/sites/*.toml) instead of the grid; --ticks
    /// counts the site's ticks.
    #[arg(long)]
    site: Option<PathBuf>,
    /// With --site: vehicles per hour per lane: RATE, one rate per vehicle group, or
    /// NAME=RATE,... (default 300).
    #[arg(long, requires = "site", allow_hyphen_values = true)]
    arrivals: Option<String>,
    /// With --site: pedestrians per hour per crosswalk, in the same forms (default 60).
    #[arg(long, requires = "site", allow_hyphen_values = true)]
    ped_arrivals: Option<String>,
    /// With --site: write groups.csv and lanes.csv to this directory.
    #[arg(long, requires = "site")]
    out: Option<PathBuf>,
    /// With --site: ideal (exact zone counts, default) or loops (the site's loops and push
    /// buttons through the node's loop front end; what --bus virtual carries).
    #[arg(long, requires = "site")]
    detection: Option<String>,
}

#[derive(Args, Debug)]
struct LoopReportArgs {
    #[command(flatten)]
    model: ModelArgs,
    /// Control method.
    #[arg(long, default_value = "sotl-platoon")]
    method: String,
    /// Cars FROM:TO:STEP (one row each).
    #[arg(long, default_value = "20:2000:220")]
    cars: String,
    /// Seeds per cars value (summed into its row).
    #[arg(long, default_value_t = 1)]
    seeds: u32,
    /// First seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

#[derive(Args, Debug)]
struct PlotArgs {
    /// A results.csv written by `sweep`.
    #[arg(long)]
    csv: PathBuf,
    /// Output directory (default: the CSV's directory).
    #[arg(long)]
    out: Option<PathBuf>,
}

#[derive(Args, Debug)]
struct BenchArgs {
    /// Cars of the single-core runs.
    #[arg(long, default_value_t = 1000)]
    cars: u32,
    /// Ticks of the single-core runs.
    #[arg(long, default_value_t = 10_000)]
    ticks: u32,
    /// Repeats of each single-core run (the median is reported).
    #[arg(long, default_value_t = 5)]
    repeats: u32,
    /// Skip the full reproduction (A and B, seven methods, 20:2000:20 cars, 10 000 ticks, one seed).
    #[arg(long)]
    skip_full: bool,
    /// Ticks of the full reproduction's runs.
    #[arg(long, default_value_t = 10_000)]
    full_ticks: u32,
    /// Worker threads of the full reproduction (default: one per core).
    #[arg(long)]
    threads: Option<usize>,
    /// Square grids of N x N roads to bench at the paper's density and block length
    /// (r = 8N, 10 N² cars), comma-separated, e.g. 10,30,100.
    #[arg(long, value_delimiter = ',')]
    grid: Vec<u16>,
    /// Ticks of each --grid run.
    #[arg(long, default_value_t = 1000)]
    grid_ticks: u32,
}

fn main() -> Result<()> {
    match Cli::parse().command {
        Command::Run(a) => run_command::cmd_run(&a),
        Command::Sweep(a) => sweep_command::cmd_sweep(&a),
        Command::Bench(a) => bench_command::cmd_bench(&a),
        Command::Plot(a) => cmd_plot(&a),
        Command::LoopReport(a) => cmd_loop_report(&a),
        Command::CandumpDecode(a) => {
            let summary = sotl_node::candump_decode::run_decode(&a)?;
            eprintln!("{summary}");
            if a.strict && !summary.clean() {
                bail!("the log has frames the DBC or the protocol refuse");
            }
            Ok(())
        }
        Command::BenchBus(a) => sotl_sim::bus_run::print_bench(&a).map_err(Into::into),
        Command::Watch(a) => pictures::cmd_watch(&a),
        Command::Gif(a) => pictures::cmd_gif(&a),
    }
}

fn parse_method(s: &str) -> Result<Method> {
    s.trim()
        .parse::<Method>()
        .map_err(|source| ConfigError::UnknownMethod { name: s.to_owned(), source }.into())
}

/// The run summary `run` prints, for a run of `ticks` ticks of `cfg`.
fn print_summary(experiment: Experiment, cfg: &RunConfig, ticks: u32, s: &sotl_sim::RunSummary) {
    let experiment = experiment.name();
    println!("experiment        {experiment}");
    println!("method            {}", cfg.method.name());
    println!("cars              {}", cfg.cars);
    println!("ticks             {ticks} (measured {})", s.ticks);
    println!("seed              {}", cfg.seed);
    println!("avg_speed         {:.6}", s.avg_speed);
    println!("stopped_fraction  {:.6}", s.stopped_fraction);
    println!("avg_wait          {:.6}", s.avg_wait);
    println!("avg_cars          {:.6}", s.avg_cars);
    println!("throughput        {:.6}", s.throughput);
    println!("avg_delay         {:.6}", s.avg_delay);
    println!("trips             {}", s.trips);
    println!("car_steps         {}", s.car_steps);
}

fn cmd_loop_report(a: &LoopReportArgs) -> Result<()> {
    use rayon::prelude::*;
    use sotl_sim::loop_report::{LoopReport, LoopStats, ReportRow, loop_report};
    let method = parse_method(&a.method)?;
    let cars = a.cars.parse::<CarsRange>()?.values();
    let seeds = seed_range(a.seed, a.seeds)?;
    let model = ModelArgs { detectors: Detectors::Loop, ..a.model.clone() };
    let configs = cars
        .iter()
        .flat_map(|&c| seeds.iter().map(move |&s| (c, s)))
        .map(|(c, s)| model.config(method, c, s))
        .collect::<Result<Vec<_>>>()?;
    let stats = configs.par_iter().map(loop_report).collect::<Result<Vec<_>, _>>()?;
    let rows = cars
        .iter()
        .zip(stats.chunks(seeds.len()))
        .map(|(&cars, runs)| {
            let mut sum = LoopStats::default();
            runs.iter().for_each(|r| sum.merge(r));
            ReportRow { cars, stats: sum }
        })
        .collect();
    print!("{}", LoopReport { rows });
    Ok(())
}

fn cmd_plot(a: &PlotArgs) -> Result<()> {
    let f = File::open(&a.csv).with_context(|| format!("--csv: opening {}", a.csv.display()))?;
    let rows =
        sotl_sim::sweep::read_csv(std::io::BufReader::new(f)).with_context(|| a.csv.display().to_string())?;
    let experiment = sotl_sim::sweep::experiment_of(&rows).with_context(|| a.csv.display().to_string())?;
    let out = a.out.clone().unwrap_or_else(|| a.csv.parent().map(PathBuf::from).unwrap_or_default());
    check_dir("--out", &out, "speed.png")?;
    let methods = sotl_sim::sweep::methods_of(&rows);
    for f in plot::plot_sweep(&out, experiment, &methods, &rows)? {
        println!("wrote {}", f.display());
    }
    Ok(())
}
