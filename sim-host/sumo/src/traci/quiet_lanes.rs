//! Which loops a step must read: a long lane that held no vehicle after the step before and
//! holds none after this one, and none of whose loops saw a vehicle in the step before, has had
//! no vehicle on any of its loops in this step, but for those a vehicle driving in could reach
//! within the step (its entry loop), which need no vehicle on the other lanes of its edge
//! either: those loops read "no vehicle" without a get.
//!
//! Why that is exact: a vehicle over one of the lane's loops during the step was, after the
//! step before, either on the lane (its front there: the lane's vehicle number was not 0), or
//! partly on it with its front past the lane's end (then it stood over every loop behind its
//! front and ahead of its back: a loop it could still reach read it in the step before), or not
//! on it. One not on it got there during the step, and SUMO inserts vehicles (departures and
//! the ends of teleports, anywhere on a lane) after it moves them, so an inserted vehicle is
//! still there after the step; one that drove in cannot also have driven out of a lane longer
//! than a vehicle at four times its speed limit covers in a step ([`is_long`]), and it can
//! only have reached the loops that close to the lane's start ([`reachable_on_entry`]). SUMO
//! changes lanes after the moves of the same step, so such a vehicle may end the step on another
//! lane, but of the same edge. Either way the lane, or for a loop near its start a lane of its
//! edge, holds a vehicle after the step.
//!
//! The same holds for an exit loop (near the start of an outgoing lane, so the edge rule
//! applies), whose bit is a vehicle *standing* on it (its mean speed over the step under 1 m/s;
//! SUMO answers −1 when no vehicle was over it): a loop no vehicle was over reads no standing
//! vehicle. Its bit of the step before does not show a vehicle that was moving over it, so the
//! case of a vehicle with its front past the lane's end is excluded by the loop's distance from
//! that end instead ([`clear_of_leavers`]).
//!
//! The vehicle numbers of the watched lanes and of the other lanes of their edges are read
//! with the step (a second message in the same write, as the loops' were); the loops of the
//! other lanes are then read in a third message. A test against real SUMO
//! (`tests/real_sumo.rs`) checks every loop's bit against reading every loop.

use crate::traci::error::TraciError;
use crate::traci::reader::Reader;
use crate::traci::step_presence::{LoopGets, read_loop_bits};

/// One watched lane: its loops, as indices into the flat presence buffer (none for a lane
/// counted only because it shares an edge with a watched one).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct WatchedLane {
    /// The SUMO lane id.
    pub lane: String,
    /// Its loops a vehicle driving in cannot reach within the step.
    pub loops: Vec<usize>,
    /// Its loops a vehicle driving in can reach within the step ([`reachable_on_entry`]).
    pub start_loops: Vec<usize>,
}

/// True when a loop `pos` metres from the start of a lane with speed limit `speed` m/s may be
/// reached within one step of `step_ms` by a vehicle entering the lane in that step (at four
/// times the limit, as [`is_long`]).
#[must_use]
pub fn reachable_on_entry(pos: f64, speed: f64, step_ms: u32) -> bool {
    pos <= 4.0 * speed * f64::from(step_ms) / 1000.0
}

/// The edge of SUMO lane `lane` (its id up to the last `_`).
#[must_use]
pub fn edge_of(lane: &str) -> &str {
    lane.rsplit_once('_').map_or(lane, |(edge, _)| edge)
}

/// `watched` with every other lane of their edges among `lanes` (the network's), without loops.
#[must_use]
pub fn with_edge_mates<'a>(
    mut watched: Vec<WatchedLane>,
    lanes: impl Iterator<Item = &'a str>,
) -> Vec<WatchedLane> {
    let edges: std::collections::BTreeSet<String> =
        watched.iter().map(|w| edge_of(&w.lane).to_owned()).collect();
    for lane in lanes {
        if edges.contains(edge_of(lane)) && !watched.iter().any(|w| w.lane == lane) {
            watched.push(WatchedLane { lane: lane.to_owned(), ..WatchedLane::default() });
        }
    }
    watched
}

/// Metres no vehicle on a road lane reaches in length (SUMO's longest road vehicle types, a
/// bus or a truck with trailer, are under 20 m; `grid4x4`'s routes use the 5 m default).
pub const LONGEST_VEHICLE: f64 = 50.0;

/// True when no vehicle whose front has left a lane of `length` metres can still stand over its
/// loop `pos` metres from its start: an exit loop's bit is a *standing* vehicle, so its bit of
/// the step before does not show a moving vehicle over it with its front past the lane's end,
/// as a presence loop's does; the loop must then be farther from the end than a vehicle is long.
#[must_use]
pub fn clear_of_leavers(length: f64, pos: f64) -> bool {
    length - pos > LONGEST_VEHICLE
}

/// True when a lane of `length` metres and speed limit `speed` m/s may be watched at step
/// length `step_ms`: a vehicle at four times the limit (SUMO's default speed factors stay under
/// two) cannot cross it in one step.
#[must_use]
pub fn is_long(length: f64, speed: f64, step_ms: u32) -> bool {
    length > 4.0 * speed * f64::from(step_ms) / 1000.0
}

/// The lanes watched, and per step which loops to read.
#[derive(Clone, Debug)]
pub struct QuietLanes {
    lanes: Vec<WatchedLane>,
    /// Per lane: its edge, an index into `edge_occupied`.
    edges: Vec<usize>,
    /// Per edge: a vehicle's front is on one of its lanes after this step.
    edge_occupied: Vec<bool>,
    /// The gets of the lanes' vehicle numbers.
    gets: LoopGets,
    /// Per lane: a vehicle's front was on it after the step before (true before the first
    /// step: nothing is known yet).
    occupied_before: Vec<bool>,
    /// Per lane: a vehicle's front is on it after this step.
    occupied: Vec<bool>,
    /// Per loop of the flat buffer: read it this step.
    wanted: Vec<bool>,
}

impl QuietLanes {
    /// Watches `lanes` among `loops` loops (every loop of the flat buffer; one not on a watched
    /// lane is read every step).
    ///
    /// # Errors
    /// [`TraciError::TooLarge`] for an oversized lane id.
    pub fn new(lanes: Vec<WatchedLane>, loops: usize) -> Result<QuietLanes, TraciError> {
        let n = lanes.len();
        let ids: Vec<String> = lanes.iter().map(|l| l.lane.clone()).collect();
        let mut names: Vec<&str> = Vec::new();
        let mut edges = Vec::with_capacity(n);
        for lane in &ids {
            let edge = edge_of(lane);
            edges.push(names.iter().position(|e| *e == edge).unwrap_or_else(|| {
                names.push(edge);
                names.len() - 1
            }));
        }
        let edge_occupied = vec![true; names.len()];
        Ok(QuietLanes {
            gets: LoopGets::lane_vehicles(&ids)?,
            lanes,
            edges,
            edge_occupied,
            occupied_before: vec![true; n],
            occupied: vec![false; n],
            wanted: vec![true; loops],
        })
    }

    /// True without a watched lane.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.lanes.is_empty()
    }

    /// The gets of the watched lanes' vehicle numbers, sent with each step.
    #[must_use]
    pub fn lane_gets(&self) -> &LoopGets {
        &self.gets
    }

    /// Reads the reply to [`lane_gets`](Self::lane_gets): this step's lane bits.
    ///
    /// # Errors
    /// As [`read_loop_bits`].
    pub fn read_occupied(&mut self, r: &mut Reader<'_>) -> Result<(), TraciError> {
        read_loop_bits(r, &self.gets, &mut self.occupied)
    }

    /// The watched lanes, in the order their vehicle numbers are read.
    #[must_use]
    pub fn lanes(&self) -> &[WatchedLane] {
        &self.lanes
    }

    /// The buffer for this step's lane bits (a vehicle's front on the lane after the step), in
    /// [`lanes`](Self::lanes) order.
    pub fn occupied_mut(&mut self) -> &mut [bool] {
        &mut self.occupied
    }

    /// The loops read this step, as the last [`plan`](Self::plan) chose.
    #[must_use]
    pub fn wanted(&self) -> &[bool] {
        &self.wanted
    }

    /// Decides which loops this step reads from this step's lane bits (and so their edges'),
    /// and `before`, every loop's bit of the step before, and moves this step's lane bits to
    /// "before". Returns the loops to read (the others read no vehicle).
    pub fn plan(&mut self, before: &[bool]) -> &[bool] {
        self.wanted.iter_mut().for_each(|w| *w = true);
        self.edge_occupied.iter_mut().for_each(|e| *e = false);
        for (&edge, &occupied) in self.edges.iter().zip(&self.occupied) {
            if let Some(e) = self.edge_occupied.get_mut(edge) {
                *e |= occupied;
            }
        }
        for (((lane, &was), &is), &edge) in
            self.lanes.iter().zip(&self.occupied_before).zip(&self.occupied).zip(&self.edges)
        {
            // A lane's loops are looked at only when it was empty after both steps.
            if was
                || is
                || lane.loops.iter().chain(&lane.start_loops).any(|&d| before.get(d).copied().unwrap_or(true))
            {
                continue;
            }
            let edge = self.edge_occupied.get(edge).copied().unwrap_or(true);
            // A vehicle on another lane of the edge may have driven in over a start loop and
            // changed lanes.
            let start: &[usize] = if edge { &[] } else { &lane.start_loops };
            for &d in lane.loops.iter().chain(start) {
                if let Some(w) = self.wanted.get_mut(d) {
                    *w = false;
                }
            }
        }
        self.occupied_before.copy_from_slice(&self.occupied);
        &self.wanted
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn two_lanes() -> QuietLanes {
        let lanes = vec![
            WatchedLane { lane: "a_0".into(), loops: vec![1], start_loops: vec![0] },
            WatchedLane { lane: "b_0".into(), loops: vec![2, 3], start_loops: vec![] },
        ];
        QuietLanes::new(lanes, 5).unwrap_or_else(|e| panic!("{e}"))
    }

    #[test]
    fn the_first_step_reads_every_loop() {
        let mut q = two_lanes();
        assert_eq!(q.plan(&[false; 5]), &[true; 5]);
    }

    #[test]
    fn a_lane_empty_after_both_steps_with_no_loop_seeing_a_vehicle_is_not_read() {
        let mut q = two_lanes();
        q.plan(&[false; 5]);
        q.occupied_mut().copy_from_slice(&[false, true]);
        assert_eq!(
            q.plan(&[false; 5]),
            &[false, false, true, true, true],
            "lane b holds a vehicle; loop 4 is not watched"
        );
    }

    #[test]
    fn a_lane_left_during_the_step_is_read() {
        let mut q = two_lanes();
        q.occupied_mut().copy_from_slice(&[true, false]);
        q.plan(&[false; 5]);
        q.occupied_mut().copy_from_slice(&[false, false]);
        assert_eq!(q.plan(&[false; 5]), &[true, true, false, false, true], "a's vehicle left in this step");
    }

    #[test]
    fn a_vehicle_partly_past_the_lane_end_keeps_its_lane_read() {
        let mut q = two_lanes();
        q.occupied_mut().copy_from_slice(&[false, false]);
        q.plan(&[false; 5]);
        let before = [false, true, false, false, false];
        assert_eq!(q.plan(&before), &[true, true, false, false, true], "a's stop-line loop saw a vehicle");
    }

    #[test]
    fn a_vehicle_on_another_lane_of_the_edge_keeps_the_lane_read() {
        // It may have driven over a's loops and changed lanes in the same step.
        let lanes = vec![WatchedLane { lane: "a_0".into(), loops: vec![1], start_loops: vec![0] }];
        let lanes = with_edge_mates(lanes, ["a_0", "a_1", "b_0"].into_iter());
        assert_eq!(lanes.iter().map(|l| l.lane.as_str()).collect::<Vec<_>>(), ["a_0", "a_1"]);
        let mut q = QuietLanes::new(lanes, 2).unwrap_or_else(|e| panic!("{e}"));
        q.occupied_mut().copy_from_slice(&[false, false]);
        q.plan(&[false; 2]);
        q.occupied_mut().copy_from_slice(&[false, true]);
        assert_eq!(q.plan(&[false; 2]), &[true, false], "only the loop near a_0's start could be reached");
        q.occupied_mut().copy_from_slice(&[false, false]);
        assert_eq!(q.plan(&[false; 2]), &[false, false], "a_1's vehicle was never on a_0");
        assert_eq!(edge_of("C2B2_1"), "C2B2");
    }

    #[test]
    fn only_a_loop_near_the_start_is_reachable_on_entry() {
        assert!(reachable_on_entry(1.0, 13.89, 1000));
        assert!(!reachable_on_entry(247.8, 13.89, 1000));
    }

    #[test]
    fn an_exit_loop_is_watched_only_farther_from_its_lane_end_than_a_vehicle_is_long() {
        assert!(clear_of_leavers(272.8, 17.5), "grid4x4's outgoing lanes");
        assert!(
            !clear_of_leavers(60.0, 17.5),
            "a long vehicle may stand over it with its front past the end"
        );
    }

    #[test]
    fn a_lane_is_long_when_four_times_its_limit_takes_more_than_a_step() {
        assert!(is_long(272.8, 13.89, 1000));
        assert!(!is_long(50.0, 13.89, 1000));
        assert!(is_long(50.0, 13.89, 100));
    }
}
