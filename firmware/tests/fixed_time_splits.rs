//! The fixed-time plans (marching, optim, no-corr) on the shipped sites keep within the site's
//! timing: no phase's green outlasts the phase's own maximum green, so a cycle over many short
//! phases comes round in minutes, and every pedestrian group with a standing call walks within
//! a cycle and a split, with the field profile's parameters (the paper's, times ticks per
//! second). With `p` per phase whatever the site says, the NEMA site's cycle was 11 minutes and
//! a site self-test of 300 s saw two of its four pedestrian groups never walk.

mod support;

use sotl_firmware::FixedRng;
use sotl_firmware::phase_control::PhaseCycle;
use sotl_firmware::site::{GroupId, Indication, Intersection};
use sotl_firmware::{Instant, Method, Params, PhaseController, Site, SiteDemand, Ticks};
use support::sites::shipped_sites;

/// The paper's parameters scaled to `site`'s tick, as a field cabinet runs them.
fn field_params(site: &Intersection) -> Params {
    let k = 1000 / site.tick().millis();
    let p = Params::PAPER;
    Params {
        period: Ticks(p.period.get() * k),
        theta: p.theta * k,
        phi_min: Ticks(p.phi_min.get() * k),
        cutoff_min_green: Ticks(p.cutoff_min_green.get() * k),
        yellow: Ticks(p.yellow.get() * k),
        all_red: Ticks(p.all_red.get() * k),
        max_green: Some(Ticks(60 * k)),
        ..p
    }
}

#[test]
fn no_fixed_plan_holds_a_green_past_its_phases_maximum_green() {
    for (name, file) in shipped_sites() {
        let site = &file.intersection;
        let params = field_params(site);
        let c: PhaseController = PhaseController::new(
            Method::Marching,
            params,
            site,
            Site::default(),
            Instant(0),
            &mut FixedRng(0),
        )
        .unwrap();
        let program = c.timing().program();
        let splits = PhaseCycle::paper_splits(program, &params);
        for (k, (split, phase)) in splits.iter().zip(program.phases()).enumerate() {
            let id = sotl_firmware::site::PhaseId(k as u8);
            let next = program.following(id);
            let change = program.transition(id, next).get();
            let green = split.get() - change;
            let shortest = program.shortest_green(id, next).get();
            if let Some(max) = phase.max_green {
                assert!(
                    green <= max.get().max(shortest),
                    "{name}: phase {k}'s fixed-time green is {green} ticks, its maximum green {}",
                    max.get()
                );
            } else {
                // No maximum green of its own (the paper's crossing): `p`, as the two-group plan.
                assert_eq!(split.get(), params.period.get().max(shortest + change), "{name}: phase {k}");
            }
        }
    }
}

#[test]
fn every_called_pedestrian_group_walks_within_one_fixed_time_cycle() {
    for (name, file) in shipped_sites() {
        let site = &file.intersection;
        let params = field_params(site);
        let pedestrians: Vec<GroupId> = (0..site.groups().len())
            .map(|g| GroupId(g as u8))
            .filter(|g| site.group(*g).unwrap().is_pedestrian())
            .collect();
        for method in [Method::Marching, Method::Optim, Method::NoCorr] {
            for seed in [0u32, 0x4000_0000, 0x8000_0000, 0xC000_0000, 0xFFFF_FFFF] {
                let mut c: PhaseController = PhaseController::new(
                    method,
                    params,
                    site,
                    Site::default(),
                    Instant(0),
                    &mut FixedRng(seed),
                )
                .unwrap();
                let program = c.timing().program();
                let splits = PhaseCycle::paper_splits(program, &params);
                let cycle: u32 = splits.iter().map(|s| s.get()).sum();
                // The plan may join inside a green it cannot add a walk to: one cycle after the
                // split it joined in (the fixed-time service bound of tests/phase_sites.rs).
                let bound = cycle + splits.iter().map(|s| s.get()).max().unwrap_or(0);
                // A call on every pedestrian group, every tick.
                let demand = pedestrians.iter().fold(SiteDemand::NONE, |d, g| d.with_call(*g));
                let mut walked = vec![false; site.groups().len()];
                for t in 0..bound {
                    let lamps = c.step(Instant(t), &demand);
                    for (g, i) in lamps.as_slice().iter().enumerate() {
                        walked[g] |= *i == Indication::Walk;
                    }
                }
                for g in &pedestrians {
                    assert!(
                        walked[g.index()],
                        "{name}: {} (offset draw {seed:#x}): pedestrian group {} never walked in {bound} ticks (a cycle of {cycle})",
                        method.name(),
                        g.0
                    );
                }
            }
        }
    }
}
