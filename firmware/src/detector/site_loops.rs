//! [`SiteLoops`]: a site's detector front end, the presence of every loop and push button per
//! tick (one SiteDetectors frame sample of `protocol/src/frames/site_detectors.rs`) to the [`SiteDemand`] a
//! [`crate::PhaseController`] reads.
//!
//! Per vehicle group, summed over its lanes, with the site's loops as the site file lists them:
//! - **approaching** (the `κ` zone): a rising edge on a lane's farthest advance loop is a
//!   vehicle in, a falling edge on the lane's stop-line loop a vehicle out (into the box); never
//!   below zero. Once no loop of the group has been occupied for
//!   [`SiteLoopsConfig::zone_clearance`] the count restarts at 0 (gapless vehicles merge on a
//!   loop and can leave a phantom count, as on [`crate::detector::LoopApproach`]);
//! - **near** (the `ω` zone): the group's stop-line loops occupied on this tick (a vehicle on
//!   the last patch before the line);
//! - **stopped** (the queue, compared with `λ`): per lane, a stop-line loop occupied for
//!   [`SiteLoopsConfig::standing`] means a vehicle stands at the line (1), and an advance loop
//!   standing as well means the queue reaches back to it (its distance over
//!   [`SiteLoopsConfig::vehicle_spacing`], at least 1);
//! - exit loops are read but feed no zone (no method uses spillback yet).
//!
//! A push button's bit is a call for its pedestrian group on that tick. A detector with its
//! fault bit set, or a card fault, puts its group on recall (NTCIP 1202): the group's demand is
//! [`SiteLoopsConfig::recall`] (a pedestrian group: a call every tick) and its zones restart
//! from empty when the fault clears.

use core::num::NonZeroU32;

use heapless::Vec;

use crate::demand::ApproachDemand;
use crate::phase_control::SiteDemand;
use crate::site::{Centimetres, DetectorKind, GroupId, GroupSet, Intersection};
use crate::time::Ticks;

/// How loop presence becomes zone counts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct SiteLoopsConfig {
    /// Continuous presence that means a vehicle stands on a loop.
    pub standing: Ticks,
    /// No loop of a group occupied for this long empties its approach count (0: never).
    pub zone_clearance: Ticks,
    /// One vehicle and its gap in a queue (the simulator's cell, 7.5 m).
    pub vehicle_spacing: Centimetres,
    /// The demand of a group whose detection failed.
    pub recall: ApproachDemand,
}

/// What the front end keeps of one detector.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
struct Input {
    kind: DetectorKind,
    group: GroupId,
    /// `group` as a set of one (empty for a group beyond [`GroupSet::CAPACITY`]).
    group_bit: GroupSet,
    /// A rising edge is a vehicle into the approach zone (the lane's farthest advance loop).
    entry: bool,
    /// Vehicles a queue standing back to this loop holds (stop line: 1).
    queue: u16,
    /// Index of the lane's stop-line loop, for an advance loop.
    stop_line: Option<u8>,
    /// Ticks occupied without a break, up to this tick.
    run: u16,
}

/// The detector front end of one site: up to `G` groups and `L` detectors (at most 64).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SiteLoops<const G: usize = 32, const L: usize = 64> {
    config: SiteLoopsConfig,
    inputs: Vec<Input, L>,
    in_zone: [u16; G],
    /// Ticks since any loop of the group was occupied.
    idle: [u32; G],
    /// Groups whose detection was failed on the last tick.
    failed: GroupSet,
    pedestrians: GroupSet,
    /// Bit `k`: detector `k` was occupied on the last tick (its run is not 0).
    occupied_last: u64,
    /// The number of the last sample's counts ([`SiteDemand::revision`]), renumbered (1 after
    /// the last) on each sample whose counts may differ from the one before.
    revision: NonZeroU32,
}

impl<const G: usize, const L: usize> SiteLoops<G, L> {
    /// The front end of `site`'s detectors, in the site's detector order (bit `k` of a sample
    /// is detector `k`); detectors beyond `L` or 64 are not read.
    #[must_use]
    pub fn new<const P: usize, const SL: usize>(
        site: &Intersection<G, P, SL>,
        config: SiteLoopsConfig,
    ) -> SiteLoops<G, L> {
        let detectors = site.detectors();
        let farthest = |group: GroupId, lane: u8| {
            detectors
                .iter()
                .filter(|d| d.group == group && d.lane == lane)
                .filter_map(|d| match d.kind {
                    DetectorKind::Advance { distance } => Some(distance.0),
                    _ => None,
                })
                .max()
        };
        let stop_line = |group: GroupId, lane: u8| {
            detectors
                .iter()
                .position(|d| d.group == group && d.lane == lane && d.kind == DetectorKind::StopLine)
                .and_then(|i| u8::try_from(i).ok())
        };
        let spacing = u32::from(config.vehicle_spacing.0.max(1));
        let mut inputs = Vec::new();
        for d in detectors.iter().take(L.min(64)) {
            let (entry, queue, stop) = match d.kind {
                DetectorKind::Advance { distance } => (
                    farthest(d.group, d.lane) == Some(distance.0),
                    u16::try_from(u32::from(distance.0).div_ceil(spacing).max(1)).unwrap_or(u16::MAX),
                    stop_line(d.group, d.lane),
                ),
                DetectorKind::StopLine => (false, 1, None),
                DetectorKind::Exit { .. } | DetectorKind::PushButton => (false, 0, None),
            };
            let group_bit = GroupSet::EMPTY.with(d.group).unwrap_or(GroupSet::EMPTY);
            let input =
                Input { kind: d.kind, group: d.group, group_bit, entry, queue, stop_line: stop, run: 0 };
            if inputs.push(input).is_err() {
                break;
            }
        }
        let pedestrians = site
            .groups()
            .iter()
            .enumerate()
            .filter(|(_, g)| g.is_pedestrian())
            .fold(GroupSet::EMPTY, |set, (i, _)| {
                set.with(GroupId(u8::try_from(i).unwrap_or(u8::MAX))).unwrap_or(set)
            });
        SiteLoops {
            config,
            inputs,
            in_zone: [0; G],
            idle: [0; G],
            failed: GroupSet::EMPTY,
            pedestrians,
            occupied_last: 0,
            revision: NonZeroU32::MIN,
        }
    }

    /// Reads one tick's sample: bit `k` of `presence` (occupied or pressed) and of `fault`
    /// (the input open or shorted) for detector `k`; `card_fault` fails every detector.
    ///
    /// One pass over the detectors with the sample's bits shifted along (at most 64 inputs),
    /// one over the detectors for the standing queues, one over the groups; the zone counts
    /// are written into the demand in place. The demand's revision is renewed when a loop
    /// changed state, a run reached [`SiteLoopsConfig::standing`], a zone was emptied or the
    /// failed groups changed (the only ways the counts change); else it is the last one's.
    pub fn sample(&mut self, presence: u64, fault: u64, card_fault: bool) -> SiteDemand<G> {
        let mut demand = SiteDemand::<G>::NONE;
        self.sample_into(presence, fault, card_fault, &mut demand);
        demand
    }

    /// [`sample`](Self::sample) written into `demand` in place (whatever it held is replaced),
    /// for a caller that keeps one demand across ticks rather than copying one out per tick.
    /// Out of line: inlined into a node's tick it costs more instructions per tick.
    #[inline(never)]
    pub fn sample_into(&mut self, presence: u64, fault: u64, card_fault: bool, demand: &mut SiteDemand<G>) {
        // Bit `k` for each detector read (at most 64).
        let read = u64::MAX.checked_shr(64 - u32::try_from(self.inputs.len()).unwrap_or(64)).unwrap_or(0);
        let present = presence & read;
        let mut failed = 0u64;
        for (k, _) in bits(if card_fault { read } else { fault & read }) {
            if let Some(input) = self.inputs.get(k) {
                failed |= input.group_bit.bits();
            }
        }
        // Whether the counts may differ from the last sample's.
        let mut changed = present != self.occupied_last || failed != self.failed.bits();
        *demand = SiteDemand::<G>::NONE;
        let mut occupied = 0u64;
        let mut calls = 0u64;
        // Only a detector occupied now or on the last tick has anything to count; the others'
        // runs stay 0. In detector order, as the counts saturate.
        for (k, bit) in bits(present | self.occupied_last) {
            let Some(input) = self.inputs.get_mut(k) else { continue };
            let now = present & bit != 0;
            let was = input.run > 0;
            if now {
                occupied |= input.group_bit.bits();
            }
            match input.kind {
                DetectorKind::PushButton if now => calls |= input.group_bit.bits(),
                DetectorKind::Advance { .. } if input.entry && now && !was => {
                    if let Some(c) = self.in_zone.get_mut(input.group.index()) {
                        *c = c.saturating_add(1);
                    }
                }
                DetectorKind::StopLine if was && !now => {
                    if let Some(c) = self.in_zone.get_mut(input.group.index()) {
                        *c = c.saturating_sub(1);
                    }
                }
                _ => {}
            }
            input.run = if now { input.run.saturating_add(1) } else { 0 };
        }
        self.occupied_last = present;
        let standing = u16::try_from(self.config.standing.get().max(1)).unwrap_or(u16::MAX);
        // `near` and `stopped` are summed straight into the groups' counts; only occupied
        // detectors add to them.
        for (k, _) in bits(present) {
            let Some(input) = self.inputs.get(k) else { continue };
            let Some(counts) = demand.groups.get_mut(input.group.index()) else { continue };
            match input.kind {
                DetectorKind::StopLine => {
                    counts.near = counts.near.saturating_add(1);
                    if input.run >= standing {
                        counts.stopped = counts.stopped.saturating_add(1);
                        changed |= input.run == standing;
                    }
                }
                DetectorKind::Advance { .. } => {
                    let head_stands = input
                        .stop_line
                        .and_then(|i| self.inputs.get(usize::from(i)))
                        .is_some_and(|s| s.run >= standing);
                    if input.run >= standing && head_stands {
                        // The lane's stop line counted 1; the queue reaches back to this loop.
                        counts.stopped = counts.stopped.saturating_add(input.queue.saturating_sub(1));
                        // (The stop line's run reaching `standing` renews it there.)
                        changed |= input.run == standing;
                    }
                }
                DetectorKind::Exit { .. } | DetectorKind::PushButton => {}
            }
        }
        let clearance = self.config.zone_clearance.get();
        // The groups 32 at a time, each word's bits shifted along with its groups (bit 0 is
        // group `g`'s): 32-bit shifts, one instruction each on a 32-bit core.
        let word = |mask: u64, w: u32| mask.checked_shr(32 * w).unwrap_or(0) as u32;
        let groups =
            self.in_zone.chunks_mut(32).zip(self.idle.chunks_mut(32)).zip(demand.groups.chunks_mut(32));
        for (((zones, idles), all_counts), w) in groups.zip(0u32..) {
            let (mut occupied_g, mut failed_g, mut pedestrian_g) =
                (word(occupied, w), word(failed, w), word(self.pedestrians.bits(), w));
            for ((zone, idle), counts) in zones.iter_mut().zip(idles.iter_mut()).zip(all_counts.iter_mut()) {
                let (is_occupied, is_failed, is_pedestrian) =
                    (occupied_g & 1 == 1, failed_g & 1 == 1, pedestrian_g & 1 == 1);
                (occupied_g, failed_g, pedestrian_g) = (occupied_g >> 1, failed_g >> 1, pedestrian_g >> 1);
                *idle = if is_occupied { 0 } else { idle.saturating_add(1) };
                if (clearance > 0 && *idle >= clearance) || is_failed {
                    changed |= *zone != 0;
                    *zone = 0;
                }
                if is_pedestrian {
                    // A pedestrian group's demand is its call alone.
                    *counts = ApproachDemand::NONE;
                } else if is_failed {
                    *counts = self.config.recall;
                } else {
                    counts.approaching = *zone;
                }
            }
        }
        // A failed pedestrian group is on recall: a call every tick.
        let failed = GroupSet::from_bits(failed);
        demand.calls = GroupSet::from_bits(calls | (failed.bits() & self.pedestrians.bits()));
        self.failed = failed;
        if changed {
            self.revision = self.revision.checked_add(1).unwrap_or(NonZeroU32::MIN);
        }
        demand.revision = Some(self.revision);
    }

    /// The groups whose detection failed on the last sample (on recall).
    #[must_use]
    pub const fn failed(&self) -> GroupSet {
        self.failed
    }

    /// The number of detectors read.
    #[must_use]
    pub fn detectors(&self) -> usize {
        self.inputs.len()
    }
}

/// The set bits of `mask`, lowest first: each one's index and the bit alone. The two 32-bit
/// halves one after the other: 32-bit arithmetic, one instruction a step on a 32-bit core.
fn bits(mask: u64) -> impl Iterator<Item = (usize, u64)> {
    let (mut low, mut high) = (mask as u32, (mask >> 32) as u32);
    core::iter::from_fn(move || {
        if low != 0 {
            let bit = low & low.wrapping_neg();
            low ^= bit;
            Some((bit.trailing_zeros() as usize, u64::from(bit)))
        } else if high != 0 {
            let bit = high & high.wrapping_neg();
            high ^= bit;
            Some((32 + bit.trailing_zeros() as usize, u64::from(bit) << 32))
        } else {
            None
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::site::{Conflict, Detector, Millis, Phase, SignalGroup, TickLength};

    fn site() -> Intersection<4, 4, 8> {
        let mut s = Intersection::new(TickLength::FIELD);
        let a = s.add_group(SignalGroup::vehicle(Millis(3000), Millis(1000))).unwrap();
        let b = s.add_group(SignalGroup::vehicle(Millis(3000), Millis(1000))).unwrap();
        s.set_conflict_pair(a, b, Conflict::Forbidden).unwrap();
        s.fill_intergreens_from_clearances().unwrap();
        for g in [a, b] {
            s.add_phase(Phase {
                groups: GroupSet::EMPTY.with(g).unwrap(),
                min_green: Millis(5000),
                max_green: None,
            })
            .unwrap();
        }
        s.add_detector(Detector { kind: DetectorKind::StopLine, group: a, lane: 1 }).unwrap();
        let far = DetectorKind::Advance { distance: Centimetres(4500) };
        s.add_detector(Detector { kind: far, group: a, lane: 1 }).unwrap();
        s.add_detector(Detector { kind: DetectorKind::StopLine, group: b, lane: 1 }).unwrap();
        s
    }

    fn config() -> SiteLoopsConfig {
        SiteLoopsConfig {
            standing: Ticks(3),
            zone_clearance: Ticks(100),
            vehicle_spacing: Centimetres(750),
            recall: ApproachDemand { approaching: 7, near: 0, stopped: 3, ..ApproachDemand::NONE },
        }
    }

    #[test]
    fn a_vehicle_counts_in_at_the_advance_loop_and_out_past_the_stop_line() {
        let mut f: SiteLoops<4, 8> = SiteLoops::new(&site(), config());
        assert_eq!(f.sample(0b010, 0, false).group(GroupId(0)).approaching, 1);
        assert_eq!(f.sample(0b010, 0, false).group(GroupId(0)).approaching, 1, "one edge, one vehicle");
        f.sample(0, 0, false);
        let on_line = f.sample(0b001, 0, false).group(GroupId(0));
        assert_eq!((on_line.approaching, on_line.near), (1, 1));
        assert_eq!(f.sample(0, 0, false).group(GroupId(0)).approaching, 0);
    }

    #[test]
    fn a_queue_standing_back_to_the_advance_loop_holds_its_distance_in_vehicles() {
        let mut f: SiteLoops<4, 8> = SiteLoops::new(&site(), config());
        let mut d = f.sample(0b011, 0, false);
        assert_eq!(d.group(GroupId(0)).stopped, 0, "not standing yet");
        for _ in 0..2 {
            d = f.sample(0b011, 0, false);
        }
        // 45 m at 7.5 m a vehicle: 6 vehicles.
        assert_eq!(d.group(GroupId(0)).stopped, 6);
    }

    #[test]
    fn a_sample_keeps_its_revision_only_while_its_counts_stay_the_same() {
        // Short clearance and standing times, so zones empty and queues form within the run.
        let quick = SiteLoopsConfig { zone_clearance: Ticks(4), ..config() };
        let mut f: SiteLoops<4, 8> = SiteLoops::new(&site(), quick);
        let mut last = f.sample(0, 0, false);
        let (mut kept, mut x) = (0, 0x2545_f491_u32);
        for t in 0..4000 {
            // A new random sample every few ticks (loops hold their state for a while), now
            // and then a fault.
            if t % 5 == 0 {
                x ^= x << 13;
                x ^= x >> 17;
                x ^= x << 5;
            }
            let fault = if x >> 29 == 0 { u64::from(x >> 3) & 0b111 } else { 0 };
            let now = f.sample(u64::from(x) & 0b111, fault, x >> 28 == 15 && t % 5 == 0);
            // A kept revision promises the same counts (a renewed one may still hold them).
            assert!(now.revision != last.revision || now == last, "tick {t}: {last:?} then {now:?}");
            kept += usize::from(now.revision == last.revision);
            last = now;
        }
        assert!(kept > 2000, "most ticks keep their revision ({kept} of 4000)");
    }

    #[test]
    fn a_faulty_loop_puts_its_group_on_recall_and_only_its_group() {
        let mut f: SiteLoops<4, 8> = SiteLoops::new(&site(), config());
        let d = f.sample(0b100, 0b010, false);
        assert_eq!(d.group(GroupId(0)), config().recall);
        assert_eq!(d.group(GroupId(1)).near, 1);
        assert_eq!(f.failed(), GroupSet::EMPTY.with(GroupId(0)).unwrap());
        let d = f.sample(0, 0, true);
        assert_eq!(d.group(GroupId(1)), config().recall, "a card fault fails every group");
    }
}
