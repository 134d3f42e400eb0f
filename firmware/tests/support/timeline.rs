//! Drives one controller through a scripted detector timeline and records its lamps.
#![allow(dead_code, missing_docs)]

use sotl_firmware::{ApproachDemand, Aspect, Controller, Demand, Instant, Lamps, Method, Params, Site};

/// A zero RNG: only no-corr draws from it.
pub struct Fixed(pub u32);

impl rand_core::TryRng for Fixed {
    type Error = core::convert::Infallible;
    fn try_next_u32(&mut self) -> Result<u32, Self::Error> {
        Ok(self.0)
    }
    fn try_next_u64(&mut self) -> Result<u64, Self::Error> {
        Ok(u64::from(self.0))
    }
    fn try_fill_bytes(&mut self, dst: &mut [u8]) -> Result<(), Self::Error> {
        dst.fill(0);
        Ok(())
    }
}

pub fn demand(a: ApproachDemand, b: ApproachDemand) -> Demand {
    Demand::new(a, b)
}

pub fn approaching(n: u16) -> ApproachDemand {
    ApproachDemand { approaching: n, ..ApproachDemand::default() }
}

pub fn controller(method: Method, params: Params) -> Controller {
    Controller::new(method, params, Site::default(), Instant(0), &mut Fixed(0)).expect("valid params")
}

/// Runs `c` for `ticks` ticks from tick 0, with `script(t)` as the demand of tick `t`.
pub fn run(c: &mut Controller, ticks: u32, mut script: impl FnMut(u32) -> Demand) -> Vec<Lamps> {
    (0..ticks).map(|t| c.step(Instant(t), &script(t))).collect()
}

/// The ticks at which the lamps changed, with the lamps shown from then on.
pub fn changes(lamps: &[Lamps]) -> Vec<(u32, Aspect, Aspect)> {
    let mut out = Vec::new();
    let mut prev: Option<Lamps> = None;
    for (t, l) in lamps.iter().enumerate() {
        if prev != Some(*l) {
            out.push((t as u32, l.a, l.b));
        }
        prev = Some(*l);
    }
    out
}

#[allow(unused_imports)]
pub use Aspect::{Green as G, Red as R, Yellow as Y};
