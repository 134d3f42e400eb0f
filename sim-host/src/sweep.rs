//! The paper's sweeps: every (method, cars, seed) of an experiment, in parallel, written as CSV.
//!
//! Runs are independent and each is deterministic, so the rows do not depend on the number of
//! threads or the order they finish in: rows are put back in the canonical order (method as in
//! the method list, then cars, then seed) and `results.csv` is byte-identical for any thread
//! count. The largest runs are started first so that both cores stay busy to the end.

use std::io::Write;
use std::str::FromStr;

use rayon::prelude::*;
use sotl_firmware::{Method, Params};

use crate::config::{Detectors, Experiment, GridConfig, RunConfig};
use crate::error::SimError;
use crate::metrics::RunSummary;
use crate::run::run;

/// `FROM:TO:STEP`, both ends included when on the step (the paper's `20:2000:20`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CarsRange {
    /// First value.
    pub from: u32,
    /// Last value (included when `from + k·step` hits it).
    pub to: u32,
    /// Step, at least 1.
    pub step: u32,
}

impl CarsRange {
    /// The paper's `20:2000:20`: 100 values from 20 to 2000.
    pub const PAPER: CarsRange = CarsRange { from: 20, to: 2000, step: 20 };

    /// The values.
    #[must_use]
    pub fn values(&self) -> Vec<u32> {
        (self.from..=self.to).step_by(self.step.max(1) as usize).collect()
    }
}

impl FromStr for CarsRange {
    type Err = SimError;
    fn from_str(s: &str) -> Result<CarsRange, SimError> {
        let bad = || SimError::Config(format!("cars range {s:?} is not FROM:TO:STEP (e.g. 20:2000:20)"));
        let parts: Vec<&str> = s.split(':').collect();
        let num = |p: &str| p.trim().parse::<u32>().map_err(|_| bad());
        match parts.as_slice() {
            [one] => {
                let v = num(one)?;
                Ok(CarsRange { from: v, to: v, step: 1 })
            }
            [from, to, step] => {
                let r = CarsRange { from: num(from)?, to: num(to)?, step: num(step)? };
                if r.step == 0 || r.from > r.to {
                    return Err(bad());
                }
                Ok(r)
            }
            _ => Err(bad()),
        }
    }
}

/// What a sweep runs.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepSpec {
    /// The experiment (named in the CSV).
    pub experiment: Experiment,
    /// Every run's configuration; method, params, cars and seed are replaced per run.
    pub base: RunConfig,
    /// Methods, in plot and CSV order.
    pub methods: Vec<Method>,
    /// Each method's controller parameters (same length as `methods`).
    pub params: Vec<Params>,
    /// Numbers of cars (`c_max` in B).
    pub cars: Vec<u32>,
    /// Seeds.
    pub seeds: Vec<u64>,
}

impl SweepSpec {
    /// The paper's sweep of `experiment`: all seven methods, `cars`, `ticks`, seeds
    /// `first_seed .. first_seed + seeds`.
    #[must_use]
    pub fn paper(
        experiment: Experiment,
        cars: &CarsRange,
        ticks: u32,
        first_seed: u64,
        seeds: u32,
    ) -> SweepSpec {
        let base = RunConfig::paper(experiment, Method::SotlPlatoon, 0, ticks, first_seed);
        SweepSpec {
            experiment,
            base,
            methods: Method::ALL.to_vec(),
            params: Method::ALL.iter().map(|&m| paper_params(m, &base.grid)).collect(),
            cars: cars.values(),
            seeds: (0..u64::from(seeds)).map(|k| first_seed + k).collect(),
        }
    }

    /// The runs, in canonical order.
    #[must_use]
    pub fn runs(&self) -> Vec<RunConfig> {
        let mut out = Vec::with_capacity(self.methods.len() * self.cars.len() * self.seeds.len());
        for (&method, &params) in self.methods.iter().zip(&self.params) {
            for &cars in &self.cars {
                for &seed in &self.seeds {
                    out.push(RunConfig { method, params, cars, seed, ..self.base });
                }
            }
        }
        out
    }
}

/// The paper's parameters of `method` on `grid`: [`Params::PAPER`], optim with `p = r + 3`.
#[must_use]
pub fn paper_params(method: Method, grid: &GridConfig) -> Params {
    let mut p = Params::PAPER;
    if method == Method::Optim {
        p.period = RunConfig::optim_period(grid);
    }
    p
}

/// One row of `results.csv`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweepRow {
    /// The experiment.
    pub experiment: Experiment,
    /// The run's configuration.
    pub config: RunConfig,
    /// Its averages.
    pub summary: RunSummary,
}

/// Runs every run of `spec` on `threads` threads (`None`: rayon's default, one per core),
/// calling `done` as each run finishes (in completion order, from worker threads).
///
/// # Errors
/// The first [`SimError`] of any run, or a thread pool that cannot be built.
pub fn run_sweep(
    spec: &SweepSpec,
    threads: Option<usize>,
    done: &(dyn Fn(&SweepRow) + Sync),
) -> Result<Vec<SweepRow>, SimError> {
    let runs = spec.runs();
    let mut by_size: Vec<usize> = (0..runs.len()).collect();
    by_size.sort_by_key(|&i| std::cmp::Reverse(runs[i].cars));
    let work = || -> Result<Vec<(usize, SweepRow)>, SimError> {
        by_size
            .par_iter()
            .map(|&i| {
                let config = runs[i];
                let summary = run(&config, false)?.summary;
                let row = SweepRow { experiment: spec.experiment, config, summary };
                done(&row);
                Ok((i, row))
            })
            .collect()
    };
    let mut rows = match threads {
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map_err(|e| SimError::Config(format!("thread pool: {e}")))?
            .install(work)?,
        None => work()?,
    };
    rows.sort_by_key(|(i, _)| *i);
    Ok(rows.into_iter().map(|(_, r)| r).collect())
}

/// The CSV header of [`write_csv`].
pub const CSV_HEADER: [&str; 16] = [
    "experiment",
    "method",
    "cars",
    "seed",
    "avg_speed",
    "stopped_fraction",
    "avg_wait",
    "avg_cars",
    "throughput",
    "avg_delay",
    "trips",
    "ticks",
    "warmup",
    "faulty",
    "detectors",
    "car_steps",
];

/// Writes `rows` as CSV (fixed decimals, so equal runs give equal bytes).
///
/// # Errors
/// [`SimError::Csv`] or [`SimError::Io`] when writing fails.
pub fn write_csv(out: impl Write, rows: &[SweepRow]) -> Result<(), SimError> {
    let mut w = csv::Writer::from_writer(out);
    w.write_record(CSV_HEADER)?;
    for r in rows {
        let c = &r.config;
        let s = &r.summary;
        w.write_record([
            r.experiment.name().to_owned(),
            c.method.name().to_owned(),
            c.cars.to_string(),
            c.seed.to_string(),
            format!("{:.6}", s.avg_speed),
            format!("{:.6}", s.stopped_fraction),
            format!("{:.6}", s.avg_wait),
            format!("{:.6}", s.avg_cars),
            format!("{:.6}", s.throughput),
            format!("{:.6}", s.avg_delay),
            s.trips.to_string(),
            c.ticks.to_string(),
            c.warmup.to_string(),
            format!("{:.4}", c.faulty),
            match c.detectors {
                Detectors::Ideal => "ideal".to_owned(),
                Detectors::Loop => "loop".to_owned(),
            },
            s.car_steps.to_string(),
        ])?;
    }
    w.flush()?;
    Ok(())
}

/// The mean over seeds of `value` for each (method, cars), methods in `methods` order, cars
/// ascending: the curves of the paper's figures.
#[must_use]
pub fn mean_over_seeds(
    rows: &[SweepRow],
    methods: &[Method],
    value: impl Fn(&SweepRow) -> f64,
) -> Vec<(Method, Vec<(u32, f64)>)> {
    methods
        .iter()
        .map(|&m| {
            let mut cars: Vec<u32> =
                rows.iter().filter(|r| r.config.method == m).map(|r| r.config.cars).collect();
            cars.sort_unstable();
            cars.dedup();
            let points = cars
                .into_iter()
                .map(|c| {
                    let vals: Vec<f64> = rows
                        .iter()
                        .filter(|r| r.config.method == m && r.config.cars == c)
                        .map(&value)
                        .collect();
                    (c, vals.iter().sum::<f64>() / vals.len().max(1) as f64)
                })
                .collect();
            (m, points)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cars_range_parses_the_paper_default() {
        let r: CarsRange = "20:2000:20".parse().unwrap();
        assert_eq!(r, CarsRange::PAPER);
        assert_eq!(r.values().len(), 100);
        assert_eq!(r.values().last(), Some(&2000));
        assert_eq!("500".parse::<CarsRange>().unwrap().values(), vec![500]);
        assert!("20:10:5".parse::<CarsRange>().is_err());
        assert!("1:2:0".parse::<CarsRange>().is_err());
        assert!("a:b".parse::<CarsRange>().is_err());
    }
}
