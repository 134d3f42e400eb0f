//! sotl-2012: Gershenson and Rosenblueth's six rules ("Modeling self-organizing traffic lights
//! with elementary cellular automata", arXiv 0907.1925; "Self-organizing traffic lights at
//! multiple-street intersections", Complexity 17(4), 2012).
//!
//! Each rule overrides those before it:
//! 1. every tick, `κ` of each waiting phase adds the vehicles approaching it within `d`; the
//!    green ends when some `κ` exceeds `n` (here `κ ≥ θ`, `θ = n + 1`), for the largest `κ`;
//! 2. a green lasts at least `u` (`φ_min`);
//! 3. it does not end while `0 < k ≤ m` vehicles are within `r` of its stop line (`ω`, `μ`);
//! 4. it ends when nothing approaches it within `d` and something approaches a red;
//! 5. it ends when a vehicle stands within `e` beyond the intersection on its exit
//!    (spillback), for a phase whose exit is free;
//! 6. when every direction's exit is blocked, every group goes red; the first direction whose
//!    exit clears gets the green (the one green before, when several clear at once).
//!
//! Rules 1 and 4 only switch to a phase whose exit is free: rule 5 would end that green on its
//! next tick (the paper's two directions never meet the case; this reading keeps the green
//! where it can be used). Rule 5 prefers a phase with a call, and rule 6's release a phase
//! with a call, then any whose exit is free.
//!
//! Over all six, bounded service: a phase with a call that waited [`crate::Params::max_red`]
//! (600 ticks in [`crate::Params::SOTL_2012`]) is served next, even into a blocked exit, and its
//! green then lasts `u` whatever rules 4–6 say (so it is not switched straight back).
//! `κ` counts while a green rests and during the all-red hold; the served phase's `κ` restarts.

use crate::methods::readings::{Choice, MethodReadings};
use crate::params::Params;
use crate::time::Ticks;

/// `κ` of every phase and the state of a green served for bounded service.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Sotl2012<const P: usize> {
    kappa: [u32; P],
    /// The resting green was served for bounded service: it lasts `u` over rules 4–6.
    forced: bool,
    /// The last [`Choice::Serve`] was for bounded service.
    overdue: bool,
}

impl<const P: usize> Sotl2012<P> {
    /// Every `κ` at 0.
    #[must_use]
    pub const fn new() -> Sotl2012<P> {
        Sotl2012 { kappa: [0; P], forced: false, overdue: false }
    }

    /// `κ` of phase `k` in vehicle·ticks (0 beyond `P`).
    #[must_use]
    pub fn kappa(&self, k: usize) -> u32 {
        self.kappa.get(k).copied().unwrap_or(0)
    }

    /// Every `κ` back to 0 (start-up, reset).
    pub fn reset(&mut self) {
        *self = Sotl2012::new();
    }

    /// The change to phase `k` that [`Sotl2012::decide`] asked for was taken: its `κ`
    /// restarts (a controller whose timing refused the change asks again on the next tick).
    pub fn served(&mut self, k: usize) {
        if let Some(kappa) = self.kappa.get_mut(k) {
            *kappa = 0;
        }
        self.forced = self.overdue;
    }

    fn count(&mut self, r: &MethodReadings<P>, skip: Option<usize>) {
        for (k, (kappa, reading)) in self.kappa.iter_mut().zip(&r.phases).enumerate().take(r.count) {
            if Some(k) != skip {
                *kappa = kappa.saturating_add(reading.approaching);
            }
        }
    }

    /// One tick of the green `r.green`, `φ` ticks old: counts `κ`, and says whether the green
    /// ends and what follows. `may_decide` is false on the tick a green began.
    pub fn decide(&mut self, params: &Params, r: &MethodReadings<P>, phi: Ticks, may_decide: bool) -> Choice {
        self.count(r, Some(r.green));
        if !may_decide {
            return Choice::Hold;
        }
        self.overdue = false;
        if let Some(k) = r.overdue(params.max_red) {
            self.overdue = true;
            return Choice::Serve(k);
        }
        let young = phi < params.phi_min;
        if self.forced && young {
            return Choice::Hold;
        }
        self.forced = false;
        let green = r.get(r.green);
        let blocked = |k: usize| r.get(k).exit_stopped > 0;
        // Rule 6: every direction's exit is blocked.
        if blocked(r.green) && r.count > 1 && r.others().all(|(k, _)| blocked(k)) {
            return Choice::AllRed;
        }
        // Rule 5: spillback beyond the green; serve a phase whose exit is free.
        if blocked(r.green)
            && let Some(k) =
                self.largest(r, |k| !blocked(k) && r.get(k).call).or_else(|| self.largest(r, |k| !blocked(k)))
        {
            return Choice::Serve(k);
        }
        // Rule 4: nothing approaches the green, something approaches a red.
        if green.approaching == 0
            && let Some(k) = self.largest(r, |k| r.get(k).approaching > 0 && !blocked(k))
        {
            return Choice::Serve(k);
        }
        // Rule 3: do not cut a short platoon.
        if green.near > 0 && green.near <= u32::from(params.mu) {
            return Choice::Hold;
        }
        // Rule 2: the minimum green `u`.
        if young {
            return Choice::Hold;
        }
        // Rule 1: `κ` reached the threshold.
        match self.largest(r, |k| self.kappa(k) >= params.theta && !blocked(k)) {
            Some(k) => Choice::Serve(k),
            None => Choice::Hold,
        }
    }

    /// One tick of an all-red hold (rule 6): counts `κ`, and names the phase released to green,
    /// if any: an overdue phase (bounded service), else among the phases whose exit is free
    /// those with a call (if none has one, all of them): the one green before, else the first
    /// after it in list order. The released phase counts as
    /// served (its green begins on this tick, whatever a timing would refuse a change for).
    pub fn release(&mut self, params: &Params, r: &MethodReadings<P>) -> Option<usize> {
        self.count(r, None);
        let overdue = r.overdue_in_hold(params.max_red);
        self.overdue = overdue.is_some();
        let free = |k: usize| r.get(k).exit_stopped == 0;
        let any_called = (0..r.count).any(|k| free(k) && r.get(k).call);
        let candidate = |k: usize| free(k) && (r.get(k).call || !any_called);
        let k = match overdue {
            Some(k) => k,
            None if candidate(r.green) => r.green,
            None => r.others().find(|(k, _)| candidate(*k)).map(|(k, _)| k)?,
        };
        self.served(k);
        Some(k)
    }

    /// Among the waiting phases that pass `ok`, the one with the largest `κ` (ties to the
    /// first after the green in list order).
    fn largest(&self, r: &MethodReadings<P>, ok: impl Fn(usize) -> bool) -> Option<usize> {
        let mut best: Option<(usize, u32)> = None;
        for (k, _) in r.others() {
            if ok(k) && best.is_none_or(|(_, kappa)| self.kappa(k) > kappa) {
                best = Some((k, self.kappa(k)));
            }
        }
        best.map(|(k, _)| k)
    }
}

impl<const P: usize> Default for Sotl2012<P> {
    fn default() -> Sotl2012<P> {
        Sotl2012::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::methods::readings::PhaseReading;

    fn two(green: PhaseReading, red: PhaseReading) -> MethodReadings<2> {
        let mut r = MethodReadings::empty(2, 0);
        r.phases = [green, red];
        r
    }

    fn cars(approaching: u32, near: u32, exit_stopped: u32) -> PhaseReading {
        PhaseReading { approaching, near, exit_stopped, call: approaching > 0, ..PhaseReading::default() }
    }

    #[test]
    fn each_rule_overrides_the_ones_before_it() {
        let p = Params::SOTL_2012;
        let young = Ticks(3);
        let old = Ticks(50);
        // Rule 1 alone: κ grows by 5 a tick and passes θ = 41 on the ninth tick.
        let mut s = Sotl2012::<2>::new();
        let r = two(cars(3, 0, 0), cars(5, 0, 0));
        let first = (0..20).position(|_| s.decide(&p, &r, old, true) != Choice::Hold);
        assert_eq!(first, Some(8));
        // Rule 2 holds rule 1 while φ < u.
        let mut s = Sotl2012::<2>::new();
        assert!((0..20).all(|_| s.decide(&p, &r, young, true) == Choice::Hold));
        // Rule 3 holds rule 1 (two cars near the green, m = 2), not three.
        let mut s = Sotl2012::<2>::new();
        assert!((0..20).all(|_| s.decide(&p, &two(cars(3, 2, 0), cars(5, 0, 0)), old, true) == Choice::Hold));
        let mut s = Sotl2012::<2>::new();
        assert!((0..20).any(|_| s.decide(&p, &two(cars(3, 3, 0), cars(5, 0, 0)), old, true) != Choice::Hold));
        // Rule 4 overrides rule 2: an empty green with a car at the red ends at once.
        let mut s = Sotl2012::<2>::new();
        assert_eq!(s.decide(&p, &two(cars(0, 0, 0), cars(1, 0, 0)), young, true), Choice::Serve(1));
        // Rule 5 overrides rule 3: spillback beyond the green ends it, platoon or not.
        let mut s = Sotl2012::<2>::new();
        assert_eq!(s.decide(&p, &two(cars(3, 1, 1), cars(1, 0, 0)), young, true), Choice::Serve(1));
        // Rule 6 overrides rule 5: both exits blocked, all red.
        let mut s = Sotl2012::<2>::new();
        assert_eq!(s.decide(&p, &two(cars(3, 1, 1), cars(1, 0, 2)), young, true), Choice::AllRed);
        // Nothing decides on the tick a green began.
        let mut s = Sotl2012::<2>::new();
        assert_eq!(s.decide(&p, &two(cars(0, 0, 1), cars(1, 0, 2)), old, false), Choice::Hold);
    }

    #[test]
    fn the_all_red_hold_restores_the_direction_that_clears_first() {
        let p = Params::SOTL_2012;
        let mut s = Sotl2012::<2>::new();
        assert_eq!(s.release(&p, &two(cars(3, 0, 1), cars(1, 0, 1))), None);
        assert_eq!(s.release(&p, &two(cars(3, 0, 1), cars(1, 0, 0))), Some(1));
        assert_eq!(s.release(&p, &two(cars(3, 0, 0), cars(1, 0, 0))), Some(0));
    }

    #[test]
    fn an_overdue_phase_is_served_over_every_rule_and_keeps_its_green_for_u() {
        let p = Params::SOTL_2012;
        let mut s = Sotl2012::<2>::new();
        let mut waiting = cars(1, 0, 5);
        waiting.waited = 600;
        assert_eq!(s.decide(&p, &two(cars(3, 2, 0), waiting), Ticks(1), true), Choice::Serve(1));
        s.served(1);
        // Served, it now sees a blocked exit (rule 5) and a blocked exit on the other (rule 6),
        // but holds its green for u = 10 ticks.
        let mut r = two(cars(3, 0, 1), cars(1, 0, 5));
        r.green = 1;
        assert_eq!(s.decide(&p, &r, Ticks(9), true), Choice::Hold);
        assert_eq!(s.decide(&p, &r, Ticks(10), true), Choice::AllRed);
        let mut s = Sotl2012::<2>::new();
        assert_eq!(s.release(&p, &two(cars(3, 0, 1), waiting)), Some(1));
        // The phase green before the hold waits too: past the maximum red it is released.
        let mut r = two(cars(0, 0, 1), waiting);
        r.green = 1;
        assert_eq!(s.release(&p, &r), Some(1));
    }
}
