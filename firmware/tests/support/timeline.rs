//! Drives one controller through a scripted detector timeline and records its lamps.
#![allow(dead_code, missing_docs)]

use sotl_firmware::{
    ApproachDemand, Aspect, Controller, Demand, FixedRng, Instant, Lamps, Method, Params, Site,
};

pub fn demand(a: ApproachDemand, b: ApproachDemand) -> Demand {
    Demand::new(a, b)
}

pub fn approaching(n: u16) -> ApproachDemand {
    ApproachDemand { approaching: n, ..ApproachDemand::default() }
}

pub fn controller(method: Method, params: Params) -> Controller {
    Controller::new(method, params, Site::default(), Instant(0), &mut FixedRng(0)).expect("valid params")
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
