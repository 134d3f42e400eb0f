//! The board's compiled-in site (`build.rs` writes it from the site file `SOTL_SITE`, default
//! `firmware/sites/four-phase.toml`): its name, counts and `site()`, the validated
//! intersection at the capacities a binary asks for (the counts: nothing to spare).
#![allow(clippy::unreadable_literal)]

include!(concat!(env!("OUT_DIR"), "/site.rs"));

/// The compiled-in site validated into `slot` (a static: the node reads it as long as it runs)
/// and the monitor card programmed from it, or `None` when either is refused. Not inlined: the
/// site's `Result` and the safety program the card is made from stay in this frame, returned
/// before the node is built, so they never add to the node's start on the stack.
#[inline(never)]
pub fn load<const G: usize, const P: usize, const L: usize>(
    slot: &mut core::mem::MaybeUninit<sotl_firmware::site::Intersection<G, P, L>>,
) -> Option<(&sotl_firmware::site::Intersection<G, P, L>, sotl_firmware::safety::MonitorProgram<G>)> {
    let site = slot.write(site::<G, P, L>().ok()?);
    let card = sotl_firmware::safety::MonitorProgram::from_site(&site.safety_program().ok()?).ok()?;
    Some((site, card))
}
