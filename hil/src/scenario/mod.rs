//! Scenario files: the node under test's configuration, the detector timeline, injected faults
//! and expectations, read from TOML (see `hil/README.md` for the format) and compiled into a
//! per-tick [`TickPlan`].
//!
//! Every mistake in a file is a typed [`ScenarioError`], never a panic: unknown keys, methods or
//! names, ticks outside the run, overlapping spans, keys that do not fit their kind, and
//! configurations the firmware itself refuses.

pub mod error;
pub mod expect;
pub mod file;
pub mod names;
pub mod span;

use std::path::Path;

use sotl_firmware::Method;
use sotl_firmware_node::node::{DetectorSource, Node, NodeConfig};
use sotl_protocol::{Group, LoopBits, LoopKind, Node as NodeId, ZoneCounts};

pub use error::ScenarioError;
pub use expect::{Check, Expectation};
use file::File;
use span::Span;

/// The longest run a scenario may ask for (the plan holds one entry per tick).
pub const MAX_TICKS: u32 = 1_000_000;

/// Where the node's detector data comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Input {
    /// LoopPresence frames: presence per loop; the node's loop detector derives the counts.
    Presence,
    /// DetectorCounts frames: zone counts.
    Counts,
}

/// The node under test, as configured by the scenario.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct NodeSpec {
    /// Its address.
    pub id: NodeId,
    /// Its method.
    pub method: Method,
    /// Its detector input.
    pub input: Input,
    /// The `key=value` arguments of `sotl_firmware_node::args` that configure it: what a board is
    /// booted with, and what the in-process node is built from.
    pub args: Vec<String>,
    /// The configuration those arguments give.
    pub config: NodeConfig,
}

/// Length and timing of a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RunSpec {
    /// Ticks played, `0..ticks`.
    pub ticks: u32,
    /// How long a silent tick lasts, ms (device time).
    pub tick_ms: u32,
    /// How long to wait for a tick's lamp state, ms.
    pub reply_timeout_ms: u32,
}

/// Which stream an injected frame fault hits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stream {
    /// The master's sync.
    Sync,
    /// The node's detector frames.
    Detector,
}

/// What the harness sends on one tick.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TickPlan {
    /// Bus silence: nothing is sent on this tick; the harness listens for `tick_ms`.
    pub silent: bool,
    /// The detector frame is withheld (missing detector frames).
    pub withhold_detector: bool,
    /// Loop presence (input `presence`), after stuck-on and chatter faults.
    pub presence: LoopBits,
    /// Card-reported loop faults.
    pub loop_fault: LoopBits,
    /// The card-fault bit.
    pub card_fault: bool,
    /// Zone counts of A and B (input `counts`).
    pub counts: [ZoneCounts; 2],
    /// Send a sync with a bad CRC (and the flash order) before the real one.
    pub corrupt_sync: bool,
    /// Send a detector frame with a bad CRC (and every loop occupied) before the real one.
    pub corrupt_detector: bool,
    /// Send the sync of this many frames ago again before the real one.
    pub replay_sync: Option<u32>,
    /// Send the detector frame of this many frames ago again before the real one.
    pub replay_detector: Option<u32>,
    /// Send a 7-byte frame on the node's detector id before the real one.
    pub malformed: bool,
}

/// A checked scenario, ready to play.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Scenario {
    /// Its name.
    pub name: String,
    /// What it shows.
    pub description: String,
    /// A test of the harness: some expectation is deliberately wrong and must fail.
    pub must_fail: bool,
    /// The node under test.
    pub node: NodeSpec,
    /// The run.
    pub run: RunSpec,
    /// What to send on each tick, `plan[t]` for tick `t`.
    pub plan: Vec<TickPlan>,
    /// What must be seen.
    pub expectations: Vec<Expectation>,
}

fn node_args(n: &file::NodeTable, what: &str) -> Result<Vec<String>, ScenarioError> {
    let mut args = vec![format!("node={}", n.id), format!("method={}", n.method)];
    args.push(match n.input.as_str() {
        "presence" => "detectors=presence".to_owned(),
        "counts" => "detectors=counts".to_owned(),
        other => {
            return Err(ScenarioError::UnknownName {
                what: what.to_owned(),
                key: "input",
                value: other.to_owned(),
                known: "presence, counts",
            });
        }
    });
    let mut push = |key: &str, v: Option<u32>| {
        if let Some(v) = v {
            args.push(format!("{key}={v}"));
        }
    };
    push("heartbeat", n.heartbeat_ticks);
    push("sync-timeout-ms", n.sync_timeout_ms);
    push("detector-timeout-ms", n.detector_timeout_ms);
    let p = &n.params;
    push("period", p.period);
    push("theta", p.theta);
    push("phi-min", p.phi_min);
    push("omega", p.omega);
    push("mu", p.mu);
    push("lambda", p.lambda);
    push("cutoff-min-green", p.cutoff_min_green);
    push("yellow", p.yellow);
    push("all-red", p.all_red);
    push("max-green", p.max_green);
    push("startup-flash", n.startup.as_ref().map(|s| s.flash));
    push("startup-all-red", n.startup.as_ref().map(|s| s.all_red));
    let l = &n.loops;
    push("max-presence", l.max_presence);
    push("no-activity", l.no_activity);
    push("chatter-window", l.chatter_window);
    push("chatter-limit", l.chatter_limit);
    Ok(args)
}

fn node_spec(n: &file::NodeTable) -> Result<NodeSpec, ScenarioError> {
    let what = "[node]";
    let method: Method = n.method.parse().map_err(|_| ScenarioError::UnknownMethod {
        name: n.method.clone(),
        known: Method::ALL.map(Method::name).join(", "),
    })?;
    let id = NodeId::new(n.id).filter(|id| !id.is_master()).ok_or_else(|| ScenarioError::Invalid {
        what: what.to_owned(),
        why: format!("id {} is not a node address 1..=127", n.id),
    })?;
    let args = node_args(n, what)?;
    let config = sotl_firmware_node::args::parse(args.iter().map(String::as_str)).map_err(|(i, e)| {
        ScenarioError::Config(format!("{}: {e}", args.get(i).map_or("?", String::as_str)))
    })?;
    Node::new(&config).map_err(|e| ScenarioError::Config(e.to_string()))?;
    let input =
        if config.detectors == DetectorSource::DetectorCounts { Input::Counts } else { Input::Presence };
    Ok(NodeSpec { id, method, input, args, config })
}

/// Spans grouped by a key, then checked for overlaps within each group.
fn no_overlaps_by<K: PartialEq>(spans: &[(K, String, Span)]) -> Result<(), ScenarioError> {
    for (i, (k, label, a)) in spans.iter().enumerate() {
        for (k2, other, b) in spans.iter().skip(i + 1) {
            if k == k2
                && let Some((first, second)) = a.overlap(b)
            {
                return Err(ScenarioError::Overlap { what: format!("{label} and {other}"), first, second });
            }
        }
    }
    Ok(())
}

fn set_bit(bits: &mut LoopBits, group: Group, kind: LoopKind, on: bool) {
    bits.set(group, kind, on);
}

impl Scenario {
    /// Reads and checks a scenario file; the name defaults to the file stem.
    ///
    /// # Errors
    /// [`ScenarioError::Io`] when the file cannot be read, any other variant for its content.
    pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
        let text = std::fs::read_to_string(path)
            .map_err(|source| ScenarioError::Io { path: path.to_owned(), source })?;
        let stem =
            path.file_stem().map_or_else(|| "scenario".to_owned(), |s| s.to_string_lossy().into_owned());
        Scenario::from_toml(&text, &stem)
    }

    /// Parses and checks a scenario from TOML text; `default_name` names it when the file does not.
    ///
    /// # Errors
    /// The first [`ScenarioError`] found.
    pub fn from_toml(text: &str, default_name: &str) -> Result<Scenario, ScenarioError> {
        let f: File = toml::from_str(text).map_err(|e| ScenarioError::Syntax { message: e.to_string() })?;
        Scenario::from_file(f, default_name)
    }

    fn from_file(f: File, default_name: &str) -> Result<Scenario, ScenarioError> {
        let must_fail = match f.harness_check.as_deref() {
            None => false,
            Some("must-fail") => true,
            Some(other) => {
                return Err(ScenarioError::UnknownName {
                    what: "harness_check".to_owned(),
                    key: "harness_check",
                    value: other.to_owned(),
                    known: "must-fail",
                });
            }
        };
        let node = node_spec(&f.node)?;
        let ticks = f.run.ticks;
        if !(1..=MAX_TICKS).contains(&ticks) {
            return Err(ScenarioError::Invalid {
                what: "[run]".to_owned(),
                why: format!("ticks must be 1..={MAX_TICKS}, not {ticks}"),
            });
        }
        let detector_timeout = node.config.detector_timeout_ms;
        let run = RunSpec {
            ticks,
            tick_ms: f.run.tick_ms.unwrap_or(100),
            reply_timeout_ms: f.run.reply_timeout_ms.unwrap_or(detector_timeout.saturating_add(3000)),
        };
        if run.reply_timeout_ms <= detector_timeout {
            return Err(ScenarioError::Invalid {
                what: "[run]".to_owned(),
                why: format!(
                    "reply_timeout_ms {} must exceed the node's detector_timeout_ms {detector_timeout}",
                    run.reply_timeout_ms
                ),
            });
        }
        let mut plan = vec![TickPlan::default(); ticks as usize];

        // Detector timeline.
        match node.input {
            Input::Presence if !f.counts.is_empty() => {
                return Err(ScenarioError::Invalid {
                    what: "[[counts]]".to_owned(),
                    why: "zone counts need node.input = \"counts\"".to_owned(),
                });
            }
            Input::Counts if !f.presence.is_empty() => {
                return Err(ScenarioError::Invalid {
                    what: "[[presence]]".to_owned(),
                    why: "loop presence needs node.input = \"presence\"".to_owned(),
                });
            }
            _ => {}
        }
        let mut spans = Vec::new();
        for (i, p) in f.presence.iter().enumerate() {
            let what = format!("presence #{} ({} {})", i + 1, p.approach, p.loop_);
            let g = names::group(&what, &p.approach)?;
            let k = names::loop_kind(&what, &p.loop_)?;
            let span = Span::compile(&p.span(), ticks, &what)?;
            for (t, tp) in plan.iter_mut().enumerate() {
                if span.contains(t as u32) {
                    set_bit(&mut tp.presence, g, k, true);
                }
            }
            spans.push(((g, k), what, span));
        }
        no_overlaps_by(&spans)?;
        let mut spans = Vec::new();
        for (i, c) in f.counts.iter().enumerate() {
            let what = format!("counts #{} ({})", i + 1, c.approach);
            let g = names::group(&what, &c.approach)?;
            let span = Span::compile(&c.span(), ticks, &what)?;
            let z = ZoneCounts::saturating(c.approaching, c.near, c.stopped);
            if (z.approaching(), z.near(), z.stopped()) != (c.approaching, c.near, c.stopped) {
                return Err(ScenarioError::Invalid {
                    what,
                    why: format!(
                        "counts above the wire's range (approaching and stopped <= {}, near <= {})",
                        ZoneCounts::MAX_APPROACHING,
                        ZoneCounts::MAX_NEAR
                    ),
                });
            }
            for (t, tp) in plan.iter_mut().enumerate() {
                if span.contains(t as u32)
                    && let Some(slot) = tp.counts.get_mut(g.index())
                {
                    *slot = z;
                }
            }
            spans.push((g, what, span));
        }
        no_overlaps_by(&spans)?;

        // Faults.
        let mut fault_spans: Vec<(String, String, Span)> = Vec::new();
        for (i, fault) in f.fault.iter().enumerate() {
            let what = format!("fault #{} ({})", i + 1, fault.kind);
            let span = Span::compile(&fault.span(), ticks, &what)?;
            let invalid = |why: &str| ScenarioError::Invalid { what: what.clone(), why: why.to_owned() };
            let needs_presence = |tp: &str| {
                if node.input == Input::Presence {
                    Ok(())
                } else {
                    Err(invalid(&format!("{tp} needs node.input = \"presence\" (a loop-detector card)")))
                }
            };
            let target = || -> Result<(Group, LoopKind), ScenarioError> {
                let a = fault
                    .approach
                    .as_deref()
                    .ok_or(ScenarioError::Missing { what: what.clone(), key: "approach" })?;
                let l = fault
                    .loop_
                    .as_deref()
                    .ok_or(ScenarioError::Missing { what: what.clone(), key: "loop" })?;
                Ok((names::group(&what, a)?, names::loop_kind(&what, l)?))
            };
            let no_target = || {
                if fault.approach.is_some() || fault.loop_.is_some() {
                    Err(invalid("approach/loop do not apply to this kind"))
                } else {
                    Ok(())
                }
            };
            let stream = || -> Result<Stream, ScenarioError> {
                match fault.frame.as_deref() {
                    Some("sync") => Ok(Stream::Sync),
                    Some("detector") => Ok(Stream::Detector),
                    Some(other) => Err(ScenarioError::UnknownName {
                        what: what.clone(),
                        key: "frame",
                        value: other.to_owned(),
                        known: "sync, detector",
                    }),
                    None => Err(ScenarioError::Missing { what: what.clone(), key: "frame" }),
                }
            };
            if fault.frame.is_some() && !matches!(fault.kind.as_str(), "corrupt-crc" | "replay") {
                return Err(invalid("frame applies to corrupt-crc and replay only"));
            }
            if fault.age.is_some() && fault.kind != "replay" {
                return Err(invalid("age applies to replay only"));
            }
            let ticks_of = |span: &Span| (0..ticks).filter(|&t| span.contains(t)).collect::<Vec<_>>();
            let key = match fault.kind.as_str() {
                "stuck-on" | "chatter" | "loop-fault" => {
                    needs_presence(&fault.kind)?;
                    let (g, k) = target()?;
                    for t in ticks_of(&span) {
                        let tp = &mut plan[t as usize];
                        match fault.kind.as_str() {
                            "stuck-on" => set_bit(&mut tp.presence, g, k, true),
                            "chatter" => {
                                let first =
                                    span.ranges().iter().find(|r| r.contains(&t)).map_or(t, |r| r.start);
                                set_bit(&mut tp.presence, g, k, (t - first) % 2 == 0);
                            }
                            _ => set_bit(&mut tp.loop_fault, g, k, true),
                        }
                    }
                    format!(
                        "{} {g:?} {k:?}",
                        if fault.kind == "loop-fault" { "loop-fault" } else { "presence" }
                    )
                }
                "card-fault" => {
                    needs_presence("card-fault")?;
                    no_target()?;
                    for t in ticks_of(&span) {
                        plan[t as usize].card_fault = true;
                    }
                    "card-fault".to_owned()
                }
                "missing-detector" | "bus-silence" | "malformed" => {
                    no_target()?;
                    for t in ticks_of(&span) {
                        let tp = &mut plan[t as usize];
                        match fault.kind.as_str() {
                            "missing-detector" => tp.withhold_detector = true,
                            "bus-silence" => tp.silent = true,
                            _ => tp.malformed = true,
                        }
                    }
                    if fault.kind == "bus-silence" && span.contains(ticks - 1) {
                        return Err(invalid(
                            "a bus silence must end before the last tick (its sync ends the run)",
                        ));
                    }
                    fault.kind.clone()
                }
                "corrupt-crc" | "replay" => {
                    no_target()?;
                    let s = stream()?;
                    let age = if fault.kind == "replay" {
                        let age = fault.age.unwrap_or(1);
                        if !(1..=15).contains(&age) {
                            return Err(invalid("age must be 1..=15 frames"));
                        }
                        Some(age)
                    } else {
                        None
                    };
                    for t in ticks_of(&span) {
                        if age.is_some_and(|a| a > t) {
                            return Err(invalid(&format!("tick {t}: fewer than age frames sent before it")));
                        }
                        let tp = &mut plan[t as usize];
                        match (s, age) {
                            (Stream::Sync, None) => tp.corrupt_sync = true,
                            (Stream::Detector, None) => tp.corrupt_detector = true,
                            (Stream::Sync, a) => tp.replay_sync = a,
                            (Stream::Detector, a) => tp.replay_detector = a,
                        }
                    }
                    format!("{} {s:?}", fault.kind)
                }
                other => {
                    return Err(ScenarioError::UnknownName {
                        what,
                        key: "kind",
                        value: other.to_owned(),
                        known: "stuck-on, chatter, card-fault, loop-fault, missing-detector, bus-silence, \
                                corrupt-crc, replay, malformed",
                    });
                }
            };
            fault_spans.push((key, what, span));
        }
        no_overlaps_by(&fault_spans)?;
        // Expectations.
        let mut expectations = Vec::with_capacity(f.expect.len());
        let mut per_kind = std::collections::BTreeMap::<String, usize>::new();
        for (i, e) in f.expect.iter().enumerate() {
            let check = expect::compile(i, e, ticks, &node.config)?;
            let n = per_kind.entry(e.kind.clone()).or_default();
            *n += 1;
            let name = e.name.clone().unwrap_or_else(|| format!("{} #{n}", e.kind));
            if expectations.iter().any(|x: &Expectation| x.name == name) {
                return Err(ScenarioError::Invalid {
                    what: format!("expect #{} ({})", i + 1, e.kind),
                    why: format!("name {name:?} used twice"),
                });
            }
            if e.deliberately_wrong && !must_fail {
                return Err(ScenarioError::Invalid {
                    what: format!("expect #{} ({})", i + 1, e.kind),
                    why: "deliberately_wrong needs harness_check = \"must-fail\"".to_owned(),
                });
            }
            expectations.push(Expectation { name, deliberately_wrong: e.deliberately_wrong, check });
        }
        if expectations.is_empty() {
            return Err(ScenarioError::Missing { what: "scenario".to_owned(), key: "expect" });
        }
        Ok(Scenario {
            name: f.name.unwrap_or_else(|| default_name.to_owned()),
            description: f.description.unwrap_or_default(),
            must_fail,
            node,
            run,
            plan,
            expectations,
        })
    }
}

#[cfg(test)]
mod tests;
