//! What the grid senses beyond each intersection for the methods that read it: cars standing
//! within `e` cells past the intersection (sotl-2012's spillback rules 5 and 6) and the queue on
//! the downstream approach zone (max-pressure). Only built for those methods, so the paper's
//! seven cost nothing more.

use sotl_grid::cell_info::NONE;
use sotl_grid::config::RunConfig;
use sotl_grid::control::SignalControl;
use sotl_grid::layout::{EXIT, Layout};

use super::{CELL_BITS, FREE, Sim};

/// The cells beyond each intersection the controllers read: spillback within `e` (sotl-2012
/// rules 5 and 6) and the downstream approach zones (max-pressure).
#[derive(Clone, Debug, Default)]
pub(super) struct Beyond {
    /// Per approach: the `e` cells after its intersection on its road ([`NONE`] past an open
    /// end), read when sensing spillback.
    exits: Vec<u32>,
    /// `e`, cells per approach in `exits` (0: spillback not sensed).
    e: usize,
    /// Per approach: the approach zones its cars enter next, straight on and after a turn
    /// ([`NONE`]: they leave the world); empty when downstream queues are not sensed.
    downstream: Vec<[u32; 2]>,
    /// Turn ratio `P_turn` in thousandths (the weight of the turning movement's downstream queue).
    turn_milli: u64,
}

impl Beyond {
    /// What `config`'s method reads beyond the intersections of `layout`: spillback for
    /// sotl-2012, downstream queues for max-pressure, nothing for the others (so their runs
    /// cost nothing more).
    pub(super) fn new(layout: &Layout, config: &RunConfig) -> Beyond {
        let method = config.method;
        let mut beyond = Beyond::default();
        if method == sotl_firmware::Method::Sotl2012 {
            let e = usize::from(config.params.exit_distance);
            beyond.e = e;
            for a in &layout.approaches {
                let mut c = a.zone.first().map_or(EXIT, |&s| after_crossing(layout, s));
                for _ in 0..e {
                    beyond.exits.push(if c == EXIT { NONE } else { c });
                    if c != EXIT {
                        c = layout.next[c as usize];
                    }
                }
            }
        }
        if method == sotl_firmware::Method::MaxPressure {
            beyond.turn_milli = turn_milli(config);
            beyond.downstream = downstream_zones(layout);
        }
        beyond
    }
}

/// The first cell past the intersection patches that follow `stop_line` ([`EXIT`] past an
/// open end): where the `e` cells beyond start.
pub(super) fn after_crossing(layout: &Layout, stop_line: u32) -> u32 {
    let mut c = layout.next[stop_line as usize];
    while c != EXIT && layout.info[c as usize].is_intersection() {
        c = layout.next[c as usize];
    }
    c
}

/// Per approach: the approach zones its cars enter next, straight on and after a turn
/// ([`NONE`]: they leave the world).
pub(super) fn downstream_zones(layout: &Layout) -> Vec<[u32; 2]> {
    let zone_from = |mut c: u32| {
        while c != EXIT && !layout.info[c as usize].in_zone() {
            c = layout.next[c as usize];
        }
        if c == EXIT { NONE } else { layout.info[c as usize].approach() }
    };
    layout
        .approaches
        .iter()
        .map(|a| match a.zone.first().map(|&s| layout.next[s as usize]) {
            Some(x) if x != EXIT => [zone_from(x), zone_from(layout.twin[x as usize])],
            _ => [NONE, NONE],
        })
        .collect()
}

/// The turn ratio `P_turn` in thousandths.
pub(super) fn turn_milli(config: &RunConfig) -> u64 {
    (config.grid.p_turn * 1000.0).round().clamp(0.0, 1000.0) as u64
}

/// `(1 − P_turn) · x_straight + P_turn · x_turn`, rounded, with `P_turn` in thousandths.
pub(super) const fn weighted(straight: u64, turn: u64, turn_milli: u64) -> u64 {
    (straight * (1000 - turn_milli) + turn * turn_milli + 500) / 1000
}

impl<C: SignalControl> Sim<C> {
    /// Fills this tick's spillback and downstream counts into the demands (for the methods
    /// that read them; see [`Beyond`]). Spillback: cars standing (speed 0) on the `e` cells
    /// beyond the intersection. Downstream: the `approaching` count of the zone each movement
    /// enters, the turning one weighted by `P_turn`: `(1 − P_turn) · x_straight + P_turn · x_turn`,
    /// rounded.
    pub(super) fn sense_beyond(&mut self) {
        let beyond = &self.beyond;
        if beyond.e > 0 {
            for (approach, cells) in beyond.exits.chunks_exact(beyond.e).enumerate() {
                let standing = cells
                    .iter()
                    .filter(|&&c| {
                        c != NONE
                            && self.cells[c as usize].occ != FREE
                            && self.cells[c as usize].occ >> CELL_BITS == 0
                    })
                    .count();
                if let Some(d) = self.demands.get_mut(approach / 2) {
                    let group = if approach % 2 == 0 { &mut d.a } else { &mut d.b };
                    group.exit_stopped = u16::try_from(standing).unwrap_or(u16::MAX);
                }
            }
        }
        if !beyond.downstream.is_empty() {
            let x = |a: u32| if a == NONE { 0 } else { self.zones[a as usize] & 0xFFFF };
            for (approach, [straight, turn]) in beyond.downstream.iter().enumerate() {
                let weighted = weighted(x(*straight), x(*turn), beyond.turn_milli);
                if let Some(d) = self.demands.get_mut(approach / 2) {
                    let group = if approach % 2 == 0 { &mut d.a } else { &mut d.b };
                    group.downstream = u16::try_from(weighted).unwrap_or(u16::MAX);
                }
            }
        }
    }
}
