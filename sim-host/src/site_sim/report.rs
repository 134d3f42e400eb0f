//! A single-intersection run's measures per lane, per group and for every vehicle, as text and
//! as CSV (`groups.csv`, `lanes.csv`).

use std::fmt;
use std::path::{Path, PathBuf};

use sotl_firmware::Method;

use crate::site_sim::error::SiteSimError;
use crate::site_sim::movement_stats::MovementSummary;

/// One lane's measures.
#[derive(Clone, Debug, PartialEq)]
pub struct LaneReport {
    /// Its group's name.
    pub group: String,
    /// Its number.
    pub lane: u8,
    /// The measures.
    pub summary: MovementSummary,
}

/// One group's measures (vehicles over all its lanes, or one crosswalk's pedestrians).
#[derive(Clone, Debug, PartialEq)]
pub struct GroupReport {
    /// The group's name.
    pub group: String,
    /// A pedestrian group: the measures are of pedestrians (delay from arrival to walk).
    pub pedestrian: bool,
    /// Its approach lanes (0 for a pedestrian group).
    pub lanes: usize,
    /// The measures.
    pub summary: MovementSummary,
}

/// The result of a single-intersection run.
#[derive(Clone, Debug, PartialEq)]
pub struct SiteReport {
    /// `[site] name`.
    pub site: String,
    /// The method.
    pub method: Method,
    /// The seed.
    pub seed: u64,
    /// Controller ticks run.
    pub ticks: u32,
    /// The site's tick.
    pub tick_ms: u32,
    /// Simulated seconds (car steps).
    pub seconds: u64,
    /// Per lane.
    pub lanes: Vec<LaneReport>,
    /// Per group, in the site file's order.
    pub groups: Vec<GroupReport>,
    /// Every vehicle of the site.
    pub total: MovementSummary,
}

/// The CSV columns of a movement's measures.
const MEASURES: [&str; 8] = [
    "arrived",
    "served",
    "delay_mean_s",
    "delay_p95_s",
    "queue_max",
    "queue_mean",
    "throughput_veh_h",
    "kind",
];

fn optional(value: Option<f64>) -> String {
    value.map_or_else(|| "-".to_owned(), |v| format!("{v:.2}"))
}

fn measures(s: &MovementSummary, kind: &str) -> [String; 8] {
    [
        s.arrived.to_string(),
        s.served.to_string(),
        optional(s.mean_delay_s),
        optional(s.p95_delay_s),
        s.max_queue.to_string(),
        format!("{:.3}", s.mean_queue),
        format!("{:.1}", s.throughput_per_h),
        kind.to_owned(),
    ]
}

impl fmt::Display for SiteReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "site              {}", self.site)?;
        writeln!(f, "method            {}", self.method.name())?;
        writeln!(f, "seed              {}", self.seed)?;
        writeln!(f, "ticks             {} of {} ms ({} s)", self.ticks, self.tick_ms, self.seconds)?;
        writeln!(
            f,
            "{:<8} {:>5} {:>8} {:>8} {:>10} {:>9} {:>9} {:>10} {:>8}",
            "group", "lanes", "arrived", "served", "delay_s", "p95_s", "queue_max", "queue_mean", "veh/h"
        )?;
        let row = |f: &mut fmt::Formatter<'_>, name: &str, lanes: &str, s: &MovementSummary, flow: String| {
            writeln!(
                f,
                "{name:<8} {lanes:>5} {:>8} {:>8} {:>10} {:>9} {:>9} {:>10.3} {flow:>8}",
                s.arrived,
                s.served,
                optional(s.mean_delay_s),
                optional(s.p95_delay_s),
                s.max_queue,
                s.mean_queue,
            )
        };
        for g in &self.groups {
            let (lanes, flow) = if g.pedestrian {
                ("ped".to_owned(), "-".to_owned())
            } else {
                (g.lanes.to_string(), format!("{:.1}", g.summary.throughput_per_h))
            };
            row(f, &g.group, &lanes, &g.summary, flow)?;
        }
        let lanes = self.lanes.len().to_string();
        row(f, "all", &lanes, &self.total, format!("{:.1}", self.total.throughput_per_h))
    }
}

impl SiteReport {
    /// Writes `groups.csv` (one row per group and a row `all` for every vehicle) and
    /// `lanes.csv` (one row per lane) into `dir`; returns the files written.
    ///
    /// # Errors
    /// [`SiteSimError::Output`] naming the file that could not be written.
    pub fn write_csv(&self, dir: &Path) -> Result<Vec<PathBuf>, SiteSimError> {
        let groups = dir.join("groups.csv");
        let lanes = dir.join("lanes.csv");
        self.write_groups(&groups).map_err(|source| SiteSimError::Output { path: groups.clone(), source })?;
        self.write_lanes(&lanes).map_err(|source| SiteSimError::Output { path: lanes.clone(), source })?;
        Ok(vec![groups, lanes])
    }

    fn header(first: &[&str]) -> Vec<String> {
        first.iter().chain(&MEASURES).map(|s| (*s).to_owned()).collect()
    }

    fn write_groups(&self, path: &Path) -> Result<(), csv::Error> {
        let mut w = csv::Writer::from_path(path)?;
        w.write_record(Self::header(&["site", "method", "seed", "group", "lanes"]))?;
        let head = |group: &str, lanes: String| {
            vec![
                self.site.clone(),
                self.method.name().to_owned(),
                self.seed.to_string(),
                group.to_owned(),
                lanes,
            ]
        };
        for g in &self.groups {
            let kind = if g.pedestrian { "pedestrian" } else { "vehicle" };
            let mut record = head(&g.group, g.lanes.to_string());
            record.extend(measures(&g.summary, kind));
            w.write_record(record)?;
        }
        let mut record = head("all", self.lanes.len().to_string());
        record.extend(measures(&self.total, "vehicle"));
        w.write_record(record)?;
        w.flush()?;
        Ok(())
    }

    fn write_lanes(&self, path: &Path) -> Result<(), csv::Error> {
        let mut w = csv::Writer::from_path(path)?;
        w.write_record(Self::header(&["site", "method", "seed", "group", "lane"]))?;
        for l in &self.lanes {
            let mut record = vec![
                self.site.clone(),
                self.method.name().to_owned(),
                self.seed.to_string(),
                l.group.clone(),
                l.lane.to_string(),
            ];
            record.extend(measures(&l.summary, "vehicle"));
            w.write_record(record)?;
        }
        w.flush()?;
        Ok(())
    }
}
