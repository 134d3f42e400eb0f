//! The paper's one-way grid in SUMO: `netgenerate --grid` with every west-bound and north-bound
//! edge removed, so horizontal streets run east and vertical streets run south (the paper's
//! first experiment, without the torus), a light at every crossing; and its demand: a Poisson
//! flow entering every street at its upstream end and running straight through (the paper's
//! cars do not turn), so SUMO's `--seed` draws the arrivals.

use std::fmt::Write as _;
use std::path::Path;

use crate::error::SumoError;
use crate::sumo_home::{SumoHome, run_tool};

/// A one-way grid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OneWayGrid {
    /// Streets each way (crossings per side), 2..=26.
    pub size: u8,
    /// Block length, metres (the paper's 17 patches of 7.5 m are 127.5 m).
    pub block: f64,
    /// Yellow, seconds (the static program's, and so the site's).
    pub yellow: u32,
    /// All-red, seconds.
    pub all_red: u32,
}

impl OneWayGrid {
    /// The paper's 10 × 10 grid with 4 s yellow and 2 s all-red.
    pub const PAPER: OneWayGrid = OneWayGrid { size: 10, block: 127.5, yellow: 4, all_red: 2 };

    fn column(x: u8) -> char {
        char::from(b'A' + x)
    }

    /// The edges netgenerate builds that run west or north, to be removed.
    #[must_use]
    pub fn removed_edges(&self) -> Vec<String> {
        let n = self.size;
        let c = OneWayGrid::column;
        let mut out = Vec::new();
        for y in 0..n {
            out.push(format!("right{y}{}{y}", c(n - 1)));
            out.push(format!("{}{y}left{y}", c(0)));
            for x in 1..n {
                out.push(format!("{}{y}{}{y}", c(x), c(x - 1)));
            }
        }
        for x in 0..n {
            out.push(format!("bottom{x}{}0", c(x)));
            out.push(format!("{}{}top{x}", c(x), n - 1));
            for y in 0..(n - 1) {
                out.push(format!("{}{y}{}{}", c(x), c(x), y + 1));
            }
        }
        out
    }

    /// The routes: east along every row, south along every column, each edge list in order.
    #[must_use]
    pub fn routes(&self) -> Vec<(String, Vec<String>)> {
        let n = self.size;
        let c = OneWayGrid::column;
        let mut out = Vec::new();
        for y in 0..n {
            let mut edges = vec![format!("left{y}{}{y}", c(0))];
            edges.extend((1..n).map(|x| format!("{}{y}{}{y}", c(x - 1), c(x))));
            edges.push(format!("{}{y}right{y}", c(n - 1)));
            out.push((format!("east{y}"), edges));
        }
        for x in 0..n {
            let mut edges = vec![format!("top{x}{}{}", c(x), n - 1)];
            edges.extend((1..n).rev().map(|y| format!("{}{y}{}{}", c(x), c(x), y - 1)));
            edges.push(format!("{}0bottom{x}", c(x)));
            out.push((format!("south{x}"), edges));
        }
        out
    }

    /// Writes the network to `net` with `netgenerate`.
    ///
    /// # Errors
    /// [`SumoError::GridSize`] for a size outside 2..=26, [`SumoError::Tool`] when netgenerate fails.
    pub fn generate(&self, sumo: &SumoHome, net: &Path) -> Result<(), SumoError> {
        let mut cmd = sumo.grid_command(self.size, self.block)?;
        cmd.args(["--default-junction-type", "traffic_light", "--no-turnarounds", "true"])
            .args([
                "--tls.yellow.time",
                &self.yellow.to_string(),
                "--tls.allred.time",
                &self.all_red.to_string(),
            ])
            .args(["--remove-edges.explicit", &self.removed_edges().join(",")])
            .args(["--no-warnings", "true", "--seed", "0"])
            .arg("-o")
            .arg(net);
        run_tool(&mut cmd)
    }

    /// The route file: on every street a flow of `per_street` vehicles an hour (Poisson
    /// arrivals), from `begin` to `end` seconds.
    #[must_use]
    pub fn demand(&self, per_street: f64, begin: u32, end: u32) -> String {
        let mut s = String::from("<routes>\n");
        s.push_str("    <vType id=\"car\" length=\"5\" minGap=\"2.5\" maxSpeed=\"13.89\"/>\n");
        let rate = per_street / 3600.0;
        for (id, edges) in self.routes() {
            let _ = writeln!(s, "    <route id=\"{id}\" edges=\"{}\"/>", edges.join(" "));
            let _ = writeln!(
                s,
                "    <flow id=\"f_{id}\" type=\"car\" route=\"{id}\" begin=\"{begin}\" end=\"{end}\" period=\"exp({rate:.6})\" departLane=\"best\" departSpeed=\"max\"/>"
            );
        }
        s.push_str("</routes>\n");
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_edge_against_the_one_way_direction_is_removed() {
        let g = OneWayGrid { size: 3, ..OneWayGrid::PAPER };
        let removed = g.removed_edges();
        // Per row: 2 west-bound inner edges and 2 fringe edges; the same per column.
        assert_eq!(removed.len(), 3 * 4 + 3 * 4);
        assert!(removed.contains(&"B1A1".to_owned()) && removed.contains(&"A0A1".to_owned()));
        assert!(!removed.contains(&"A1B1".to_owned()) && !removed.contains(&"B2B1".to_owned()));
    }

    #[test]
    fn routes_run_straight_east_and_south() {
        let g = OneWayGrid { size: 3, ..OneWayGrid::PAPER };
        let routes = g.routes();
        assert_eq!(routes.len(), 6);
        assert_eq!(routes[1].1, ["left1A1", "A1B1", "B1C1", "C1right1"]);
        assert_eq!(routes[4].1, ["top1B2", "B2B1", "B1B0", "B0bottom1"]);
    }

    #[test]
    fn the_demand_has_a_poisson_flow_per_street() {
        let xml = OneWayGrid { size: 3, ..OneWayGrid::PAPER }.demand(360.0, 0, 600);
        assert_eq!(xml.matches("<flow ").count(), 6);
        assert!(xml.contains("period=\"exp(0.100000)\""));
    }
}
