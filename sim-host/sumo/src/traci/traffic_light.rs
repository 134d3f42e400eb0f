//! Traffic-light variables: get (`0xA2`) controlled lanes, controlled links, state, phase and
//! the complete program definition; set (`0xC2`) the red-yellow-green state.

use crate::traci::error::TraciError;
use crate::traci::value::Value;

/// Get a traffic-light variable.
pub const CMD_GET: u8 = 0xA2;
/// Set a traffic-light variable.
pub const CMD_SET: u8 = 0xC2;
/// The red-yellow-green state string (get and set).
pub const VAR_STATE: u8 = 0x20;
/// The lanes controlled, one per link.
pub const VAR_CONTROLLED_LANES: u8 = 0x26;
/// The links controlled, per signal index.
pub const VAR_CONTROLLED_LINKS: u8 = 0x27;
/// The current phase index.
pub const VAR_PHASE: u8 = 0x28;
/// The id of the program the light runs.
pub const VAR_CURRENT_PROGRAM: u8 = 0x29;
/// Every program of the light.
pub const VAR_COMPLETE_DEFINITION: u8 = 0x2B;
/// The id list of the domain (object id ignored).
pub const VAR_ID_LIST: u8 = 0x00;

/// One link of a signal index: the incoming lane, the outgoing lane and the internal lane.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Link {
    /// The lane the link leaves.
    pub incoming: String,
    /// The lane it enters.
    pub outgoing: String,
    /// The junction-internal lane ("" when none).
    pub via: String,
}

/// A phase of a program.
#[derive(Clone, Debug, PartialEq)]
pub struct ProgramPhase {
    /// Seconds.
    pub duration: f64,
    /// One character per signal index (`G g y r u o O s`).
    pub state: String,
    /// Minimum duration, seconds.
    pub min_dur: f64,
    /// Maximum duration, seconds.
    pub max_dur: f64,
}

/// One program of a light.
#[derive(Clone, Debug, PartialEq)]
pub struct Program {
    /// Program id (`0` for netconvert's).
    pub id: String,
    /// The phases in cycle order.
    pub phases: Vec<ProgramPhase>,
}

/// Parses controlled links: a compound of the signal count, then per signal its link count and
/// one string list `[incoming, outgoing, via]` per link.
///
/// # Errors
/// [`TraciError::WrongType`] or [`TraciError::Shape`] for another structure.
pub fn controlled_links(value: &Value) -> Result<Vec<Vec<Link>>, TraciError> {
    let items = value.as_compound("controlled links")?;
    let mut it = items.iter();
    let n = count(it.next(), "controlled links signal count")?;
    let mut signals = Vec::with_capacity(n.min(items.len()));
    for _ in 0..n {
        let k = count(it.next(), "controlled links link count")?;
        let mut links = Vec::with_capacity(k.min(items.len()));
        for _ in 0..k {
            let lanes = next(it.next(), "controlled link")?.as_string_list("controlled link")?;
            match lanes {
                [incoming, outgoing, via] => {
                    links.push(Link {
                        incoming: incoming.clone(),
                        outgoing: outgoing.clone(),
                        via: via.clone(),
                    });
                }
                other => {
                    return Err(TraciError::Shape {
                        what: "controlled link",
                        detail: format!("{} lanes, expected 3", other.len()),
                    });
                }
            }
        }
        signals.push(links);
    }
    extra(it.next(), "controlled links")?;
    Ok(signals)
}

/// Parses the complete definition: a compound holding per program a compound
/// `(id, type, current phase, phases, parameters)`, each phase
/// `(duration, state, minDur, maxDur, next, name)`.
///
/// # Errors
/// [`TraciError::WrongType`] or [`TraciError::Shape`] for another structure.
pub fn programs(value: &Value) -> Result<Vec<Program>, TraciError> {
    let items = value.as_compound("program definition")?;
    let mut out = Vec::with_capacity(items.len());
    for item in items {
        let logic = item.as_compound("program")?;
        let [id, _kind, _current, phases, _params] = logic else {
            return Err(TraciError::Shape {
                what: "program",
                detail: format!("{} fields, expected 5", logic.len()),
            });
        };
        let mut program = Program { id: id.as_str("program id")?.to_owned(), phases: Vec::new() };
        for phase in phases.as_compound("phases")? {
            let fields = phase.as_compound("phase")?;
            let [duration, state, min_dur, max_dur, _next, _name] = fields else {
                return Err(TraciError::Shape {
                    what: "phase",
                    detail: format!("{} fields, expected 6", fields.len()),
                });
            };
            program.phases.push(ProgramPhase {
                duration: duration.as_double("phase duration")?,
                state: state.as_str("phase state")?.to_owned(),
                min_dur: min_dur.as_double("phase minDur")?,
                max_dur: max_dur.as_double("phase maxDur")?,
            });
        }
        out.push(program);
    }
    Ok(out)
}

fn next<'a>(v: Option<&'a Value>, what: &'static str) -> Result<&'a Value, TraciError> {
    v.ok_or(TraciError::Shape { what, detail: "missing".into() })
}

fn count(v: Option<&Value>, what: &'static str) -> Result<usize, TraciError> {
    let n = next(v, what)?.as_int(what)?;
    usize::try_from(n).map_err(|_| TraciError::NegativeLength { what, value: n })
}

fn extra(v: Option<&Value>, what: &'static str) -> Result<(), TraciError> {
    match v {
        None => Ok(()),
        Some(v) => Err(TraciError::Shape { what, detail: format!("unexpected trailing item {v:?}") }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::traci::reader::Reader;

    /// The start of SUMO 1.28's controlled links of a netgenerate junction: 2 signals.
    fn links_value() -> Value {
        let link = |a: &str, b: &str, c: &str| Value::StringList(vec![a.into(), b.into(), c.into()]);
        Value::Compound(vec![
            Value::Int(2),
            Value::Int(1),
            link("B2B1_0", "B1A1_0", ":B1_0_0"),
            Value::Int(1),
            link("B2B1_0", "B1B0_0", ":B1_1_0"),
        ])
    }

    #[test]
    fn controlled_links_read_per_signal_index() {
        let links = controlled_links(&links_value()).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(links.len(), 2);
        assert_eq!(links[1][0].outgoing, "B1B0_0");
        // And from the bytes SUMO sends (type 0x0F, item count, then typed items).
        let mut bytes = Vec::new();
        assert!(links_value().emit(&mut bytes).is_ok());
        assert_eq!(&bytes[..10], &[0x0F, 0, 0, 0, 5, 0x09, 0, 0, 0, 2]);
        let back = Value::read(&mut Reader::new(&bytes), "links").unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(controlled_links(&back).ok(), Some(links));
    }

    #[test]
    fn a_link_with_two_lanes_is_refused() {
        let v = Value::Compound(vec![
            Value::Int(1),
            Value::Int(1),
            Value::StringList(vec!["a".into(), "b".into()]),
        ]);
        assert!(matches!(controlled_links(&v), Err(TraciError::Shape { what: "controlled link", .. })));
    }

    #[test]
    fn links_promising_more_signals_than_they_hold_are_refused() {
        let v = Value::Compound(vec![Value::Int(3), Value::Int(0)]);
        assert!(matches!(controlled_links(&v), Err(TraciError::Shape { .. })));
    }

    #[test]
    fn a_program_definition_reads_its_phases() {
        let phase = |d: f64, s: &str| {
            Value::Compound(vec![
                Value::Double(d),
                Value::String(s.into()),
                Value::Double(d),
                Value::Double(d),
                Value::Compound(vec![]),
                Value::String(String::new()),
            ])
        };
        // As SUMO 1.28 sends it: the outer compound's count is the number of programs.
        let v = Value::Compound(vec![Value::Compound(vec![
            Value::String("0".into()),
            Value::Int(0),
            Value::Int(0),
            Value::Compound(vec![phase(42.0, "GGrr"), phase(3.0, "yyrr")]),
            Value::Compound(vec![]),
        ])]);
        let p = programs(&v).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(p[0].id, "0");
        assert_eq!(
            p[0].phases[1],
            ProgramPhase { duration: 3.0, state: "yyrr".into(), min_dur: 3.0, max_dur: 3.0 }
        );
    }

    #[test]
    fn a_phase_with_missing_fields_is_refused() {
        let v = Value::Compound(vec![Value::Compound(vec![
            Value::String("0".into()),
            Value::Int(0),
            Value::Int(0),
            Value::Compound(vec![Value::Compound(vec![Value::Double(1.0)])]),
            Value::Compound(vec![]),
        ])]);
        assert!(matches!(programs(&v), Err(TraciError::Shape { what: "phase", .. })));
    }
}
