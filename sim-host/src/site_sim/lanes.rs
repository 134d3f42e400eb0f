//! Which approach lanes a site has, and which signal group each lane obeys.
//!
//! A site file has no separate list of lanes: its vehicle loops name them. A vehicle group's
//! lanes are the distinct `lane` numbers of its stop-line and advance loops (exit loops sit
//! downstream, on no approach lane); a vehicle group with no such loop (or only loops without a
//! lane number) gets one lane. Each lane obeys its group's lamps alone, so a group is one
//! movement (or one approach, where the site gives an approach one group): the four-phase
//! site's `N_T` is the north approach's through-and-right lanes 1 and 2, `N_L` its left-turn bay
//! (lane 3). Pedestrian groups have no lanes; their push buttons are their detectors.

use sotl_firmware::site::{DetectorKind, GroupId, GroupKind, Intersection};

/// One approach lane: the group whose lamps it obeys and its number (from the curb, as the
/// site's loops count).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Lane {
    /// The group.
    pub group: GroupId,
    /// The lane number (0 when the site's loops give none).
    pub number: u8,
}

/// The lanes of `site`, by group order, then lane number.
#[must_use]
pub fn site_lanes<const G: usize, const P: usize, const L: usize>(site: &Intersection<G, P, L>) -> Vec<Lane> {
    let mut lanes = Vec::new();
    for (i, group) in site.groups().iter().enumerate() {
        let Ok(index) = u8::try_from(i) else { break };
        let id = GroupId(index);
        if !matches!(group.kind, GroupKind::Vehicle(_)) {
            continue;
        }
        let mut numbers: Vec<u8> = site
            .detectors()
            .iter()
            .filter(|d| {
                d.group == id && matches!(d.kind, DetectorKind::StopLine | DetectorKind::Advance { .. })
            })
            .map(|d| d.lane)
            .collect();
        numbers.sort_unstable();
        numbers.dedup();
        if numbers.is_empty() {
            numbers.push(0);
        }
        lanes.extend(numbers.into_iter().map(|number| Lane { group: id, number }));
    }
    lanes
}
