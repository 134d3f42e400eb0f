//! [`paper_params`]: the controller parameters the paper runs each method with.

use sotl_firmware::{Method, Params};

use crate::config::{GridConfig, RunConfig};

/// The paper's parameters of `method` on `grid`: [`Params::PAPER`], optim with `p = r + 3`.
#[must_use]
pub fn paper_params(method: Method, grid: &GridConfig) -> Params {
    let mut p = Params::PAPER;
    if method == Method::Optim {
        p.period = RunConfig::optim_period(grid);
    }
    p
}
