//! The sotl family: sotl-request, sotl-phase and sotl-platoon.
//!
//! Every tick the green rests, `κ` adds the vehicles approaching the red light (moving or
//! stopped). The green ends when `κ ≥ θ` and the variant's extra conditions hold; `κ` then
//! restarts from 0.
//! - **sotl-request**: nothing more; no clock, no minimum.
//! - **sotl-phase**: not while `φ < φ_min`.
//! - **sotl-platoon**: sotl-phase, and not while `0 < n_ω ≤ μ` on the green approach (do not cut
//!   a short platoon; a platoon of more than `μ` may be cut).

use crate::demand::Demand;
use crate::group::Group;
use crate::params::Params;
use crate::time::Ticks;

/// Which sotl rule set runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum SotlVariant {
    /// `κ ≥ θ`.
    Request,
    /// `κ ≥ θ` and `φ ≥ φ_min`.
    Phase,
    /// `κ ≥ θ`, `φ ≥ φ_min`, and not `0 < n_ω ≤ μ`.
    Platoon,
}

/// The sotl counter `κ` and its rule.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Sotl {
    variant: SotlVariant,
    kappa: u32,
}

impl Sotl {
    /// A fresh rule with `κ = 0`.
    #[must_use]
    pub const fn new(variant: SotlVariant) -> Sotl {
        Sotl { variant, kappa: 0 }
    }

    /// The counter `κ` in vehicle·ticks.
    #[must_use]
    pub const fn kappa(&self) -> u32 {
        self.kappa
    }

    /// Restarts `κ` from 0.
    pub const fn reset(&mut self) {
        self.kappa = 0;
    }

    /// One tick of a resting green of `green`, `φ` ticks old: counts, and returns `true` when
    /// the green must end now. `may_decide` is false on the tick a green began.
    pub fn tick(
        &mut self,
        params: &Params,
        green: Group,
        phi: Ticks,
        demand: &Demand,
        may_decide: bool,
    ) -> bool {
        let red = demand.get(green.other());
        self.kappa = self.kappa.saturating_add(u32::from(red.approaching));
        if !may_decide || self.kappa < params.theta {
            return false;
        }
        let allowed = match self.variant {
            SotlVariant::Request => true,
            SotlVariant::Phase => phi >= params.phi_min,
            SotlVariant::Platoon => {
                phi >= params.phi_min && !holds_platoon(demand.get(green).near, params.mu)
            }
        };
        if allowed {
            self.kappa = 0;
        }
        allowed
    }
}

/// The platoon rule: hold the green while `0 < n_ω ≤ μ`.
#[must_use]
pub const fn holds_platoon(n_omega: u16, mu: u16) -> bool {
    n_omega > 0 && n_omega <= mu
}
