//! JUnit XML: one `<testsuite>` per scenario, one `<testcase>` per expectation.
//!
//! In a `must-fail` scenario the deliberately wrong expectations that failed are passing test
//! cases (their output says "failed as intended"); one that passed is a failure ("harness bug").

use std::fmt::Write as _;

use super::{ScenarioResult, Verdict};
use crate::xml_char::xml_char;

/// XML text and attribute escaping; a character XML 1.0 forbids is written as the visible text
/// `\u{XXXX}`, so the document stays well-formed and the report still shows it was there.
#[must_use]
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c if !xml_char(c) => {
                let _ = write!(out, "\\u{{{:04X}}}", u32::from(c));
            }
            c => out.push(c),
        }
    }
    out
}

/// The JUnit document of a suite run against `device`.
#[must_use]
pub fn render(suite: &str, device: &str, results: &[ScenarioResult]) -> String {
    let mut x = String::new();
    let failure_of = |r: &ScenarioResult, o: &crate::evaluate::Outcome| -> Option<String> {
        match (r.must_fail, o.deliberately_wrong, o.passed) {
            (true, true, true) => {
                Some(format!("harness bug: a deliberately wrong expectation passed: {}", o.detail))
            }
            (true, true, false) => None,
            (true, false, true) => None,
            (true, false, false) if r.outcomes.iter().any(|x| x.deliberately_wrong) => {
                Some(format!("failed, but it is not the deliberately wrong one: {}", o.detail))
            }
            (true, false, false) => None,
            (false, _, true) => None,
            (false, _, false) => Some(o.detail.clone()),
        }
    };
    let mut total = 0;
    let mut failures = 0;
    let mut errors = 0;
    let mut body = String::new();
    for r in results {
        let cases = r.outcomes.len() + usize::from(r.error.is_some() || r.verdict() == Verdict::HarnessBug);
        let fails = r.outcomes.iter().filter(|o| failure_of(r, o).is_some()).count()
            + usize::from(
                r.verdict() == Verdict::HarnessBug && r.outcomes.iter().all(|o| failure_of(r, o).is_none()),
            );
        total += cases;
        failures += fails;
        errors += usize::from(r.error.is_some());
        let _ = writeln!(
            body,
            "  <testsuite name=\"{}\" tests=\"{cases}\" failures=\"{fails}\" errors=\"{}\" time=\"{:.3}\">",
            escape(&r.name),
            usize::from(r.error.is_some()),
            r.duration.as_secs_f64()
        );
        let _ = writeln!(
            body,
            "    <properties><property name=\"device\" value=\"{}\"/><property name=\"verdict\" value=\"{}\"/></properties>",
            escape(device),
            r.verdict().word()
        );
        for o in &r.outcomes {
            let _ =
                write!(body, "    <testcase classname=\"{}\" name=\"{}\"", escape(&r.name), escape(&o.name));
            match failure_of(r, o) {
                Some(msg) => {
                    let _ = writeln!(
                        body,
                        ">\n      <failure message=\"{}\" type=\"{}\"/>\n    </testcase>",
                        escape(&msg),
                        o.kind
                    );
                }
                None if o.deliberately_wrong => {
                    let _ = writeln!(
                        body,
                        ">\n      <system-out>failed as intended: {}</system-out>\n    </testcase>",
                        escape(&o.detail)
                    );
                }
                None => {
                    let _ = writeln!(body, "/>");
                }
            }
        }
        if let Some(e) = &r.error {
            let _ = writeln!(
                body,
                "    <testcase classname=\"{0}\" name=\"run\">\n      <error message=\"{1}\"/>\n    </testcase>",
                escape(&r.name),
                escape(e)
            );
        } else if r.verdict() == Verdict::HarnessBug && r.outcomes.iter().all(|o| failure_of(r, o).is_none())
        {
            let _ = writeln!(
                body,
                "    <testcase classname=\"{}\" name=\"must-fail\">\n      <failure message=\"harness bug: this must-fail scenario passed\"/>\n    </testcase>",
                escape(&r.name)
            );
        }
        let _ = writeln!(body, "  </testsuite>");
    }
    let _ = writeln!(x, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>");
    let _ = writeln!(
        x,
        "<testsuites name=\"{}\" tests=\"{total}\" failures=\"{failures}\" errors=\"{errors}\">",
        escape(suite)
    );
    x.push_str(&body);
    x.push_str("</testsuites>\n");
    x
}

#[cfg(test)]
mod tests {
    use std::time::Duration;

    use super::*;
    use crate::evaluate::Outcome;

    fn o(name: &str, passed: bool, wrong: bool) -> Outcome {
        super::super::switch_outcome(name, passed, wrong, "d<&>")
    }

    #[test]
    fn failures_counted_and_escaped() {
        let results = vec![
            ScenarioResult {
                name: "good".into(),
                description: String::new(),
                must_fail: false,
                outcomes: vec![o("a", true, false), o("b \"q\"", false, false)],
                error: None,
                duration: Duration::from_millis(5),
            },
            ScenarioResult {
                name: "check".into(),
                description: String::new(),
                must_fail: true,
                outcomes: vec![o("x", true, false), o("wrong", false, true)],
                error: None,
                duration: Duration::ZERO,
            },
        ];
        let x = render("suite", "inproc", &results);
        assert!(x.contains("<testsuites name=\"suite\" tests=\"4\" failures=\"1\" errors=\"0\">"), "{x}");
        assert!(x.contains("name=\"b &quot;q&quot;\""));
        assert!(x.contains("<failure message=\"d&lt;&amp;&gt;\""));
        assert!(x.contains("failed as intended: d&lt;&amp;&gt;"));
        assert!(x.contains("value=\"expected-fail\""));
    }

    #[test]
    fn characters_xml_forbids_are_written_visibly_and_the_document_stays_well_formed() {
        let e = escape("a\u{FFFE}b\u{FFFF}c\u{1}d\u{1b}e\tf\u{10000}");
        assert_eq!(e, "a\\u{FFFE}b\\u{FFFF}c\\u{0001}d\\u{001B}e\tf\u{10000}");
        assert!(e.chars().all(xml_char), "{e:?}");
        let results = vec![ScenarioResult {
            name: "n\u{FFFF}".into(),
            description: String::new(),
            must_fail: false,
            outcomes: vec![o("x\u{FFFE}", false, false)],
            error: Some("err\u{0}".into()),
            duration: Duration::ZERO,
        }];
        let x = render("suite\u{FFFE}", "inproc", &results);
        assert!(x.chars().all(xml_char), "{x:?}");
    }

    #[test]
    fn a_passing_must_fail_scenario_is_a_failure() {
        let results = vec![ScenarioResult {
            name: "check".into(),
            description: String::new(),
            must_fail: true,
            outcomes: vec![o("x", true, false)],
            error: None,
            duration: Duration::ZERO,
        }];
        let x = render("suite", "inproc", &results);
        assert!(x.contains("failures=\"1\""), "{x}");
        assert!(x.contains("harness bug: this must-fail scenario passed"));
    }
}
