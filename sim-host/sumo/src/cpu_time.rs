//! CPU time of a process from Linux's `/proc/<pid>/stat` (user and system time, in clock ticks
//! of 1/100 s): the benchmark's load-independent figure, since wall-clock rates move with
//! whatever else the machine runs. Zero where `/proc` cannot be read (not Linux).

use std::time::Duration;

/// Clock ticks a second of `/proc/<pid>/stat` (`sysconf(_SC_CLK_TCK)`, 100 on Linux).
const TICKS_PER_SECOND: u64 = 100;

/// CPU time of process `pid`, or of this process for `None`; with `children`, also that of
/// its children it has waited for.
#[must_use]
pub fn of_process(pid: Option<u32>, children: bool) -> Duration {
    let path = pid.map_or_else(|| "/proc/self/stat".to_owned(), |p| format!("/proc/{p}/stat"));
    std::fs::read_to_string(path).map_or(Duration::ZERO, |stat| from_stat(&stat, children))
}

/// The CPU time in one `/proc/<pid>/stat` line.
fn from_stat(stat: &str, children: bool) -> Duration {
    // After the command name (in parentheses, which may hold spaces): the state is field 3 of
    // stat(5); utime, stime, cutime, cstime are fields 14 to 17, so 11 to 14 from the state.
    let after = stat.rsplit_once(')').map_or("", |(_, rest)| rest);
    let fields: Vec<u64> = after.split_whitespace().map(|f| f.parse().unwrap_or(0)).collect();
    let count = if children { 4 } else { 2 };
    let ticks: u64 = fields.get(11..11 + count).map_or(0, |f| f.iter().sum());
    Duration::from_millis(ticks * 1000 / TICKS_PER_SECOND)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A `/proc/<pid>/stat` line of a `sumo` process, its name holding a space.
    const STAT: &str = "4242 (su mo) S 1 4242 4242 0 -1 4194304 900 0 0 0 123 45 6 7 20 0 1 0 99 1 2";

    #[test]
    fn user_and_system_ticks_are_the_cpu_time() {
        assert_eq!(from_stat(STAT, false), Duration::from_millis(1680));
        assert_eq!(from_stat(STAT, true), Duration::from_millis(1810));
    }

    #[test]
    fn an_unreadable_line_is_no_time() {
        assert_eq!(from_stat("garbage", true), Duration::ZERO);
    }

    #[test]
    #[cfg(target_os = "linux")]
    fn a_busy_process_reads_a_cpu_time_above_zero() {
        let until = std::time::Instant::now() + Duration::from_secs(5);
        let mut spin = 0u64;
        while of_process(None, false) == Duration::ZERO && std::time::Instant::now() < until {
            spin = (0..100_000u64).fold(spin, |a, b| a.wrapping_add(b * b));
        }
        assert!(of_process(None, false) > Duration::ZERO, "after {spin} of spinning");
    }
}
