//! The rules of the paper's seven methods; [`crate::Controller`] runs whichever one is chosen.
//!
//! Each rule only decides *when* a green ends; [`crate::signal::SignalTiming`] does the
//! changing, so no rule can produce an unsafe lamp sequence.

pub mod cut_off;
pub mod fixed_time;
pub mod marching;
pub mod no_corr;
pub mod optim;
pub mod sotl;
