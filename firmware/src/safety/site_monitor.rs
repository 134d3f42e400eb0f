//! The site monitor: a conflict monitor programmed with a site's conflict matrix, apart from
//! the controller and from the lamp-sequence rule set, reading one [`LampReading`] per signal
//! group per tick.
//!
//! Rules, each tripping into a latched fault that only [`SiteMonitor::manual_reset`] clears:
//! - **conflict**: two groups of a forbidden pair both letting traffic in (green lit, or yellow
//!   without red); permissive pairs may; timed by the profile ([`MonitorTiming`]: in field
//!   profiles no trip at 200 ms or less, a trip by 500 ms, fault ticks added up across short
//!   gaps so a chattering conflict trips; one tick in the paper profile);
//! - **short yellow**: a group going from green or yellow to red after less than its minimum
//!   yellow (a green straight to red is a yellow of 0; a yellow whose start the monitor did not
//!   see is not judged, nor a green or yellow shorter than the trip time that falls back to
//!   red: that transient is the conflict rule's);
//! - **red fail**: a group with no lamp lit (a dead red), with the same timing;
//! - **multiple indications**: green lit with red or yellow, or red with yellow on a group not
//!   programmed for red-yellow, with the same timing;
//! - **short clearance**: a group starting to let traffic in fewer ticks after the end of a
//!   conflicting group's green than the programmed minimum clearance (the intergreen), judged
//!   once the start has lasted the trip time (at once in the paper profile), so that a transient
//!   is the conflict rule's as above.
//!
//! A reading missing from the slice (fewer readings than groups) reads as dark: an unreported
//! channel is a dead one. A flashing output reads as lit, so a flashing yellow arrow's minimum
//! yellow counts its whole yellow run.

use core::fmt;

use crate::safety::fault_integrator::FaultIntegrator;
use crate::safety::lamp_reading::LampReading;
use crate::safety::monitor_program::{MonitorProgram, group};
use crate::safety::monitor_timing::{MonitorProfile, MonitorTiming};
use crate::safety::program_check::{ProgramMismatch, check_program};
use crate::site::{GroupId, GroupSet, Indication, SafetyProgram};
use crate::time::Ticks;

/// Why the site monitor tripped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum SiteMonitorFault {
    /// Forbidden pair `a`, `b` let traffic in together (the pair seen on the tripping tick).
    Conflict {
        /// The lower-numbered group.
        a: GroupId,
        /// The other one.
        b: GroupId,
    },
    /// `group` turned red after `yellow` ticks of yellow, less than its `min`.
    ShortYellow {
        /// The group.
        group: GroupId,
        /// The yellow it showed.
        yellow: Ticks,
        /// The programmed minimum.
        min: Ticks,
    },
    /// `group` lit no lamp (red fail: a dead red).
    RedFail {
        /// The group.
        group: GroupId,
    },
    /// `group` lit lamps that make no aspect together.
    MultipleIndications {
        /// The group.
        group: GroupId,
    },
    /// `to` started letting traffic in `clearance` ticks after the end of `from`'s green, less
    /// than the programmed `min`.
    ShortClearance {
        /// The group whose green ended.
        from: GroupId,
        /// The group that started.
        to: GroupId,
        /// Ticks from the end of `from`'s green.
        clearance: Ticks,
        /// The programmed minimum.
        min: Ticks,
    },
}

impl SiteMonitorFault {
    /// Wire code of the fault class, as the two-group monitor's where the classes match:
    /// conflict 1, short yellow 2, red fail 3, multiple indications 4, short clearance 5.
    #[must_use]
    pub const fn code(self) -> u8 {
        match self {
            SiteMonitorFault::Conflict { .. } => 1,
            SiteMonitorFault::ShortYellow { .. } => 2,
            SiteMonitorFault::RedFail { .. } => 3,
            SiteMonitorFault::MultipleIndications { .. } => 4,
            SiteMonitorFault::ShortClearance { .. } => 5,
        }
    }
}

impl fmt::Display for SiteMonitorFault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            SiteMonitorFault::Conflict { a, b } => write!(f, "conflict: {a} and {b} let traffic in together"),
            SiteMonitorFault::ShortYellow { group, yellow, min } => {
                write!(f, "{group} yellow of {} ticks, minimum {}", yellow.get(), min.get())
            }
            SiteMonitorFault::RedFail { group } => write!(f, "{group} is dark (red fail)"),
            SiteMonitorFault::MultipleIndications { group } => {
                write!(f, "{group} lights lamps that make no aspect together")
            }
            SiteMonitorFault::ShortClearance { from, to, clearance, min } => write!(
                f,
                "{to} started {} ticks after the end of {from}'s green, minimum clearance {}",
                clearance.get(),
                min.get()
            ),
        }
    }
}

/// One tick's lamps as the monitor's channels read them, channel `g` for group `g`: the lamps
/// read back from the drivers (`[LampReading]`), or the commanded indications themselves
/// (`[Indication]`, each read as [`LampReading::of_indication`], so commanded lamps are judged
/// without a table of readings built for them). A channel past the slice reads as dark.
trait ChannelReadings {
    /// The channels the slice reports.
    fn channels(&self) -> usize;
    /// Channel `g`'s lamps (dark past the slice).
    fn reading(&self, g: usize) -> LampReading;
    /// Channel `g`'s reading classified, `red_yellow_allowed` for a group programmed for
    /// red-yellow: [`Channel::of`] its lamps.
    fn channel(&self, g: usize, red_yellow_allowed: bool) -> Channel {
        Channel::of(self.reading(g), red_yellow_allowed)
    }
}

impl ChannelReadings for [LampReading] {
    fn channels(&self) -> usize {
        self.len()
    }

    fn reading(&self, g: usize) -> LampReading {
        self.get(g).copied().unwrap_or_default()
    }
}

/// Every indication in declaration order (the order of its discriminants, `as usize`).
const INDICATIONS: [Indication; 10] = [
    Indication::Red,
    Indication::RedYellow,
    Indication::Green,
    Indication::Yellow,
    Indication::FlashingYellow,
    Indication::FlashingRed,
    Indication::Walk,
    Indication::FlashingDontWalk,
    Indication::DontWalk,
    Indication::Dark,
];

// An indication added to `Indication` fails this match: list it in `INDICATIONS` too.
const _: () = {
    const fn listed(shown: Indication) -> bool {
        match shown {
            Indication::Red
            | Indication::RedYellow
            | Indication::Green
            | Indication::Yellow
            | Indication::FlashingYellow
            | Indication::FlashingRed
            | Indication::Walk
            | Indication::FlashingDontWalk
            | Indication::DontWalk
            | Indication::Dark => true,
        }
    }
    assert!(listed(Indication::Dark) && Indication::Dark as usize + 1 == INDICATIONS.len());
};

/// [`Channel::of`] the lamps each indication lights ([`LampReading::of_indication`]), without
/// and with red-yellow allowed, worked out at compile time from those two functions: a
/// commanded channel is classified by one lookup, exactly as its lamps would be.
// Evaluated at compile time: an index out of range fails the build, it never runs.
#[allow(clippy::indexing_slicing)]
const CHANNEL_OF_INDICATION: [[Channel; 2]; 10] = {
    let mut table = [[Channel::Dark; 2]; 10];
    let mut i = 0;
    while i < INDICATIONS.len() {
        let lamps = LampReading::of_indication(INDICATIONS[i]);
        table[INDICATIONS[i] as usize] = [Channel::of(lamps, false), Channel::of(lamps, true)];
        i += 1;
    }
    table
};

impl ChannelReadings for [Indication] {
    fn channels(&self) -> usize {
        self.len()
    }

    fn reading(&self, g: usize) -> LampReading {
        self.get(g).map_or(LampReading::default(), |shown| LampReading::of_indication(*shown))
    }

    fn channel(&self, g: usize, red_yellow_allowed: bool) -> Channel {
        let Some(shown) = self.get(g) else { return Channel::Dark };
        CHANNEL_OF_INDICATION
            .get(*shown as usize)
            .and_then(|both| both.get(usize::from(red_yellow_allowed)))
            .copied()
            .unwrap_or(Channel::Multiple)
    }
}

/// One channel's reading, as the site monitor classifies it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
enum Channel {
    Red,
    RedYellow,
    Yellow,
    Green,
    Dark,
    Multiple,
}

impl Channel {
    const fn of(reading: LampReading, red_yellow_allowed: bool) -> Channel {
        match (reading.red, reading.yellow, reading.green) {
            (false, false, false) => Channel::Dark,
            (true, false, false) => Channel::Red,
            (false, true, false) => Channel::Yellow,
            (false, false, true) => Channel::Green,
            (true, true, false) if red_yellow_allowed => Channel::RedYellow,
            _ => Channel::Multiple,
        }
    }
}

/// Lets traffic in: green lit (with any other lamp), or yellow without red.
const fn lets_traffic_in(reading: LampReading) -> bool {
    reading.green || (reading.yellow && !reading.red)
}

/// A saturating tick counter's value; a saturated one reads as forever (longer than any
/// minimum, which a program holds in 16 bits).
const fn count(run: u16) -> u32 {
    if run == u16::MAX { u32::MAX } else { run as u32 }
}

/// What the monitor remembers of one channel (16-bit counters, saturating).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
struct ChannelTrack {
    /// The last clear aspect (red, red-yellow, yellow, green), `None` before the first.
    last: Option<Channel>,
    /// Ticks of the current yellow run (0 when not yellow).
    yellow_run: u16,
    /// True when the current yellow run's start was seen.
    yellow_whole: bool,
    /// Ticks of the current run of green and yellow (0 when neither).
    go_run: u16,
    /// True when the current go run's start was seen.
    go_whole: bool,
    /// Ticks since the last tick with green lit, up to the tick before (`u16::MAX`: never seen,
    /// or longer ago than any clearance).
    since_green: u16,
    /// Ticks the channel has let traffic in, up to the tick before (0: it did not then).
    in_run: u16,
    /// The short clearance the current entry started with, judged once the entry has lasted
    /// the trip time (a shorter one that falls back is a transient).
    /// The conflicting group and the ticks since its green, as the entry began.
    pending_clearance: Option<(GroupId, u16)>,
    dark: FaultIntegrator,
    multiple: FaultIntegrator,
}

const FRESH: ChannelTrack = ChannelTrack {
    last: None,
    yellow_run: 0,
    yellow_whole: false,
    go_run: 0,
    go_whole: false,
    since_green: u16::MAX,
    in_run: 0,
    pending_clearance: None,
    dark: FaultIntegrator::NEW,
    multiple: FaultIntegrator::NEW,
};

/// A conflict monitor for one site of up to `G` groups (at most 64); fixed memory, never
/// panics.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SiteMonitor<const G: usize = 32> {
    program: MonitorProgram<G>,
    timing: MonitorTiming,
    channels: [ChannelTrack; G],
    conflict: FaultIntegrator,
    started: bool,
    tripped: Option<SiteMonitorFault>,
}

impl<const G: usize> SiteMonitor<G> {
    /// Starts a monitor with `program` and the timing of `profile`, after checking the program
    /// against `site` ([`check_program`]).
    ///
    /// # Errors
    /// [`ProgramMismatch`] naming the pair or group that does not match, or
    /// [`ProgramMismatch::NoTs2Timing`] for a field profile at a tick too long for TS2.
    pub fn start(
        program: MonitorProgram<G>,
        profile: MonitorProfile,
        site: &SafetyProgram<G>,
    ) -> Result<SiteMonitor<G>, ProgramMismatch> {
        let mut monitor = SiteMonitor::EMPTY;
        monitor.restart(&program, profile, site)?;
        Ok(monitor)
    }

    /// A monitor of [`MonitorProgram::EMPTY`]: storage for [`restart`](Self::restart).
    pub const EMPTY: SiteMonitor<G> = SiteMonitor {
        program: MonitorProgram::EMPTY,
        timing: MonitorTiming::PAPER,
        channels: [FRESH; G],
        conflict: FaultIntegrator::NEW,
        started: false,
        tripped: None,
    };

    /// [`start`](Self::start) in place: `self` becomes the monitor `start` returns (nothing
    /// latched, no lamp history).
    ///
    /// # Errors
    /// As [`start`](Self::start); `self` is left as it was (the program and timing are checked
    /// before anything is written).
    pub fn restart(
        &mut self,
        program: &MonitorProgram<G>,
        profile: MonitorProfile,
        site: &SafetyProgram<G>,
    ) -> Result<(), ProgramMismatch> {
        check_program(program, site)?;
        let timing = MonitorTiming::of(profile, program.tick())?;
        self.program = *program;
        self.timing = timing;
        self.channels = [FRESH; G];
        self.conflict = FaultIntegrator::NEW;
        self.started = false;
        self.tripped = None;
        Ok(())
    }

    /// The program.
    #[must_use]
    pub const fn program(&self) -> &MonitorProgram<G> {
        &self.program
    }

    /// The fault timing in ticks.
    #[must_use]
    pub const fn timing(&self) -> MonitorTiming {
        self.timing
    }

    /// Checks this tick's readings, `readings[g]` for group `g`; returns the latched fault, if
    /// the monitor has tripped.
    pub fn observe(&mut self, readings: &[LampReading]) -> Option<SiteMonitorFault> {
        self.judge(readings);
        self.tripped
    }

    /// [`observe`](Self::observe) of the commanded lamps, `shown[g]` for group `g`, each
    /// channel read as its indication lights it ([`LampReading::of_indication`]); returns
    /// true when the monitor has tripped ([`tripped`](Self::tripped) holds the fault).
    pub fn observe_indications(&mut self, shown: &[Indication]) -> bool {
        self.judge(shown)
    }

    /// Checks this tick's readings unless tripped; true when the monitor has tripped.
    fn judge<R: ChannelReadings + ?Sized>(&mut self, readings: &R) -> bool {
        if self.tripped.is_some() {
            return true;
        }
        self.tripped = self.check(readings);
        self.started = true;
        self.tripped.is_some()
    }

    // Out of line: inlined into a node's tick (beside the loop front end and the controller)
    // its loop costs more instructions per tick.
    #[inline(never)]
    fn check<R: ChannelReadings + ?Sized>(&mut self, readings: &R) -> Option<SiteMonitorFault> {
        let n = usize::from(self.program.groups()).min(G);
        let reading = |g: usize| readings.reading(g);
        // Bit `g`: channel `g` lets traffic in, and shows green, on this tick (a missing
        // reading is dark). One pass, the bit shifted along (a 64-bit shift by a variable
        // amount is a branchy sequence on a 32-bit core).
        let (mut letting_in, mut green_bits, mut bit) = (0u64, 0u64, 1u64);
        for g in 0..n.min(readings.channels()) {
            let r = &readings.reading(g);
            if lets_traffic_in(*r) {
                letting_in |= bit;
            }
            if r.green {
                green_bits |= bit;
            }
            bit <<= 1;
        }
        let letting_in = GroupSet::from_bits(letting_in);
        let conflicting = self.conflicting_pair(letting_in);
        if self.conflict.observe(conflicting.is_some(), self.timing)
            && let Some((a, b)) = conflicting
        {
            return Some(SiteMonitorFault::Conflict { a, b });
        }
        // A group starting to let traffic in: the clearance it started with, against every
        // other group's ticks since green as they stood before this tick (nothing below has
        // counted this tick in yet).
        if self.started {
            for to in letting_in.iter() {
                if self.channels.get(to.index()).is_some_and(|track| track.in_run == 0) {
                    let pending = self.clearance_fault(n, to.index(), &reading);
                    if let Some(track) = self.channels.get_mut(to.index()) {
                        track.pending_clearance = pending;
                    }
                }
            }
        }
        // One pass over the channels (bit 0 of the shifted masks is channel `g`'s): red fail,
        // multiple indications and short yellow, whose faults come before any short clearance;
        // then each entry's clearance judged once it has lasted the trip time, and this tick
        // counted into the channel.
        let timing = self.timing;
        let trip = timing.trip.get();
        let mut fault = None;
        let (mut red_yellow, mut now_in_bits) = (self.program.red_yellow().bits(), letting_in.bits());
        for (g, track) in self.channels.iter_mut().enumerate().take(n) {
            let id = group(g);
            let channel = readings.channel(g, red_yellow & 1 == 1);
            let (now_in, green) = (now_in_bits & 1 == 1, green_bits & 1 == 1);
            (red_yellow, now_in_bits, green_bits) = (red_yellow >> 1, now_in_bits >> 1, green_bits >> 1);
            if let Some(fault) = observe_channel(track, id, channel, self.program.min_yellow(id), timing) {
                return Some(fault);
            }
            if now_in {
                if count(track.in_run).saturating_add(1) >= trip
                    && let Some((from, clearance)) = track.pending_clearance
                {
                    let min = self.program.min_clearance(from, id);
                    let clearance = Ticks(count(clearance));
                    fault = fault.or(Some(SiteMonitorFault::ShortClearance { from, to: id, clearance, min }));
                }
                track.in_run = track.in_run.saturating_add(1);
            } else {
                track.pending_clearance = None;
                track.in_run = 0;
            }
            track.since_green = if green { 0 } else { track.since_green.saturating_add(1) };
        }
        fault
    }

    /// The first forbidden pair letting traffic in together on this tick (the lowest group
    /// `a` with a forbidden partner among `letting_in`, and its lowest such partner `b > a`):
    /// one mask per group letting traffic in.
    fn conflicting_pair(&self, letting_in: GroupSet) -> Option<(GroupId, GroupId)> {
        let mut above = letting_in.bits();
        for a in letting_in.iter() {
            // The groups letting traffic in above `a`.
            above &= !(1u64 << a.0);
            let partners = GroupSet::from_bits(above & self.program.forbidden_with(a).bits());
            if let Some(b) = partners.iter().next() {
                return Some((a, b));
            }
        }
        None
    }

    /// Group `to` starting to let traffic in (this tick) before a conflicting group's clearance
    /// ran out. A group whose green is still lit is left to the conflict rule and its timing; one
    /// in its yellow has ended its green, and its clearance runs.
    fn clearance_fault(
        &self,
        n: usize,
        to: usize,
        reading: &impl Fn(usize) -> LampReading,
    ) -> Option<(GroupId, u16)> {
        (0..n).filter(|from| *from != to && !reading(*from).green).find_map(|from| {
            let min = self.program.min_clearance(group(from), group(to));
            let since = self.channels.get(from)?.since_green;
            (count(since) < min.get()).then_some((group(from), since))
        })
    }

    /// The latched fault, if tripped.
    #[must_use]
    pub const fn tripped(&self) -> Option<SiteMonitorFault> {
        self.tripped
    }

    /// Latches `fault` (restored from non-volatile memory after a power cycle) unless a fault
    /// is latched already.
    pub const fn latch(&mut self, fault: SiteMonitorFault) {
        if self.tripped.is_none() {
            self.tripped = Some(fault);
        }
    }

    /// Forgets the lamp history and keeps a latched fault: for heads that went to flash (a
    /// stop indication: a green or yellow cut by it is no short yellow) while the monitor was
    /// not judging them.
    pub const fn forget_lamp_history(&mut self) {
        self.channels = [FRESH; G];
        self.conflict = FaultIntegrator::NEW;
        self.started = false;
    }

    /// Clears a latched fault (the technician's reset button) and forgets the lamp history.
    pub const fn manual_reset(&mut self) {
        self.channels = [FRESH; G];
        self.conflict = FaultIntegrator::NEW;
        self.started = false;
        self.tripped = None;
    }
}

/// Red fail, multiple indications and short yellow of channel `id`, tracked by `track`, showing
/// `channel` on this tick.
fn observe_channel(
    track: &mut ChannelTrack,
    id: GroupId,
    channel: Channel,
    min_yellow: Ticks,
    timing: MonitorTiming,
) -> Option<SiteMonitorFault> {
    if track.dark.observe(channel == Channel::Dark, timing) {
        return Some(SiteMonitorFault::RedFail { group: id });
    }
    if track.multiple.observe(channel == Channel::Multiple, timing) {
        return Some(SiteMonitorFault::MultipleIndications { group: id });
    }
    if matches!(channel, Channel::Dark | Channel::Multiple) {
        return None;
    }
    // A go shorter than the trip time that falls back to red is a transient, left to the
    // conflict rule (which adds transients up); in the paper profile no go is that short.
    let transient = track.go_whole && count(track.go_run) < timing.trip.get();
    let fault = match (track.last, channel) {
        _ if transient => None,
        (Some(Channel::Green), Channel::Red) if min_yellow.get() > 0 => {
            Some(SiteMonitorFault::ShortYellow { group: id, yellow: Ticks::ZERO, min: min_yellow })
        }
        (Some(Channel::Yellow), Channel::Red)
            if track.yellow_whole && count(track.yellow_run) < min_yellow.get() =>
        {
            Some(SiteMonitorFault::ShortYellow {
                group: id,
                yellow: Ticks(count(track.yellow_run)),
                min: min_yellow,
            })
        }
        _ => None,
    };
    if matches!(channel, Channel::Green | Channel::Yellow) {
        if !matches!(track.last, Some(Channel::Green | Channel::Yellow)) {
            track.go_whole = track.last.is_some();
            track.go_run = 0;
        }
        track.go_run = track.go_run.saturating_add(1);
    } else {
        track.go_run = 0;
        track.go_whole = false;
    }
    if channel == Channel::Yellow {
        if track.last != Some(Channel::Yellow) {
            track.yellow_whole = track.last.is_some();
            track.yellow_run = 0;
        }
        track.yellow_run = track.yellow_run.saturating_add(1);
    } else {
        track.yellow_run = 0;
        track.yellow_whole = false;
    }
    track.last = Some(channel);
    fault
}

#[cfg(feature = "defmt")]
impl<const G: usize> defmt::Format for SiteMonitor<G> {
    fn format(&self, f: defmt::Formatter<'_>) {
        defmt::write!(f, "SiteMonitor<{=usize}> tripped: {}", G, self.tripped);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_commanded_indication_is_classified_as_the_lamps_it_lights_would_be() {
        for (i, shown) in INDICATIONS.iter().enumerate() {
            assert_eq!(*shown as usize, i, "INDICATIONS is in discriminant order");
            for allowed in [false, true] {
                let lamps = LampReading::of_indication(*shown);
                assert_eq!([*shown].channel(0, allowed), Channel::of(lamps, allowed), "{shown:?} {allowed}");
                assert_eq!([lamps].channel(0, allowed), Channel::of(lamps, allowed));
            }
        }
        let none: [Indication; 0] = [];
        assert_eq!(none.channel(0, true), Channel::Dark, "a missing channel reads dark");
    }
}
