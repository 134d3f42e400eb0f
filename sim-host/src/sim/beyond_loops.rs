//! What the loops beyond each intersection read with `--detectors loop`, for the methods that
//! read past the stop lines (only built for them, so the paper's seven cost nothing more):
//!
//! - **Exit loops** (sotl-2012's spillback, rules 5 and 6): one loop per outgoing road on the
//!   `e`-th patch past the intersection, where a queue spilling back within `e` stands first
//!   (on the first patch it saw the queue only once it reached the intersection, and A locked
//!   up from about 1 100 cars); its presence goes to the controller side, whose
//!   `sotl_firmware::detector::ExitLoop` turns a car standing over it into `exit_stopped`.
//! - **Downstream estimates** (max-pressure): the queue a movement feeds is the `approaching`
//!   count of the approach zone it enters next, as that downstream intersection's own loops
//!   estimate it: the firmware's `LoopApproach`, with the controllers' configuration, fed the
//!   same (faulted) samples as that intersection's controller, so the value is the one that
//!   controller holds. Weighted by the turn ratio as the ideal count is, and saturated to what
//!   the bus carries (`sotl_protocol::BeyondCounts`), so the direct and the bus paths read the
//!   same.

use sotl_firmware::PerGroup;
use sotl_firmware::detector::{ApproachSensor, BeyondSample, LoopApproach, LoopApproachConfig, LoopSample};
use sotl_grid::cell_info::NONE;
use sotl_grid::config::{Detectors, RunConfig};
use sotl_grid::control::SignalControl;
use sotl_grid::layout::{EXIT, Layout};
use sotl_protocol::BeyondCounts;

use super::beyond::{after_crossing, downstream_zones, turn_milli, weighted};
use super::{FREE, Sim};

/// The exit loops and downstream estimates of a loop-detection run (empty otherwise).
#[derive(Clone, Debug, Default)]
pub(super) struct BeyondLoops {
    /// Per approach: its exit loop's cell ([`NONE`]: past an open end, or no exit loop).
    exit_cells: Vec<u32>,
    /// Per approach: the approach zones its cars enter next, straight on and after a turn
    /// ([`NONE`]: they leave the world); empty when downstream queues are not estimated.
    downstream: Vec<[u32; 2]>,
    /// `P_turn` in thousandths.
    turn_milli: u64,
    /// Per approach: its loops as its controller runs them (the downstream estimate source).
    estimates: Vec<LoopApproach>,
    /// This tick's readings per intersection, what the controller side is handed.
    pub(super) samples: Vec<PerGroup<BeyondSample>>,
}

impl BeyondLoops {
    /// The exit loops (sotl-2012) or downstream estimates (max-pressure) of `layout` when
    /// `config` runs loop detection; nothing otherwise.
    pub(super) fn new(layout: &Layout, config: &RunConfig) -> BeyondLoops {
        let method = config.method;
        if config.detectors != Detectors::Loop || !method.reads_beyond() {
            return BeyondLoops::default();
        }
        let n = layout.approaches.len();
        let mut loops =
            BeyondLoops { samples: vec![PerGroup::default(); n.div_ceil(2)], ..BeyondLoops::default() };
        if method == sotl_firmware::Method::Sotl2012 {
            loops.exit_cells = layout
                .approaches
                .iter()
                .map(|a| match a.zone.first().map(|&s| after_crossing(layout, s)) {
                    Some(c) if c != EXIT => exit_loop_cell(layout, c, config.params.exit_distance),
                    _ => NONE,
                })
                .collect();
        }
        if method == sotl_firmware::Method::MaxPressure {
            loops.downstream = downstream_zones(layout);
            loops.turn_milli = turn_milli(config);
            loops.estimates = vec![LoopApproach::new(LoopApproachConfig::for_params(&config.params)); n];
        }
        loops
    }
}

impl<C: SignalControl> Sim<C> {
    /// This tick's exit-loop presence and downstream estimates, after the approach loops were
    /// sampled (see [`BeyondLoops`]).
    pub(super) fn sense_beyond_loops(&mut self) {
        let loops = &mut self.beyond_loops;
        if loops.samples.is_empty() {
            return;
        }
        for (approach, &cell) in loops.exit_cells.iter().enumerate() {
            let present = cell != NONE && self.cells[cell as usize].occ != FREE;
            if let Some(s) = loops.samples.get_mut(approach / 2) {
                group_mut(s, approach).exit = present;
            }
        }
        if loops.estimates.is_empty() {
            return;
        }
        for (approach, estimate) in loops.estimates.iter_mut().enumerate() {
            let sample = self
                .samples
                .get(approach / 2)
                .map_or(LoopSample::default(), |s| if approach.is_multiple_of(2) { s.a } else { s.b });
            estimate.sample(sample);
        }
        let x = |a: u32| {
            if a == NONE {
                0
            } else {
                loops.estimates.get(a as usize).map_or(0, |l| u64::from(l.demand().approaching))
            }
        };
        for (approach, &[straight, turn]) in loops.downstream.iter().enumerate() {
            let queue = weighted(x(straight), x(turn), loops.turn_milli);
            let wire = u16::try_from(queue).unwrap_or(u16::MAX).min(BeyondCounts::MAX_DOWNSTREAM);
            if let Some(s) = loops.samples.get_mut(approach / 2) {
                group_mut(s, approach).downstream = wire;
            }
        }
    }
}

/// The entry of approach `approach` (id `2 · intersection + group`) in its intersection's pair.
fn group_mut(s: &mut PerGroup<BeyondSample>, approach: usize) -> &mut BeyondSample {
    if approach.is_multiple_of(2) { &mut s.a } else { &mut s.b }
}

/// The cell of the exit loop that starts at `first` (the first cell past the intersection):
/// the `e`-th cell, where a queue spilling back within `e` stands first, or the last cell
/// before an open end or the next intersection.
fn exit_loop_cell(layout: &Layout, first: u32, e: u16) -> u32 {
    let mut c = first;
    for _ in 1..e {
        let next = layout.next[c as usize];
        if next == EXIT || layout.info[next as usize].is_intersection() {
            break;
        }
        c = next;
    }
    c
}
