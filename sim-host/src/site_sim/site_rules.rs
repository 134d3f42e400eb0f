//! The lamp-sequence rule set configured from a site's data: the judge of every tick's lamps.
//!
//! Each group's head follows its kind's sequence (vehicle red → [red-yellow →] green → yellow →
//! red, pedestrian don't walk → walk → flashing don't walk → don't walk) with its exact yellow,
//! red-yellow and flashing don't walk, a green (walk) at least the shortest minimum green of
//! its phases (and a walk at least the group's walk); each forbidden pair conflicts, with a
//! clearance of its intergreen less the leaving group's own clearance (the red from its last
//! permissive tick to the other's first). It is the rule set the firmware's site property tests
//! use (`firmware/tests/support/sites.rs`), built here without panics.

use sotl_firmware::Ticks;
use sotl_firmware::lamp_sequence::{
    AspectId, AspectRule, AspectSet, AspectTable, Conflicts, LampRules, Role,
};
use sotl_firmware::site::{Conflict, GroupId, GroupKind, Indication, Intersection, Millis};

/// Groups the rule set holds: the site model's default capacity.
pub const HEADS: usize = 32;

/// The aspect id of each indication in the rule set's tables.
#[must_use]
pub const fn aspect_id(i: Indication) -> AspectId {
    AspectId(match i {
        Indication::Red => 0,
        Indication::Yellow => 1,
        Indication::Green => 2,
        Indication::FlashingRed => 3,
        Indication::RedYellow => 4,
        Indication::Walk => 5,
        Indication::FlashingDontWalk => 6,
        Indication::DontWalk => 7,
        // No table has these aspects: the rule set reports them as unknown.
        Indication::FlashingYellow | Indication::Dark => 8,
    })
}

fn rule(name: &'static str, role: Role, min: u32, max: Option<u32>, next: &[Indication]) -> AspectRule {
    let ids: Vec<AspectId> = next.iter().map(|i| aspect_id(*i)).collect();
    AspectRule { name, role, min: Ticks(min), max: max.map(Ticks), next: AspectSet::of(&ids) }
}

fn ticks<const G: usize, const P: usize, const L: usize>(site: &Intersection<G, P, L>, time: Millis) -> u32 {
    site.tick().ticks(time).map_or(0, |t| t.get())
}

/// The aspect table of group `g` of `site`.
fn head<const G: usize, const P: usize, const L: usize>(
    site: &Intersection<G, P, L>,
    g: GroupId,
) -> AspectTable {
    let min_green = site
        .phases()
        .iter()
        .filter(|p| p.groups.contains(g))
        .map(|p| ticks(site, p.min_green))
        .min()
        .unwrap_or(0);
    let mut rules = [None; 8];
    let mut put = |i: Indication, r: AspectRule| {
        if let Some(slot) = rules.get_mut(usize::from(aspect_id(i).0)) {
            *slot = Some(r);
        }
    };
    match site.group(g).map(|group| group.kind) {
        Some(GroupKind::Vehicle(v)) => {
            let y = ticks(site, v.yellow);
            put(Indication::Yellow, rule("yellow", Role::Permissive, y, Some(y), &[Indication::Red]));
            put(Indication::Green, rule("green", Role::Permissive, min_green, None, &[Indication::Yellow]));
            put(Indication::FlashingRed, rule("flashing red", Role::Flash, 0, None, &[Indication::Red]));
            if let Some(ry) = v.red_yellow {
                let ry = ticks(site, ry);
                put(Indication::Red, rule("red", Role::Stop, 0, None, &[Indication::RedYellow]));
                put(
                    Indication::RedYellow,
                    rule("red-yellow", Role::Stop, ry, Some(ry), &[Indication::Green]),
                );
            } else {
                put(Indication::Red, rule("red", Role::Stop, 0, None, &[Indication::Green]));
            }
        }
        Some(GroupKind::Pedestrian(p)) => {
            let (walk, fdw) = (ticks(site, p.walk), ticks(site, p.flashing_dont_walk));
            put(Indication::DontWalk, rule("don't walk", Role::Stop, 0, None, &[Indication::Walk]));
            put(
                Indication::Walk,
                rule("walk", Role::Permissive, walk.max(min_green), None, &[Indication::FlashingDontWalk]),
            );
            put(
                Indication::FlashingDontWalk,
                rule("flashing don't walk", Role::Permissive, fdw, Some(fdw), &[Indication::DontWalk]),
            );
        }
        None => return AspectTable::vehicle(Ticks(1), Ticks(1)),
    }
    AspectTable::new(rules)
}

/// The rule set of `site` for [`HEADS`] heads; heads beyond the site's groups stay red.
#[must_use]
pub fn site_rules<const G: usize, const P: usize, const L: usize>(
    site: &Intersection<G, P, L>,
) -> LampRules<HEADS> {
    let n = site.groups().len().min(HEADS);
    let id = |i: usize| GroupId(u8::try_from(i).unwrap_or(u8::MAX));
    let heads: [AspectTable; HEADS] =
        std::array::from_fn(
            |g| if g < n { head(site, id(g)) } else { AspectTable::vehicle(Ticks(1), Ticks(1)) },
        );
    let gap = |from: GroupId, to: GroupId| {
        let intergreen = site.intergreen(from, to).map_or(0, |t| ticks(site, t));
        let clearance = site.group(from).map_or(0, |g| ticks(site, g.clearance()));
        Ticks(intergreen.saturating_sub(clearance))
    };
    let mut conflicts = Conflicts::<HEADS>::none();
    for i in 0..n {
        for j in i + 1..n {
            let (a, b) = (id(i), id(j));
            if site.conflict(a, b) == Some(Conflict::Forbidden) {
                conflicts = conflicts.with_pair(i, j, gap(a, b), gap(b, a)).unwrap_or(conflicts);
            }
        }
    }
    LampRules::new(heads, conflicts, Ticks(0))
}

/// The rule set's view of a tick's lamps (groups beyond the site's shown red).
#[must_use]
pub fn shown(lamps: &[Indication]) -> [AspectId; HEADS] {
    let mut ids = [aspect_id(Indication::Red); HEADS];
    for (id, lamp) in ids.iter_mut().zip(lamps) {
        *id = aspect_id(*lamp);
    }
    ids
}
