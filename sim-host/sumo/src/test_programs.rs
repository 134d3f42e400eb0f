//! Programs and lights the unit tests share: netgenerate's light with a protected left turn,
//! and a light of given groups with nothing else to it.

use std::collections::BTreeMap;

use crate::site_from_program::{GroupSpec, LightSite};
use crate::traci::traffic_light::{Link, Program, ProgramPhase};

/// Light `light` of one-second ticks whose groups are `(name, signal indices, incoming lane)`,
/// each with a 4 s yellow and a 2 s red clearance; no phases, conflicts or intergreens.
pub fn light_site(light: &str, groups: &[(&str, &[usize], &str)], signals: usize) -> LightSite {
    let group = |&(name, signals, lane): &(&str, &[usize], &str)| GroupSpec {
        name: name.into(),
        signals: signals.to_vec(),
        lanes: vec![lane.into()],
        yellow_ms: 4000,
        red_clearance_ms: 2000,
    };
    LightSite {
        light: light.into(),
        tick_ms: 1000,
        groups: groups.iter().map(group).collect(),
        phases: vec![],
        conflicts: vec![],
        intergreens: BTreeMap::default(),
        unserved: vec![],
        signals,
    }
}

/// One link from `lane` into `o_0`.
pub fn link(lane: &str) -> Vec<Link> {
    vec![Link { incoming: lane.into(), outgoing: "o_0".into(), via: String::new() }]
}

/// Through (index 0) with the left turn (1) yielding, the through's yellow with the left
/// still green, the protected left, its yellow, an all-red, then the cross street (2), its
/// yellow and an all-red; every phase fixed time.
pub fn through_left_cross() -> Program {
    let phases = [
        (30.0, "Ggr"),
        (4.0, "ygr"),
        (6.0, "rGr"),
        (4.0, "ryr"),
        (2.0, "rrr"),
        (30.0, "rrG"),
        (4.0, "rry"),
        (2.0, "rrr"),
    ]
    .iter()
    .map(|&(d, s)| ProgramPhase { duration: d, state: s.into(), min_dur: d, max_dur: d })
    .collect();
    Program { id: "0".into(), phases }
}
