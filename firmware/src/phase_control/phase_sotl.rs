//! The sotl family over phases: a counter `κ` per waiting phase.
//!
//! Every tick a phase rests green, each other phase's `κ` adds the vehicles approaching its
//! groups that are not green now (the sum over its groups' approach zones, pending push-button
//! calls counted as one vehicle each). The green ends when some waiting phase's `κ ≥ θ` and the
//! variant's conditions hold (sotl-phase: `φ ≥ φ_min`; sotl-platoon: also not `0 < n_ω ≤ μ`,
//! `n_ω` summed over the green phase's approaches). The phase chosen next restarts its `κ` from
//! 0; the others keep theirs. `κ` is not counted during a change, as in the two-group
//! controller, where `κ` counts only while a green rests.

use crate::methods::sotl::{SotlVariant, holds_platoon};
use crate::params::Params;
use crate::phase_control::waiting_demand::{WaitingDemand, phase};
use crate::site::PhaseId;
use crate::time::Ticks;

/// `κ` of every phase and the variant's rule.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct PhaseSotl<const P: usize = 16> {
    variant: SotlVariant,
    kappa: [u32; P],
}

impl<const P: usize> PhaseSotl<P> {
    /// Every `κ` at 0.
    #[must_use]
    pub const fn new(variant: SotlVariant) -> PhaseSotl<P> {
        PhaseSotl { variant, kappa: [0; P] }
    }

    /// `κ` of phase `k` in vehicle·ticks (0 beyond `P`).
    #[must_use]
    pub fn kappa(&self, k: PhaseId) -> u32 {
        self.kappa.get(k.index()).copied().unwrap_or(0)
    }

    /// Every `κ` back to 0.
    pub fn reset(&mut self) {
        self.kappa = [0; P];
    }

    /// Phase `k` is served next: its `κ` restarts from 0.
    pub fn served(&mut self, k: PhaseId) {
        if let Some(kappa) = self.kappa.get_mut(k.index()) {
            *kappa = 0;
        }
    }

    /// One tick of `green` resting `φ` ticks: counts, and returns `true` when the green must
    /// end now. `may_decide` is false on the tick a green began.
    pub fn tick<const G: usize>(
        &mut self,
        params: &Params,
        green: PhaseId,
        phi: Ticks,
        demand: &WaitingDemand<'_, G, P>,
        count: usize,
        may_decide: bool,
    ) -> bool {
        let mut reached = false;
        for (k, kappa) in self.kappa.iter_mut().enumerate().take(count) {
            if phase(k) != green {
                *kappa = kappa.saturating_add(demand.approaching(phase(k)));
                reached |= *kappa >= params.theta;
            }
        }
        if !may_decide || !reached {
            return false;
        }
        match self.variant {
            SotlVariant::Request => true,
            SotlVariant::Phase => phi >= params.phi_min,
            SotlVariant::Platoon => {
                let near = u16::try_from(demand.near_green()).unwrap_or(u16::MAX);
                phi >= params.phi_min && !holds_platoon(near, params.mu)
            }
        }
    }
}
