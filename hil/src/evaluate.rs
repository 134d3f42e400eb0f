//! Expectations checked against a recording: one [`Outcome`] per expectation, plus the harness's
//! own checks that every scenario gets (every synced tick answered, the device runs the
//! scenario's method).

use std::ops::Range;

use sotl_protocol::{Aspect, Group, Message};

use crate::recording::{Lamps, Recording};
use crate::scenario::names::{aspect_name, fault_code_name, mode_name};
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

fn lamps_str(l: &Lamps) -> String {
    format!("A {} B {}", aspect_name(l.a), aspect_name(l.b))
}

const fn permissive(a: Aspect) -> bool {
    matches!(a, Aspect::Green | Aspect::Yellow)
}

/// A run of one aspect on one group: `(aspect, start, end, seen_whole)`; `seen_whole` is false
/// for runs cut by the recording's start, end or a gap (silence, no answer).
type Run = (Aspect, u32, u32, bool);

/// The runs of `group` over the contiguous stretches of the timeline.
fn runs(rec: &Recording, group: Group) -> Vec<Run> {
    let mut runs: Vec<Run> = Vec::new();
    let mut current: Option<(Aspect, u32, bool)> = None;
    for (t, l) in rec.lamps.iter().enumerate() {
        let t = t as u32;
        match (l, current) {
            (Some(l), Some((a, start, whole))) if l.get(group) == a => {
                let _ = (start, whole);
            }
            (Some(l), Some((a, start, whole))) => {
                runs.push((a, start, t, whole));
                current = Some((l.get(group), t, true));
            }
            (Some(l), None) => current = Some((l.get(group), t, false)),
            (None, Some((a, start, _))) => {
                runs.push((a, start, t, false));
                current = None;
            }
            (None, None) => {}
        }
    }
    if let Some((a, start, _)) = current {
        runs.push((a, start, rec.ticks, false));
    }
    runs
}

/// The lamps at tick `t`.
fn at(rec: &Recording, t: u32) -> Option<Lamps> {
    rec.lamps.get(t as usize).copied().flatten()
}

fn in_window(w: &Range<u32>, t: u32) -> bool {
    w.contains(&t)
}

fn check(s: &Scenario, rec: &Recording, c: &Check) -> Result<String, String> {
    let node = s.node.id;
    match c {
        Check::NoConflict => {
            let mut seen = 0usize;
            for (t, m) in rec.messages_of(node) {
                if let Message::LampState(l) = m {
                    seen += 1;
                    let l = Lamps::of(l);
                    if permissive(l.a) && permissive(l.b) {
                        return Err(format!("tick {t}: {} (both permissive)", lamps_str(&l)));
                    }
                }
            }
            if seen == 0 {
                return Err("no lamp state received".to_owned());
            }
            Ok(format!("{seen} lamp states, never both groups permissive"))
        }
        Check::Yellow { ticks } => {
            let mut yellows = 0;
            for g in [Group::A, Group::B] {
                let rs = runs(rec, g);
                for pair in rs.windows(2) {
                    let [(prev, _, prev_end, _), (next, start, end, whole)] = [pair[0], pair[1]];
                    if prev_end != start {
                        // Ticks without a lamp state between them (a bus silence, the node on its
                        // own clock meanwhile): not one transition.
                        continue;
                    }
                    match (prev, next) {
                        (Aspect::Green, Aspect::Red) => {
                            return Err(format!("tick {start}: group {g:?} green to red without yellow"));
                        }
                        (Aspect::Red, Aspect::Yellow) => {
                            return Err(format!("tick {start}: group {g:?} red to yellow"));
                        }
                        (Aspect::Yellow, Aspect::Green) => {
                            return Err(format!("tick {start}: group {g:?} yellow back to green"));
                        }
                        _ => {}
                    }
                    if next == Aspect::Yellow && whole {
                        yellows += 1;
                        if end - start != *ticks {
                            return Err(format!(
                                "tick {start}: group {g:?} yellow for {} ticks, expected {ticks}",
                                end - start
                            ));
                        }
                    }
                }
            }
            if yellows == 0 {
                return Err("no complete yellow seen".to_owned());
            }
            Ok(format!("{yellows} yellows of {ticks} ticks, each between green and red"))
        }
        Check::MinGreen { ticks } => {
            let mut greens = 0;
            for g in [Group::A, Group::B] {
                for (a, start, end, whole) in runs(rec, g) {
                    if a == Aspect::Green && whole {
                        greens += 1;
                        if end - start < *ticks {
                            return Err(format!(
                                "tick {start}: group {g:?} green for only {} ticks, minimum {ticks}",
                                end - start
                            ));
                        }
                    }
                }
            }
            if greens == 0 {
                return Err("no complete green seen".to_owned());
            }
            Ok(format!("{greens} complete greens, each at least {ticks} ticks"))
        }
        Check::Switch { at: t, group, to } => {
            let now = at(rec, *t).ok_or_else(|| format!("tick {t}: no lamp state"))?;
            let before = t.checked_sub(1).and_then(|p| at(rec, p));
            match before {
                Some(b) if b.get(*group) != *to && now.get(*group) == *to => Ok(format!(
                    "tick {t}: group {group:?} {} -> {}",
                    aspect_name(b.get(*group)),
                    aspect_name(*to)
                )),
                _ => {
                    let nearest = runs(rec, *group)
                        .into_iter()
                        .skip(1)
                        .filter(|&(a, _, _, _)| a == *to)
                        .map(|(_, start, _, _)| start)
                        .min_by_key(|&start| start.abs_diff(*t));
                    Err(match nearest {
                        Some(st) => {
                            format!(
                                "group {group:?} switched to {} at tick {st}, expected tick {t}",
                                aspect_name(*to)
                            )
                        }
                        None => format!("group {group:?} never switched to {}", aspect_name(*to)),
                    })
                }
            }
        }
        Check::Changes { window, changes } => {
            let mut seen = Vec::new();
            let mut last: Option<(Aspect, Aspect)> = None;
            for t in window.clone() {
                let Some(l) = at(rec, t) else {
                    return Err(format!("tick {t}: no lamp state"));
                };
                if last != Some((l.a, l.b)) {
                    seen.push((t, l.a, l.b));
                    last = Some((l.a, l.b));
                }
            }
            let show = |v: &[(u32, Aspect, Aspect)]| {
                v.iter()
                    .map(|&(t, a, b)| format!("{t}: {} {}", aspect_name(a), aspect_name(b)))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            if &seen == changes {
                Ok(format!("changes {}", show(&seen)))
            } else {
                let first_diff = seen
                    .iter()
                    .zip(changes)
                    .position(|(a, b)| a != b)
                    .unwrap_or(seen.len().min(changes.len()));
                Err(format!(
                    "changes differ from #{}: seen [{}], expected [{}]",
                    first_diff + 1,
                    show(&seen),
                    show(changes)
                ))
            }
        }
        Check::Heartbeat { every, window } => {
            let ticks: Vec<u32> = rec
                .messages_of(node)
                .filter(|(t, m)| matches!(m, Message::Status(_)) && in_window(window, *t))
                .map(|(t, _)| t)
                .collect();
            // Any `every` consecutive ticks of the window hold a status: the gaps between the
            // tick before the window, each status tick and the tick after the window are at most
            // `every`.
            let mut prev = i64::from(window.start) - 1;
            for t in ticks.iter().map(|&t| i64::from(t)).chain(std::iter::once(i64::from(window.end))) {
                if t - prev > i64::from(*every) {
                    return Err(format!(
                        "no status frame in ticks {}..{} ({} ticks, at most {} allowed)",
                        prev + 1,
                        t,
                        t - prev - 1,
                        every - 1
                    ));
                }
                prev = t;
            }
            Ok(format!("{} status frames, at most {every} ticks apart", ticks.len()))
        }
        Check::Served { group, from, within } => {
            let until = from + within;
            (*from..=until)
                .find(|&t| at(rec, t).is_some_and(|l| l.get(*group) == Aspect::Green))
                .map(|t| format!("group {group:?} green at tick {t} ({} after {from})", t - from))
                .ok_or_else(|| format!("group {group:?} not green in ticks {from}..={until}"))
        }
        Check::FaultReport { code, detail, active, window } => {
            let mut others = Vec::new();
            for (t, m) in rec.messages_of(node) {
                if let Message::FaultReport(f) = m {
                    if f.code == *code
                        && f.active == *active
                        && detail.is_none_or(|d| d == f.detail)
                        && in_window(window, t)
                    {
                        return Ok(format!(
                            "tick {t}: {} detail {:#04x} {}",
                            fault_code_name(f.code),
                            f.detail,
                            if f.active { "raised" } else { "cleared" }
                        ));
                    }
                    others.push(format!(
                        "{t}: {} {:#04x} {}",
                        fault_code_name(f.code),
                        f.detail,
                        if f.active { "raised" } else { "cleared" }
                    ));
                }
            }
            Err(format!(
                "no {} report {} in ticks {}..{}{}",
                fault_code_name(*code),
                if *active { "raised" } else { "cleared" },
                window.start,
                window.end,
                if others.is_empty() {
                    String::new()
                } else {
                    format!(" (reports seen: {})", others.join(", "))
                }
            ))
        }
        Check::Status { window, mode, set, clear, all } => {
            let statuses: Vec<_> = rec
                .messages_of(node)
                .filter_map(|(t, m)| match m {
                    Message::Status(st) if in_window(window, t) => Some((t, *st)),
                    _ => None,
                })
                .collect();
            let ok = |st: &sotl_protocol::frames::status::Repr| {
                mode.is_none_or(|m| m == st.mode)
                    && st.faults.contains(*set)
                    && st.faults.bits() & clear.bits() == 0
            };
            let show = |st: &sotl_protocol::frames::status::Repr| {
                format!("mode {} faults {:#04x}", mode_name(st.mode), st.faults.bits())
            };
            let want = format!(
                "mode {}, flags {:#04x} set, {:#04x} clear",
                mode.map_or("any", mode_name),
                set.bits(),
                clear.bits()
            );
            if statuses.is_empty() {
                return Err(format!("no status frame in ticks {}..{}", window.start, window.end));
            }
            if *all {
                match statuses.iter().find(|(_, st)| !ok(st)) {
                    None => Ok(format!("all {} status frames: {want}", statuses.len())),
                    Some((t, st)) => Err(format!("tick {t}: status {}, expected {want}", show(st))),
                }
            } else {
                match statuses.iter().find(|(_, st)| ok(st)) {
                    Some((t, st)) => Ok(format!("tick {t}: status {}", show(st))),
                    None => Err(format!(
                        "none of {} status frames has {want} (last: {})",
                        statuses.len(),
                        statuses.last().map(|(_, st)| show(st)).unwrap_or_default()
                    )),
                }
            }
        }
        Check::Counters { until, crc_errors, sequence_errors, malformed } => {
            let last = rec
                .messages_of(node)
                .filter_map(|(t, m)| match m {
                    Message::Status(st) if t < *until => Some((t, *st)),
                    _ => None,
                })
                .last();
            let (t, st) = last.ok_or_else(|| format!("no status frame before tick {until}"))?;
            let got = (st.crc_errors, st.sequence_errors, st.malformed);
            let matches = crc_errors.is_none_or(|v| v == got.0)
                && sequence_errors.is_none_or(|v| v == got.1)
                && malformed.is_none_or(|v| v == got.2);
            let text = format!("tick {t}: crc {} sequence {} malformed {}", got.0, got.1, got.2);
            if matches {
                Ok(text)
            } else {
                let want = |v: &Option<u8>| v.map_or("any".to_owned(), |v| v.to_string());
                Err(format!(
                    "{text}, expected crc {} sequence {} malformed {}",
                    want(crc_errors),
                    want(sequence_errors),
                    want(malformed)
                ))
            }
        }
        Check::LocalLamps { window } => {
            let lamps: Vec<(u32, Lamps)> = rec
                .messages_of(node)
                .filter_map(|(t, m)| match m {
                    Message::LampState(l) if in_window(window, t) => Some((t, Lamps::of(l))),
                    _ => None,
                })
                .collect();
            if lamps.is_empty() {
                return Err(format!("no lamp state in ticks {}..{}", window.start, window.end));
            }
            match lamps.iter().find(|(_, l)| !l.local) {
                Some((t, _)) => Err(format!("tick {t}: lamp state without the local flag")),
                None => Ok(format!("{} local lamp states", lamps.len())),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    //! Each expectation on synthetic recordings: one that holds and one that does not.

    use sotl_protocol::frames::{fault_report, lamp_state, status};
    use sotl_protocol::{FaultCode, FaultFlags, Mode, Node, TickEcho};

    use super::*;
    use crate::recording::Received;

    const NODE: u8 = 7;

    /// A scenario of `ticks` ticks with the given `[[expect]]` tables.
    fn scenario(ticks: u32, expects: &str) -> Scenario {
        let text = format!(
            "[node]\nid = {NODE}\nmethod = \"sotl-phase\"\ninput = \"presence\"\n[run]\nticks = {ticks}\n{expects}"
        );
        Scenario::from_toml(&text, "synthetic").unwrap()
    }

    fn lamp_frame(t: u32, a: Aspect, b: Aspect, local: bool) -> Received {
        let r = lamp_state::Repr {
            node: Node::new(NODE).unwrap(),
            aspects: [a, b, Aspect::Red, Aspect::Red],
            tick: TickEcho::of(t),
            local,
            ..Default::default()
        };
        Received { tick: t, frame: r.emit(), message: Ok(Message::LampState(r)) }
    }

    /// A recording whose lamps follow `changes` (tick, A, B) over `ticks` ticks, one lamp frame
    /// per tick, `None` on the `gaps`.
    fn recording(ticks: u32, changes: &[(u32, Aspect, Aspect)], gaps: &[u32]) -> Recording {
        let mut rec = Recording { ticks, lamps: vec![None; ticks as usize], ..Recording::default() };
        for t in 0..ticks {
            if gaps.contains(&t) {
                rec.silent.push(t);
                continue;
            }
            let &(_, a, b) = changes.iter().rev().find(|c| c.0 <= t).unwrap();
            rec.lamps[t as usize] = Some(Lamps { a, b, local: false, fail_safe: false });
            rec.frames.push(lamp_frame(t, a, b, false));
        }
        rec
    }

    fn status_frame(t: u32, mode: Mode, faults: FaultFlags, crc: u8) -> Received {
        let r = status::Repr {
            node: Node::new(NODE).unwrap(),
            method: sotl_protocol::MethodCode::new(sotl_firmware::Method::SotlPhase.code()).unwrap(),
            mode,
            faults,
            crc_errors: crc,
            ..Default::default()
        };
        Received { tick: t, frame: r.emit(), message: Ok(Message::Status(r)) }
    }

    fn report_frame(t: u32, code: FaultCode, detail: u8, active: bool) -> Received {
        let r =
            fault_report::Repr { node: Node::new(NODE).unwrap(), code, detail, active, ..Default::default() };
        Received { tick: t, frame: r.emit(), message: Ok(Message::FaultReport(r)) }
    }

    /// The outcome of the scenario's only expectation (after the two harness checks).
    fn verdict(s: &Scenario, rec: &Recording) -> Outcome {
        let out = evaluate(s, rec);
        assert_eq!(out.len(), 3);
        out[2].clone()
    }

    use Aspect::{FlashingRed as F, Green as G, Red as R, Yellow as Y};

    const GOOD: [(u32, Aspect, Aspect); 5] = [(0, G, R), (20, Y, R), (21, R, G), (41, R, Y), (42, G, R)];

    #[test]
    fn harness_checks_unanswered_ticks_and_the_method() {
        let s = scenario(50, "[[expect]]\nkind = \"no-conflict\"\n");
        let mut rec = recording(50, &GOOD, &[]);
        let out = evaluate(&s, &rec);
        assert!(out[0].passed, "{out:?}");
        assert!(!out[1].passed, "no status frame at all");
        rec.frames.push(status_frame(9, Mode::Normal, FaultFlags::NONE, 0));
        rec.unanswered.push(30);
        let out = evaluate(&s, &rec);
        assert!(!out[0].passed && out[0].detail.contains("first 30"), "{out:?}");
        assert!(out[1].passed);
        let mut other = status::Repr { node: Node::new(NODE).unwrap(), ..Default::default() };
        other.method = sotl_protocol::MethodCode::new(0).unwrap();
        rec.frames.push(Received { tick: 19, frame: other.emit(), message: Ok(Message::Status(other)) });
        assert!(!evaluate(&s, &rec)[1].passed, "a status with another method");
    }

    #[test]
    fn no_conflict() {
        let s = scenario(50, "[[expect]]\nkind = \"no-conflict\"\n");
        let mut rec = recording(50, &GOOD, &[]);
        assert!(verdict(&s, &rec).passed);
        // A local lamp state (not in the timeline) with both green.
        rec.frames.push(lamp_frame(30, G, G, true));
        let v = verdict(&s, &rec);
        assert!(!v.passed && v.detail.contains("tick 30"), "{v:?}");
        assert!(!verdict(&s, &Recording { ticks: 50, lamps: vec![None; 50], ..Recording::default() }).passed);
    }

    #[test]
    fn yellow() {
        let s = scenario(50, "[[expect]]\nkind = \"yellow\"\nticks = 1\n");
        assert!(verdict(&s, &recording(50, &GOOD, &[])).passed);
        let long = [(0, G, R), (20, Y, R), (22, R, G)];
        assert!(verdict(&s, &recording(50, &long, &[])).detail.contains("2 ticks"));
        let skipped = [(0, G, R), (20, R, G)];
        assert!(verdict(&s, &recording(50, &skipped, &[])).detail.contains("without yellow"));
        let backwards = [(0, G, R), (20, Y, R), (21, G, R)];
        assert!(verdict(&s, &recording(50, &backwards, &[])).detail.contains("back to green"));
        let from_red = [(0, G, R), (20, Y, R), (21, R, G), (30, R, R), (31, R, Y)];
        assert!(!verdict(&s, &recording(50, &from_red, &[])).passed);
        // A yellow cut by a gap is not judged, but no complete yellow at all fails.
        let cut = [(0, G, R), (20, Y, R), (24, R, G)];
        assert!(!verdict(&s, &recording(50, &cut, &[21, 22, 23])).passed);
        // Lamps that differ across a gap (a bus silence) are no transition seen.
        let across = [(0, G, R), (20, Y, R), (21, R, G), (30, G, R)];
        assert!(verdict(&s, &recording(50, &across, &[28, 29, 30, 31])).passed);
        // Start-up flashing red to red is no yellow rule matter.
        let startup = [(0, F, F), (3, R, R), (5, G, R), (25, Y, R), (26, R, G)];
        assert!(verdict(&s, &recording(50, &startup, &[])).passed);
    }

    #[test]
    fn min_green() {
        let s = scenario(50, "[[expect]]\nkind = \"min-green\"\nticks = 20\n");
        assert!(verdict(&s, &recording(50, &GOOD, &[])).passed);
        let short = [(0, G, R), (20, Y, R), (21, R, G), (40, R, Y), (41, G, R)];
        let v = verdict(&s, &recording(50, &short, &[]));
        assert!(!v.passed && v.detail.contains("only 19"), "{v:?}");
        // The first green (its start unseen) and a green cut by a gap are not judged...
        let first_short = [(0, G, R), (5, Y, R), (6, R, G), (30, R, Y), (31, G, R)];
        assert!(verdict(&s, &recording(50, &first_short, &[])).passed);
        // ...and no complete green at all fails.
        assert!(!verdict(&s, &recording(50, &[(0, G, R)], &[])).passed);
    }

    #[test]
    fn switch() {
        let s = scenario(50, "[[expect]]\nkind = \"switch\"\nat = 20\ngroup = \"A\"\nto = \"yellow\"\n");
        assert!(verdict(&s, &recording(50, &GOOD, &[])).passed);
        let late = [(0, G, R), (21, Y, R), (22, R, G)];
        let v = verdict(&s, &recording(50, &late, &[]));
        assert!(!v.passed && v.detail.contains("at tick 21, expected tick 20"), "{v:?}");
        assert!(verdict(&s, &recording(50, &[(0, G, R)], &[])).detail.contains("never"));
        assert!(!verdict(&s, &recording(50, &GOOD, &[20])).passed, "no lamp state on the tick");
        let b = scenario(50, "[[expect]]\nkind = \"switch\"\nat = 21\ngroup = \"B\"\nto = \"green\"\n");
        assert!(verdict(&b, &recording(50, &GOOD, &[])).passed);
    }

    #[test]
    fn changes() {
        let s = scenario(
            50,
            "[[expect]]\nkind = \"changes\"\nuntil = 30\nchanges = [{ at = 0, a = \"green\", b = \"red\" }, \
             { at = 20, a = \"yellow\", b = \"red\" }, { at = 21, a = \"red\", b = \"green\" }]\n",
        );
        assert!(verdict(&s, &recording(50, &GOOD, &[])).passed, "changes after the window do not count");
        let extra = [(0, G, R), (10, G, G), (11, G, R), (20, Y, R), (21, R, G)];
        let v = verdict(&s, &recording(50, &extra, &[]));
        assert!(!v.passed && v.detail.contains("differ from #2"), "{v:?}");
        assert!(!verdict(&s, &recording(50, &GOOD, &[5])).passed, "a gap in the window");
    }

    #[test]
    fn heartbeat() {
        let s = scenario(30, "[[expect]]\nkind = \"heartbeat\"\nevery = 10\n");
        let mut rec = recording(30, &GOOD[..1], &[]);
        for t in [9, 19, 29] {
            rec.frames.push(status_frame(t, Mode::Normal, FaultFlags::NONE, 0));
        }
        assert!(verdict(&s, &rec).passed);
        let mut late = recording(30, &GOOD[..1], &[]);
        for t in [10, 19, 29] {
            late.frames.push(status_frame(t, Mode::Normal, FaultFlags::NONE, 0));
        }
        assert!(!verdict(&s, &late).passed, "ticks 0..=9 without a status");
        let mut gap = recording(30, &GOOD[..1], &[]);
        for t in [9, 20] {
            gap.frames.push(status_frame(t, Mode::Normal, FaultFlags::NONE, 0));
        }
        assert!(!verdict(&s, &gap).passed, "ticks 10..=19 without a status");
    }

    #[test]
    fn served() {
        let s = scenario(50, "[[expect]]\nkind = \"served\"\ngroup = \"B\"\nfrom = 5\nwithin = 16\n");
        assert!(verdict(&s, &recording(50, &GOOD, &[])).passed);
        let s = scenario(50, "[[expect]]\nkind = \"served\"\ngroup = \"B\"\nfrom = 5\nwithin = 15\n");
        let v = verdict(&s, &recording(50, &GOOD, &[]));
        assert!(!v.passed && v.detail.contains("5..=20"), "{v:?}");
    }

    #[test]
    fn fault_report() {
        let s = scenario(
            50,
            "[[expect]]\nkind = \"fault-report\"\ncode = \"detector-stuck-on\"\ndetail = 7\nfrom = 20\nuntil = 30\n",
        );
        let mut rec = recording(50, &GOOD, &[]);
        rec.frames.push(report_frame(25, FaultCode::DetectorStuckOn, 7, true));
        assert!(verdict(&s, &rec).passed);
        for (t, code, detail, active) in [
            (31, FaultCode::DetectorStuckOn, 7, true),
            (25, FaultCode::DetectorStuckOn, 6, true),
            (25, FaultCode::DetectorChatter, 7, true),
            (25, FaultCode::DetectorStuckOn, 7, false),
        ] {
            let mut rec = recording(50, &GOOD, &[]);
            rec.frames.push(report_frame(t, code, detail, active));
            let v = verdict(&s, &rec);
            assert!(!v.passed && v.detail.contains("reports seen"), "{t} {code:?} {detail} {active}: {v:?}");
        }
    }

    #[test]
    fn status() {
        let any = scenario(
            50,
            "[[expect]]\nkind = \"status\"\nfrom = 10\nuntil = 40\nmode = \"local\"\nfaults = [\"sync-lost\"]\n",
        );
        let all = scenario(
            50,
            "[[expect]]\nkind = \"status\"\nfrom = 10\nclear = [\"detector\"]\nmatch = \"all\"\n",
        );
        let mut rec = recording(50, &GOOD, &[]);
        rec.frames.push(status_frame(9, Mode::Local, FaultFlags::SYNC_LOST | FaultFlags::DETECTOR, 0));
        rec.frames.push(status_frame(19, Mode::Normal, FaultFlags::NONE, 0));
        assert!(!verdict(&any, &rec).passed, "the local status is outside the window");
        assert!(verdict(&all, &rec).passed);
        rec.frames.push(status_frame(29, Mode::Local, FaultFlags::SYNC_LOST | FaultFlags::DETECTOR, 0));
        assert!(verdict(&any, &rec).passed);
        let v = verdict(&all, &rec);
        assert!(!v.passed && v.detail.contains("tick 29"), "{v:?}");
        assert!(!verdict(&all, &recording(50, &GOOD, &[])).passed, "no status at all");
    }

    #[test]
    fn counters() {
        let s = scenario(50, "[[expect]]\nkind = \"counters\"\nuntil = 30\ncrc_errors = 2\n");
        let mut rec = recording(50, &GOOD, &[]);
        rec.frames.push(status_frame(19, Mode::Normal, FaultFlags::NONE, 1));
        rec.frames.push(status_frame(29, Mode::Normal, FaultFlags::NONE, 2));
        rec.frames.push(status_frame(39, Mode::Normal, FaultFlags::NONE, 5));
        assert!(verdict(&s, &rec).passed, "the last status before tick 30");
        rec.frames.remove(rec.frames.len() - 2);
        let v = verdict(&s, &rec);
        assert!(!v.passed && v.detail.contains("crc 1"), "{v:?}");
        assert!(!verdict(&s, &recording(50, &GOOD, &[])).passed);
    }

    #[test]
    fn local_lamps() {
        let s = scenario(50, "[[expect]]\nkind = \"local-lamps\"\nfrom = 20\nuntil = 30\n");
        let gaps: Vec<u32> = (20..30).collect();
        let mut rec = recording(50, &GOOD, &gaps);
        assert!(!verdict(&s, &rec).passed, "nothing during the silence");
        rec.frames.push(lamp_frame(22, R, G, true));
        assert!(verdict(&s, &rec).passed);
        rec.frames.push(lamp_frame(23, R, G, false));
        assert!(!verdict(&s, &rec).passed, "a lamp state without local");
    }
}
