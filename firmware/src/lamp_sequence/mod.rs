//! The lamp-sequence rule set: what every tick of every intersection's lamps must keep, checked
//! from the lamps alone.
//!
//! One definition for every checker: the firmware's property and long random tests, the node's
//! tests and the emulated board's on-target selftest, the node fuzz target and the HIL
//! evaluator. It is a test oracle, not the safety function: the conflict monitor
//! ([`crate::safety::ConflictMonitor`]) is a separate implementation on purpose (a monitor that
//! shared the checker's code would share its bugs), and a property test requires the two to
//! agree on the rules both check.
//!
//! The rules are data, so that other intersections change tables, not code:
//! - [`AspectTable`]: per kind of head, what each aspect means ([`Role`]: stop, permissive,
//!   flash), its shortest and longest run, and which aspects may follow it. Today's vehicle head
//!   is [`AspectTable::vehicle`]; a head with red-yellow before green, or a pedestrian head
//!   (walk → flashing don't walk → don't walk), is another table.
//! - [`Conflicts`]: which pairs of groups may not be permissive together, and the clearance
//!   (intergreen) from one's end to the other's start, per ordered pair.
//! - the after-flash clearance: ticks of red after a start-up or fail-safe flash before any
//!   group turns permissive.
//!
//! [`LampRules`] holds `N` groups (a const generic: fixed memory, any `N`); a site's rule set is
//! [`LampRules::for_site`], configured from its groups, phases, conflicts and intergreens; today's
//! two-group intersection is [`LampRules::two_groups`] with a [`SequenceTiming`] from the controller's
//! [`crate::Params`], the monitor's [`crate::safety::MonitorConfig`] or a
//! [`crate::FieldTiming`].
//!
//! | rule | violation |
//! |---|---|
//! | a change the aspect's table does not allow (green → red, red → yellow, yellow → green, flash → green) | [`Violation::WrongOrder`] |
//! | a whole run shorter than its aspect's minimum (yellow, minimum green) | [`Violation::TooShort`] |
//! | a whole run longer than its aspect's maximum (an exact yellow) | [`Violation::TooLong`] |
//! | two conflicting groups permissive at once | [`Violation::Conflict`] |
//! | a group permissive before a conflicting group's clearance (all-red, intergreen) | [`Violation::ShortClearance`] |
//! | a group permissive before the after-flash clearance | [`Violation::ShortAfterFlash`] |
//! | an aspect the group's table does not have | [`Violation::UnknownAspect`] |

pub mod aspect_table;
pub mod conflicts;
pub mod rules;
pub mod site_rules;
pub mod two_groups;
pub mod violation;

#[cfg(test)]
mod tests;

pub use aspect_table::{AspectId, AspectRule, AspectSet, AspectTable, MAX_ASPECTS, Role};
pub use conflicts::Conflicts;
pub use rules::LampRules;
pub use site_rules::{site_aspect, site_shown};
pub use two_groups::SequenceTiming;
pub use violation::{Shown, Violation};
