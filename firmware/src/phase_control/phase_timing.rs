//! Phase signal timing, safe by construction: the only code that changes a site's lamps.
//!
//! A method names the next phase, nothing else. [`PhaseTiming::change_to`] refuses while the
//! green phase is younger than its minimum green or a leaving pedestrian group has not shown
//! its whole walk; otherwise the groups that leave begin their clearance (yellow, flashing
//! don't-walk) on that tick, the groups in both phases stay green (overlaps), and each entering
//! group starts (red-yellow first where it has one) on the first tick on which
//! - no group it may never show together with is anywhere but at its stop indication, and
//! - every group `i` with an intergreen to it has been out of its go for at least that
//!   intergreen by the time its green begins (after the red-yellow), unless `i` stays green in
//!   the new phase.
//!
//! The new phase rests green (and its `φ` counts from 0) once all its groups show their go. A
//! change under way is never redirected, and no other request is taken until it is over.
//! [`PhaseTiming::clear`] (a reset on a running controller) ends every go at once, minimum
//! green and walk or not, but runs every clearance and intergreen.
//!
//! A flashing-yellow-arrow group shows its go as its own aspect: the flashing yellow arrow
//! while any permissive partner (the opposing through it yields to) shows its go or clearance,
//! the steady green arrow otherwise. A change that keeps such a group but makes its go
//! permissive (protected in the resting phase, a partner in the next) ends its green arrow
//! through its yellow, and it enters again as a flashing yellow arrow once its intergreens
//! allow: protected to permissive never skips the yellow. Permissive to protected needs no
//! yellow: the arrow turns green once the partner's clearance is over.
//!
//! Taking over from dark or red (start-up, the end of a reset's clearance, after a flash)
//! starts the phase's red-yellow groups with their red-yellow, never straight at
//! green; the phase rests green once they show it.

use heapless::Vec;

use crate::phase_control::group_signal::{GroupSignal, Stage};
use crate::phase_control::program::{PhaseProgram, minus};
use crate::site::{GroupId, GroupSet, Indication, Intersection, PhaseId, SiteError};
use crate::time::Ticks;

/// Where the phase timing stands.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum PhaseState {
    /// `phase` rests green, for `elapsed` ticks (`φ`; 0 on its first tick).
    Green {
        /// The served phase.
        phase: PhaseId,
        /// Ticks since every group of the phase showed its go.
        elapsed: Ticks,
    },
    /// A change to `to`: leaving groups clear, entering groups wait for their intergreens.
    Changing {
        /// The phase being brought in.
        to: PhaseId,
        /// Ticks before any entering group may start, whatever the intergreens (a controller
        /// joining a fixed-time plan waits for the plan's next green).
        hold: Ticks,
    },
}

/// The lamps of a site of up to `G` groups on one tick.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct PhaseLamps<const G: usize = 32> {
    shown: [Indication; G],
    len: u8,
}

impl<const G: usize> PhaseLamps<G> {
    /// No group: storage for a lamp state written in place.
    pub const NONE: PhaseLamps<G> = PhaseLamps { shown: [Indication::Dark; G], len: 0 };

    /// The first `len` indications of `shown` (at most `G`).
    #[must_use]
    pub fn of(shown: [Indication; G], len: u8) -> PhaseLamps<G> {
        PhaseLamps { shown, len: len.min(u8::try_from(G).unwrap_or(u8::MAX)) }
    }

    /// The indications of the site's groups, in group order.
    #[must_use]
    pub fn as_slice(&self) -> &[Indication] {
        self.shown.get(..usize::from(self.len)).unwrap_or(&[])
    }

    /// Group `group`'s indication; `None` beyond the site's groups.
    #[must_use]
    pub fn get(&self, group: GroupId) -> Option<Indication> {
        self.as_slice().get(group.index()).copied()
    }
}

/// The signal timing of one site: every group's sequence, driven phase by phase.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PhaseTiming<const G: usize = 32, const P: usize = 16> {
    program: PhaseProgram<G, P>,
    signals: Vec<GroupSignal, G>,
    state: PhaseState,
}

impl<const G: usize, const P: usize> PhaseTiming<G, P> {
    /// `phase` green for `elapsed` ticks already, every other group at its stop indication (a
    /// phase beyond the program is taken as phase 0).
    #[must_use]
    pub fn green(program: PhaseProgram<G, P>, phase: PhaseId, elapsed: Ticks) -> PhaseTiming<G, P> {
        let mut timing = PhaseTiming {
            program,
            signals: Vec::new(),
            state: PhaseState::Changing { to: phase, hold: Ticks(1) },
        };
        timing.jump_to_green(phase, elapsed);
        timing
    }

    /// Every group at its stop indication, `to` to be brought in no earlier than `hold` ticks
    /// from now (the lamps having been dark or red before).
    #[must_use]
    pub fn all_stop(program: PhaseProgram<G, P>, to: PhaseId, hold: Ticks) -> PhaseTiming<G, P> {
        let mut timing =
            PhaseTiming { program, signals: Vec::new(), state: PhaseState::Changing { to, hold } };
        timing.jump_to_all_stop(to, hold);
        timing
    }

    /// No program and no signal: storage for [`init_all_stop`](Self::init_all_stop).
    pub(crate) const EMPTY: PhaseTiming<G, P> = PhaseTiming {
        program: PhaseProgram::EMPTY,
        signals: Vec::new(),
        state: PhaseState::Changing { to: PhaseId(0), hold: Ticks(1) },
    };

    /// [`all_stop`](Self::all_stop) of `site`'s program, written in place.
    ///
    /// # Errors
    /// As [`PhaseProgram::fill_from_site`] (the timing is then left with no signal).
    pub(crate) fn init_all_stop<const L: usize>(
        &mut self,
        site: &Intersection<G, P, L>,
        to: PhaseId,
        hold: Ticks,
    ) -> Result<(), SiteError> {
        self.signals.clear();
        self.program.fill_from_site(site)?;
        self.jump_to_all_stop(to, hold);
        Ok(())
    }

    /// Takes over as [`PhaseTiming::green`] does, whatever the lamps showed (the phase's
    /// groups already at their go).
    pub(crate) fn jump_to_green(&mut self, phase: PhaseId, elapsed: Ticks) {
        self.jump(phase, elapsed, false);
    }

    /// Takes over from dark or red (start-up, the end of a reset's [`clear`](Self::clear), a
    /// fail-safe) with `phase`'s go: as [`jump_to_green`](Self::jump_to_green), but a group
    /// with a red-yellow shows it first, and the phase rests green (`φ` from 0) once they all
    /// show their green.
    pub(crate) fn jump_from_red(&mut self, phase: PhaseId, elapsed: Ticks) {
        self.jump(phase, elapsed, true);
    }

    fn jump(&mut self, phase: PhaseId, elapsed: Ticks, from_red: bool) {
        let phase = if self.program.phase(phase).is_some() { phase } else { PhaseId(0) };
        let groups = self.program.phase(phase).map_or(GroupSet::EMPTY, |p| p.groups);
        self.signals = self
            .program
            .groups()
            .iter()
            .enumerate()
            .map(|(i, t)| {
                if !groups.contains(group(i)) {
                    GroupSignal::stopped(t)
                } else if from_red && t.red_yellow.get() > 0 {
                    let mut s = GroupSignal::stopped(t);
                    s.start_go(t);
                    s
                } else {
                    GroupSignal::going(t, elapsed)
                }
            })
            .collect();
        let preparing = self.signals.iter().any(|s| s.stage() == Stage::Preparing);
        self.state = if preparing {
            PhaseState::Changing { to: phase, hold: Ticks::ZERO }
        } else {
            PhaseState::Green { phase, elapsed }
        };
    }

    /// Takes over as [`PhaseTiming::all_stop`] does, whatever the lamps showed (see
    /// [`PhaseTiming::jump_to_green`]).
    pub(crate) fn jump_to_all_stop(&mut self, to: PhaseId, hold: Ticks) {
        let to = if self.program.phase(to).is_some() { to } else { PhaseId(0) };
        self.signals = self.program.groups().iter().map(GroupSignal::stopped).collect();
        self.state = PhaseState::Changing { to, hold };
    }

    /// The site's tables.
    #[must_use]
    pub const fn program(&self) -> &PhaseProgram<G, P> {
        &self.program
    }

    /// Where the timing stands.
    #[must_use]
    pub const fn state(&self) -> PhaseState {
        self.state
    }

    /// The resting green phase and its `φ`, or `None` during a change.
    #[must_use]
    pub const fn resting(&self) -> Option<(PhaseId, Ticks)> {
        match self.state {
            PhaseState::Green { phase, elapsed } => Some((phase, elapsed)),
            PhaseState::Changing { .. } => None,
        }
    }

    /// Each group's sequence state, in group order.
    #[must_use]
    pub fn signals(&self) -> &[GroupSignal] {
        &self.signals
    }

    /// The lamps shown now.
    #[must_use]
    pub fn lamps(&self) -> PhaseLamps<G> {
        let mut lamps = PhaseLamps::NONE;
        self.lamps_into(&mut lamps);
        lamps
    }

    /// [`lamps`](Self::lamps) written into `lamps` in place (the groups past the site's keep
    /// what they held and are not shown).
    pub fn lamps_into(&self, lamps: &mut PhaseLamps<G>) {
        for (cell, signal) in lamps.shown.iter_mut().zip(&self.signals) {
            *cell = signal.shown();
        }
        // A flashing-yellow-arrow group at its go shows the arrow while a permissive partner's
        // go or clearance is lit; a site without such a group is done.
        let arrows = self.program.flashing_arrows();
        if !arrows.is_empty() {
            let lit = self
                .signals
                .iter()
                .enumerate()
                .filter(|(_, s)| matches!(s.stage(), Stage::Go | Stage::Clearing))
                .fold(GroupSet::EMPTY, |set, (i, _)| set.with(group(i)).unwrap_or(set));
            for g in arrows.iter() {
                if let (Some(cell), Some(signal)) =
                    (lamps.shown.get_mut(g.index()), self.signals.get(g.index()))
                    && signal.stage() == Stage::Go
                    && self.program.yields_in(g, lit)
                {
                    *cell = Indication::FlashingYellow;
                }
            }
        }
        // At most `G` signals: the cast keeps the length.
        lamps.len = u8::try_from(self.signals.len().min(G)).unwrap_or(u8::MAX);
    }

    /// True when `change_to(next)` would be taken now.
    #[must_use]
    pub fn may_change_to(&self, next: PhaseId) -> bool {
        match self.state {
            PhaseState::Green { phase, elapsed } => {
                next != phase
                    && self.program.phase(next).is_some()
                    && elapsed >= self.program.shortest_green(phase, next)
                    && self.walks_done(phase, next)
            }
            PhaseState::Changing { .. } => false,
        }
    }

    /// Asks for `next` to follow the resting phase; returns `true` when the change began on
    /// this tick (see the module docs for when it is refused).
    pub fn change_to(&mut self, next: PhaseId) -> bool {
        let PhaseState::Green { phase, .. } = self.state else { return false };
        if !self.may_change_to(next) {
            return false;
        }
        let (Some(from), Some(to)) = (self.program.phase(phase), self.program.phase(next)) else {
            return false;
        };
        // Groups that leave, and flashing-yellow-arrow groups whose protected arrow would turn
        // permissive: they clear through their yellow and enter again.
        let mut leaving = minus(from.groups, to.groups);
        for g in from.groups.iter() {
            if to.groups.contains(g)
                && !self.program.yields_in(g, from.groups)
                && self.program.yields_in(g, to.groups)
            {
                leaving = leaving.with(g).unwrap_or(leaving);
            }
        }
        for (i, (signal, times)) in self.signals.iter_mut().zip(self.program.groups()).enumerate() {
            if leaving.contains(group(i)) {
                signal.end_go(times);
            }
        }
        self.state = PhaseState::Changing { to: next, hold: Ticks::ZERO };
        true
    }

    /// Moves time on by one tick; returns `true` when a phase began resting green on this tick.
    pub fn advance(&mut self) -> bool {
        for (signal, times) in self.signals.iter_mut().zip(self.program.groups()) {
            signal.advance(times);
        }
        match self.state {
            PhaseState::Green { phase, elapsed } => {
                self.state = PhaseState::Green { phase, elapsed: elapsed.saturating_inc() };
                false
            }
            PhaseState::Changing { to, hold } if hold.get() > 1 => {
                self.state = PhaseState::Changing { to, hold: Ticks(hold.get() - 1) };
                false
            }
            PhaseState::Changing { to, .. } => self.bring_in(to),
        }
    }

    /// Moves time on by one tick through a clearance that ends with every group stopped (a
    /// reset on a running controller): each group at its go begins its own clearance (yellow,
    /// flashing don't-walk) on this tick, a clearance or red-yellow under way runs out (a
    /// red-yellow into its green, which then clears on the next tick: a head never leaves its
    /// sequence), and a joining hold runs out. Then every group stays stopped until each has
    /// been out of its go for its longest intergreen and at least one tick past its clearance:
    /// on a site whose intergreens are the clearances, its red clearance, at least one tick (on
    /// the paper site the configured all-red, as [`crate::SignalTiming::clear`]). Returns
    /// `true` once that is over, on the tick the caller takes over (as after start-up): every
    /// intergreen from this tick on holds. Never
    /// restarts a clearance.
    pub fn clear(&mut self) -> bool {
        let (to, hold) = match self.state {
            PhaseState::Green { phase, .. } => (self.program.following(phase), Ticks::ZERO),
            PhaseState::Changing { to, hold } => (to, hold),
        };
        for (signal, times) in self.signals.iter_mut().zip(self.program.groups()) {
            if signal.stage() == Stage::Go {
                signal.end_go(times);
            } else {
                signal.advance(times);
            }
        }
        let held = hold.get() > 1;
        self.state = PhaseState::Changing { to, hold: Ticks(hold.get().saturating_sub(1)) };
        !held && (0..self.signals.len()).all(|i| self.cleared(group(i)))
    }

    /// Brings `to` in on this tick once [`clear`](Self::clear) has returned `true` (every group
    /// stopped, every intergreen held from now on), as a change's last step: red-yellow first
    /// where a group has one, and each group only as its conflicts allow. Returns `true` when
    /// `to` rests green on this tick; otherwise the change goes on with [`advance`](Self::advance).
    pub(crate) fn bring_in_after_clear(&mut self, to: PhaseId) -> bool {
        let to = if self.program.phase(to).is_some() { to } else { PhaseId(0) };
        self.bring_in(to)
    }

    /// True when group `i` is stopped and has been out of its go for its longest intergreen
    /// and at least one tick past its clearance.
    fn cleared(&self, i: GroupId) -> bool {
        let (Some(signal), Some(times)) = (self.signals.get(i.index()), self.program.groups().get(i.index()))
        else {
            return true;
        };
        let longest =
            (0..self.signals.len()).map(|j| self.program.intergreen(i, group(j)).get()).max().unwrap_or(0);
        let stopped_from = times.clearance.get().saturating_add(1);
        signal.stage() == Stage::Stop && signal.since_go().get() >= stopped_from.max(longest)
    }

    /// Starts every entering group of `to` whose conflicts allow it; rests `to` green once all
    /// its groups show their go.
    fn bring_in(&mut self, to: PhaseId) -> bool {
        let target = self.program.phase(to).map_or(GroupSet::EMPTY, |p| p.groups);
        self.state = PhaseState::Changing { to, hold: Ticks::ZERO };
        // The groups that can hold no start: stopped for their longest intergreen already.
        let mut settled = self.settled();
        for j in target.iter() {
            if self.signals.get(j.index()).is_some_and(|s| s.stage() == Stage::Stop)
                && self.may_start(j, target, settled)
                && let (Some(signal), Some(times)) =
                    (self.signals.get_mut(j.index()), self.program.groups().get(j.index()))
            {
                signal.start_go(times);
                settled = minus(settled, GroupSet::EMPTY.with(j).unwrap_or(GroupSet::EMPTY));
            }
        }
        let all_go =
            target.iter().all(|j| self.signals.get(j.index()).is_some_and(|s| s.stage() == Stage::Go));
        if all_go {
            self.state = PhaseState::Green { phase: to, elapsed: Ticks::ZERO };
        }
        all_go
    }

    /// The groups stopped for at least their longest intergreen: none of them can hold any
    /// group's start.
    fn settled(&self) -> GroupSet {
        self.signals
            .iter()
            .enumerate()
            .filter(|(i, s)| {
                s.stage() == Stage::Stop && s.since_go() >= self.program.longest_intergreen_from(group(*i))
            })
            .fold(GroupSet::EMPTY, |set, (i, _)| set.with(group(i)).unwrap_or(set))
    }

    /// True when group `j` of phase `target` may start its go (its red-yellow, if any) now;
    /// the `settled` groups are known not to hold it.
    fn may_start(&self, j: GroupId, target: GroupSet, settled: GroupSet) -> bool {
        let red_yellow = self.program.groups().get(j.index()).map_or(0, |t| t.red_yellow.get());
        let forbidden = self.program.forbidden_with(j);
        // Only a group forbidden with `j` or with an intergreen to it can hold its start.
        minus(self.program.holding(j), settled).iter().all(|i| {
            let Some(other) = self.signals.get(i.index()) else { return true };
            if i == j {
                return true;
            }
            if forbidden.contains(i) && other.stage() != Stage::Stop {
                return false;
            }
            let intergreen = self.program.intergreen(i, j).get();
            if intergreen == 0 || (target.contains(i) && other.stage() == Stage::Go) {
                return true;
            }
            other.stage() != Stage::Go && other.since_go().get().saturating_add(red_yellow) >= intergreen
        })
    }

    /// True when each pedestrian group leaving `phase` for `next` has shown its whole walk.
    fn walks_done(&self, phase: PhaseId, next: PhaseId) -> bool {
        let (Some(from), Some(to)) = (self.program.phase(phase), self.program.phase(next)) else {
            return false;
        };
        minus(from.groups, to.groups).iter().all(|g| {
            match (self.signals.get(g.index()), self.program.groups().get(g.index())) {
                (Some(signal), Some(times)) => !times.pedestrian || signal.run() >= times.walk,
                _ => true,
            }
        })
    }
}

fn group(i: usize) -> GroupId {
    GroupId(u8::try_from(i).unwrap_or(u8::MAX))
}
