//! `LampRules::for_site` is the rule set the site property tests judge with
//! (`support/sites.rs`, written apart from it), for every shipped site, and it refuses a
//! conflict and a shortened yellow on a site's lamps.

mod support;

use sotl_firmware::lamp_sequence::{LampRules, Violation, site_aspect, site_shown};
use sotl_firmware::site::Indication;
use support::sites::{aspect_id, lamp_rules, shipped_sites};

#[test]
fn the_rule_set_of_every_shipped_site_is_the_property_tests_judge() {
    for (name, site) in shipped_sites() {
        assert_eq!(LampRules::<32>::for_site(&site.intersection), lamp_rules(&site.intersection), "{name}");
    }
    for i in [
        Indication::Red,
        Indication::Yellow,
        Indication::Green,
        Indication::FlashingRed,
        Indication::RedYellow,
        Indication::Walk,
        Indication::FlashingDontWalk,
        Indication::DontWalk,
        Indication::FlashingYellow,
        Indication::Dark,
    ] {
        assert_eq!(site_aspect(i), aspect_id(i), "{i:?}");
    }
}

#[test]
fn a_sites_rule_set_refuses_two_forbidden_groups_green_and_a_short_yellow() {
    let (_, site) = shipped_sites().into_iter().find(|(name, _)| name == "four-phase.toml").unwrap();
    let (n_t, e_t) = (site.group("N_T").unwrap(), site.group("E_T").unwrap());
    let rest: Vec<Indication> = site
        .intersection
        .groups()
        .iter()
        .map(|g| if g.is_pedestrian() { Indication::DontWalk } else { Indication::Red })
        .collect();
    let mut rules = LampRules::<32>::for_site(&site.intersection);
    rules.observe(site_shown(&rest)).unwrap();
    let mut both = rest.clone();
    both[n_t.index()] = Indication::Green;
    both[e_t.index()] = Indication::Green;
    assert!(matches!(rules.observe(site_shown(&both)), Err(Violation::Conflict { .. })));

    let mut rules = LampRules::<32>::for_site(&site.intersection);
    let mut lamps = rest.clone();
    lamps[n_t.index()] = Indication::Green;
    // The first green's start is not seen: its length is not judged; then one tick of yellow.
    rules.observe(site_shown(&lamps)).unwrap();
    lamps[n_t.index()] = Indication::Yellow;
    rules.observe(site_shown(&lamps)).unwrap();
    assert!(matches!(rules.observe(site_shown(&rest)), Err(Violation::TooShort { .. })), "a 0.1 s yellow");
}
