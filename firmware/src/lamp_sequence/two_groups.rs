//! The rule set of today's intersection: two conflicting vehicle groups (`Group::A` is group
//! 0, `Group::B` group 1) with the timing of [`Params`], [`MonitorConfig`] or [`FieldTiming`].

use crate::field_timing::{FieldTiming, FieldTimingError};
use crate::lamp_sequence::aspect_table::{AspectId, AspectRule, AspectTable};
use crate::lamp_sequence::conflicts::Conflicts;
use crate::lamp_sequence::rules::LampRules;
use crate::lamp_sequence::violation::Violation;
use crate::params::Params;
use crate::safety::conflict_monitor::MonitorConfig;
use crate::signal::{Aspect, Lamps};
use crate::time::Ticks;

/// The timing a two-group intersection's lamps keep, in ticks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct SequenceTiming {
    /// The shortest yellow before red.
    pub yellow: Ticks,
    /// The longest yellow, if bounded (the controller's yellow is exact: `Some(yellow)`).
    pub yellow_max: Option<Ticks>,
    /// The all-red between one group's yellow and the other's green.
    pub all_red: Ticks,
    /// The shortest green (a green whose start was not seen is not judged).
    pub min_green: Ticks,
    /// Ticks of red after a flash before any green (at least one: a flash is never left
    /// straight to green).
    pub after_flash: Ticks,
}

impl SequenceTiming {
    /// The timing a controller with `params` keeps: exactly its yellow, at least its all-red,
    /// greens of at least `min_green`, and at least its all-red (one tick at least) after a
    /// flash.
    #[must_use]
    pub const fn of_params(params: &Params, min_green: Ticks) -> SequenceTiming {
        // `SignalTiming` raises a zero yellow to one tick.
        let yellow = if params.yellow.get() == 0 { Ticks(1) } else { params.yellow };
        SequenceTiming {
            yellow,
            yellow_max: Some(yellow),
            all_red: params.all_red,
            min_green,
            after_flash: Ticks(if params.all_red.get() > 1 { params.all_red.get() } else { 1 }),
        }
    }

    /// What the conflict `monitor` demands: a yellow of at least its minimum (no maximum), with
    /// `all_red` and no minimum green.
    #[must_use]
    pub const fn of_monitor(monitor: &MonitorConfig, all_red: Ticks) -> SequenceTiming {
        SequenceTiming {
            yellow: monitor.min_yellow,
            yellow_max: None,
            all_red,
            min_green: Ticks::ZERO,
            after_flash: Ticks(if all_red.get() > 1 { all_red.get() } else { 1 }),
        }
    }

    /// The timing of a field profile: its yellow, all-red and minimum green in ticks.
    ///
    /// # Errors
    /// [`FieldTimingError`] when the profile is refused.
    pub fn of_field_timing(field: &FieldTiming) -> Result<SequenceTiming, FieldTimingError> {
        let (params, _) = field.to_params()?;
        Ok(SequenceTiming::of_params(&params, params.phi_min))
    }
}

impl LampRules<2> {
    /// Today's intersection: groups A and B conflict with `timing.all_red` both ways.
    #[must_use]
    pub fn two_groups(timing: &SequenceTiming) -> LampRules<2> {
        let mut head = AspectTable::vehicle(timing.yellow, timing.min_green);
        let yellow = AspectId::from(Aspect::Yellow);
        if let Some(rule) = head.rule(yellow).copied() {
            head = head.with(yellow, AspectRule { max: timing.yellow_max, ..rule }).unwrap_or(head);
        }
        LampRules::new([head, head], Conflicts::all_pairs(timing.all_red), timing.after_flash)
    }

    /// Checks the next tick's lamps of groups A and B.
    ///
    /// # Errors
    /// The first [`Violation`] of this tick.
    pub fn observe_lamps(&mut self, lamps: Lamps) -> Result<(), Violation> {
        self.observe([AspectId::from(lamps.a), AspectId::from(lamps.b)])
    }
}
