//! What a light senses beyond its junction, for the two methods that read it:
//!
//! - **sotl-2012**'s spillback (rules 5 and 6): an E1 *exit* loop on every outgoing lane, under
//!   the `e`-th vehicle past the junction (`7.5 e − 5` m from the lane's start, `e` =
//!   `exit_distance`), subscribed to its mean speed: a vehicle standing on it (under 1 m/s) means
//!   the exit is full within `e`;
//! - **max-pressure**'s downstream queues: where the outgoing lane is an incoming lane of another
//!   controlled light, that light's own approach detection on the lane (its loops' approach
//!   count, read a step late, as a neighbour's report would arrive); where it leads out of the
//!   network or to a junction without a light, nothing downstream is measured, so an exit loop
//!   is placed as for sotl-2012 and the queue is estimated as the lane's whole storage (its
//!   length over 7.5 m) while a vehicle stands on it, and as none (a free exit) otherwise.
//!
//! The other methods read nothing beyond the junction: they get no exit loop.

use sotl_firmware::Method;
use std::collections::BTreeMap;

use crate::loop_layout::{LoopKind, LoopSpec, VEHICLE_SPACE, detector_id, queued_car_distance};
use crate::network::{Network, NetworkError};
use crate::site_from_program::LightSite;
use crate::traci::traffic_light::Link;

/// One outgoing lane of a light and what its controller reads of it.
#[derive(Clone, Debug, PartialEq)]
pub struct ExitLane {
    /// The outgoing lane.
    pub lane: String,
    /// The movements into it: (group index, incoming lane).
    pub movements: Vec<(usize, String)>,
    /// Its exit loop (`light.lane.exit`), where one is placed.
    pub loop_id: Option<String>,
    /// The controlled light whose approach the lane is (its detection measures the queue).
    pub downstream_light: Option<String>,
    /// Vehicles the lane holds: its length over [`VEHICLE_SPACE`], at least 1.
    pub storage: u16,
    /// Lane number from the curb, 1 first.
    pub lane_number: u8,
    /// Metres past the junction of the exit loop.
    pub distance: f64,
}

/// Which light's approach each lane is: lane id to light id, over every light of the network.
#[must_use]
pub fn approach_owners<'a>(sites: impl Iterator<Item = &'a LightSite>) -> BTreeMap<String, String> {
    let mut owners = BTreeMap::new();
    for site in sites {
        for lane in site.groups.iter().flat_map(|g| &g.lanes) {
            owners.entry(lane.clone()).or_insert_with(|| site.light.clone());
        }
    }
    owners
}

/// The outgoing lanes of `site` (its signal indices' links) that `method` reads, with their
/// loops; empty for a method that reads nothing beyond the junction.
///
/// # Errors
/// [`NetworkError::UnknownLane`] for an outgoing lane missing from `net`.
pub fn exits_for(
    site: &LightSite,
    links: &[Vec<Link>],
    net: &Network,
    owners: &BTreeMap<String, String>,
    method: Method,
    exit_distance: u16,
) -> Result<Vec<ExitLane>, NetworkError> {
    if !matches!(method, Method::Sotl2012 | Method::MaxPressure) {
        return Ok(Vec::new());
    }
    let mut exits: Vec<ExitLane> = Vec::new();
    for (g, group) in site.groups.iter().enumerate() {
        for link in group.signals.iter().filter_map(|&s| links.get(s)).flatten() {
            let i = match exits.iter().position(|e| e.lane == link.outgoing) {
                Some(i) => i,
                None => {
                    let lane = net.lane(&link.outgoing)?;
                    let downstream_light = owners.get(&link.outgoing).cloned();
                    let sensed = method == Method::Sotl2012 || downstream_light.is_none();
                    let wanted = queued_car_distance(exit_distance);
                    let distance = wanted.clamp(0.1, (lane.length - 0.1).max(0.1));
                    exits.push(ExitLane {
                        lane: link.outgoing.clone(),
                        movements: Vec::new(),
                        loop_id: sensed.then(|| detector_id(&site.light, &link.outgoing, LoopKind::Exit)),
                        downstream_light,
                        storage: u16::try_from(((lane.length / VEHICLE_SPACE).floor() as i64).max(1))
                            .unwrap_or(u16::MAX),
                        lane_number: lane.index.saturating_add(1),
                        distance,
                    });
                    exits.len() - 1
                }
            };
            if let Some(exit) = exits.get_mut(i) {
                let movement = (g, link.incoming.clone());
                if !exit.movements.contains(&movement) {
                    exit.movements.push(movement);
                }
            }
        }
    }
    Ok(exits)
}

/// The exit loops of `exits` as loop specs, one per lane and feeding group (the site file wires
/// each to the groups whose movements enter the lane).
#[must_use]
pub fn exit_loops(exits: &[ExitLane]) -> Vec<LoopSpec> {
    let mut out = Vec::new();
    for exit in exits {
        let Some(id) = &exit.loop_id else { continue };
        let mut groups: Vec<usize> = exit.movements.iter().map(|(g, _)| *g).collect();
        groups.sort_unstable();
        groups.dedup();
        for group in groups {
            out.push(LoopSpec {
                id: id.clone(),
                group,
                lane: exit.lane.clone(),
                lane_number: exit.lane_number,
                kind: LoopKind::Exit,
                distance: exit.distance,
                pos: exit.distance,
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::network::Lane;
    use crate::test_programs::light_site;

    /// A light `B` of two groups: group 0 from `a_0` into `x_0` (another light's approach) and
    /// `y_0` (out of the network), group 1 from `c_0` into `y_0`.
    fn light() -> (LightSite, Vec<Vec<Link>>, Network, BTreeMap<String, String>) {
        let site = light_site("B", &[("L0-1", &[0, 1], "a_0"), ("L2", &[2], "c_0")], 3);
        let link =
            |i: &str, o: &str| vec![Link { incoming: i.into(), outgoing: o.into(), via: String::new() }];
        let links = vec![link("a_0", "x_0"), link("a_0", "y_0"), link("c_0", "y_0")];
        let mut net = Network::default();
        for (id, length) in [("a_0", 100.0), ("c_0", 100.0), ("x_0", 120.0), ("y_0", 10.0)] {
            net.lanes.insert(id.into(), Lane { length, speed: 13.89, index: 0, heading: (1.0, 0.0) });
        }
        let owners = BTreeMap::from([("x_0".to_owned(), "C".to_owned())]);
        (site, links, net, owners)
    }

    #[test]
    fn the_paper_s_methods_read_nothing_beyond_the_junction() {
        let (site, links, net, owners) = light();
        for m in [Method::SotlPlatoon, Method::CutOff, Method::Actuated, Method::Marching] {
            assert_eq!(exits_for(&site, &links, &net, &owners, m, 3), Ok(vec![]), "{m:?}");
        }
    }

    #[test]
    fn sotl_2012_gets_a_loop_under_the_e_th_vehicle_of_every_exit() {
        let (site, links, net, owners) = light();
        let exits = exits_for(&site, &links, &net, &owners, Method::Sotl2012, 3).unwrap_or_default();
        assert_eq!(exits.len(), 2);
        assert_eq!(exits[0].loop_id.as_deref(), Some("B.x_0.exit"));
        assert!((exits[0].distance - 17.5).abs() < 1e-9, "7.5 e - 5 m past the junction");
        assert!((exits[1].distance - 9.9).abs() < 1e-9, "clamped to a short lane");
        assert_eq!(exits[1].movements, vec![(0, "a_0".to_owned()), (1, "c_0".to_owned())]);
        assert_eq!(exit_loops(&exits).len(), 3, "one loop spec per lane and feeding group");
    }

    #[test]
    fn max_pressure_measures_a_controlled_exit_by_its_light_and_loops_only_the_others() {
        let (site, links, net, owners) = light();
        let exits = exits_for(&site, &links, &net, &owners, Method::MaxPressure, 3).unwrap_or_default();
        assert_eq!(exits[0].downstream_light.as_deref(), Some("C"));
        assert_eq!(exits[0].loop_id, None);
        assert_eq!(exits[1].downstream_light, None);
        assert_eq!(exits[1].loop_id.as_deref(), Some("B.y_0.exit"));
        assert_eq!((exits[0].storage, exits[1].storage), (16, 1));
    }

    #[test]
    fn an_exit_lane_missing_from_the_network_is_named() {
        let (site, links, mut net, owners) = light();
        net.lanes.remove("y_0");
        assert_eq!(
            exits_for(&site, &links, &net, &owners, Method::Sotl2012, 3),
            Err(NetworkError::UnknownLane("y_0".to_owned()))
        );
    }
}
