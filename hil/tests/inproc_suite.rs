//! The whole scenario suite against the in-process native node, end to end through the public
//! API: every scenario correct, the must-fail one failing exactly as marked, and the reports
//! agreeing with the results.

mod support;

use std::time::Duration;

use sotl_hil::device::inproc::InProcess;
use sotl_hil::device::{Device, DeviceError};
use sotl_hil::evaluate::{ANSWERED, evaluate};
use sotl_hil::player::play;
use sotl_hil::report::{Verdict, junit, verdicts};
use sotl_hil::scenario::Scenario;
use sotl_hil::suite::{DeviceSpec, Options, run_scenario};
use sotl_protocol::CanFrame;
use support::suite_files;

#[test]
fn every_scenario_is_correct_on_the_native_node() {
    let mut results = Vec::new();
    for path in suite_files() {
        let s = Scenario::load(&path).unwrap();
        let r = run_scenario(&s, &DeviceSpec::InProcess, &Options::default());
        let v = r.verdict();
        if s.must_fail {
            assert_eq!(v, Verdict::ExpectedFail, "{}: {r:#?}", s.name);
            // Exactly the marked expectations failed.
            assert!(r.outcomes.iter().any(|o| o.deliberately_wrong && !o.passed), "{r:#?}");
            assert!(r.outcomes.iter().filter(|o| !o.deliberately_wrong).all(|o| o.passed), "{r:#?}");
        } else {
            assert_eq!(
                v,
                Verdict::Pass,
                "{}: {:#?}",
                s.name,
                r.outcomes.iter().filter(|o| !o.passed).collect::<Vec<_>>()
            );
        }
        results.push(r);
    }
    assert!(results.len() >= 19, "{} scenarios", results.len());
    assert!(results.iter().any(|r| r.must_fail), "the suite holds a must-fail harness check");
    let list = verdicts::render(&results);
    assert!(list.contains("must-fail-wrong-switch\t*\texpected-fail\n"), "{list}");
    assert_eq!(
        list.lines().filter(|l| l.ends_with("\tfail")).count(),
        1,
        "only the deliberate failure: {list}"
    );
    let xml = junit::render("sotl-hil", "inproc", &results);
    assert!(xml.contains("failures=\"0\" errors=\"0\">"), "{}", &xml[..200]);
}

#[test]
fn two_runs_of_the_suite_give_identical_recordings() {
    for path in suite_files() {
        let s = Scenario::load(&path).unwrap();
        let a = play(&s, &mut InProcess::new(&s.node.config).unwrap()).unwrap();
        let b = play(&s, &mut InProcess::new(&s.node.config).unwrap()).unwrap();
        assert_eq!(a, b, "{}", s.name);
        assert_eq!(evaluate(&s, &a), evaluate(&s, &b));
    }
}

#[test]
fn the_in_process_clock_runs_on_across_the_u32_millisecond_wrap() {
    let s = Scenario::load(&suite_files()[0]).unwrap();
    let start = u64::from(u32::MAX) - 50;
    let mut d = InProcess::starting_at(&s.node.config, start).unwrap();
    let before = d.now();
    let deadline = before + Duration::from_millis(200);
    while d.now() < deadline {
        let _ = d.recv(deadline - d.now()).unwrap();
    }
    assert!(d.now() >= deadline && d.now() < deadline + Duration::from_millis(5), "{:?}", d.now());
    assert!(d.now() > Duration::from_millis(u64::from(u32::MAX)), "the clock wrapped: {:?}", d.now());
}

/// A device that swallows every frame and never answers.
struct Mute {
    now: Duration,
}

impl Device for Mute {
    fn describe(&self) -> String {
        "mute".into()
    }
    fn send(&mut self, _: &CanFrame) -> Result<(), DeviceError> {
        Ok(())
    }
    fn recv(&mut self, timeout: Duration) -> Result<Option<CanFrame>, DeviceError> {
        self.now += timeout;
        Ok(None)
    }
    fn now(&self) -> Duration {
        self.now
    }
}

/// A device whose link breaks after `left` frames sent.
struct Breaks {
    inner: InProcess,
    left: u32,
}

impl Device for Breaks {
    fn describe(&self) -> String {
        "breaks".into()
    }
    fn send(&mut self, f: &CanFrame) -> Result<(), DeviceError> {
        if self.left == 0 {
            return Err(DeviceError::Closed);
        }
        self.left -= 1;
        self.inner.send(f)
    }
    fn recv(&mut self, timeout: Duration) -> Result<Option<CanFrame>, DeviceError> {
        self.inner.recv(timeout)
    }
    fn now(&self) -> Duration {
        self.inner.now()
    }
}

fn sotl_request() -> Scenario {
    Scenario::load(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/sotl-request.toml"))
        .unwrap()
}

#[test]
fn a_device_that_never_answers_fails_every_expectation_it_touches() {
    let s = sotl_request();
    let rec = play(&s, &mut Mute { now: Duration::ZERO }).unwrap();
    assert_eq!(rec.unanswered.len(), s.run.ticks as usize);
    let out = evaluate(&s, &rec);
    assert!(out.iter().all(|o| !o.passed), "{out:#?}");
    assert_eq!(out[0].name, ANSWERED);
}

#[test]
fn a_broken_link_stops_the_run_with_what_was_recorded() {
    let s = sotl_request();
    let mut dev = Breaks { inner: InProcess::new(&s.node.config).unwrap(), left: 21 };
    let e = play(&s, &mut dev).unwrap_err();
    // Two frames a tick: the 22nd send (tick 10's detector frame) fails.
    assert_eq!(e.tick, 10);
    assert_eq!(e.partial.lamps.iter().flatten().count(), 10);
    assert!(matches!(e.source, DeviceError::Closed));
}
