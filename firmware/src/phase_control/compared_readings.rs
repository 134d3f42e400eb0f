//! What the methods users compare against (sotl-2012, max-pressure, actuated) read of a site
//! each tick: one [`MethodReadings`](crate::methods::readings::MethodReadings) row per phase, so each of their rules is written once for
//! the two-group crossing and for any site.
//!
//! The controller keeps one table and rewrites its site's rows in place on each tick they are
//! read (rows past the site's phases are never read): no table is built on the stack, cleared
//! and copied out per tick.

use crate::methods::readings::PhaseReading;
use crate::phase_control::phase_controller::PhaseController;
use crate::phase_control::site_demand::SiteDemand;
use crate::phase_control::waiting_demand::{WaitingDemand, phase};
use crate::site::{GroupSet, PhaseId};

impl<const G: usize, const P: usize> PhaseController<G, P> {
    /// Rewrites the controller's table with every phase's readings for the methods users
    /// compare against, `green` resting (or last rested) green: a waiting phase counts its
    /// groups that are not green now (with the pending calls); exits and pressure count every
    /// group of the phase.
    ///
    /// While the demand, the calls and the green phase are those the table was last filled
    /// from (most ticks: loops change state far less often than every tick), only each row's
    /// red clock is rewritten. A loop front end's demand is known unchanged by its
    /// [revision](SiteDemand::revision) alone, without comparing every group.
    pub(super) fn fill_readings(&mut self, demand: &SiteDemand<G>, green: PhaseId) {
        let from = &self.read_from;
        let same_demand = match (from.demand.revision, demand.revision) {
            (Some(then), Some(now)) => then == now,
            (None, None) => from.demand == *demand,
            _ => false,
        };
        if same_demand && from.green == Some(green) && from.calls == self.calls {
            let count = self.readings.count;
            for (k, cell) in self.readings.phases.iter_mut().enumerate().take(count) {
                cell.waited = self.red_clock.waited(k);
            }
            return;
        }
        if demand.revision.is_some() {
            self.read_from.demand.revision = demand.revision;
        } else {
            self.read_from.demand = *demand;
        }
        (self.read_from.calls, self.read_from.green) = (self.calls, Some(green));
        let (r, timing, calls, red_clock) = (&mut self.readings, &self.timing, self.calls, &self.red_clock);
        let program = timing.program();
        let count = program.phase_count().min(P);
        let waiting = WaitingDemand::new(program, demand, calls, green);
        r.count = count;
        r.green = green.index();
        for (k, cell) in r.phases.iter_mut().enumerate().take(count) {
            let id = phase(k);
            let all = program.phase(id).map_or(GroupSet::EMPTY, |p| p.groups);
            let counted = if id == green { all } else { waiting.waiting_groups(id) };
            // One pass over the phase's groups, summed straight into the row: the waiting ones
            // (`counted`, a subset) feed the approach, near, queue and call readings; every one
            // the exits and the pressure.
            let (mut approaching, mut near, mut stopped, mut exit_stopped, mut pressure, mut call) =
                (0u32, 0u32, 0u32, 0u32, 0i32, false);
            for g in all.iter() {
                let with_call = waiting.group(g);
                let raw = demand.group(g);
                exit_stopped += u32::from(with_call.exit_stopped);
                pressure += i32::from(raw.approaching) - i32::from(raw.downstream);
                if counted.contains(g) {
                    approaching += u32::from(with_call.approaching);
                    near += u32::from(with_call.near);
                    stopped = stopped.max(u32::from(with_call.stopped));
                    call |= with_call.has_call();
                }
            }
            let waited = red_clock.waited(k);
            *cell = PhaseReading { approaching, near, stopped, exit_stopped, pressure, call, waited };
        }
    }
}

/// What a controller's readings table was last filled from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct ReadFrom<const G: usize> {
    /// A numbered demand's revision alone (its counts are not copied), or a demand's counts.
    demand: SiteDemand<G>,
    calls: GroupSet,
    /// `None`: the table was not filled yet.
    green: Option<PhaseId>,
}

impl<const G: usize> ReadFrom<G> {
    /// Nothing read yet. No `Option` around the whole key: with one, building the node in
    /// place took 1.4 KiB more stack (site_selftest's peak on nema-eight-phase).
    pub(super) const NOTHING: ReadFrom<G> =
        ReadFrom { demand: SiteDemand::NONE, calls: GroupSet::EMPTY, green: None };
}
