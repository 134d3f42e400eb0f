//! How a run steps SUMO ([`Stepping`]) and which way ([`Backend`]): TraCI over TCP to a `sumo`
//! process ([`crate::tcp_stepping`]), or SUMO in this process through libsumo
//! (`src/libsumo/`, with the `libsumo` feature). The controller loop of [`crate::cosim`] drives
//! either the same way; both give the same run, state for state and in every SUMO output.

use std::path::Path;
use std::time::Duration;

use crate::error::SumoError;
use crate::libsumo_error::LibsumoError;
use crate::sumo_home::SumoHome;
use crate::traci::quiet_lanes::QuietLanes;
use crate::traci::step_presence::LoopRead;

/// Which way SUMO runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Backend {
    /// A `sumo` process, driven over TraCI on a loopback TCP port.
    #[default]
    Tcp,
    /// SUMO in this process through its C++ API (libsumo): no socket, no encoding. One
    /// simulation per process at a time.
    Libsumo,
}

impl Backend {
    /// `tcp` or `libsumo`.
    ///
    /// # Errors
    /// [`SumoError::UnknownBackend`] naming the unknown choice.
    pub fn parse(name: &str) -> Result<Backend, SumoError> {
        match name {
            "tcp" => Ok(Backend::Tcp),
            "libsumo" => Ok(Backend::Libsumo),
            other => Err(SumoError::UnknownBackend(other.to_owned())),
        }
    }

    /// The name `parse` reads.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Backend::Tcp => "tcp",
            Backend::Libsumo => "libsumo",
        }
    }

    /// Whether this binary can run this backend against the SUMO of `sumo`.
    ///
    /// # Errors
    /// [`LibsumoError::NotBuilt`] for libsumo without the `libsumo` feature;
    /// [`LibsumoError::OtherSumo`] when libsumo was linked from another SUMO than `sumo`'s.
    pub fn check(self, sumo: &SumoHome) -> Result<(), LibsumoError> {
        match self {
            Backend::Tcp => Ok(()),
            Backend::Libsumo => libsumo_available(sumo),
        }
    }
}

#[cfg(feature = "libsumo")]
fn libsumo_available(sumo: &SumoHome) -> Result<(), LibsumoError> {
    let linked = Path::new(crate::libsumo::LINKED_SUMO_HOME);
    let run = sumo.home.canonicalize().unwrap_or_else(|_| sumo.home.clone());
    if run == linked { Ok(()) } else { Err(LibsumoError::OtherSumo { linked: linked.to_owned(), run }) }
}

#[cfg(not(feature = "libsumo"))]
fn libsumo_available(_: &SumoHome) -> Result<(), LibsumoError> {
    Err(LibsumoError::NotBuilt)
}

/// The loops a run reads after every step: their SUMO ids and what each bit says (the flat
/// presence buffer's order), and the lanes that tell which need no read.
#[derive(Clone, Copy, Debug)]
pub struct LoopsRead<'a> {
    /// SUMO ids of the loops.
    pub ids: &'a [String],
    /// What each loop's bit says.
    pub reads: &'a [LoopRead],
    /// The watched lanes ([`QuietLanes::lanes`] order).
    pub quiet: &'a QuietLanes,
}

/// One running SUMO simulation that a run steps.
pub trait Stepping: Sized {
    /// Starts SUMO with `args` (its console output into `log`) to read `loops` after every
    /// step.
    ///
    /// # Errors
    /// SUMO not starting or refusing its arguments.
    fn start(sumo: &SumoHome, args: &[String], log: &Path, loops: LoopsRead<'_>) -> Result<Self, SumoError>;

    /// Sets each `(light, state)` of `states`, runs one step, and writes each loop's bit of that
    /// step into `presence` (the loops of [`start`](Self::start), in order): read, or "no
    /// vehicle" where `quiet` proves it (`src/traci/quiet_lanes.rs`); `presence` holds the bits
    /// of the step before on entry.
    ///
    /// # Errors
    /// A refused state (wrong length, unknown light) or loop, or a failed exchange.
    fn set_states_and_step<'a>(
        &mut self,
        states: impl Iterator<Item = (&'a str, &'a [u8])>,
        quiet: &mut QuietLanes,
        presence: &mut [bool],
    ) -> Result<(), SumoError>;

    /// Runs the simulation up to `target` seconds (SUMO's own controllers: no state set, no
    /// loop read).
    ///
    /// # Errors
    /// A failed step.
    fn step_to(&mut self, target: f64) -> Result<(), SumoError>;

    /// CPU time SUMO and this process have used so far (zero where `/proc` cannot be read).
    fn cpu(&self) -> Duration;

    /// Ends the simulation; SUMO's outputs are complete when it returns.
    ///
    /// # Errors
    /// SUMO failing to close or exit.
    fn close(self) -> Result<(), SumoError>;
}

#[cfg(test)]
mod tests {
    use std::path::PathBuf;

    use super::*;

    fn fake_sumo() -> SumoHome {
        SumoHome { python: PathBuf::from("python3"), home: PathBuf::from("/no/such/sumo") }
    }

    #[test]
    fn a_backend_is_tcp_or_libsumo_and_tcp_by_default() {
        assert_eq!(Backend::parse("tcp").ok(), Some(Backend::Tcp));
        assert_eq!(Backend::parse("libsumo").ok(), Some(Backend::Libsumo));
        assert!(matches!(Backend::parse("udp"), Err(SumoError::UnknownBackend(b)) if b == "udp"));
        assert_eq!(Backend::default(), Backend::Tcp);
        for b in [Backend::Tcp, Backend::Libsumo] {
            assert_eq!(Backend::parse(b.name()).ok(), Some(b));
        }
        assert_eq!(Backend::Tcp.check(&fake_sumo()), Ok(()));
    }

    #[test]
    #[cfg(not(feature = "libsumo"))]
    fn without_the_libsumo_feature_the_libsumo_backend_is_a_typed_error() {
        assert_eq!(Backend::Libsumo.check(&fake_sumo()), Err(LibsumoError::NotBuilt));
    }

    #[test]
    #[cfg(feature = "libsumo")]
    fn the_libsumo_backend_refuses_another_sumo_than_the_one_it_was_linked_from() {
        let refused = Backend::Libsumo.check(&fake_sumo());
        assert!(
            matches!(refused, Err(LibsumoError::OtherSumo { ref run, .. }) if run == Path::new("/no/such/sumo"))
        );
    }
}
