//! Results of a suite and the three ways to write them: the terminal, JUnit XML, and a verdict
//! list that two runs (two devices) can be compared with.

pub mod junit;
pub mod terminal;
pub mod verdicts;

use std::time::Duration;

use crate::evaluate::Outcome;

/// The result of one scenario on one device.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ScenarioResult {
    /// The scenario's name.
    pub name: String,
    /// Its description.
    pub description: String,
    /// A `must-fail` harness check.
    pub must_fail: bool,
    /// One outcome per expectation (the harness's checks first).
    pub outcomes: Vec<Outcome>,
    /// Why the run stopped early, if it did.
    pub error: Option<String>,
    /// How long it took (wall time).
    pub duration: Duration,
}

/// The suite-level verdict on a scenario.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// Every expectation held.
    Pass,
    /// Some expectation failed.
    Fail,
    /// A `must-fail` scenario failed as intended (exactly its deliberately wrong expectations,
    /// or, when none is marked, at least one).
    ExpectedFail,
    /// A `must-fail` scenario did not fail as intended: the harness is broken.
    HarnessBug,
    /// The run could not complete (device link failed, boot failed).
    Error,
}

impl Verdict {
    /// The word in reports and verdict lists.
    #[must_use]
    pub const fn word(self) -> &'static str {
        match self {
            Verdict::Pass => "pass",
            Verdict::Fail => "fail",
            Verdict::ExpectedFail => "expected-fail",
            Verdict::HarnessBug => "harness-bug",
            Verdict::Error => "error",
        }
    }

    /// True when the suite counts the scenario as correct.
    #[must_use]
    pub const fn ok(self) -> bool {
        matches!(self, Verdict::Pass | Verdict::ExpectedFail)
    }
}

impl ScenarioResult {
    /// The suite-level verdict.
    #[must_use]
    pub fn verdict(&self) -> Verdict {
        if self.error.is_some() {
            return Verdict::Error;
        }
        let any_failed = self.outcomes.iter().any(|o| !o.passed);
        if !self.must_fail {
            return if any_failed { Verdict::Fail } else { Verdict::Pass };
        }
        let marked = self.outcomes.iter().any(|o| o.deliberately_wrong);
        let as_intended =
            if marked { self.outcomes.iter().all(|o| o.passed != o.deliberately_wrong) } else { any_failed };
        if as_intended { Verdict::ExpectedFail } else { Verdict::HarnessBug }
    }
}

/// An outcome of a `switch` expectation, for the report tests.
#[cfg(test)]
pub(crate) fn switch_outcome(name: &str, passed: bool, wrong: bool, detail: &str) -> Outcome {
    Outcome { name: name.into(), kind: "switch", deliberately_wrong: wrong, passed, detail: detail.into() }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn o(name: &str, passed: bool, wrong: bool) -> Outcome {
        switch_outcome(name, passed, wrong, "")
    }

    fn r(must_fail: bool, outcomes: Vec<Outcome>) -> ScenarioResult {
        ScenarioResult {
            name: "s".into(),
            description: String::new(),
            must_fail,
            outcomes,
            error: None,
            duration: Duration::ZERO,
        }
    }

    #[test]
    fn verdicts() {
        assert_eq!(r(false, vec![o("a", true, false)]).verdict(), Verdict::Pass);
        assert_eq!(r(false, vec![o("a", true, false), o("b", false, false)]).verdict(), Verdict::Fail);
        assert_eq!(r(true, vec![o("a", true, false), o("b", false, true)]).verdict(), Verdict::ExpectedFail);
        // The wrong expectation passed: the harness is broken.
        assert_eq!(r(true, vec![o("a", true, false), o("b", true, true)]).verdict(), Verdict::HarnessBug);
        // Something else failed too: not the intended failure.
        assert_eq!(r(true, vec![o("a", false, false), o("b", false, true)]).verdict(), Verdict::HarnessBug);
        assert_eq!(r(true, vec![o("a", false, false)]).verdict(), Verdict::ExpectedFail);
        assert_eq!(r(true, vec![o("a", true, false)]).verdict(), Verdict::HarnessBug);
        let mut e = r(false, vec![]);
        e.error = Some("x".into());
        assert_eq!(e.verdict(), Verdict::Error);
        assert!(Verdict::ExpectedFail.ok() && !Verdict::HarnessBug.ok() && !Verdict::Error.ok());
    }
}
