//! One run from start to end: build the controllers, step the grid, average the metrics.

use sotl_grid::config::RunConfig;
use sotl_grid::control::SignalControl;
use sotl_grid::controllers::build_controllers;
use sotl_grid::layout::Layout;
use std::io::Write;

use crate::error::SimError;
use crate::grid_event_log::GridEventLog;
use crate::local_control::LocalControl;
use crate::metrics::{RunSummary, TickMetrics};
use crate::run_progress::RunProgress;

/// A finished run.
#[derive(Clone, Debug, PartialEq)]
pub struct RunOutput {
    /// The run averages.
    pub summary: RunSummary,
    /// Every tick's metrics, when asked for.
    pub series: Option<Vec<TickMetrics>>,
}

/// Runs `config` with in-process controllers ([`LocalControl`] over [`build_controllers`]).
/// Nobody reads their lights, so a grid frozen in a gridlock no light can release is stepped
/// without them ([`crate::Sim::skip_gridlock`]): the output is [`run_with`]'s, byte for byte.
///
/// # Errors
/// [`SimError`] for a bad configuration.
pub fn run(config: &RunConfig, keep_series: bool) -> Result<RunOutput, SimError> {
    let control = local_control(config)?;
    run_to_end(RunProgress::new(config, control)?.skipping_gridlock(), config, keep_series)
}

/// The in-process controller side of `config`.
///
/// # Errors
/// [`SimError`] for a bad configuration.
pub fn local_control(config: &RunConfig) -> Result<LocalControl, SimError> {
    let layout = Layout::new(&config.grid)?;
    let controllers =
        build_controllers(&layout, config.method, config.params, config.faulty, config.seed, config.cars)?;
    Ok(LocalControl::new(controllers))
}

/// Runs `config` with in-process controllers that log every lamp change, loop edge and green
/// termination; the output is [`run`]'s, byte for byte.
///
/// # Errors
/// [`SimError`] for a bad configuration.
pub fn run_logged(config: &RunConfig, keep_series: bool) -> Result<(RunOutput, GridEventLog), SimError> {
    let mut control = local_control(config)?.with_event_log();
    let out = run_with(config, sotl_node::bus_control::Borrowed(&mut control), keep_series)?;
    let mut log = control.take_event_log().unwrap_or_else(|| GridEventLog::new(0));
    let counted = control
        .loops()
        .iter()
        .flat_map(|approaches| [approaches.a, approaches.b])
        .flat_map(|approach| approach.loops().map(|l| u64::from(l.arrivals())))
        .sum();
    log.set_counted_rising_edges(counted);
    Ok((out, log))
}

/// Runs `config` against any controller side; the same controllers give the same output.
///
/// # Errors
/// [`SimError`] for a bad configuration or a failing controller side.
pub fn run_with<C: SignalControl>(
    config: &RunConfig,
    control: C,
    keep_series: bool,
) -> Result<RunOutput, SimError> {
    run_to_end(RunProgress::new(config, control)?, config, keep_series)
}

/// Steps `progress` to the end of `config`'s ticks.
fn run_to_end<C: SignalControl>(
    mut progress: RunProgress<C>,
    config: &RunConfig,
    keep_series: bool,
) -> Result<RunOutput, SimError> {
    let mut series = keep_series.then(|| Vec::with_capacity(config.ticks as usize));
    while !progress.is_finished() {
        let m = progress.step()?;
        if let Some(s) = series.as_mut() {
            s.push(m);
        }
    }
    Ok(RunOutput { summary: progress.summary(), series })
}

/// Writes a per-tick series as CSV: `tick,cars,avg_speed,stopped_fraction,avg_wait,left,entered,lost`.
///
/// # Errors
/// [`SimError::Host`] or [`SimError::Csv`] when writing fails.
pub fn write_series(out: impl Write, series: &[TickMetrics]) -> Result<(), SimError> {
    let mut w = csv::Writer::from_writer(out);
    w.write_record(["tick", "cars", "avg_speed", "stopped_fraction", "avg_wait", "left", "entered", "lost"])?;
    for m in series {
        w.write_record([
            m.tick.to_string(),
            m.cars.to_string(),
            format!("{:.6}", m.mean_speed),
            format!("{:.6}", m.stopped_fraction),
            format!("{:.6}", m.mean_wait),
            m.left.to_string(),
            m.entered.to_string(),
            format!("{:.3}", m.lost),
        ])?;
    }
    w.flush()?;
    Ok(())
}
