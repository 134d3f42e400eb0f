//! The comparison's `results.csv`: one row per network, controller and seed.

use std::fmt::Write as _;

use crate::outputs::Metrics;

/// The header of `results.csv`.
pub const HEADER: &str = "network,controller,seed,trips,mean_travel_time,mean_time_loss,mean_waiting_time,mean_stops,teleports,throughput,unfinished,mean_depart_delay,p95_time_loss";

/// One row.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// The network's name (its file name without `.net.xml`).
    pub network: String,
    /// A project method's name, or `sumo:static`, `sumo:actuated`.
    pub controller: String,
    /// SUMO's seed.
    pub seed: u64,
    /// The figures.
    pub metrics: Metrics,
}

impl Row {
    /// The row as CSV (no line end).
    #[must_use]
    pub fn to_csv(&self) -> String {
        let m = &self.metrics;
        let mut s = String::new();
        let _ = write!(
            s,
            "{},{},{},{},{:.2},{:.2},{:.2},{:.3},{},{:.1},{},{:.2},{:.2}",
            field(&self.network),
            field(&self.controller),
            self.seed,
            m.trips,
            m.mean_travel_time,
            m.mean_time_loss,
            m.mean_waiting_time,
            m.mean_stops,
            m.teleports,
            m.throughput,
            m.unfinished,
            m.mean_depart_delay,
            m.p95_time_loss
        );
        s
    }
}

/// A CSV field, quoted when it holds a comma or a quote.
fn field(s: &str) -> String {
    if s.contains([',', '"', '\n']) { format!("\"{}\"", s.replace('"', "\"\"")) } else { s.to_owned() }
}

/// The whole file.
#[must_use]
pub fn to_csv(rows: &[Row]) -> String {
    let mut s = String::from(HEADER);
    s.push('\n');
    for r in rows {
        s.push_str(&r.to_csv());
        s.push('\n');
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_row_has_a_field_per_header_column() {
        let row = Row {
            network: "grid,3".into(),
            controller: "sumo:static".into(),
            seed: 1,
            metrics: Metrics::default(),
        };
        let csv = to_csv(&[row]);
        let line = csv.lines().nth(1).unwrap_or_default();
        assert!(line.starts_with("\"grid,3\",sumo:static,1,0,"));
        assert_eq!(line.replacen("\"grid,3\"", "g", 1).split(',').count(), HEADER.split(',').count());
    }
}
