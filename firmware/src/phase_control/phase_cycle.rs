//! A fixed-time cycle over a site's phases: marching, optim and no-corr on any site.
//!
//! Phase `k` is served for its split `s_k` ticks (its green, then the change to the next phase),
//! in list order without skipping (a plan is a clock: demand does not enter it), so the cycle
//! is `Σ s_k`. The plan is shifted by its offset in `[0, cycle)`: at `epoch + offset (mod cycle)`
//! phase 0's green begins. Phase `k`'s green is asked to end `transition(k → k+1)` ticks before
//! its split is over, so the next green begins on the split boundary. On the paper's two-phase
//! site with splits `p` this is the two-group plan exactly: a cycle of `2p`, the green turning
//! yellow at `p - 1`.

use heapless::Vec;

use crate::params::Params;
use crate::phase_control::program::PhaseProgram;
use crate::site::PhaseId;
use crate::time::{Instant, Ticks};

/// Where a cycle stands at an instant.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct CyclePosition {
    /// The phase whose split it is.
    pub serving: PhaseId,
    /// Ticks since that split began.
    pub into: Ticks,
}

/// Why a cycle was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum CycleError {
    /// The number of splits differs from the number of phases.
    SplitCount,
    /// A split is shorter than the phase's shortest green plus the change to the next phase.
    SplitTooShort(PhaseId),
}

impl core::fmt::Display for CycleError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            CycleError::SplitCount => f.write_str("a cycle needs one split per phase"),
            CycleError::SplitTooShort(p) => {
                write!(f, "the split of {p} is shorter than its minimum green and the change after it")
            }
        }
    }
}

impl core::error::Error for CycleError {}

/// A fixed-time cycle of up to `P` phases.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct PhaseCycle<const P: usize = 16> {
    /// Split of each phase, in list order.
    splits: [u32; P],
    /// Ticks from each split's start to its green's end request.
    greens: [u32; P],
    len: u8,
    cycle: u32,
    offset: u32,
    epoch: Instant,
}

impl<const P: usize> PhaseCycle<P> {
    /// A cycle with `splits` (one per phase, in list order) whose phase-0 green begins `offset`
    /// ticks after `epoch` (taken modulo the cycle).
    ///
    /// # Errors
    /// [`CycleError`] when the splits do not match the phases or one is too short.
    pub fn new<const G: usize>(
        program: &PhaseProgram<G, P>,
        splits: &[Ticks],
        offset: Ticks,
        epoch: Instant,
    ) -> Result<PhaseCycle<P>, CycleError> {
        let n = program.phase_count();
        if splits.len() != n || n == 0 || n > P {
            return Err(CycleError::SplitCount);
        }
        let mut cycle = PhaseCycle { splits: [0; P], greens: [0; P], len: 0, cycle: 0, offset: 0, epoch };
        for (k, (split, (cell, green))) in
            splits.iter().zip(cycle.splits.iter_mut().zip(cycle.greens.iter_mut())).enumerate()
        {
            let id = phase(k);
            let next = program.following(id);
            let change = program.transition(id, next).get();
            let shortest = program.shortest_green(id, next).get();
            if split.get() < shortest.saturating_add(change) {
                return Err(CycleError::SplitTooShort(id));
            }
            *cell = split.get();
            *green = split.get() - change;
        }
        cycle.len = u8::try_from(n).map_err(|_| CycleError::SplitCount)?;
        cycle.cycle = cycle.splits.iter().fold(0u32, |a, s| a.saturating_add(*s)).max(1);
        cycle.offset = u32::try_from(u64::from(offset.get()) % u64::from(cycle.cycle)).unwrap_or(0);
        Ok(cycle)
    }

    /// The splits the paper's profile gives every phase: `p` each, cut to the phase's own
    /// maximum green and the change after it (the site's timing bounds a fixed plan's green as
    /// it bounds a demand method's), and raised where a phase needs more for its shortest green
    /// and the change after it. Without the cut, `p` per phase on a site of many short phases
    /// makes a cycle far longer than the site's timing allows (eight phases of 83 s on the NEMA
    /// site: 11 minutes before a pedestrian group's phase comes round). A phase without its own
    /// maximum green (the paper's) keeps `p`: [`Params::max_green`] bounds demand methods only.
    pub fn paper_splits<const G: usize>(program: &PhaseProgram<G, P>, params: &Params) -> Vec<Ticks, P> {
        (0..program.phase_count())
            .map(|k| {
                let id = phase(k);
                let next = program.following(id);
                let change = program.transition(id, next).get();
                let need = program.shortest_green(id, next).get().saturating_add(change);
                let most = program
                    .phase(id)
                    .and_then(|t| t.max_green)
                    .map_or(u32::MAX, |m| m.get().saturating_add(change));
                Ticks(params.period.get().min(most).max(need))
            })
            .collect()
    }

    /// The cycle length `Σ s_k` in ticks.
    #[must_use]
    pub const fn cycle(&self) -> Ticks {
        Ticks(self.cycle)
    }

    /// The offset in `[0, cycle)`.
    #[must_use]
    pub const fn offset(&self) -> Ticks {
        Ticks(self.offset)
    }

    /// The same cycle restarted at `epoch`.
    #[must_use]
    pub const fn restarted(self, epoch: Instant) -> PhaseCycle<P> {
        PhaseCycle { epoch, ..self }
    }

    /// The serving phase and the ticks into its split at `now`.
    #[must_use]
    pub fn position(&self, now: Instant) -> CyclePosition {
        let cycle = u64::from(self.cycle);
        // Adding the cycle keeps the value positive; the remainder is the place in the cycle.
        let mut left =
            (u64::from(now.wrapping_since(self.epoch).get()) + cycle - u64::from(self.offset)) % cycle;
        for (k, split) in self.splits.iter().take(usize::from(self.len)).enumerate() {
            if left < u64::from(*split) {
                return CyclePosition { serving: phase(k), into: Ticks(u32::try_from(left).unwrap_or(0)) };
            }
            left -= u64::from(*split);
        }
        CyclePosition { serving: PhaseId(0), into: Ticks::ZERO }
    }

    /// Ticks from the start of `phase`'s split to its green's end request.
    #[must_use]
    pub fn green_of(&self, phase: PhaseId) -> Ticks {
        Ticks(self.greens.get(phase.index()).copied().unwrap_or(0))
    }

    /// Ticks of `phase`'s split.
    #[must_use]
    pub fn split_of(&self, phase: PhaseId) -> Ticks {
        Ticks(self.splits.get(phase.index()).copied().unwrap_or(0))
    }

    /// True when the green of `green` must end at `now`: its split's green time is over, or
    /// the cycle serves another phase (a missed tick is caught up, never skipped).
    #[must_use]
    pub fn green_ends(&self, now: Instant, green: PhaseId) -> bool {
        let CyclePosition { serving, into } = self.position(now);
        serving != green || into >= self.green_of(green)
    }
}

fn phase(k: usize) -> PhaseId {
    PhaseId(u8::try_from(k).unwrap_or(u8::MAX))
}
