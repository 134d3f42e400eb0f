//! cut-off: a green stays until `λ` vehicles stand on the red approach.
//!
//! The paper does not say whether cut-off keeps a minimum green. Read literally, once both queues
//! hold `λ` stopped cars the lights flip every two ticks; here the green lasts at least
//! [`Params::cutoff_min_green`] (default `φ_min`; set it to 0 for the literal reading).

use crate::demand::Demand;
use crate::group::Group;
use crate::params::Params;
use crate::time::Ticks;

/// True when the green of `green`, `φ` ticks old, must end now.
#[must_use]
pub fn green_ends(params: &Params, green: Group, phi: Ticks, demand: &Demand) -> bool {
    phi >= params.cutoff_min_green && demand.get(green.other()).stopped >= params.lambda
}
