//! The controller-parameter flags shared by `sotl-sim` and `sotl-node`, so both apply the same
//! overrides to the paper's parameters and build the same controllers from the same flags.

use clap::Args;
use sotl_firmware::{Params, Ticks};

/// Overrides of the paper's parameters; every flag left out keeps the paper's value.
#[derive(Args, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ParamFlags {
    /// Half cycle p of the fixed-time methods (default 83; optim uses r + 3).
    #[arg(long)]
    pub period: Option<u32>,
    /// sotl threshold θ.
    #[arg(long)]
    pub theta: Option<u32>,
    /// sotl minimum green φ_min.
    #[arg(long)]
    pub phi_min: Option<u32>,
    /// Platoon distance ω.
    #[arg(long)]
    pub omega: Option<u16>,
    /// Platoon size μ.
    #[arg(long)]
    pub mu: Option<u16>,
    /// Cut-off queue λ.
    #[arg(long)]
    pub lambda: Option<u16>,
    /// Cut-off minimum green (default φ_min; 0 = literal reading).
    #[arg(long)]
    pub cutoff_min_green: Option<u32>,
    /// Yellow ticks (paper 1).
    #[arg(long)]
    pub yellow: Option<u32>,
    /// All-red ticks (paper 0).
    #[arg(long)]
    pub all_red: Option<u32>,
    /// Maximum green ticks of the demand methods (0: none, the paper's).
    #[arg(long)]
    pub max_green: Option<u32>,
}

impl ParamFlags {
    /// `base` with these overrides applied (cut-off's minimum green follows `φ_min` unless set).
    #[must_use]
    pub fn apply(&self, base: Params) -> Params {
        let mut p = base;
        p.period = self.period.map_or(p.period, Ticks);
        p.theta = self.theta.unwrap_or(p.theta);
        p.phi_min = self.phi_min.map_or(p.phi_min, Ticks);
        p.omega = self.omega.unwrap_or(p.omega);
        p.mu = self.mu.unwrap_or(p.mu);
        p.lambda = self.lambda.unwrap_or(p.lambda);
        p.cutoff_min_green = self.cutoff_min_green.map_or(p.phi_min, Ticks);
        p.yellow = self.yellow.map_or(p.yellow, Ticks);
        p.all_red = self.all_red.map_or(p.all_red, Ticks);
        if let Some(m) = self.max_green {
            p.max_green = (m > 0).then_some(Ticks(m));
        }
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_flags_keep_the_base_and_each_flag_overrides_its_parameter() {
        assert_eq!(ParamFlags::default().apply(Params::PAPER), Params::PAPER);
        let f =
            ParamFlags { phi_min: Some(10), yellow: Some(3), max_green: Some(90), ..ParamFlags::default() };
        let p = f.apply(Params::PAPER);
        assert_eq!(
            (p.phi_min, p.cutoff_min_green, p.yellow, p.max_green),
            (Ticks(10), Ticks(10), Ticks(3), Some(Ticks(90)))
        );
        let off = ParamFlags { max_green: Some(0), ..ParamFlags::default() };
        assert_eq!(off.apply(Params { max_green: Some(Ticks(5)), ..Params::PAPER }).max_green, None);
    }
}
