//! The phase controller's event log on every shipped site (`firmware/sites/*.toml`), against
//! its own lamp series: every head change appears once, in order, under its primary event
//! (green 1, yellow 8, end of yellow 9, red-yellow 0, walk 21, flashing don't walk 22, don't
//! walk 23), and every vehicle green's end has one counted termination (4, 5 or 6) carrying the
//! controller's reason, then 7.

mod support;

use sotl_firmware::FixedRng;
use sotl_firmware::event_log::{Event, EventCode, LogTime, primary_code};
use sotl_firmware::site::{GroupId, Indication};
use sotl_firmware::{ApproachDemand, Instant, Method, Params, PhaseController, Site, SiteDemand, Ticks};
use support::sites::shipped_sites;

const PARAMS: Params = Params { max_green: Some(Ticks(60)), ..Params::PAPER };

#[test]
fn every_head_change_on_every_shipped_site_is_logged_once_in_order() {
    for (name, file) in shipped_sites() {
        let site = &file.intersection;
        for (m, method) in Method::ALL.into_iter().enumerate() {
            let mut c: PhaseController =
                PhaseController::new(method, PARAMS, site, Site::default(), Instant(0), &mut FixedRng(7))
                    .unwrap();
            let mut log = c.lamp_log();
            let n = site.groups().len();
            let mut before: Vec<Indication> = site
                .groups()
                .iter()
                .map(|g| if g.is_pedestrian() { Indication::DontWalk } else { Indication::Red })
                .collect();
            let mut expected = vec![Vec::new(); n];
            let mut events: Vec<Event> = Vec::new();
            let mut greens_ended = 0;
            let mut draw = 0x9e37_79b9_u32.wrapping_mul(m as u32 + 1);
            for t in 0..4_000u32 {
                let mut demand = SiteDemand::NONE;
                for g in 0..n {
                    draw ^= draw << 13;
                    draw ^= draw >> 17;
                    draw ^= draw << 5;
                    let id = GroupId(g as u8);
                    demand = if site.groups()[g].is_pedestrian() {
                        if draw.is_multiple_of(40) { demand.with_call(id) } else { demand }
                    } else {
                        let cars = (draw % 5) as u16;
                        demand.with_group(
                            id,
                            ApproachDemand {
                                approaching: cars,
                                stopped: cars / 2,
                                near: cars / 3,
                                ..ApproachDemand::NONE
                            },
                        )
                    };
                }
                if t % 1_500 == 1_499 {
                    c.reset(Instant(t));
                }
                let lamps = c.step_logged(Instant(t), &demand, LogTime(u64::from(t)), &mut log, &mut |e| {
                    events.push(e)
                });
                for (g, (&b, &now)) in before.iter().zip(lamps.as_slice()).enumerate() {
                    if b != now {
                        expected[g].push((u64::from(t), primary_code(b, now).unwrap()));
                        greens_ended += usize::from(b == Indication::Green && now != Indication::Green);
                    }
                }
                before.copy_from_slice(lamps.as_slice());
            }
            let primary = |c: EventCode| matches!(c.number(), 0 | 1 | 8 | 9 | 21 | 22 | 23 | 32);
            let mut logged = vec![Vec::new(); n];
            for e in events.iter().filter(|e| primary(e.code)) {
                logged[usize::from(e.parameter) - 1].push((e.at.0, e.code));
            }
            assert!(expected.iter().map(Vec::len).sum::<usize>() > 50, "{name} {method}: an idle run");
            assert_eq!(logged, expected, "{name} {method}");
            let counted: Vec<&Event> = events
                .iter()
                .filter(|e| {
                    matches!(
                        e.code,
                        EventCode::PhaseGapOut | EventCode::PhaseMaxOut | EventCode::PhaseForceOff
                    )
                })
                .collect();
            let terminations = events.iter().filter(|e| e.code == EventCode::PhaseGreenTermination).count();
            assert_eq!(terminations, greens_ended, "{name} {method}: one green termination per green end");
            assert_eq!(counted.len(), terminations, "{name} {method}: one counted termination per green end");
            assert!(counted.iter().all(|e| e.reason.is_some()), "{name} {method}");
            assert!(events.windows(2).all(|w| w[0].at <= w[1].at), "{name} {method}");
        }
    }
}
