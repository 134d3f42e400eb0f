//! E1 induction loops placed like the firmware's loop zones (`firmware/src/detector/
//! loop_approach.rs`), on every incoming lane of every signal group: **entry** at the start of
//! the block, **near** under the ω-th queued car, **queue** under the λ-th, **stop** under the
//! first (at the stop line). A queued car takes [`VEHICLE_SPACE`] metres (SUMO's default car:
//! 5 m long, 2.5 m gap), so the k-th car's middle is `7.5 k − 5` m upstream of the stop line.

use std::fmt::Write as _;

use crate::network::{Network, NetworkError};
use crate::site_from_program::LightSite;

/// Metres of lane one queued car takes: a patch of the paper's model.
pub const VEHICLE_SPACE: f64 = 7.5;

/// Which zone boundary a loop marks.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum LoopKind {
    /// Start of the approach zone (the block).
    Entry,
    /// ω cars from the stop line.
    Near,
    /// λ cars from the stop line.
    Queue,
    /// The stop line.
    Stop,
    /// Past the junction on an outgoing lane (`src/exit_layout.rs`); not an approach loop.
    Exit,
}

impl LoopKind {
    /// Every approach kind, in `LoopSample` order.
    pub const ALL: [LoopKind; 4] = [LoopKind::Entry, LoopKind::Near, LoopKind::Queue, LoopKind::Stop];

    /// Lower-case name.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            LoopKind::Entry => "entry",
            LoopKind::Near => "near",
            LoopKind::Queue => "queue",
            LoopKind::Stop => "stop",
            LoopKind::Exit => "exit",
        }
    }
}

/// One loop.
#[derive(Clone, Debug, PartialEq)]
pub struct LoopSpec {
    /// The SUMO detector id, shared by the groups of one lane: `light.lane.kind`.
    pub id: String,
    /// Index of its group in the light's site.
    pub group: usize,
    /// The lane.
    pub lane: String,
    /// Lane number from the curb, 1 first (the site file's `lane`).
    pub lane_number: u8,
    /// Zone boundary.
    pub kind: LoopKind,
    /// Metres upstream of the stop line (an exit loop: downstream of the junction).
    pub distance: f64,
    /// Position on the lane, metres from its start.
    pub pos: f64,
}

/// The SUMO id of the `kind` loop on `lane` of light `light`: one detector per lane and kind,
/// whichever groups the lane serves (a shared lane's loop calls each of its groups, as a
/// field detector wired to several phases does).
#[must_use]
pub fn detector_id(light: &str, lane: &str, kind: LoopKind) -> String {
    format!("{light}.{lane}.{}", kind.name())
}

/// Metres upstream of the stop line of the middle of the `k`-th queued car.
#[must_use]
pub fn queued_car_distance(k: u16) -> f64 {
    VEHICLE_SPACE * f64::from(k.max(1)) - 5.0
}

/// The loops of every group of `site`, for platoon distance `omega` and queue `lambda`.
///
/// # Errors
/// [`NetworkError::UnknownLane`] for a lane missing from `net`.
pub fn loops_for(
    site: &LightSite,
    net: &Network,
    omega: u16,
    lambda: u16,
) -> Result<Vec<LoopSpec>, NetworkError> {
    let mut out = Vec::new();
    for (g, group) in site.groups.iter().enumerate() {
        for lane_id in &group.lanes {
            let lane = net.lane(lane_id)?;
            let near = queued_car_distance(omega);
            for kind in LoopKind::ALL {
                let distance = match kind {
                    LoopKind::Entry => (lane.length - 1.0).max(near + 1.0),
                    LoopKind::Near => near,
                    LoopKind::Queue => queued_car_distance(lambda),
                    LoopKind::Stop | LoopKind::Exit => queued_car_distance(1),
                };
                let pos = (lane.length - distance).clamp(0.1, (lane.length - 0.1).max(0.1));
                out.push(LoopSpec {
                    id: detector_id(&site.light, lane_id, kind),
                    group: g,
                    lane: lane_id.clone(),
                    lane_number: lane.index.saturating_add(1),
                    kind,
                    distance: lane.length - pos,
                    pos,
                });
            }
        }
    }
    Ok(out)
}

/// The SUMO additional file declaring `loops`, each detector once (outputs discarded: the
/// controllers read them over TraCI).
#[must_use]
pub fn additional_file(loops: &[LoopSpec]) -> String {
    let mut s = String::from("<additional>\n");
    let mut declared = std::collections::HashSet::new();
    for l in loops.iter().filter(|l| declared.insert(l.id.as_str())) {
        let _ = writeln!(
            s,
            "    <inductionLoop id=\"{}\" lane=\"{}\" pos=\"{:.2}\" period=\"86400\" file=\"NUL\"/>",
            xml_escape(&l.id),
            xml_escape(&l.lane),
            l.pos
        );
    }
    s.push_str("</additional>\n");
    s
}

/// Escapes `& < > "` for an XML attribute.
#[must_use]
pub fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::network::Lane;
    use crate::test_programs::light_site;

    fn site() -> (LightSite, Network) {
        let site = light_site("B1", &[("L0-1", &[0], "B2B1_0"), ("L2-3", &[0], "A1B1_0")], 4);
        let mut net = Network::default();
        for id in ["B2B1_0", "A1B1_0"] {
            net.lanes.insert(id.into(), Lane { length: 120.0, speed: 13.89, index: 0, heading: (1.0, 0.0) });
        }
        (site, net)
    }

    #[test]
    fn four_loops_per_lane_at_the_zone_boundaries() {
        let (site, net) = site();
        let loops = loops_for(&site, &net, 4, 3).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(loops.len(), 8);
        let d: Vec<f64> = loops[..4].iter().map(|l| (l.distance * 10.0).round() / 10.0).collect();
        assert_eq!(d, [119.0, 25.0, 17.5, 2.5], "entry at the block start, ω = 4, λ = 3, stop line");
        assert_eq!(loops[3].id, "B1.B2B1_0.stop");
    }

    #[test]
    fn a_lane_shared_by_two_groups_gets_each_loop_once() {
        let (mut site, net) = site();
        site.groups[1].lanes = site.groups[0].lanes.clone();
        let loops = loops_for(&site, &net, 4, 3).unwrap_or_default();
        assert_eq!(loops.len(), 8, "the site file wires each loop to both groups");
        assert_eq!(additional_file(&loops).matches("<inductionLoop ").count(), 4);
    }

    #[test]
    fn a_lane_missing_from_the_network_is_named() {
        let (site, _) = site();
        assert!(
            loops_for(&site, &Network::default(), 4, 3)
                .is_err_and(|e| e == NetworkError::UnknownLane("B2B1_0".to_owned()))
        );
    }

    #[test]
    fn the_additional_file_declares_every_loop() {
        let (site, net) = site();
        let loops = loops_for(&site, &net, 4, 3).unwrap_or_default();
        let xml = additional_file(&loops);
        assert_eq!(xml.matches("<inductionLoop ").count(), 8);
        assert!(xml.contains(r#"id="B1.A1B1_0.queue" lane="A1B1_0" pos="102.50""#));
    }
}
