//! marching: every intersection on the same fixed-time plan, offset 0.
//!
//! The global phase counts `0..p`; at 0 the red turns green and the yellow red, at `p - 1` the
//! green turns yellow (paper timing; with longer yellow or all-red the green ends earlier so the
//! next green still starts at phase 0). A full cycle is `2p` ticks.

use crate::methods::fixed_time::FixedTimePlan;
use crate::params::Params;
use crate::time::{Instant, Ticks};

/// The marching plan starting at `epoch`: group A green from phase 0 of the first half cycle.
#[must_use]
pub fn plan(params: &Params, epoch: Instant) -> FixedTimePlan {
    FixedTimePlan::new(params, Ticks::ZERO, epoch)
}
