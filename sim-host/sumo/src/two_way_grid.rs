//! A two-way grid with turn lanes: `netgenerate --grid` with two lanes each way, an exclusive
//! left-turn lane at every crossing (`--turn-lanes 1`) and netgenerate's static programs with a
//! protected left-turn phase after each through phase (4 s yellow, 2 s all-red). Its lights
//! have four signal groups and four green phases each: the multi-group case the paper's
//! one-way grid does not exercise.
//!
//! The demand enters at every fringe edge and leaves at every other fringe edge, one Poisson
//! flow per pair; SUMO routes each vehicle at insertion (fastest path), so vehicles turn left
//! and right on the way.

use std::fmt::Write as _;
use std::path::Path;

use crate::error::SumoError;
use crate::sumo_home::{SumoHome, run_tool};

/// The grid's geometry and timing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwoWayGrid {
    /// Crossings each way.
    pub size: u8,
    /// Block length, m.
    pub block: f64,
    /// Length of the left-turn lane, m.
    pub turn_lane: f64,
}

impl TwoWayGrid {
    /// A 3×3 grid of 200 m blocks with 50 m turn lanes.
    pub const DEFAULT: TwoWayGrid = TwoWayGrid { size: 3, block: 200.0, turn_lane: 50.0 };

    /// Writes the network to `net` with `netgenerate`.
    ///
    /// # Errors
    /// [`SumoError::GridSize`] for a size outside 2..=26, [`SumoError::Tool`] when netgenerate fails.
    pub fn generate(&self, sumo: &SumoHome, net: &Path) -> Result<(), SumoError> {
        let mut cmd = sumo.grid_command(self.size, self.block)?;
        cmd.args([
            "--default.lanenumber",
            "2",
            "--turn-lanes",
            "1",
            "--turn-lanes.length",
            &self.turn_lane.to_string(),
        ])
        .args(["--default-junction-type", "traffic_light", "--no-turnarounds", "true"])
        .args(["--tls.yellow.time", "4", "--tls.allred.time", "2", "--tls.left-green.time", "6"])
        .args(["--no-warnings", "true", "--seed", "0"])
        .arg("-o")
        .arg(net);
        run_tool(&mut cmd)
    }

    /// The route file for the network `net_text`: from every fringe edge to every fringe edge
    /// leaving elsewhere, a Poisson flow, `per_entry` vehicles an hour entering at each fringe
    /// edge in all, from `begin` to `end` seconds.
    ///
    /// # Errors
    /// [`DemandError`] when the network is not XML or has no fringe edges.
    pub fn demand(net_text: &str, per_entry: f64, begin: u32, end: u32) -> Result<String, DemandError> {
        let (entries, exits) = fringe_edges(net_text)?;
        let mut s = String::from("<routes>\n");
        s.push_str("    <vType id=\"car\" length=\"5\" minGap=\"2.5\" maxSpeed=\"13.89\"/>\n");
        for (from, from_node) in &entries {
            let targets: Vec<&String> =
                exits.iter().filter(|(_, node)| node != from_node).map(|(e, _)| e).collect();
            let rate = per_entry / 3600.0 / targets.len().max(1) as f64;
            for to in targets {
                let _ = writeln!(
                    s,
                    "    <flow id=\"f_{from}_{to}\" type=\"car\" from=\"{from}\" to=\"{to}\" begin=\"{begin}\" end=\"{end}\" period=\"exp({rate:.6})\" departLane=\"best\" departSpeed=\"max\"/>"
                );
            }
        }
        s.push_str("</routes>\n");
        Ok(s)
    }
}

/// Why no demand could be written for a network.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DemandError {
    /// The network is not XML.
    #[error("not XML: {0}")]
    Xml(#[from] roxmltree::Error),
    /// No edge starts or ends at a dead-end junction.
    #[error("no edge enters or leaves at a dead-end junction")]
    NoFringe,
}

/// An edge at the fringe and its dead-end node: `(edge id, node id)`.
type FringeEdge = (String, String);

/// The edges entering the grid from a fringe node and those leaving to one, each with its
/// fringe node, in file order.
fn fringe_edges(net_text: &str) -> Result<(Vec<FringeEdge>, Vec<FringeEdge>), DemandError> {
    let doc = roxmltree::Document::parse(net_text)?;
    let fringe: Vec<&str> = doc
        .root_element()
        .children()
        .filter(|n| n.has_tag_name("junction") && n.attribute("type") == Some("dead_end"))
        .filter_map(|n| n.attribute("id"))
        .collect();
    let (mut entries, mut exits) = (Vec::new(), Vec::new());
    for edge in doc.root_element().children().filter(|n| n.has_tag_name("edge")) {
        let (Some(id), Some(from), Some(to)) =
            (edge.attribute("id"), edge.attribute("from"), edge.attribute("to"))
        else {
            continue;
        };
        if fringe.contains(&from) {
            entries.push((id.to_owned(), from.to_owned()));
        }
        if fringe.contains(&to) {
            exits.push((id.to_owned(), to.to_owned()));
        }
    }
    if entries.is_empty() || exits.is_empty() {
        return Err(DemandError::NoFringe);
    }
    Ok((entries, exits))
}

#[cfg(test)]
mod tests {
    use super::*;

    const NET: &str = r#"<net>
        <edge id="left0A0" from="left0" to="A0"/><edge id="A0left0" from="A0" to="left0"/>
        <edge id="top0A0" from="top0" to="A0"/><edge id="A0top0" from="A0" to="top0"/>
        <edge id="right0A0" from="right0" to="A0"/><edge id="A0right0" from="A0" to="right0"/>
        <junction id="left0" type="dead_end"/><junction id="top0" type="dead_end"/>
        <junction id="right0" type="dead_end"/><junction id="A0" type="traffic_light"/>
    </net>"#;

    #[test]
    fn every_fringe_entry_flows_to_every_other_fringe_exit() {
        let routes = TwoWayGrid::demand(NET, 600.0, 0, 3600).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(routes.matches("<flow ").count(), 6, "three entries, two exits elsewhere each");
        assert!(routes.contains(r#"from="left0A0" to="A0top0""#));
        assert!(!routes.contains(r#"from="left0A0" to="A0left0""#), "no U-turn back to the entry's node");
        assert!(routes.contains("period=\"exp(0.083333)\""), "600 an hour split over two exits");
    }

    #[test]
    fn a_network_without_fringe_is_refused() {
        assert!(matches!(TwoWayGrid::demand("<net/>", 600.0, 0, 3600), Err(DemandError::NoFringe)));
        assert!(matches!(TwoWayGrid::demand("<net", 600.0, 0, 3600), Err(DemandError::Xml(_))));
    }
}
