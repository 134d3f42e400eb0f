//! A SUMO light as a site: its controlled links and static program turned into signal groups,
//! conflicts, intergreens and phases.
//!
//! - **Signal groups**: the signal indices whose state columns are identical across the whole
//!   program (they always show the same lamp). Indices never green are unserved, not a group.
//! - **Phases**: the program's green phases (some index green, none yellow or red-yellow), with
//!   their `minDur`/`maxDur` as minimum and maximum green. Phases with the same groups merge.
//! - **Conflicts**: two groups shown green together, both `G`, do not conflict; green together
//!   with one of them yielding (`g`), they are a permissive pair; never green together, they
//!   are forbidden (the safe reading: the program never lets them run together).
//! - **Intergreens**: from the end of group i's green to the start of group j's, as the program
//!   times it (the shortest over the cycle); a group's yellow is its `y` run, its red clearance
//!   the rest of its shortest intergreen. A pair the program never sequences directly gets the
//!   leaving group's yellow plus red clearance.

use std::collections::BTreeMap;

use sotl_firmware::site::Conflict;

use crate::error::SumoError;
use crate::traci::traffic_light::{Link, Program};

/// A signal group of a light.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GroupSpec {
    /// `L` and its signal indices: `L2-3`.
    pub name: String,
    /// Its signal indices.
    pub signals: Vec<usize>,
    /// The incoming lanes of its links, sorted.
    pub lanes: Vec<String>,
    /// Yellow, milliseconds.
    pub yellow_ms: u32,
    /// Red clearance after the yellow, milliseconds.
    pub red_clearance_ms: u32,
}

/// A phase of a light: groups green together.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PhaseSpec {
    /// `p` and the program's phase index: `p0`.
    pub name: String,
    /// Group indices, ascending.
    pub groups: Vec<usize>,
    /// Minimum green, milliseconds.
    pub min_green_ms: u32,
    /// Maximum green, milliseconds (`None`: unbounded).
    pub max_green_ms: Option<u32>,
    /// The program's phase index.
    pub program_index: usize,
}

/// A light as a site, before validation.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LightSite {
    /// The light's id.
    pub light: String,
    /// The control tick, milliseconds (the simulation step).
    pub tick_ms: u32,
    /// Signal groups.
    pub groups: Vec<GroupSpec>,
    /// Phases in program order.
    pub phases: Vec<PhaseSpec>,
    /// Conflict per pair of groups (symmetric, `None` on the diagonal).
    pub conflicts: Vec<Vec<Conflict>>,
    /// Intergreen per forbidden ordered pair `(from, to)`, milliseconds.
    pub intergreens: BTreeMap<(usize, usize), u32>,
    /// Signal indices the program never shows green.
    pub unserved: Vec<usize>,
    /// The number of signal indices.
    pub signals: usize,
}

/// What a state character shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Shows {
    Green,
    Yielding,
    Yellow,
    RedYellow,
    Red,
    Off,
}

impl Shows {
    fn of(c: u8) -> Option<Shows> {
        Some(match c {
            b'G' => Shows::Green,
            b'g' => Shows::Yielding,
            b'y' | b'Y' => Shows::Yellow,
            b'u' => Shows::RedYellow,
            b'r' | b'R' | b's' => Shows::Red,
            b'o' | b'O' => Shows::Off,
            _ => return None,
        })
    }

    const fn is_green(self) -> bool {
        matches!(self, Shows::Green | Shows::Yielding)
    }
}

impl LightSite {
    /// Builds the site of light `light` from its `links` (per signal index) and `program`, at a
    /// control tick of `tick_ms` (every time is rounded up to whole ticks).
    ///
    /// # Errors
    /// [`SumoError::Program`] for a program this cannot read: no phase, states of another
    /// length than the links, an unknown state character, a green that turns red without yellow,
    /// a conflicting green started during a yellow, or a group green only in transitions.
    pub fn from_program(
        light: &str,
        links: &[Vec<Link>],
        program: &Program,
        tick_ms: u32,
    ) -> Result<LightSite, SumoError> {
        let fail = |detail: String| SumoError::Program { light: light.to_owned(), detail };
        let n = links.len();
        if program.phases.is_empty() {
            return Err(fail(format!("program `{}` has no phase", program.id)));
        }
        let mut table: Vec<Vec<Shows>> = Vec::with_capacity(program.phases.len());
        for (k, phase) in program.phases.iter().enumerate() {
            if phase.state.len() != n {
                return Err(fail(format!(
                    "phase {k} state `{}` has {} signals, the light {n}",
                    phase.state,
                    phase.state.len()
                )));
            }
            let row = phase
                .state
                .bytes()
                .map(|c| {
                    Shows::of(c)
                        .ok_or_else(|| fail(format!("phase {k}: unknown state character `{}`", c as char)))
                })
                .collect::<Result<Vec<_>, _>>()?;
            table.push(row);
        }
        let durations: Vec<u32> = program.phases.iter().map(|p| round_up_ms(p.duration, tick_ms)).collect();

        // Groups: identical columns.
        let mut columns: BTreeMap<String, usize> = BTreeMap::new();
        let mut members: Vec<Vec<usize>> = Vec::new();
        let mut unserved = Vec::new();
        for i in 0..n {
            if !table.iter().any(|row| row[i].is_green()) {
                unserved.push(i);
                continue;
            }
            let column: String = program.phases.iter().map(|p| char::from(p.state.as_bytes()[i])).collect();
            let next = members.len();
            let g = *columns.entry(column).or_insert(next);
            if g == next {
                members.push(Vec::new());
            }
            members[g].push(i);
        }
        let shows = |g: usize, k: usize| table[k][members[g][0]];
        let green = |g: usize, k: usize| shows(g, k).is_green();
        let groups_n = members.len();
        let phases_n = table.len();

        // Conflicts.
        let mut conflicts = vec![vec![Conflict::None; groups_n]; groups_n];
        for a in 0..groups_n {
            for b in (a + 1)..groups_n {
                let mut together = false;
                let mut both_priority = false;
                for k in 0..phases_n {
                    if green(a, k) && green(b, k) {
                        together = true;
                        both_priority |= shows(a, k) == Shows::Green && shows(b, k) == Shows::Green;
                    }
                }
                let c = match (together, both_priority) {
                    (false, _) => Conflict::Forbidden,
                    (true, false) => Conflict::Permissive,
                    (true, true) => Conflict::None,
                };
                conflicts[a][b] = c;
                conflicts[b][a] = c;
            }
        }

        // Ends of green, yellows and the intergreens the program times.
        let ends = |g: usize| (0..phases_n).filter(move |&k| green(g, k) && !green(g, (k + 1) % phases_n));
        let mut yellows = Vec::with_capacity(groups_n);
        for g in 0..groups_n {
            let mut yellow: Option<u32> = None;
            for k in ends(g) {
                let mut run = 0;
                let mut m = (k + 1) % phases_n;
                while shows(g, m) == Shows::Yellow && m != k {
                    run += durations[m];
                    m = (m + 1) % phases_n;
                }
                if run == 0 {
                    return Err(fail(format!(
                        "group {} turns from green (phase {k}) to {:?} without yellow",
                        group_name(&members[g]),
                        shows(g, (k + 1) % phases_n)
                    )));
                }
                yellow = Some(yellow.map_or(run, |y: u32| y.min(run)));
            }
            yellows.push(yellow);
        }
        let mut observed: BTreeMap<(usize, usize), u32> = BTreeMap::new();
        for i in 0..groups_n {
            for j in 0..groups_n {
                if conflicts[i][j] != Conflict::Forbidden {
                    continue;
                }
                for k in ends(i) {
                    let mut acc = 0u32;
                    for step in 1..=phases_n {
                        let m = (k + step) % phases_n;
                        if green(j, m) {
                            let e = observed.entry((i, j)).or_insert(acc);
                            *e = (*e).min(acc);
                            break;
                        }
                        if green(i, m) {
                            break;
                        }
                        acc += durations[m];
                    }
                }
            }
        }
        let default_yellow = yellows.iter().flatten().copied().min().unwrap_or(round_up_ms(3.0, tick_ms));
        let yellow_of = |g: usize| yellows[g].unwrap_or(default_yellow);
        for (&(i, j), &ig) in &observed {
            if ig < yellow_of(i) {
                return Err(fail(format!(
                    "group {} turns green {ig} ms after {}'s green ends, inside its {} ms yellow",
                    group_name(&members[j]),
                    group_name(&members[i]),
                    yellow_of(i)
                )));
            }
        }
        let red_clearance: Vec<u32> = (0..groups_n)
            .map(|i| {
                observed
                    .iter()
                    .filter(|((from, _), _)| *from == i)
                    .map(|(_, ig)| ig - yellow_of(i))
                    .min()
                    .unwrap_or(0)
            })
            .collect();
        let mut intergreens = BTreeMap::new();
        for i in 0..groups_n {
            for j in 0..groups_n {
                if conflicts[i][j] == Conflict::Forbidden {
                    let ig = observed.get(&(i, j)).copied().unwrap_or(yellow_of(i) + red_clearance[i]);
                    intergreens.insert((i, j), ig);
                }
            }
        }

        // Phases: green, no clearance shown; the same groups merge.
        let mut phases: Vec<PhaseSpec> = Vec::new();
        for (k, row) in table.iter().enumerate() {
            let transition = row.iter().any(|s| matches!(s, Shows::Yellow | Shows::RedYellow));
            let groups: Vec<usize> = (0..groups_n).filter(|&g| green(g, k)).collect();
            if transition || groups.is_empty() {
                continue;
            }
            let p = &program.phases[k];
            let min = round_up_ms(if p.min_dur > 0.0 { p.min_dur } else { p.duration }, tick_ms).max(tick_ms);
            let max =
                (p.max_dur > 0.0 && p.max_dur < 1.0e6).then(|| round_up_ms(p.max_dur, tick_ms).max(min));
            if let Some(same) = phases.iter_mut().find(|q| q.groups == groups) {
                same.min_green_ms = same.min_green_ms.min(min);
                same.max_green_ms = same.max_green_ms.zip(max).map(|(a, b)| a.max(b));
                continue;
            }
            phases.push(PhaseSpec {
                name: format!("p{k}"),
                groups,
                min_green_ms: min,
                max_green_ms: max,
                program_index: k,
            });
        }
        for g in 0..groups_n {
            if !phases.iter().any(|p| p.groups.contains(&g)) {
                return Err(fail(format!(
                    "group {} is green only in transition phases",
                    group_name(&members[g])
                )));
            }
        }

        let groups = members
            .iter()
            .enumerate()
            .map(|(g, signals)| {
                let mut lanes: Vec<String> =
                    signals.iter().flat_map(|&i| links[i].iter().map(|l| l.incoming.clone())).collect();
                lanes.sort();
                lanes.dedup();
                GroupSpec {
                    name: group_name(signals),
                    signals: signals.clone(),
                    lanes,
                    yellow_ms: yellow_of(g),
                    red_clearance_ms: red_clearance[g],
                }
            })
            .collect();
        Ok(LightSite {
            light: light.to_owned(),
            tick_ms,
            groups,
            phases,
            conflicts,
            intergreens,
            unserved,
            signals: n,
        })
    }

    /// The forbidden pairs, `a < b`.
    pub fn forbidden_pairs(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        let n = self.groups.len();
        (0..n)
            .flat_map(move |a| ((a + 1)..n).map(move |b| (a, b)))
            .filter(|&(a, b)| self.conflicts[a][b] == Conflict::Forbidden)
    }
}

fn group_name(signals: &[usize]) -> String {
    let parts: Vec<String> = signals.iter().map(usize::to_string).collect();
    format!("L{}", parts.join("-"))
}

/// Seconds to milliseconds, rounded up to whole ticks of `tick_ms`.
#[must_use]
pub fn round_up_ms(seconds: f64, tick_ms: u32) -> u32 {
    let ms = (seconds * 1000.0).round().max(0.0);
    let tick = f64::from(tick_ms.max(1));
    let ticks = (ms / tick).ceil();
    (ticks * tick).min(f64::from(u32::MAX / 2)) as u32
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::traci::traffic_light::ProgramPhase;

    fn link(lane: &str) -> Vec<Link> {
        vec![Link { incoming: lane.into(), outgoing: "out_0".into(), via: String::new() }]
    }

    fn program(phases: &[(f64, &str)]) -> Program {
        Program {
            id: "0".into(),
            phases: phases
                .iter()
                .map(|&(d, s)| ProgramPhase { duration: d, state: s.into(), min_dur: d, max_dur: d })
                .collect(),
        }
    }

    /// The one-way grid's light: two links from the south-bound lane, two from the east-bound.
    fn grid_light() -> LightSite {
        let links = [link("B2B1_0"), link("B2B1_0"), link("A1B1_0"), link("A1B1_0")];
        let p = program(&[
            (39.0, "GGrr"),
            (4.0, "yyrr"),
            (2.0, "rrrr"),
            (39.0, "rrGG"),
            (4.0, "rryy"),
            (2.0, "rrrr"),
        ]);
        LightSite::from_program("B1", &links, &p, 1000).unwrap_or_else(|e| panic!("{e}"))
    }

    #[test]
    fn identical_columns_form_one_group_and_green_phases_are_the_phases() {
        let site = grid_light();
        let names: Vec<&str> = site.groups.iter().map(|g| g.name.as_str()).collect();
        assert_eq!(names, ["L0-1", "L2-3"]);
        assert_eq!(site.groups[0].lanes, ["B2B1_0"]);
        assert_eq!(site.phases.len(), 2);
        assert_eq!((site.phases[1].groups.as_slice(), site.phases[1].min_green_ms), ([1].as_slice(), 39_000));
    }

    #[test]
    fn yellow_and_all_red_phases_give_the_intergreens() {
        let site = grid_light();
        assert_eq!(site.conflicts[0][1], Conflict::Forbidden);
        assert_eq!(site.intergreens.get(&(0, 1)), Some(&6000));
        assert_eq!((site.groups[1].yellow_ms, site.groups[1].red_clearance_ms), (4000, 2000));
    }

    #[test]
    fn a_yielding_movement_green_with_its_opposing_through_is_permissive() {
        let links = [link("n_0"), link("n_0"), link("s_0"), link("e_0")];
        let p = program(&[(30.0, "Gggr"), (3.0, "yyyr"), (30.0, "rrrG"), (3.0, "rrry")]);
        let site = LightSite::from_program("J", &links, &p, 1000).unwrap_or_else(|e| panic!("{e}"));
        // Groups: L0 (G), L1-2 (g g), L3.
        assert_eq!(site.groups.len(), 3);
        assert_eq!(site.conflicts[0][1], Conflict::Permissive);
        assert_eq!(site.conflicts[0][2], Conflict::Forbidden);
    }

    #[test]
    fn a_green_that_turns_red_without_yellow_is_refused() {
        let links = [link("a_0"), link("b_0")];
        let p = program(&[(30.0, "Gr"), (30.0, "rG"), (3.0, "ry")]);
        let err = LightSite::from_program("J", &links, &p, 1000);
        assert!(
            matches!(err, Err(SumoError::Program { ref detail, .. }) if detail.contains("without yellow")),
            "{err:?}"
        );
    }

    #[test]
    fn a_state_of_the_wrong_length_is_refused() {
        let err = LightSite::from_program("J", &[link("a_0")], &program(&[(30.0, "Gr")]), 1000);
        assert!(
            matches!(err, Err(SumoError::Program { ref detail, .. }) if detail.contains("2 signals, the light 1"))
        );
    }

    #[test]
    fn a_never_green_index_is_unserved() {
        let links = [link("a_0"), link("b_0"), link("c_0")];
        let p = program(&[(30.0, "Grr"), (3.0, "yrr"), (30.0, "rGr"), (3.0, "ryr")]);
        let site = LightSite::from_program("J", &links, &p, 1000).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!((site.groups.len(), site.unserved.as_slice()), (2, [2].as_slice()));
    }

    #[test]
    fn times_round_up_to_the_tick() {
        assert_eq!(round_up_ms(3.0, 1000), 3000);
        assert_eq!(round_up_ms(3.2, 1000), 4000);
        assert_eq!(round_up_ms(3.2, 100), 3200);
    }
}
