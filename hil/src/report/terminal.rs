//! The human-readable report: one block per scenario, one line per expectation.

use std::fmt::Write as _;

use super::{ScenarioResult, Verdict};

/// One scenario's block.
#[must_use]
pub fn scenario(r: &ScenarioResult) -> String {
    let mut out = String::new();
    let v = r.verdict();
    let head = match v {
        Verdict::Pass => "PASS",
        Verdict::Fail => "FAIL",
        Verdict::ExpectedFail => "PASS (must-fail scenario failed as intended)",
        Verdict::HarnessBug => "FAIL (harness bug: must-fail scenario did not fail as intended)",
        Verdict::Error => "ERROR",
    };
    let _ = writeln!(out, "{head}  {}  ({:.2} s)", r.name, r.duration.as_secs_f64());
    if !r.description.is_empty() {
        let _ = writeln!(out, "      {}", r.description);
    }
    for o in &r.outcomes {
        let mark = match (o.passed, o.deliberately_wrong) {
            (true, false) => "ok  ",
            (false, false) => "FAIL",
            (false, true) => "fail (intended)",
            (true, true) => "PASS (should have failed)",
        };
        let _ = writeln!(out, "    {mark} {}: {}", o.name, o.detail);
    }
    if let Some(e) = &r.error {
        let _ = writeln!(out, "    ERROR {e}");
    }
    out
}

/// The closing summary: counts per verdict, and `N passed, N failed` on its own line.
#[must_use]
pub fn summary(device: &str, results: &[ScenarioResult]) -> String {
    let ok = results.iter().filter(|r| r.verdict().ok()).count();
    let bad = results.len() - ok;
    let expected = results.iter().filter(|r| r.verdict() == Verdict::ExpectedFail).count();
    let mut out = String::new();
    let _ = writeln!(
        out,
        "sotl-hil: {} scenarios on {device}: {ok} correct ({expected} must-fail failing as intended), {bad} not",
        results.len()
    );
    for r in results.iter().filter(|r| !r.verdict().ok()) {
        let _ = writeln!(out, "  not correct: {} ({})", r.name, r.verdict().word());
    }
    let _ = writeln!(out, "sotl-hil: {ok} passed, {bad} failed");
    out
}
