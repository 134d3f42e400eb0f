//! Expectations checked against a recording: one [`Outcome`] per expectation, plus the harness's
//! own checks that every scenario gets (every synced tick answered, the device runs the
//! scenario's method).
//!
//! One function per kind of expectation: the lamp timeline's (`lamp_checks.rs`; the yellow,
//! minimum-green and lamp-sequence checks judge with `sotl_firmware::lamp_sequence`, the one
//! rule set) and the other frames' (`frame_checks.rs`).

mod frame_checks;
mod lamp_checks;
mod timeline;

use sotl_protocol::Message;

use crate::recording::Recording;
use crate::scenario::{Check, Expectation, Scenario};

/// The verdict on one expectation.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Outcome {
    /// The expectation's name.
    pub name: String,
    /// Its kind.
    pub kind: &'static str,
    /// Marked deliberately wrong.
    pub deliberately_wrong: bool,
    /// True when the recording shows what it expects.
    pub passed: bool,
    /// What was seen, in a sentence.
    pub detail: String,
}

/// Names of the harness's own checks.
pub const ANSWERED: &str = "harness: every synced tick answered";
/// Names of the harness's own checks.
pub const CONFIGURED: &str = "harness: device runs the scenario's method";

fn outcome(e: &Expectation, result: Result<String, String>) -> Outcome {
    let (passed, detail) = match result {
        Ok(d) => (true, d),
        Err(d) => (false, d),
    };
    Outcome {
        name: e.name.clone(),
        kind: e.check.kind(),
        deliberately_wrong: e.deliberately_wrong,
        passed,
        detail,
    }
}

/// Every expectation of `s` (the harness's own checks first) checked against `rec`.
#[must_use]
pub fn evaluate(s: &Scenario, rec: &Recording) -> Vec<Outcome> {
    let mut out = Vec::with_capacity(s.expectations.len() + 2);
    let answered = match rec.unanswered.as_slice() {
        [] => Ok(format!("{} synced ticks answered", rec.ticks as usize - rec.silent.len())),
        [t, ..] => Err(format!("{} ticks without a lamp state, the first {t}", rec.unanswered.len())),
    };
    let harness = |name: &str, r: Result<String, String>| Outcome {
        name: name.to_owned(),
        kind: "harness",
        deliberately_wrong: false,
        passed: r.is_ok(),
        detail: r.unwrap_or_else(|e| e),
    };
    out.push(harness(ANSWERED, answered));
    let code = s.node.method.code();
    let methods: Vec<Option<u8>> = rec
        .messages_of(s.node.id)
        .filter_map(|(_, m)| if let Message::Status(st) = m { Some(st.method.get()) } else { None })
        .collect();
    let configured = if methods.is_empty() {
        Err("no status frame received".to_owned())
    } else if let Some(other) = methods.iter().find(|&&m| m != Some(code)) {
        Err(format!(
            "status reports method code {other:?}, the scenario's {} is {code}",
            s.node.method.name()
        ))
    } else {
        Ok(format!("{} status frames report {}", methods.len(), s.node.method.name()))
    };
    out.push(harness(CONFIGURED, configured));
    for e in &s.expectations {
        out.push(outcome(e, check(s, rec, &e.check)));
    }
    out
}

/// One expectation's verdict: `Ok` with what was seen, or `Err` with what went wrong.
fn check(s: &Scenario, rec: &Recording, c: &Check) -> Result<String, String> {
    let node = s.node.id;
    match c {
        Check::NoConflict => lamp_checks::no_conflict(rec, node),
        Check::Yellow { ticks } => lamp_checks::yellow(rec, *ticks),
        Check::MinGreen { ticks } => lamp_checks::min_green(rec, *ticks),
        Check::LampSequence { timing } => lamp_checks::lamp_sequence(rec, timing),
        Check::Switch { at, group, to } => lamp_checks::switch(rec, *at, *group, *to),
        Check::Changes { window, changes } => lamp_checks::changes(rec, window, changes),
        Check::Served { group, from, within } => lamp_checks::served(rec, *group, *from, *within),
        Check::LocalLamps { window } => lamp_checks::local_lamps(rec, node, window),
        Check::Heartbeat { every, window } => frame_checks::heartbeat(rec, node, *every, window),
        Check::FaultReport { code, detail, active, window } => {
            frame_checks::fault_report(rec, node, *code, *detail, *active, window)
        }
        Check::Status { window, mode, set, clear, all } => {
            frame_checks::status(rec, node, window, *mode, *set, *clear, *all)
        }
        Check::Counters { until, crc_errors, sequence_errors, malformed } => {
            frame_checks::counters(rec, node, *until, *crc_errors, *sequence_errors, *malformed)
        }
    }
}

#[cfg(test)]
mod tests;
