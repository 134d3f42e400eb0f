//! Building one firmware controller per intersection, faulty ones included.
//!
//! Every implementation of [`crate::SignalControl`] must start from the same controllers to give
//! the same results: [`build_controllers`] is the one place that draws them.

use sotl_firmware::{Controller, FixedTimePlan, Instant, Method, Params, Ticks};

use crate::error::{ConfigError, GridError};
use crate::layout::Layout;
use crate::seed::{self, Stream};

/// The controllers of a run, in intersection order.
///
/// A fraction `faulty` of the intersections (rounded to the nearest count, chosen uniformly)
/// runs a fixed-time plan with a random offset in `[0, 2p)` whatever `method` is: the paper's
/// "faulty" intersections. Draws come from the run's [`Stream::Control`]: first the faulty set
/// and their offsets, then no-corr's offsets in intersection order.
///
/// # Errors
/// [`GridError::Params`] when `params` fail validation, [`GridError::Config`] for a `faulty`
/// outside `[0, 1]`.
pub fn build_controllers(
    layout: &Layout,
    method: Method,
    params: Params,
    faulty: f64,
    seed: u64,
    cars: u32,
) -> Result<Vec<Controller>, GridError> {
    if !(0.0..=1.0).contains(&faulty) {
        return Err(ConfigError::OutOfRange {
            field: "--faulty",
            value: faulty.to_string(),
            bound: "in [0, 1]",
        }
        .into());
    }
    let n = layout.intersections.len();
    let mut rng = seed::stream(seed, cars, Stream::Control);
    let n_faulty = ((faulty * n as f64).round() as usize).min(n);
    // Partial Fisher–Yates: the first `n_faulty` entries are a uniform subset.
    let mut ids: Vec<u32> = (0..u32::try_from(n).unwrap_or(u32::MAX)).collect();
    let mut offsets = vec![None; n];
    let cycle = params.period.get().saturating_mul(2).max(1);
    for k in 0..n_faulty {
        let rest = u32::try_from(n - k).unwrap_or(u32::MAX);
        let j = k + seed::below(&mut rng, rest) as usize;
        ids.swap(k, j);
        offsets[ids[k] as usize] = Some(Ticks(seed::below(&mut rng, cycle)));
    }
    let mut out = Vec::with_capacity(n);
    for (id, offset) in offsets.into_iter().enumerate() {
        let c = match offset {
            Some(offset) => Controller::fixed_time(
                method,
                params,
                FixedTimePlan::new(&params, offset, Instant::ZERO),
                Instant::ZERO,
            )?,
            None => Controller::new(method, params, layout.site(id), Instant::ZERO, &mut rng)?,
        };
        out.push(c);
    }
    Ok(out)
}
