//! A run advanced one tick at a time, with the averages of its measured ticks so far.
//!
//! [`crate::run_with`] is this loop run to the end; the live view (`sotl-sim watch`) and the
//! animated figures (`sotl-sim gif`) step the same loop and only read the state between ticks,
//! so what they show is the run `sotl-sim run` measures, tick for tick.

use sotl_grid::config::RunConfig;
use sotl_grid::control::SignalControl;

use crate::error::SimError;
use crate::metrics::{RunAccumulator, RunSummary, TickMetrics};
use crate::sim::Sim;

/// One run between two ticks: the grid and the accumulator of its measured ticks.
#[derive(Debug)]
pub struct RunProgress<C: SignalControl> {
    sim: Sim<C>,
    acc: RunAccumulator,
    last: Option<TickMetrics>,
}

impl<C: SignalControl> RunProgress<C> {
    /// The run of `config` at tick 0, its lights set by `control`.
    ///
    /// # Errors
    /// [`SimError`] for a bad configuration (see [`Sim::new`]).
    pub fn new(config: &RunConfig, control: C) -> Result<RunProgress<C>, SimError> {
        let sim = Sim::new(config, control)?;
        Ok(RunProgress { sim, acc: RunAccumulator::new(0), last: None })
    }

    /// The same run, its frozen gridlock (if it comes to one) stepped without the controllers
    /// and the car procedure ([`Sim::skip_gridlock`]): for runs whose lights nobody reads.
    #[must_use]
    pub fn skipping_gridlock(mut self) -> RunProgress<C> {
        self.sim.skip_gridlock();
        self
    }

    /// Runs one tick; the measured window starts at the warm-up's end (`config.warmup`).
    ///
    /// # Errors
    /// [`SimError::Host`] (its `Control` variant) when the controller side fails.
    pub fn step(&mut self) -> Result<TickMetrics, SimError> {
        let t = self.sim.tick();
        if t == self.sim.config().warmup {
            self.acc = RunAccumulator::new(self.sim.car_count());
            self.sim.reset_waits();
        }
        let cars_before = self.sim.car_count();
        let m = self.sim.step()?;
        self.acc.add_car_steps(u64::from(m.moved_cars) + u64::from(m.left));
        debug_assert!(m.moved_cars + m.left == cars_before);
        if t >= self.sim.config().warmup {
            self.acc.add(&m);
        }
        self.last = Some(m);
        Ok(m)
    }

    /// True once the run's `config.ticks` ticks have run.
    #[must_use]
    pub fn is_finished(&self) -> bool {
        self.sim.tick() >= self.sim.config().ticks
    }

    /// Ticks run so far.
    #[must_use]
    pub fn ticks_run(&self) -> u32 {
        self.sim.tick()
    }

    /// The metrics of the last tick run (`None` before the first).
    #[must_use]
    pub fn last(&self) -> Option<&TickMetrics> {
        self.last.as_ref()
    }

    /// The averages over the measured ticks run so far, with the tail of the waits
    /// ([`Sim::wait_tail`]): after `n` ticks, the summary `run` gives for the same
    /// configuration with `ticks = n`.
    #[must_use]
    pub fn summary(&self) -> RunSummary {
        let (p95_wait, max_wait) = self.sim.wait_tail();
        RunSummary { p95_wait, max_wait, ..self.acc.finish() }
    }

    /// The grid, to read (never to step: [`step`](Self::step) keeps the averages).
    #[must_use]
    pub fn sim(&self) -> &Sim<C> {
        &self.sim
    }
}
