//! [`SiteCore`]: one site's control step, whoever calls it: the detector sample of a tick
//! through the site's loop front end ([`SiteLoops`]) into the [`SiteSupervisor`] (phase
//! controller, start-up, site monitor), the lamps out. The site node calls it on its lock-step
//! ticks; the simulator's direct path calls it itself, so a run over the bus and a direct run
//! step the same code on the same samples.

use sotl_firmware::Instant;
use sotl_firmware::detector::SiteLoops;
use sotl_firmware::phase_control::{PhaseLamps, SiteDemand};
use sotl_firmware::safety::{MonitorProgram, SiteSupervisor, SiteSupervisorError};
use sotl_firmware::site::Intersection;
use sotl_protocol::frames::{site_detectors, site_lamp_state};

use super::{SiteNodeConfig, SiteNodeError};
use crate::rng::SplitMix64;

/// A site's supervisor and its loop front end.
#[derive(Clone, Debug)]
pub struct SiteCore<const G: usize = 32, const P: usize = 16, const L: usize = 64> {
    supervisor: SiteSupervisor<G, P>,
    loops: SiteLoops<G, L>,
    /// The demand of the last sample, written in place each tick.
    demand: SiteDemand<G>,
}

impl<const G: usize, const P: usize, const L: usize> SiteCore<G, P, L> {
    /// The core of `site` with the monitor programmed by `card` (checked against the
    /// controller's site: a mismatch refuses to start). The no-corr offset is drawn from
    /// `config.seed`.
    ///
    /// # Errors
    /// [`SiteNodeError`] when the site does not fit the protocol's pages, the controller
    /// refuses the site or the parameters, or the card does not match.
    pub fn new<const SL: usize>(
        config: &SiteNodeConfig,
        site: &Intersection<G, P, SL>,
        card: MonitorProgram<G>,
    ) -> Result<SiteCore<G, P, L>, SiteNodeError> {
        let mut core = SiteCore::unarmed(site, config);
        core.arm(config, site, &card)?;
        Ok(core)
    }

    /// The core of `site`'s loop front end and [`SiteSupervisor::EMPTY`], to be
    /// [`arm`](Self::arm)ed before it is stepped (inlined: the site node builds it in its own
    /// storage).
    #[inline(always)]
    pub(super) fn unarmed<const SL: usize>(
        site: &Intersection<G, P, SL>,
        config: &SiteNodeConfig,
    ) -> SiteCore<G, P, L> {
        SiteCore {
            supervisor: SiteSupervisor::EMPTY,
            loops: SiteLoops::new(site, config.loops),
            demand: SiteDemand::NONE,
        }
    }

    /// The supervisor of [`new`](Self::new), built in place: the size check, the controller
    /// and the card.
    ///
    /// # Errors
    /// As [`new`](Self::new); on an error the supervisor is left partly built.
    pub(super) fn arm<const SL: usize>(
        &mut self,
        config: &SiteNodeConfig,
        site: &Intersection<G, P, SL>,
        card: &MonitorProgram<G>,
    ) -> Result<(), SiteNodeError> {
        if site.groups().len() > site_lamp_state::MAX_GROUPS
            || site.detectors().len() > site_detectors::MAX_DETECTORS.min(L)
        {
            return Err(SiteNodeError::TooLargeForTheBus);
        }
        let mut rng = SplitMix64::new(config.seed);
        self.supervisor
            .init(
                config.method,
                config.params,
                config.position,
                &mut rng,
                site,
                card,
                config.profile,
                config.startup,
                config.source,
            )
            .map_err(|e| match e {
                SiteSupervisorError::Controller(e) => SiteNodeError::Controller(e),
                e => SiteNodeError::Supervisor(e),
            })
    }

    /// One control step at `now` on a sample: bit `k` of `presence` and `fault` for detector
    /// `k`, `card_fault` for the whole card (every group on recall).
    pub fn tick(&mut self, now: Instant, presence: u64, fault: u64, card_fault: bool) -> PhaseLamps<G> {
        let mut lamps = PhaseLamps::NONE;
        self.tick_into(now, presence, fault, card_fault, &mut lamps);
        lamps
    }

    /// [`tick`](Self::tick) with the lamps written into `lamps` in place (the node's lamp
    /// queue slot), not returned.
    pub fn tick_into(
        &mut self,
        now: Instant,
        presence: u64,
        fault: u64,
        card_fault: bool,
        lamps: &mut PhaseLamps<G>,
    ) {
        self.loops.sample_into(presence, fault, card_fault, &mut self.demand);
        self.supervisor.step_into(now, &self.demand, lamps);
    }

    /// The supervisor.
    #[must_use]
    pub const fn supervisor(&self) -> &SiteSupervisor<G, P> {
        &self.supervisor
    }

    /// The supervisor, for orders (reset, flash, read-back).
    pub const fn supervisor_mut(&mut self) -> &mut SiteSupervisor<G, P> {
        &mut self.supervisor
    }

    /// The loop front end.
    #[must_use]
    pub const fn loops(&self) -> &SiteLoops<G, L> {
        &self.loops
    }
}
