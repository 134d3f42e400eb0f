//! The human-readable report: one block per scenario, one line per expectation.

use std::borrow::Cow;
use std::fmt::Write as _;

use super::{ScenarioResult, Verdict};

/// `s` as the terminal may show it: a control character (an escape sequence, a carriage
/// return, a bell) is written as its Rust escape (`\u{1b}`), never sent raw.
#[must_use]
pub fn printable(s: &str) -> Cow<'_, str> {
    if s.chars().any(char::is_control) {
        Cow::Owned(
            s.chars()
                .map(|c| if c.is_control() { c.escape_debug().to_string() } else { c.to_string() })
                .collect(),
        )
    } else {
        Cow::Borrowed(s)
    }
}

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
    let _ = writeln!(out, "{head}  {}  ({:.2} s)", printable(&r.name), r.duration.as_secs_f64());
    if !r.description.is_empty() {
        let _ = writeln!(out, "      {}", printable(&r.description));
    }
    for o in &r.outcomes {
        let mark = match (o.passed, o.deliberately_wrong) {
            (true, false) => "ok  ",
            (false, false) => "FAIL",
            (false, true) => "fail (intended)",
            (true, true) => "PASS (should have failed)",
        };
        let _ = writeln!(out, "    {mark} {}: {}", printable(&o.name), printable(&o.detail));
    }
    if let Some(e) = &r.error {
        let _ = writeln!(out, "    ERROR {}", printable(e));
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
        "sotl-hil: {} scenarios on {}: {ok} correct ({expected} must-fail failing as intended), {bad} not",
        results.len(),
        printable(device)
    );
    for r in results.iter().filter(|r| !r.verdict().ok()) {
        let _ = writeln!(out, "  not correct: {} ({})", printable(&r.name), r.verdict().word());
    }
    let _ = writeln!(out, "sotl-hil: {ok} passed, {bad} failed");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn control_characters_are_escaped_and_plain_text_is_untouched() {
        assert_eq!(printable("no\u{1b}[2Jclear\r\u{7}"), "no\\u{1b}[2Jclear\\r\\u{7}");
        assert!(matches!(printable("plain name é"), Cow::Borrowed("plain name é")));
    }

    #[test]
    fn a_scenario_block_never_prints_a_control_character_raw() {
        let r = ScenarioResult {
            name: "evil\u{1b}[31m".into(),
            description: "bell\u{7}".into(),
            must_fail: false,
            outcomes: Vec::new(),
            error: Some("cr\rhere".into()),
            duration: std::time::Duration::ZERO,
        };
        let text = scenario(&r) + &summary("inproc", std::slice::from_ref(&r));
        assert!(!text.chars().any(|c| c.is_control() && c != '\n'), "{text:?}");
        assert!(text.contains("evil\\u{1b}[31m"), "{text}");
    }
}
