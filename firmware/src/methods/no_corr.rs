//! no-corr: fixed-time with a random offset per intersection.
//!
//! A random phase offset in `[0, p)` and a random initial green group make the intersection's
//! position uniform over the whole `2p` cycle, drawn once from the caller's seeded RNG; then it
//! runs like marching. There is no correlation between intersections.

use rand_core::Rng;

use crate::methods::fixed_time::FixedTimePlan;
use crate::params::Params;
use crate::time::{Instant, Ticks};

/// A no-corr plan with an offset drawn uniformly from `[0, 2p)`.
pub fn plan(params: &Params, epoch: Instant, rng: &mut impl Rng) -> FixedTimePlan {
    let cycle = u64::from(params.period.get()) * 2;
    // Lemire's multiply-shift: uniform enough (bias below 2p / 2³²) and division-free.
    let offset = (u64::from(rng.next_u32()) * cycle) >> 32;
    FixedTimePlan::new(params, Ticks(u32::try_from(offset).unwrap_or(0)), epoch)
}
