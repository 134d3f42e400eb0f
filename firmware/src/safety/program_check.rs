//! The monitor's program checked against the controller's site before the monitor starts: a
//! cabinet with the wrong monitor card refuses to run rather than trip in service or, worse,
//! let a conflict through.

use core::fmt;

use crate::safety::monitor_program::{MonitorProgram, group};
use crate::safety::monitor_timing::TickTooLongForTs2;
use crate::site::{Conflict, GroupId, SafetyProgram};
use crate::time::Ticks;

/// Why a monitor program does not fit the site (or cannot run), naming the pair or group.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum ProgramMismatch {
    /// The site has more groups than a monitor program holds.
    TooManyGroups,
    /// A time of `group` is longer than a monitor program holds (65 535 ticks).
    TimeOutOfRange {
        /// The group.
        group: GroupId,
    },
    /// The program counts in a different tick length from the site.
    TickLength {
        /// The program's tick, in milliseconds.
        monitor_ms: u32,
        /// The site's tick, in milliseconds.
        site_ms: u32,
    },
    /// The field profile cannot time NEMA TS2 faults at the site's tick.
    NoTs2Timing(TickTooLongForTs2),
    /// The program monitors a different number of groups from the site's.
    GroupCount {
        /// Groups the program monitors.
        monitor: u8,
        /// Groups of the site.
        site: u8,
    },
    /// The program lets `a` and `b` be green together, which the site forbids.
    PermitsForbiddenPair {
        /// The lower-numbered group.
        a: GroupId,
        /// The other one.
        b: GroupId,
    },
    /// The program forbids `a` with `b`, which the site allows together (permissively or
    /// freely): the monitor would trip on a phase the controller may show.
    ForbidsAllowedPair {
        /// The lower-numbered group.
        a: GroupId,
        /// The other one.
        b: GroupId,
    },
    /// The program's minimum yellow of `group` is longer than the site's yellow (or flashing
    /// don't-walk): every change would trip.
    MinYellowAboveSite {
        /// The group.
        group: GroupId,
        /// The program's minimum.
        monitor: Ticks,
        /// The site's yellow.
        site: Ticks,
    },
    /// The program's minimum clearance from `from` to `to` is longer than the site's
    /// intergreen: the controller's correct change would trip.
    ClearanceAboveIntergreen {
        /// The group whose green ends.
        from: GroupId,
        /// The group whose green starts.
        to: GroupId,
        /// The program's minimum clearance.
        monitor: Ticks,
        /// The site's intergreen.
        site: Ticks,
    },
    /// The site shows red-yellow before `group`'s green, which the program does not allow.
    RedYellowNotProgrammed {
        /// The group.
        group: GroupId,
    },
}

impl fmt::Display for ProgramMismatch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            ProgramMismatch::TooManyGroups => {
                f.write_str("the site has more groups than a monitor program holds")
            }
            ProgramMismatch::TimeOutOfRange { group } => {
                write!(f, "a time of {group} is longer than a monitor program holds (65 535 ticks)")
            }
            ProgramMismatch::TickLength { monitor_ms, site_ms } => {
                write!(f, "the monitor counts {monitor_ms} ms ticks, the site {site_ms} ms ticks")
            }
            ProgramMismatch::NoTs2Timing(e) => write!(f, "{e}"),
            ProgramMismatch::GroupCount { monitor, site } => {
                write!(f, "the monitor is programmed for {monitor} groups, the site has {site}")
            }
            ProgramMismatch::PermitsForbiddenPair { a, b } => {
                write!(f, "the monitor permits {a} with {b}, which the site forbids")
            }
            ProgramMismatch::ForbidsAllowedPair { a, b } => {
                write!(f, "the monitor forbids {a} with {b}, which the site allows together")
            }
            ProgramMismatch::MinYellowAboveSite { group, monitor, site } => write!(
                f,
                "the monitor's minimum yellow of {group} ({} ticks) is longer than the site's ({} ticks)",
                monitor.get(),
                site.get()
            ),
            ProgramMismatch::ClearanceAboveIntergreen { from, to, monitor, site } => write!(
                f,
                "the monitor's minimum clearance from {from} to {to} ({} ticks) is longer than the site's intergreen ({} ticks)",
                monitor.get(),
                site.get()
            ),
            ProgramMismatch::RedYellowNotProgrammed { group } => {
                write!(f, "the site shows red-yellow on {group}, which the monitor is not programmed for")
            }
        }
    }
}

impl core::error::Error for ProgramMismatch {}

impl From<TickTooLongForTs2> for ProgramMismatch {
    fn from(e: TickTooLongForTs2) -> ProgramMismatch {
        ProgramMismatch::NoTs2Timing(e)
    }
}

/// Compares `monitor` with `site`: the same tick and group count, the same forbidden pairs, no
/// minimum yellow above the site's yellow, no minimum clearance above the site's intergreen,
/// red-yellow programmed wherever the site shows it. A program may be laxer than the site in
/// yellows and clearances (down to 0, not checked), never in conflicts.
///
/// # Errors
/// The first [`ProgramMismatch`], in the order above (pairs and groups lowest first).
pub fn check_program<const G: usize>(
    monitor: &MonitorProgram<G>,
    site: &SafetyProgram<G>,
) -> Result<(), ProgramMismatch> {
    if monitor.tick() != site.tick {
        return Err(ProgramMismatch::TickLength {
            monitor_ms: monitor.tick().millis(),
            site_ms: site.tick.millis(),
        });
    }
    let count = u8::try_from(site.groups.len()).map_err(|_| ProgramMismatch::TooManyGroups)?;
    if monitor.groups() != count {
        return Err(ProgramMismatch::GroupCount { monitor: monitor.groups(), site: count });
    }
    let n = site.groups.len();
    for i in 0..n {
        for j in (i + 1)..n {
            let (a, b) = (group(i), group(j));
            let site_forbids = site.conflict(a, b) == Some(Conflict::Forbidden)
                || site.conflict(b, a) == Some(Conflict::Forbidden);
            let monitor_forbids = monitor.forbids(a, b) || monitor.forbids(b, a);
            if site_forbids && !monitor_forbids {
                return Err(ProgramMismatch::PermitsForbiddenPair { a, b });
            }
            if monitor_forbids && !site_forbids {
                return Err(ProgramMismatch::ForbidsAllowedPair { a, b });
            }
        }
    }
    for (i, times) in site.groups.iter().enumerate() {
        let g = group(i);
        if monitor.min_yellow(g) > times.clearance {
            return Err(ProgramMismatch::MinYellowAboveSite {
                group: g,
                monitor: monitor.min_yellow(g),
                site: times.clearance,
            });
        }
        if times.red_yellow.get() > 0 && !monitor.allows_red_yellow(g) {
            return Err(ProgramMismatch::RedYellowNotProgrammed { group: g });
        }
    }
    for i in 0..n {
        for j in 0..n {
            let (from, to) = (group(i), group(j));
            let intergreen = site.intergreen(from, to).unwrap_or(Ticks::ZERO);
            if monitor.min_clearance(from, to) > intergreen {
                return Err(ProgramMismatch::ClearanceAboveIntergreen {
                    from,
                    to,
                    monitor: monitor.min_clearance(from, to),
                    site: intergreen,
                });
            }
        }
    }
    Ok(())
}
