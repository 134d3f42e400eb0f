//! [`PhaseController`]: one site run by any of the seven methods, phase by phase.
//!
//! Each [`PhaseController::step`] is one control tick, as in [`crate::Controller`]: the
//! [`PhaseTiming`] moves on, then the method decides whether the resting green ends and names
//! the next phase; only the timing changes lamps. A phase that began resting on this tick is not
//! decided again until the next one.
//!
//! | method | when a green ends | next phase |
//! |---|---|---|
//! | marching, optim, no-corr | the [`PhaseCycle`]'s clock | the next in list order, never skipped |
//! | sotl-request, sotl-phase, sotl-platoon | some waiting phase's `κ ≥ θ` (see [`PhaseSotl`]) | the site's [`PhaseOrder`] (pressure `κ`) |
//! | cut-off | after [`Params::cutoff_min_green`], a waiting phase's queue reaches `λ` | the site's [`PhaseOrder`] (pressure: the queue) |
//! | sotl-2012 | its six rules ([`crate::methods::sotl_2012`]) | the largest `κ` among those the rule allows |
//! | max-pressure | every `Δ` after its minimum green, a larger pressure waits ([`crate::methods::max_pressure`]) | the largest pressure |
//! | actuated | gap-out or max-out with a conflicting call ([`crate::methods::actuated`]) | the next in list order with a call |
//!
//! The demand methods also end a green that reached its phase's maximum green (or
//! [`Params::max_green`] for a phase without one) once another phase has demand, and a green
//! while a phase with demand has not rested green for [`Params::max_red`] (bounded service:
//! that phase is served next). sotl-2012's rule 6 holds every group stopped: once the green's
//! minimum green and walks are over, the lamps clear as on a reset ([`PhaseTiming::clear`],
//! every clearance and intergreen held) and stay stopped until the rule releases a phase, which
//! is then brought in as at the end of any change.

use rand_core::Rng;

// Parts of the controller's own impl, each in its file (they read its private state).
#[path = "compared_readings.rs"]
mod compared_readings;
#[path = "logged_step.rs"]
mod logged_step;

use crate::event_log::Termination;
use crate::method::Method;
use crate::methods::actuated::Actuated;
use crate::methods::max_pressure;
use crate::methods::optim::{self, Site};
use crate::methods::readings::{Choice, MethodReadings, RedClock};
use crate::methods::sotl::SotlVariant;
use crate::methods::sotl_2012::Sotl2012;
use crate::params::{Params, ParamsError};
use crate::phase_control::next_phase::next_phase;
use crate::phase_control::phase_cycle::{CycleError, PhaseCycle};
use crate::phase_control::phase_sotl::PhaseSotl;
use crate::phase_control::phase_timing::{PhaseLamps, PhaseState, PhaseTiming};
use crate::phase_control::program::{PhaseProgram, minus};
use crate::phase_control::site_demand::SiteDemand;
use crate::phase_control::waiting_demand::{WaitingDemand, phase};
use crate::site::{GroupSet, Indication, Intersection, PhaseId, PhaseOrder, SiteError};
use crate::time::{Instant, Ticks};

/// Why a phase controller could not be built.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum PhaseControllerError {
    /// The site does not validate.
    Site(SiteError),
    /// The parameters fail [`Params::validate`].
    Params(ParamsError),
    /// The fixed-time cycle does not fit the site.
    Cycle(CycleError),
}

impl core::fmt::Display for PhaseControllerError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            PhaseControllerError::Site(e) => write!(f, "site: {e}"),
            PhaseControllerError::Params(e) => write!(f, "parameters: {e}"),
            PhaseControllerError::Cycle(e) => write!(f, "fixed-time cycle: {e}"),
        }
    }
}

impl core::error::Error for PhaseControllerError {}

impl From<SiteError> for PhaseControllerError {
    fn from(e: SiteError) -> PhaseControllerError {
        PhaseControllerError::Site(e)
    }
}

impl From<ParamsError> for PhaseControllerError {
    fn from(e: ParamsError) -> PhaseControllerError {
        PhaseControllerError::Params(e)
    }
}

impl From<CycleError> for PhaseControllerError {
    fn from(e: CycleError) -> PhaseControllerError {
        PhaseControllerError::Cycle(e)
    }
}

/// The rule that decides when a green ends.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
enum PhaseRule<const P: usize> {
    FixedTime(PhaseCycle<P>),
    Sotl(PhaseSotl<P>),
    CutOff,
    Sotl2012(Sotl2012<P>),
    MaxPressure,
    Actuated(Actuated),
}

/// One site's controller running one [`Method`] over its phases: up to `G` groups and `P`
/// phases.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PhaseController<const G: usize = 32, const P: usize = 16> {
    method: Method,
    params: Params,
    rule: PhaseRule<P>,
    timing: PhaseTiming<G, P>,
    /// Pedestrian groups with a call whose walk has not begun.
    calls: GroupSet,
    /// True until the first step after construction or after taking over: that tick counts as
    /// a change.
    fresh: bool,
    /// A reset was ordered while lamps were lit: the clearance runs before the rule takes over.
    clearing: bool,
    /// Why the green ended on the last step (`None` when none did): the event log's reason.
    ended: Option<Termination>,
    /// `κ ≥ θ` was reached during this green but the platoon rule held it.
    held: bool,
    /// sotl-2012's rule 6 holds every group stopped; `last_green` rested green before.
    holding: bool,
    last_green: PhaseId,
    /// Ticks since each phase last rested green (bounded service).
    red_clock: RedClock<P>,
    /// The compared methods' readings, rewritten in place on each tick they decide.
    readings: MethodReadings<P>,
    /// What `readings` was last filled from.
    read_from: compared_readings::ReadFrom<G>,
}

impl<const G: usize, const P: usize> PhaseController<G, P> {
    /// A controller for `site` at grid position `position`, whose first step is at `start`.
    ///
    /// Fixed-time methods run a [`PhaseCycle`] of [`PhaseCycle::paper_splits`] (`p` per phase)
    /// with offset 0 (marching), the optim offset of `position`, or a random offset in
    /// `[0, cycle)` drawn from `rng` (no-corr; the only draw), joined where it stands at `start`.
    /// The demand methods start with phase 0 green.
    ///
    /// # Errors
    /// [`PhaseControllerError`] when the site, the parameters or the cycle are refused.
    pub fn new<const L: usize>(
        method: Method,
        params: Params,
        site: &Intersection<G, P, L>,
        position: Site,
        start: Instant,
        rng: &mut impl Rng,
    ) -> Result<PhaseController<G, P>, PhaseControllerError> {
        let mut controller = PhaseController::EMPTY;
        controller.init(method, params, site, position, start, rng)?;
        Ok(controller)
    }

    /// No program, no rule: storage for [`init`](Self::init) (a board's static), never stepped
    /// before it.
    pub const EMPTY: PhaseController<G, P> = PhaseController {
        method: Method::CutOff,
        params: Params::PAPER,
        rule: PhaseRule::CutOff,
        timing: PhaseTiming::EMPTY,
        calls: GroupSet::EMPTY,
        fresh: true,
        clearing: false,
        ended: None,
        held: false,
        holding: false,
        last_green: PhaseId(0),
        red_clock: RedClock::new(),
        readings: MethodReadings::empty(0, 0),
        read_from: compared_readings::ReadFrom::NOTHING,
    };

    /// [`new`](Self::new) written in place: the program and timing are built in `self` (no
    /// controller crosses the stack or a `Result`).
    ///
    /// # Errors
    /// As [`new`](Self::new); the parameters are checked before anything is written. On an
    /// error `self` is left partly built: build it again before stepping it.
    pub fn init<const L: usize>(
        &mut self,
        method: Method,
        params: Params,
        site: &Intersection<G, P, L>,
        position: Site,
        start: Instant,
        rng: &mut impl Rng,
    ) -> Result<(), PhaseControllerError> {
        self.init_with(method, params, site, start, |program, params| {
            let splits = PhaseCycle::paper_splits(program, params);
            let cycle = |offset: Ticks| PhaseCycle::new(program, &splits, offset, Instant::ZERO);
            Ok(match method {
                Method::Marching => PhaseRule::FixedTime(cycle(Ticks::ZERO)?),
                Method::Optim => PhaseRule::FixedTime(cycle(optim::offset(position))?),
                Method::NoCorr => {
                    let length = u64::from(cycle(Ticks::ZERO)?.cycle().get());
                    // Lemire's multiply-shift, as the two-group no-corr draws its offset.
                    let offset = (u64::from(rng.next_u32()) * length) >> 32;
                    PhaseRule::FixedTime(cycle(Ticks(u32::try_from(offset).unwrap_or(0)))?)
                }
                Method::SotlRequest => PhaseRule::Sotl(PhaseSotl::new(SotlVariant::Request)),
                Method::SotlPhase => PhaseRule::Sotl(PhaseSotl::new(SotlVariant::Phase)),
                Method::SotlPlatoon => PhaseRule::Sotl(PhaseSotl::new(SotlVariant::Platoon)),
                Method::CutOff => PhaseRule::CutOff,
                Method::Sotl2012 => PhaseRule::Sotl2012(Sotl2012::new()),
                Method::MaxPressure => PhaseRule::MaxPressure,
                Method::Actuated => PhaseRule::Actuated(Actuated::new()),
            })
        })
    }

    /// A controller running `cycle` whatever its method is called (a cycle with its own
    /// splits and offset, or the paper's "faulty" intersections).
    ///
    /// # Errors
    /// [`PhaseControllerError`] when the site or the parameters are refused.
    pub fn fixed_time<const L: usize>(
        method: Method,
        params: Params,
        site: &Intersection<G, P, L>,
        cycle: PhaseCycle<P>,
        start: Instant,
    ) -> Result<PhaseController<G, P>, PhaseControllerError> {
        let mut controller = PhaseController::EMPTY;
        controller.init_with(method, params, site, start, |_, _| Ok(PhaseRule::FixedTime(cycle)))?;
        Ok(controller)
    }

    /// The controller of `site` whose rule `rule` makes from its program and the validated
    /// parameters, taken over at `start`, written in place.
    fn init_with<const L: usize>(
        &mut self,
        method: Method,
        params: Params,
        site: &Intersection<G, P, L>,
        start: Instant,
        rule: impl FnOnce(&PhaseProgram<G, P>, &Params) -> Result<PhaseRule<P>, PhaseControllerError>,
    ) -> Result<(), PhaseControllerError> {
        let params = params.validate()?;
        self.timing.init_all_stop(site, PhaseId(0), Ticks(1))?;
        self.rule = rule(self.timing.program(), &params)?;
        self.method = method;
        self.params = params;
        self.calls = GroupSet::EMPTY;
        self.fresh = true;
        self.clearing = false;
        self.ended = None;
        self.held = false;
        self.holding = false;
        self.last_green = PhaseId(0);
        self.red_clock = RedClock::new();
        self.readings = MethodReadings::empty(0, 0);
        self.read_from = compared_readings::ReadFrom::NOTHING;
        self.take_over(start);
        Ok(())
    }

    /// The timing the controller takes over with at `now`, the lamps having been dark or red:
    /// the demand methods rest phase 0 green (its red-yellow groups through their red-yellow); a fixed-time cycle its phase's green when `now`
    /// falls inside it, else every group stopped until the next phase's split begins (never
    /// inside a change it did not time). The next step must be at `now`.
    fn take_over(&mut self, now: Instant) {
        self.held = false;
        match &self.rule {
            PhaseRule::FixedTime(cycle) => {
                let position = cycle.position(now);
                let next = self.timing.program().following(position.serving);
                // Join a green only with its shortest green still ahead: a green shown for less
                // than its phase's minimum green is a short green, whoever started it.
                let left = cycle.green_of(position.serving).get().saturating_sub(position.into.get());
                if position.into < cycle.green_of(position.serving)
                    && left >= self.timing.program().shortest_green(position.serving, next).get()
                {
                    self.timing.jump_from_red(position.serving, position.into);
                } else {
                    let left = cycle.split_of(position.serving).get().saturating_sub(position.into.get());
                    self.timing.jump_to_all_stop(next, Ticks(left.max(1)));
                }
            }
            PhaseRule::Sotl(_)
            | PhaseRule::CutOff
            | PhaseRule::Sotl2012(_)
            | PhaseRule::MaxPressure
            | PhaseRule::Actuated(_) => self.timing.jump_from_red(PhaseId(0), Ticks::ZERO),
        }
        self.fresh = true;
        self.clearing = false;
        self.holding = false;
        self.red_clock = RedClock::new();
    }

    /// The paper's reset experiment at `now`, safe on a running cabinet, as the two-group
    /// [`crate::Controller::reset`]: the rule restarts as at power-on (demand methods every
    /// `κ = 0` and no call, fixed-time cycles restart at `now` with their own offset), but the
    /// lamps first finish their clearance ([`PhaseTiming::clear`]). Every group at its go begins
    /// its own clearance (yellow, flashing don't-walk) on the step of `now`, a change under way
    /// runs out, then every group is stopped until each has been out of its go for its longest
    /// intergreen, at least one tick past its clearance (on the paper site: the configured
    /// all-red, at least one tick). On that step the controller takes over as after start-up
    /// ([`rejoin`](Self::rejoin)): demand methods with phase 0 green, fixed-time cycles where
    /// their restarted cycle stands. A reset during that clearance restarts the rule again and
    /// never restarts the clearance. A reset before the first step (nothing shown yet) restarts
    /// at once.
    pub fn reset(&mut self, now: Instant) {
        match &mut self.rule {
            PhaseRule::FixedTime(cycle) => *cycle = cycle.restarted(now),
            PhaseRule::Sotl(sotl) => sotl.reset(),
            PhaseRule::Sotl2012(rule) => rule.reset(),
            PhaseRule::Actuated(rule) => rule.reset(),
            PhaseRule::CutOff | PhaseRule::MaxPressure => {}
        }
        self.calls = GroupSet::EMPTY;
        if self.fresh {
            self.take_over(now);
        } else {
            self.clearing = true;
        }
    }

    /// True while a reset's clearance runs (the rule has not taken over yet).
    #[must_use]
    pub const fn is_clearing(&self) -> bool {
        self.clearing
    }

    /// Takes over at `now` after the lamps were dark or red (start-up, a fail-safe reset): the
    /// next step must be at `now`. Demand methods start with phase 0 green and every `κ = 0`;
    /// fixed-time cycles keep their epoch and join where they stand. Pending calls are kept; a
    /// reset's clearance under way is abandoned (the lamps must be dark or red).
    pub fn rejoin(&mut self, now: Instant) {
        match &mut self.rule {
            PhaseRule::Sotl(sotl) => sotl.reset(),
            PhaseRule::Sotl2012(rule) => rule.reset(),
            PhaseRule::Actuated(rule) => rule.reset(),
            PhaseRule::FixedTime(_) | PhaseRule::CutOff | PhaseRule::MaxPressure => {}
        }
        self.take_over(now);
    }

    /// One control tick at `now` with this tick's detector `demand`; returns the lamps to show.
    pub fn step(&mut self, now: Instant, demand: &SiteDemand<G>) -> PhaseLamps<G> {
        let mut lamps = PhaseLamps::NONE;
        self.step_into(now, demand, &mut lamps);
        lamps
    }

    /// [`step`](Self::step) with the lamps written into `lamps` in place (a board's lamp
    /// queue slot), not returned. Out of line: inlined into a node's tick it costs more
    /// instructions per tick.
    #[inline(never)]
    pub fn step_into(&mut self, now: Instant, demand: &SiteDemand<G>, lamps: &mut PhaseLamps<G>) {
        self.ended = None;
        if self.clearing {
            if self.timing.resting().is_some() {
                self.ended = Some(Termination::Reset);
            }
            if !self.timing.clear() {
                self.serve_calls(demand.calls);
                return self.timing.lamps_into(lamps);
            }
            self.rejoin(now);
        }
        let began = if self.fresh {
            self.fresh = false;
            true
        } else if self.holding {
            match self.release(demand) {
                Some(rests) => rests,
                None => {
                    self.serve_calls(demand.calls);
                    self.red_clock.tick(None);
                    return self.timing.lamps_into(lamps);
                }
            }
        } else {
            self.timing.advance()
        };
        self.serve_calls(demand.calls);
        let resting = self.timing.resting();
        self.red_clock.tick(resting.map(|(k, _)| k.index()));
        if let Some((green, phi)) = resting {
            self.last_green = green;
            let next = self.decide(now, green, phi, demand, !began);
            if self.holding {
                self.timing.clear();
                self.ended = Some(Termination::MethodRule);
                return self.timing.lamps_into(lamps);
            }
            if let Some((next, reason)) = next
                && self.timing.change_to(next)
            {
                self.ended = Some(reason);
                self.held = false;
                match &mut self.rule {
                    PhaseRule::Sotl(sotl) => sotl.served(next),
                    PhaseRule::Sotl2012(rule) => rule.served(next.index()),
                    _ => {}
                }
            }
        }
        self.timing.lamps_into(lamps);
    }

    /// One tick of sotl-2012's all-red hold: the clearance runs, then every group stays
    /// stopped until the rule releases a phase, which is brought in from this tick (red-yellow
    /// first where a group has one). `None` while the hold goes on; then whether the released
    /// phase rests green on this tick.
    fn release(&mut self, demand: &SiteDemand<G>) -> Option<bool> {
        if !self.timing.clear() {
            return None;
        }
        self.fill_readings(demand, self.last_green);
        let PhaseRule::Sotl2012(rule) = &mut self.rule else {
            self.holding = false;
            return None;
        };
        let k = rule.release(&self.params, &self.readings)?;
        self.holding = false;
        Some(self.timing.bring_in_after_clear(phase(k)))
    }

    /// Latches this tick's presses and clears the calls of groups that walk now (only a
    /// pedestrian group has a call or a walk: the calls alone are looked at).
    fn serve_calls(&mut self, pressed: GroupSet) {
        let pedestrians = self.timing.program().pedestrians();
        let calls = GroupSet::from_bits(self.calls.bits() | (pressed.bits() & pedestrians.bits()));
        let signals = self.timing.signals();
        let walking = calls
            .iter()
            .filter(|g| signals.get(g.index()).is_some_and(|s| s.shown() == Indication::Walk))
            .fold(GroupSet::EMPTY, |set, g| set.with(g).unwrap_or(set));
        self.calls = minus(calls, walking);
    }

    /// The next phase, and why, when the green of `green`, `φ` ticks old, must end now.
    fn decide(
        &mut self,
        now: Instant,
        green: PhaseId,
        phi: Ticks,
        demand: &SiteDemand<G>,
        may_decide: bool,
    ) -> Option<(PhaseId, Termination)> {
        let program = self.timing.program();
        let count = program.phase_count();
        let waiting = WaitingDemand::new(program, demand, self.calls, green);
        let max_green = program.phase(green).and_then(|p| p.max_green).or(self.params.max_green);
        // Bounded service: the phase with demand that waited longest past the maximum red.
        let overdue = self.params.max_red.and_then(|max| {
            (1..count)
                .rev()
                .map(|step| phase((green.index() + step) % count))
                .filter(|&k| self.red_clock.waited(k.index()) >= max.get() && waiting.has_demand(k))
                .max_by_key(|k| self.red_clock.waited(k.index()))
        });
        let capped = may_decide
            && ((max_green.is_some_and(|max| phi >= max) && waiting.any_waiting(green)) || overdue.is_some());
        let order = program.order();
        match &mut self.rule {
            // The clock alone decides; the plan serves the phases in list order.
            PhaseRule::FixedTime(cycle) => (may_decide && cycle.green_ends(now, green))
                .then(|| (program.following(green), Termination::Plan)),
            PhaseRule::Sotl(sotl) => {
                let by_rule = sotl.tick(&self.params, green, phi, &waiting, count, may_decide);
                let ends = by_rule || capped;
                let sotl = *sotl;
                if !by_rule
                    && may_decide
                    && phi >= self.params.phi_min
                    && (0..count).map(phase).any(|k| k != green && sotl.kappa(k) >= self.params.theta)
                {
                    // Only the platoon rule holds a green past φ_min once κ ≥ θ.
                    self.held = true;
                }
                let reason = match (by_rule, self.held) {
                    (true, true) => Termination::PlatoonPassed,
                    (true, false) => Termination::Threshold,
                    (false, _) => Termination::MaxGreen,
                };
                if let Some(k) = overdue
                    && may_decide
                {
                    return Some((k, Termination::MaxGreen));
                }
                ends.then(|| {
                    let demand = |k: PhaseId| sotl.kappa(k) > 0 || waiting.has_demand(k);
                    next_phase(order, green, count, demand, |k| sotl.kappa(k))
                })
                .flatten()
                .map(|next| (next, reason))
            }
            PhaseRule::CutOff => {
                let full =
                    (0..count).map(phase).any(|k| k != green && waiting.queue(k) >= self.params.lambda);
                let ends = capped || (may_decide && phi >= self.params.cutoff_min_green && full);
                let reason = if capped { Termination::MaxGreen } else { Termination::CutOff };
                if let Some(k) = overdue
                    && may_decide
                {
                    return Some((k, Termination::MaxGreen));
                }
                ends.then(|| {
                    next_phase(
                        order,
                        green,
                        count,
                        |k| waiting.has_demand(k),
                        |k| u32::from(waiting.queue(k)),
                    )
                })
                .flatten()
                .map(|next| (next, reason))
            }
            PhaseRule::Sotl2012(_) | PhaseRule::MaxPressure | PhaseRule::Actuated(_) => {
                self.fill_readings(demand, green);
                let r = &self.readings;
                let choice = match &mut self.rule {
                    PhaseRule::Sotl2012(rule) => rule.decide(&self.params, r, phi, may_decide),
                    PhaseRule::MaxPressure => max_pressure::decide(&self.params, r, phi, may_decide),
                    PhaseRule::Actuated(rule) => rule.decide(&self.params, r, phi, may_decide),
                    PhaseRule::FixedTime(_) | PhaseRule::Sotl(_) | PhaseRule::CutOff => Choice::Hold,
                };
                // Read again: writing the table took the controller.
                let waiting = WaitingDemand::new(self.timing.program(), demand, self.calls, green);
                let capped_next = || next_phase(order, green, count, |k| waiting.has_demand(k), |_| 0);
                match choice {
                    Choice::Serve(k) => Some((phase(k), Termination::MethodRule)),
                    // The hold clears every group at once: only once the site's minimum green
                    // and walks would let the green end for any phase (asked again each tick).
                    Choice::AllRed => {
                        let timing = &self.timing;
                        self.holding =
                            (0..count).map(phase).filter(|&k| k != green).all(|k| timing.may_change_to(k));
                        None
                    }
                    // A phase's own maximum green (the site's) still ends the green.
                    Choice::Hold if capped => capped_next().map(|next| (next, Termination::MaxGreen)),
                    Choice::Hold => None,
                }
            }
        }
    }

    /// The method this controller runs.
    #[must_use]
    pub const fn method(&self) -> Method {
        self.method
    }

    /// The validated parameters.
    #[must_use]
    pub const fn params(&self) -> &Params {
        &self.params
    }

    /// The signal timing (its state, program and group sequences).
    #[must_use]
    pub const fn timing(&self) -> &PhaseTiming<G, P> {
        &self.timing
    }

    /// The phase timing's state after the last step.
    #[must_use]
    pub const fn state(&self) -> PhaseState {
        self.timing.state()
    }

    /// The lamps shown since the last step.
    #[must_use]
    pub fn lamps(&self) -> PhaseLamps<G> {
        self.timing.lamps()
    }

    /// Pedestrian groups with a call waiting for their walk.
    #[must_use]
    pub const fn calls(&self) -> GroupSet {
        self.calls
    }

    /// Why the green ended on the last step, `None` when no green ended: the reason the
    /// event log keeps beside the standard termination events.
    #[must_use]
    pub const fn last_termination(&self) -> Option<Termination> {
        self.ended
    }

    /// `κ` of phase `k` (0 for methods without one).
    #[must_use]
    pub fn kappa(&self, k: PhaseId) -> u32 {
        match &self.rule {
            PhaseRule::Sotl(sotl) => sotl.kappa(k),
            PhaseRule::Sotl2012(rule) => rule.kappa(k.index()),
            PhaseRule::FixedTime(_) | PhaseRule::CutOff | PhaseRule::MaxPressure | PhaseRule::Actuated(_) => {
                0
            }
        }
    }

    /// True while sotl-2012's rule 6 holds every group stopped.
    #[must_use]
    pub const fn is_holding_all_red(&self) -> bool {
        self.holding
    }

    /// The order policy the demand methods follow (the site's); fixed-time methods always go
    /// round in list order.
    #[must_use]
    pub fn order(&self) -> PhaseOrder {
        self.timing.program().order()
    }
}
