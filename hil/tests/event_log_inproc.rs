//! `sotl-hil run --event-log`: the in-process node with its event log on plays every scenario
//! with the same verdicts as without it, and the event records it sends hold every lamp change
//! the node drove (each green and each yellow once, per group) and are written as ATSPM CSV.

mod support;

use sotl_firmware::Aspect;
use sotl_firmware::event_log::EventCode;
use sotl_hil::device::inproc::InProcess;
use sotl_hil::evaluate::evaluate;
use sotl_hil::event_log_files::events_of;
use sotl_hil::player::play;
use sotl_hil::scenario::Scenario;
use sotl_hil::suite::{DeviceSpec, Options, run_scenario};
use support::suite_files;

/// Changes into `to` of each group in the lamps the node drove.
fn changes_into(driven: &[sotl_firmware::Lamps], to: Aspect) -> [usize; 2] {
    let mut n = [0; 2];
    let mut before = [Aspect::Red; 2];
    for l in driven {
        for (g, now) in [l.a, l.b].into_iter().enumerate() {
            n[g] += usize::from(now == to && before[g] != to);
            before[g] = now;
        }
    }
    n
}

#[test]
fn a_logging_node_plays_every_scenario_alike_and_logs_every_lamp_change_it_drove() {
    let mut logged_any = false;
    for path in suite_files() {
        let s = Scenario::load(&path).unwrap();
        let mut plain = InProcess::new(&s.node.config).unwrap();
        let mut logging = InProcess::logging(&s.node.config, s.run.tick_ms).unwrap();
        let (a, b) = (play(&s, &mut plain), play(&s, &mut logging));
        let (Ok(a), Ok(mut b)) = (a, b) else { panic!("{}: a run failed", s.name) };
        sotl_hil::event_log_files::drain_after_run(&mut logging, &mut b);
        assert_eq!(a.lamps, b.lamps, "{}: the log changed the lamps", s.name);
        assert_eq!(evaluate(&s, &a), evaluate(&s, &b), "{}: the log changed a verdict", s.name);
        let events = events_of(&b);
        assert!(events_of(&a).is_empty(), "{}: a plain node sent event records", s.name);
        for (code, aspect) in [
            (EventCode::PhaseBeginGreen, Aspect::Green),
            (EventCode::PhaseBeginYellowClearance, Aspect::Yellow),
        ] {
            let mut logged = [0; 2];
            for (_, e) in events.iter().filter(|(_, e)| e.code == code) {
                logged[usize::from(e.parameter) - 1] += 1;
            }
            assert_eq!(logged, changes_into(logging.driven_lamps(), aspect), "{}: {code:?}", s.name);
        }
        logged_any |= !events.is_empty();
    }
    assert!(logged_any);
}

#[test]
fn run_event_log_writes_the_three_files_of_each_scenario() {
    let dir = std::env::temp_dir().join(format!("sotl-hil-event-log-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = suite_files().into_iter().find(|p| p.ends_with("sotl-platoon-holds.toml")).unwrap();
    let s = Scenario::load(&path).unwrap();
    let options = Options { event_log_dir: Some(dir.clone()), ..Options::default() };
    let r = run_scenario(&s, &DeviceSpec::InProcess, &options);
    assert!(r.error.is_none(), "{r:#?}");
    let events = std::fs::read_to_string(dir.join(format!("{}.csv", s.name))).unwrap();
    let detectors = std::fs::read_to_string(dir.join(format!("{}.detectors.csv", s.name))).unwrap();
    let notes = std::fs::read_to_string(dir.join(format!("{}.annotations.csv", s.name))).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(events.starts_with("TimeStamp,DeviceId,EventId,Parameter\n2024-01-01 00:00:00.0,"));
    assert!(events.lines().any(|l| l.ends_with(",1,1")), "a green of phase 1");
    assert_eq!(detectors.lines().count(), 1 + 6);
    assert!(notes.lines().count() > 1 && notes.lines().skip(1).all(|l| l.split(',').count() == 5));
}
