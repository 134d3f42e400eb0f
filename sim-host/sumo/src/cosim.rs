//! One co-simulation run: SUMO started on a free port, every light driven by the chosen
//! controller, SUMO's outputs read back.
//!
//! With a project method, a first short SUMO start reads every light's controlled links and
//! static program over TraCI; each becomes a site ([`crate::site_from_program`]), written as a
//! site file and validated, and its loops are declared in an additional file. In the run, on
//! every step each light's [`SiteNode`] (the firmware's phase controller over its site) steps on
//! its loops' presence (never SUMO's vehicle list), directly or over the virtual CAN bus
//! ([`ControllerLink`]); its groups' indications become the light's red-yellow-green state
//! ([`LightSignals`]), which the firmware's site monitor reads back and checks before it is
//! pushed; the changed states go to SUMO with the step, and the loops' bits of that step come
//! back, over TraCI to a `sumo` process or through libsumo in this process ([`Backend`]).

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant as WallClock};

use rand_pcg::Pcg32;
use sotl_firmware::safety::{LampReading, MonitorProfile, MonitorProgram, SiteMonitor};
use sotl_firmware::site::Indication;
use sotl_firmware::{Instant, Method};

use crate::controller_link::{BusChoice, ControllerLink, Slots};
use crate::error::SumoError;
#[cfg(feature = "libsumo")]
use crate::libsumo::stepping::LibsumoStepping;
#[cfg(not(feature = "libsumo"))]
use crate::libsumo_error::LibsumoError;
use crate::light_signals::LightSignals;
use crate::loop_layout::{self, LoopSpec};
use crate::network::Network;
use crate::optim_position::optim_site;
use crate::outputs::{Metrics, read_metrics};
use crate::own_program::{self, LightProgram, SumoType};
use crate::run_event_log;
use crate::site_node::{NodeControl, SiteNode};
use crate::stepping::{Backend, LoopsRead, Stepping};
use crate::sumo_home::SumoHome;
use crate::tcp_stepping::TcpStepping;
use crate::traci::quiet_lanes::{self, QuietLanes, WatchedLane};
use crate::traci::step_presence::LoopRead;

pub use crate::light_sites::{BuiltSite, LightInfo, build_sites, field_params, inspect};

/// Who drives the lights.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ControllerChoice {
    /// One of the project's methods, through TraCI.
    Project(Method),
    /// One of SUMO's own controllers, on programs written by [`own_program`].
    Sumo(SumoType),
}

impl ControllerChoice {
    /// A method's name, or `sumo:<type>` (`sumo:static`, `sumo:actuated`, `sumo:delay_based`,
    /// `sumo:sotl_platoon`, …).
    ///
    /// # Errors
    /// [`SumoError::UnknownController`] naming the unknown controller.
    pub fn parse(name: &str) -> Result<ControllerChoice, SumoError> {
        if let Some(kind) = name.strip_prefix("sumo:").and_then(SumoType::parse) {
            return Ok(ControllerChoice::Sumo(kind));
        }
        name.parse::<Method>().map(ControllerChoice::Project).map_err(|source| {
            let mut known: Vec<String> = Method::ALL.iter().map(|m| m.name().to_owned()).collect();
            known.extend(SumoType::ALL.iter().map(|t| format!("sumo:{}", t.name())));
            SumoError::UnknownController { name: name.to_owned(), known: known.join(", "), source }
        })
    }

    /// The name in `results.csv`.
    #[must_use]
    pub fn name(self) -> String {
        match self {
            ControllerChoice::Project(m) => m.name().to_owned(),
            ControllerChoice::Sumo(t) => format!("sumo:{}", t.name()),
        }
    }
}

/// One run's settings.
#[derive(Clone, Debug, PartialEq)]
pub struct RunConfig {
    /// The network.
    pub net: PathBuf,
    /// The demand.
    pub routes: PathBuf,
    /// Who drives the lights.
    pub controller: ControllerChoice,
    /// SUMO's seed (and no-corr's offsets).
    pub seed: u64,
    /// Simulated start, s.
    pub begin: u32,
    /// Simulated end, s.
    pub end: u32,
    /// Step length, ms (1000 or 100): the controllers' tick.
    pub step_ms: u32,
    /// How the project's controllers are reached.
    pub bus: BusChoice,
    /// How SUMO runs: a process over TraCI, or in this process through libsumo.
    pub backend: Backend,
    /// Output folder (created).
    pub out: PathBuf,
    /// Show a progress bar.
    pub progress: bool,
    /// Write every light's hi-resolution event log here (ATSPM CSV, `src/run_event_log.rs`).
    pub event_log: Option<PathBuf>,
}

/// What a run did.
#[derive(Clone, Debug, PartialEq)]
pub struct RunReport {
    /// SUMO's figures.
    pub metrics: Metrics,
    /// Simulation steps run.
    pub steps: u64,
    /// Wall-clock time of the stepping.
    pub wall: Duration,
    /// CPU time of the stepping, SUMO's and this process's together (zero where `/proc` cannot
    /// be read): what a loaded machine disturbs less than the wall clock.
    pub cpu: Duration,
    /// Lights driven by the project's controllers (0 for SUMO's own).
    pub lights: usize,
    /// States pushed.
    pub pushed: u64,
    /// Lamp states the site monitor checked (every light, every step).
    pub checked: u64,
    /// FNV-1a digest of every pushed state with its step and light: two runs that pushed the
    /// same states in the same order have the same digest.
    pub digest: u64,
    /// Events written to the event log (0 without one).
    pub events: usize,
}

impl RunReport {
    /// Simulation steps per wall-clock second.
    #[must_use]
    pub fn steps_per_second(&self) -> f64 {
        self.steps as f64 / self.wall.as_secs_f64().max(1e-9)
    }

    /// Simulation steps per CPU second of the stepping (both processes).
    #[must_use]
    pub fn steps_per_cpu_second(&self) -> f64 {
        self.steps as f64 / self.cpu.as_secs_f64().max(1e-9)
    }
}

/// The wall clock and the CPU time of SUMO and this process, from the start of the stepping.
struct SteppingClock {
    wall: WallClock,
    cpu: Duration,
}

impl SteppingClock {
    fn start(sumo: &impl Stepping) -> SteppingClock {
        SteppingClock { wall: WallClock::now(), cpu: sumo.cpu() }
    }

    /// Wall-clock and CPU time since the start.
    fn read(&self, sumo: &impl Stepping) -> (Duration, Duration) {
        (self.wall.elapsed(), sumo.cpu().saturating_sub(self.cpu))
    }
}

/// One light under a project controller, as the co-simulation sees it: its signals, its
/// monitor, and the state last pushed.
struct DrivenLight {
    id: String,
    signals: LightSignals,
    monitor: SiteMonitor,
    /// The state shown since the last push.
    shown: Vec<u8>,
    /// The state of this step.
    next: Vec<u8>,
}

/// One light's exit whose queue the next light's approach detection measures.
#[derive(Clone, Copy, Debug)]
struct DownstreamFeed {
    /// The light reading it, and its exit.
    node: usize,
    exit: usize,
    /// The light measuring it, and its approach lane.
    from: usize,
    lane: usize,
}

/// The project's controllers of every light, how they are reached, and the loops they read.
struct Driven {
    lights: Vec<DrivenLight>,
    slots: Vec<Slots>,
    link: ControllerLink,
    /// SUMO ids of every light's detectors, light after light ([`Slots::detectors`]).
    loop_ids: Vec<String>,
    /// What each detector's bit says, in `loop_ids` order.
    reads: Vec<LoopRead>,
    /// The long approach and outgoing lanes and their loops (indices into `loop_ids`): a step reads
    /// them only when a vehicle may have been over them (`src/traci/quiet_lanes.rs`).
    watched: Vec<WatchedLane>,
    /// max-pressure's downstream queues, from light to light.
    feeds: Vec<DownstreamFeed>,
}

impl Driven {
    /// Hands each light the queues its exits' next lights measured in the last step (a
    /// neighbour's report arrives a step late; the same whichever light steps first).
    fn pass_downstream(&mut self, queues: &mut Vec<u16>) {
        if self.feeds.is_empty() {
            return;
        }
        queues.clear();
        let nodes = self.link.nodes();
        queues.extend(self.feeds.iter().map(|f| nodes.get(f.from).map_or(0, |n| n.lane_approaching(f.lane))));
        let nodes = self.link.nodes_mut();
        for (f, &q) in self.feeds.iter().zip(queues.iter()) {
            if let Some(n) = nodes.get_mut(f.node) {
                n.set_downstream(f.exit, q);
            }
        }
    }
}

fn drive(
    sites: &[BuiltSite],
    lights: &[LightInfo],
    net: &Network,
    method: Method,
    cfg: &RunConfig,
) -> Result<Driven, SumoError> {
    let params = field_params(cfg.step_ms)?;
    let bounds = net.junctions.values().fold(
        (f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY),
        |(a, b, c, d), &(x, y)| (a.min(x), b.min(y), c.max(x), d.max(y)),
    );
    let mut rng = Pcg32::new(cfg.seed, 0x5eed_u64);
    let (mut nodes, mut driven, mut slots, mut loop_ids) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let (mut reads, mut watched) = (Vec::new(), Vec::new());
    let mut groups = 0;
    for (built, info) in sites.iter().zip(lights) {
        let position =
            net.junctions.get(&info.id).map_or_else(Default::default, |&(x, y)| optim_site(x, y, bounds));
        let names: Vec<String> = built.site.groups.iter().map(|g| g.name.clone()).collect();
        let control = NodeControl { method, params, position, step_ms: cfg.step_ms };
        // A fixed-time plan reads no detector: its loops are neither declared nor read (SUMO's
        // answers to the loop reads are much of a run's cost).
        let loops: &[LoopSpec] = if method.is_fixed_time() { &[] } else { &built.loops };
        let node = SiteNode::new(&info.id, &built.file, &names, loops, &built.exits, &control, &mut rng)?;
        let safety = built
            .file
            .intersection
            .safety_program()
            .map_err(|source| SumoError::Controller { light: info.id.clone(), source: source.into() })?;
        let monitor = MonitorProgram::from_site(&safety)
            .and_then(|program| SiteMonitor::start(program, MonitorProfile::Paper, &safety))
            .map_err(|source| SumoError::Monitor { light: info.id.clone(), source })?;
        slots.push(Slots {
            detectors: loop_ids.len(),
            detector_count: node.detectors().len(),
            groups,
            group_count: node.groups(),
        });
        groups += node.groups();
        watch_lanes(&mut watched, loop_ids.len(), &node, &built.loops, net, cfg.step_ms);
        loop_ids.extend(node.detectors().iter().cloned());
        reads.extend_from_slice(node.detector_reads());
        driven.push(DrivenLight {
            id: info.id.clone(),
            signals: LightSignals::new(&built.site, &info.program),
            monitor,
            shown: Vec::new(),
            next: Vec::new(),
        });
        nodes.push(node);
    }
    let ids: Vec<String> = lights.iter().map(|l| l.id.clone()).collect();
    let mut feeds = Vec::new();
    for (node, built) in sites.iter().enumerate() {
        for (exit, e) in built.exits.iter().enumerate() {
            let Some(light) = &e.downstream_light else { continue };
            let from = ids.iter().position(|id| id == light);
            let lane = from.and_then(|j| nodes.get(j)).and_then(|n: &SiteNode| n.lane_index(&e.lane));
            if let (Some(from), Some(lane)) = (from, lane) {
                feeds.push(DownstreamFeed { node, exit, from, lane });
            }
        }
    }
    let link = ControllerLink::new(cfg.bus, nodes, &ids, cfg.step_ms)?;
    let watched = quiet_lanes::with_edge_mates(watched, net.lanes.keys().map(String::as_str));
    Ok(Driven { lights: driven, slots, link, loop_ids, reads, watched, feeds })
}

/// Adds to `watched` the long lanes of `node`'s loops (its detectors from `first` in the flat
/// buffer: approach loops, and exit loops far enough from their lane's end), each lane once
/// with all its loops.
fn watch_lanes(
    watched: &mut Vec<WatchedLane>,
    first: usize,
    node: &SiteNode,
    loops: &[LoopSpec],
    net: &Network,
    step_ms: u32,
) {
    for (j, (id, read)) in node.detectors().iter().zip(node.detector_reads()).enumerate() {
        let Some(spec) = loops.iter().find(|l| l.id == *id) else { continue };
        let Ok(lane) = net.lane(&spec.lane) else { continue };
        if !quiet_lanes::is_long(lane.length, lane.speed, step_ms)
            || (*read == LoopRead::Standing && !quiet_lanes::clear_of_leavers(lane.length, spec.pos))
        {
            continue;
        }
        let w = match watched.iter().position(|w| w.lane == spec.lane) {
            Some(i) => i,
            None => {
                watched.push(WatchedLane { lane: spec.lane.clone(), ..WatchedLane::default() });
                watched.len() - 1
            }
        };
        if let Some(w) = watched.get_mut(w) {
            if quiet_lanes::reachable_on_entry(spec.pos, lane.speed, step_ms) {
                w.start_loops.push(first + j);
            } else {
                w.loops.push(first + j);
            }
        }
    }
}

/// The SUMO arguments every run shares: network, demand, seed, window, step and outputs.
fn sumo_args(cfg: &RunConfig, additional: Option<&Path>) -> Vec<String> {
    let out = |name: &str| path_arg(&cfg.out.join(name));
    let mut args = vec![
        "-n".into(),
        path_arg(&cfg.net),
        "-r".into(),
        path_arg(&cfg.routes),
        "--seed".into(),
        cfg.seed.to_string(),
        "-b".into(),
        cfg.begin.to_string(),
        "-e".into(),
        cfg.end.to_string(),
        "--step-length".into(),
        format!("{:?}", f64::from(cfg.step_ms) / 1000.0),
        "--tripinfo-output".into(),
        out("tripinfo.xml"),
        "--statistic-output".into(),
        out("statistic.xml"),
        "--summary-output".into(),
        out("summary.xml"),
        "--no-step-log".into(),
        "true".into(),
    ];
    if let Some(a) = additional {
        args.push("-a".into());
        args.push(path_arg(a));
    }
    args
}

/// Runs `cfg`.
///
/// # Errors
/// Any failure of SUMO, TraCI, the sites or the outputs; [`SumoError::Conflict`] when the
/// site monitor trips on a state about to be pushed.
pub fn run(sumo: &SumoHome, cfg: &RunConfig) -> Result<RunReport, SumoError> {
    if cfg.end <= cfg.begin {
        return Err(SumoError::EndBeforeBegin { begin: cfg.begin, end: cfg.end });
    }
    if !matches!(cfg.step_ms, 100 | 1000) {
        return Err(SumoError::Step(cfg.step_ms));
    }
    let log_paths = cfg.event_log.as_deref().map(run_event_log::paths).transpose()?;
    if log_paths.is_some()
        && let ControllerChoice::Sumo(kind) = cfg.controller
    {
        return Err(SumoError::EventLogOfSumo(format!("sumo:{}", kind.name())));
    }
    cfg.backend.check(sumo)?;
    std::fs::create_dir_all(&cfg.out).map_err(SumoError::io(&cfg.out))?;
    let steps = u64::from(cfg.end - cfg.begin) * 1000 / u64::from(cfg.step_ms);
    let bar = progress_bar(cfg, steps);
    let report = match cfg.controller {
        ControllerChoice::Project(method) => run_project(sumo, cfg, method, steps, log_paths.as_ref(), &bar)?,
        ControllerChoice::Sumo(SumoType::Static) => run_sumo_own(sumo, cfg, None, steps, &bar)?,
        ControllerChoice::Sumo(kind) => {
            let lights = inspect(sumo, &cfg.net, &cfg.out.join("inspect.log"))?;
            let programs: Vec<LightProgram<'_>> = lights
                .iter()
                .map(|l| LightProgram { id: &l.id, links: &l.links, program: &l.program })
                .collect();
            let params = field_params(1000)?;
            let min = f64::from(params.phi_min.get());
            let max = params.max_green.map_or(60.0, |m| f64::from(m.get()));
            let path = cfg.out.join(format!("{}.add.xml", kind.name()));
            std::fs::write(&path, own_program::additional_file(&programs, kind, min, max))
                .map_err(SumoError::io(&path))?;
            run_sumo_own(sumo, cfg, Some(&path), steps, &bar)?
        }
    };
    bar.finish_and_clear();
    Ok(report)
}

fn run_project(
    sumo: &SumoHome,
    cfg: &RunConfig,
    method: Method,
    steps: u64,
    log: Option<&sotl_atspm_csv::EventLogPaths>,
    bar: &indicatif::ProgressBar,
) -> Result<RunReport, SumoError> {
    let net = Network::read(&cfg.net)?;
    let lights = inspect(sumo, &cfg.net, &cfg.out.join("inspect.log"))?;
    let params = field_params(cfg.step_ms)?;
    let sites = build_sites(&lights, &net, cfg.step_ms, &params, Some(method), &cfg.out.join("sites"))?;
    let all_loops: Vec<LoopSpec> = if method.is_fixed_time() {
        Vec::new()
    } else {
        sites.iter().flat_map(|b| b.loops.iter().cloned()).collect()
    };
    let loops_path = cfg.out.join("loops.add.xml");
    std::fs::write(&loops_path, loop_layout::additional_file(&all_loops))
        .map_err(SumoError::io(&loops_path))?;
    let mut driven = drive(&sites, &lights, &net, method, cfg)?;
    if log.is_some() {
        for node in driven.link.nodes_mut() {
            node.start_event_log(cfg.step_ms, run_event_log::start(cfg.begin));
        }
    }

    let start = Start { sumo, args: sumo_args(cfg, Some(&loops_path)), log: cfg.out.join("sumo.log") };
    let Stepped { wall, cpu, pushed, checked, digest } = match cfg.backend {
        Backend::Tcp => step_project::<TcpStepping>(&start, cfg, &mut driven, steps, bar)?,
        #[cfg(feature = "libsumo")]
        Backend::Libsumo => step_project::<LibsumoStepping>(&start, cfg, &mut driven, steps, bar)?,
        #[cfg(not(feature = "libsumo"))]
        Backend::Libsumo => return Err(LibsumoError::NotBuilt.into()),
    };
    let metrics = read_outputs(cfg)?;
    let events = match log {
        Some(paths) => {
            let ids: Vec<String> = lights.iter().map(|l| l.id.clone()).collect();
            run_event_log::write(paths, driven.link.nodes(), &ids)?
        }
        None => 0,
    };
    Ok(RunReport { metrics, steps, wall, cpu, lights: driven.lights.len(), pushed, checked, digest, events })
}

/// FNV-1a over `bytes`, continuing from `hash`.
fn fnv1a(hash: u64, bytes: &[u8]) -> u64 {
    bytes.iter().fold(hash, |h, b| (h ^ u64::from(*b)).wrapping_mul(0x0100_0000_01b3))
}

/// What the stepping of a project run did.
struct Stepped {
    wall: Duration,
    cpu: Duration,
    pushed: u64,
    checked: u64,
    digest: u64,
}

/// How a run's SUMO starts: its installation, arguments and console log.
struct Start<'a> {
    sumo: &'a SumoHome,
    args: Vec<String>,
    log: PathBuf,
}

/// Starts SUMO, steps a project run to its end and closes SUMO.
fn step_project<S: Stepping>(
    start: &Start<'_>,
    cfg: &RunConfig,
    driven: &mut Driven,
    steps: u64,
    bar: &indicatif::ProgressBar,
) -> Result<Stepped, SumoError> {
    let mut quiet = QuietLanes::new(driven.watched.clone(), driven.loop_ids.len())?;
    let loops = LoopsRead { ids: &driven.loop_ids, reads: &driven.reads, quiet: &quiet };
    let mut sumo = S::start(start.sumo, &start.args, &start.log, loops)?;
    let mut queues = Vec::with_capacity(driven.feeds.len());
    let mut presence = vec![false; driven.loop_ids.len()];
    let groups = driven.slots.last().map_or(0, |s| s.groups + s.group_count);
    let mut shown = vec![Indication::Red; groups];
    let mut readings: Vec<LampReading> = Vec::new();
    let mut changed: Vec<usize> = Vec::with_capacity(driven.lights.len());
    let (mut pushed, mut checked, mut digest) = (0u64, 0u64, 0xcbf2_9ce4_8422_2325_u64);
    let clock = SteppingClock::start(&sumo);
    for k in 0..steps {
        let now = Instant(u32::try_from(k).unwrap_or(u32::MAX));
        driven.pass_downstream(&mut queues);
        driven.link.step(now, &driven.slots, &presence, &mut shown)?;
        changed.clear();
        for (i, (light, s)) in driven.lights.iter_mut().zip(&driven.slots).enumerate() {
            let lamps = shown.get(s.groups..s.groups + s.group_count).unwrap_or_default();
            light.signals.write_state(lamps, &mut light.next);
            light.signals.read_back(&light.next, &mut readings);
            checked += 1;
            if let Some(fault) = light.monitor.observe(&readings) {
                return Err(SumoError::Conflict {
                    light: light.id.clone(),
                    time: f64::from(cfg.begin) + k as f64 * f64::from(cfg.step_ms) / 1000.0,
                    state: String::from_utf8_lossy(&light.next).into_owned(),
                    fault,
                });
            }
            if light.next != light.shown {
                std::mem::swap(&mut light.next, &mut light.shown);
                changed.push(i);
                digest = fnv1a(fnv1a(fnv1a(digest, &k.to_le_bytes()), light.id.as_bytes()), &light.shown);
            }
        }
        pushed += changed.len() as u64;
        let lights = &driven.lights;
        let sets = changed.iter().filter_map(|&i| lights.get(i)).map(|l| (l.id.as_str(), l.shown.as_slice()));
        sumo.set_states_and_step(sets, &mut quiet, &mut presence)?;
        if k % 64 == 0 {
            bar.set_position(k);
        }
    }
    let (wall, cpu) = clock.read(&sumo);
    sumo.close()?;
    Ok(Stepped { wall, cpu, pushed, checked, digest })
}

fn run_sumo_own(
    sumo: &SumoHome,
    cfg: &RunConfig,
    additional: Option<&Path>,
    steps: u64,
    bar: &indicatif::ProgressBar,
) -> Result<RunReport, SumoError> {
    let start = Start { sumo, args: sumo_args(cfg, additional), log: cfg.out.join("sumo.log") };
    let (wall, cpu) = match cfg.backend {
        Backend::Tcp => step_sumo_own::<TcpStepping>(&start, cfg, steps, bar)?,
        #[cfg(feature = "libsumo")]
        Backend::Libsumo => step_sumo_own::<LibsumoStepping>(&start, cfg, steps, bar)?,
        #[cfg(not(feature = "libsumo"))]
        Backend::Libsumo => return Err(LibsumoError::NotBuilt.into()),
    };
    let metrics = read_outputs(cfg)?;
    Ok(RunReport { metrics, steps, wall, cpu, lights: 0, pushed: 0, checked: 0, digest: 0, events: 0 })
}

/// Starts SUMO, steps a run of SUMO's own controllers a simulated minute per call, and closes
/// SUMO: the wall-clock and CPU time of the stepping.
fn step_sumo_own<S: Stepping>(
    start: &Start<'_>,
    cfg: &RunConfig,
    steps: u64,
    bar: &indicatif::ProgressBar,
) -> Result<(Duration, Duration), SumoError> {
    let quiet = QuietLanes::new(Vec::new(), 0)?;
    let mut sumo =
        S::start(start.sumo, &start.args, &start.log, LoopsRead { ids: &[], reads: &[], quiet: &quiet })?;
    let clock = SteppingClock::start(&sumo);
    let chunk = (60_000 / u64::from(cfg.step_ms)).max(1);
    let mut k = 0;
    while k < steps {
        let n = chunk.min(steps - k);
        k += n;
        let target = f64::from(cfg.begin) + k as f64 * f64::from(cfg.step_ms) / 1000.0;
        sumo.step_to(target)?;
        bar.set_position(k);
    }
    let times = clock.read(&sumo);
    sumo.close()?;
    Ok(times)
}

fn read_outputs(cfg: &RunConfig) -> Result<Metrics, SumoError> {
    read_metrics(
        &cfg.out.join("tripinfo.xml"),
        &cfg.out.join("statistic.xml"),
        &cfg.out.join("summary.xml"),
        f64::from(cfg.end - cfg.begin),
    )
}

fn progress_bar(cfg: &RunConfig, steps: u64) -> indicatif::ProgressBar {
    if !cfg.progress {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(steps);
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{msg} [{bar:30}] {pos}/{len} steps of simulated time ({per_sec}, eta {eta})",
    ) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message(cfg.controller.name());
    bar
}

/// A path as a command-line argument.
pub(crate) fn path_arg(p: &Path) -> String {
    p.to_string_lossy().into_owned()
}

/// A light id as a file name (`/` and other separators replaced).
#[must_use]
pub fn file_safe(id: &str) -> String {
    id.chars()
        .map(|c| if c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.') { c } else { '_' })
        .collect()
}
