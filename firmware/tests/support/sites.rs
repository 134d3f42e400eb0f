//! The shipped sites and an independent judge of a site's lamps: the lamp-sequence rule set
//! configured from the site's data, plus per-pair intergreen, conflict, clearance and service
//! checks written apart from the phase timing.
#![allow(dead_code)]

use std::path::PathBuf;

use sotl_firmware::Ticks;
use sotl_firmware::lamp_sequence::{
    AspectId, AspectRule, AspectSet, AspectTable, Conflicts, LampRules, Role,
};
use sotl_firmware::site::{Conflict, GroupId, GroupKind, Indication, Intersection};

/// Every `firmware/sites/*.toml`, read and validated, with its file name.
pub fn shipped_sites() -> Vec<(String, sotl_site_file::SiteFile)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("sites");
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    paths.sort();
    assert!(paths.len() >= 4, "the four shipped sites are in {}", dir.display());
    paths
        .into_iter()
        .map(|p| {
            (p.file_name().unwrap().to_string_lossy().into_owned(), sotl_site_file::read_path(&p).unwrap())
        })
        .collect()
}

/// `ms` in ticks of the site (validated sites keep every time on the tick).
pub fn ticks(site: &Intersection, ms: u32) -> u32 {
    let tick = site.tick().millis();
    assert_eq!(ms % tick, 0);
    ms / tick
}

/// The longest change on `site`: its longest intergreen, clearance and red-yellow, plus a tick.
pub fn longest_change(site: &Intersection) -> u32 {
    let n = site.groups().len();
    let mut ig = 0;
    for i in 0..n {
        for j in 0..n {
            if let Some(t) = site.intergreen(GroupId(i as u8), GroupId(j as u8)) {
                ig = ig.max(ticks(site, t.0));
            }
        }
    }
    let clearance = site.groups().iter().map(|g| ticks(site, g.clearance().0)).max().unwrap();
    let red_yellow = site
        .groups()
        .iter()
        .map(|g| match g.kind {
            GroupKind::Vehicle(v) => v.red_yellow.map_or(0, |r| ticks(site, r.0)),
            GroupKind::Pedestrian(_) => 0,
        })
        .max()
        .unwrap();
    ig + clearance + red_yellow + 1
}

/// The aspect id of each indication in the rule set's tables (the firmware's own mapping: the
/// tests rebuild the rules, not the numbering).
pub use sotl_firmware::lamp_sequence::site_aspect as aspect_id;

fn rule(name: &'static str, role: Role, min: u32, max: Option<u32>, next: &[Indication]) -> AspectRule {
    let ids: Vec<AspectId> = next.iter().map(|i| aspect_id(*i)).collect();
    AspectRule { name, role, min: Ticks(min), max: max.map(Ticks), next: AspectSet::of(&ids) }
}

/// The aspect table of group `g`: its sequence, an exact clearance and red-yellow, the walk and
/// the shortest minimum green among its phases.
pub fn head(site: &Intersection, g: GroupId) -> AspectTable {
    let group = site.group(g).unwrap();
    let min_green = site
        .phases()
        .iter()
        .filter(|p| p.groups.contains(g))
        .map(|p| ticks(site, p.min_green.0))
        .min()
        .unwrap();
    let mut rules = [None; sotl_firmware::lamp_sequence::MAX_ASPECTS];
    let mut put = |i: Indication, r: AspectRule| rules[usize::from(aspect_id(i).0)] = Some(r);
    match group.kind {
        GroupKind::Vehicle(v) => {
            let y = ticks(site, v.yellow.0);
            put(Indication::Yellow, rule("yellow", Role::Permissive, y, Some(y), &[Indication::Red]));
            put(Indication::Green, rule("green", Role::Permissive, min_green, None, &[Indication::Yellow]));
            put(Indication::FlashingRed, rule("flashing red", Role::Flash, 0, None, &[Indication::Red]));
            // No shipped site has a flashing-yellow-arrow group: a main-street group may flash
            // yellow, a flash aspect left to red.
            assert_eq!(v.permissive_display, sotl_firmware::site::PermissiveDisplay::Green);
            if group.flash == sotl_firmware::site::FlashMode::Yellow {
                put(
                    Indication::FlashingYellow,
                    rule("flashing yellow", Role::Flash, 0, None, &[Indication::Red]),
                );
            }
            match v.red_yellow {
                Some(ry) => {
                    let ry = ticks(site, ry.0);
                    put(Indication::Red, rule("red", Role::Stop, 0, None, &[Indication::RedYellow]));
                    put(
                        Indication::RedYellow,
                        rule("red-yellow", Role::Stop, ry, Some(ry), &[Indication::Green]),
                    );
                }
                None => put(Indication::Red, rule("red", Role::Stop, 0, None, &[Indication::Green])),
            }
        }
        GroupKind::Pedestrian(p) => {
            let (walk, fdw) = (ticks(site, p.walk.0), ticks(site, p.flashing_dont_walk.0));
            put(Indication::DontWalk, rule("don't walk", Role::Stop, 0, None, &[Indication::Walk]));
            put(Indication::Dark, rule("dark", Role::Flash, 0, None, &[Indication::DontWalk]));
            put(
                Indication::Walk,
                rule("walk", Role::Permissive, walk.max(min_green), None, &[Indication::FlashingDontWalk]),
            );
            put(
                Indication::FlashingDontWalk,
                rule("flashing don't walk", Role::Permissive, fdw, Some(fdw), &[Indication::DontWalk]),
            );
        }
    }
    AspectTable::new(rules)
}

/// The rule set of `site` for 32 heads: each forbidden pair conflicts with a clearance of its
/// intergreen less the leaving group's clearance (the red between its last permissive tick and
/// the other's first); heads beyond the site's groups stay red.
pub fn lamp_rules(site: &Intersection) -> LampRules<32> {
    let n = site.groups().len();
    let spare = AspectTable::vehicle(Ticks(1), Ticks(1));
    let heads: [AspectTable; 32] =
        std::array::from_fn(|g| if g < n { head(site, GroupId(g as u8)) } else { spare });
    let mut conflicts = Conflicts::<32>::none();
    for i in 0..n {
        for j in i + 1..n {
            let (a, b) = (GroupId(i as u8), GroupId(j as u8));
            if site.conflict(a, b) == Some(Conflict::Forbidden) {
                let gap = |from: GroupId, to: GroupId| {
                    let ig = ticks(site, site.intergreen(from, to).unwrap().0);
                    Ticks(ig - ticks(site, site.group(from).unwrap().clearance().0))
                };
                conflicts = conflicts.with_pair(i, j, gap(a, b), gap(b, a)).unwrap();
            }
        }
    }
    LampRules::new(heads, conflicts, Ticks(0))
}

/// True for the indications of a group's go (where its green starts and its intergreens are
/// counted from when it ends).
pub fn is_go(i: Indication) -> bool {
    matches!(i, Indication::Green | Indication::Walk | Indication::FlashingYellow)
}

/// Tick-by-tick judge of a site's lamps, independent of the phase timing.
pub struct Judge<'a> {
    site: &'a Intersection,
    rules: LampRules<32>,
    before: Option<Vec<Indication>>,
    /// Tick each group's last go ended (its first tick out of go).
    go_end: Vec<Option<u32>>,
    /// Tick each group's current clearance began.
    clearance_start: Vec<Option<u32>>,
}

impl<'a> Judge<'a> {
    pub fn new(site: &'a Intersection) -> Judge<'a> {
        let n = site.groups().len();
        Judge {
            site,
            rules: lamp_rules(site),
            before: None,
            go_end: vec![None; n],
            clearance_start: vec![None; n],
        }
    }

    /// Checks tick `t`'s lamps.
    pub fn observe(&mut self, t: u32, shown: &[Indication]) -> Result<(), String> {
        let site = self.site;
        let n = site.groups().len();
        assert_eq!(shown.len(), n);
        let mut ids = [aspect_id(Indication::Red); 32];
        for (id, s) in ids.iter_mut().zip(shown) {
            *id = aspect_id(*s);
        }
        self.rules.observe(ids).map_err(|v| format!("tick {t}: rule set: {v}"))?;
        for i in 0..n {
            for j in i + 1..n {
                let (a, b) = (GroupId(i as u8), GroupId(j as u8));
                if site.conflict(a, b) == Some(Conflict::Forbidden)
                    && shown[i].lets_traffic_in()
                    && shown[j].lets_traffic_in()
                {
                    return Err(format!(
                        "tick {t}: forbidden {a} and {b} both {:?}/{:?}",
                        shown[i], shown[j]
                    ));
                }
            }
        }
        if let Some(before) = self.before.take() {
            for g in 0..n {
                let id = GroupId(g as u8);
                let (was, now) = (before[g], shown[g]);
                if is_go(was) && !is_go(now) {
                    self.go_end[g] = Some(t);
                }
                if matches!(now, Indication::Yellow | Indication::FlashingDontWalk) && was != now {
                    self.clearance_start[g] = Some(t);
                }
                if matches!(was, Indication::Yellow | Indication::FlashingDontWalk) && was != now {
                    let clearance = ticks(site, site.group(id).unwrap().clearance().0);
                    if let Some(start) = self.clearance_start[g]
                        && t - start < clearance
                    {
                        return Err(format!("tick {t}: {id}'s {was:?} lasted {} < {clearance}", t - start));
                    }
                }
                if !is_go(was) && is_go(now) {
                    for (i, other) in shown.iter().enumerate() {
                        let from = GroupId(i as u8);
                        let Some(ig) = site.intergreen(from, id) else { continue };
                        let ig = ticks(site, ig.0);
                        if is_go(*other) {
                            continue; // a permissive partner green together: no change between them
                        }
                        if let Some(end) = self.go_end[i]
                            && t - end < ig
                        {
                            return Err(format!(
                                "tick {t}: {id} green {} ticks after {from}'s ended, intergreen {ig}",
                                t - end
                            ));
                        }
                    }
                }
            }
        }
        self.before = Some(shown.to_vec());
        Ok(())
    }
}
