//! The verdict list: one line per expectation and one per scenario, tab-separated, no timings
//! or device names, so the lists of two devices are byte-identical exactly when every verdict
//! agrees (`cmp a.tsv b.tsv`).
//!
//! ```text
//! # sotl-hil verdicts v1
//! sotl-request-switch<TAB>harness: every synced tick answered<TAB>pass
//! sotl-request-switch<TAB>switch #1<TAB>pass
//! sotl-request-switch<TAB>*<TAB>pass
//! ```

use std::fmt::Write as _;

use super::ScenarioResult;

/// The first line of a verdict list.
pub const HEADER: &str = "# sotl-hil verdicts v1";

fn clean(s: &str) -> String {
    s.replace(['\t', '\n', '\r'], " ")
}

/// The verdict list of a suite run.
#[must_use]
pub fn render(results: &[ScenarioResult]) -> String {
    let mut out = format!("{HEADER}\n");
    for r in results {
        for o in &r.outcomes {
            let _ = writeln!(
                out,
                "{}\t{}\t{}",
                clean(&r.name),
                clean(&o.name),
                if o.passed { "pass" } else { "fail" }
            );
        }
        let _ = writeln!(out, "{}\t*\t{}", clean(&r.name), r.verdict().word());
    }
    out
}

#[cfg(test)]
mod tests {
    use std::time::Duration;

    use super::*;

    #[test]
    fn one_line_per_expectation_and_scenario() {
        let r = ScenarioResult {
            name: "s\t1".into(),
            description: String::new(),
            must_fail: false,
            outcomes: vec![super::super::switch_outcome("a", false, false, "took 3 ms")],
            error: None,
            duration: Duration::from_millis(3),
        };
        assert_eq!(render(&[r]), "# sotl-hil verdicts v1\ns 1\ta\tfail\ns 1\t*\tfail\n");
    }
}
