//! Communication faults on the virtual bus: lost frames and restarting nodes.
//! The grid keeps running, the lamps handed to the cars never conflict (the run would fail),
//! and the degradation is counted: detector timeouts, held lamps, local mode, dropped frames.

use sotl_firmware::Method;
use sotl_node::node_restart::NodeRestart;
use sotl_sim::bus_run::{BusArgs, run_virtual};
use sotl_sim::{Detectors, Experiment, RunConfig, run};

fn config(method: Method, ticks: u32) -> RunConfig {
    RunConfig::paper(Experiment::B, method, 600, ticks, 11)
}

#[test]
fn ten_percent_frame_loss_degrades_but_stays_safe() {
    for (method, detectors) in [(Method::SotlPlatoon, Detectors::Ideal), (Method::Marching, Detectors::Loop)]
    {
        let cfg = RunConfig { detectors, ..config(method, 400) };
        let args = BusArgs { frame_loss: 0.1, ..BusArgs::default() };
        let (out, r) = run_virtual(&cfg, &args, false).unwrap();
        let m = &r.master;
        assert_eq!(m.conflicts, 0);
        // A held green turns yellow, then red: a lost frame never lets a green skip its yellow
        // (the price: yellows that the controller's next frame turns back to green).
        assert_eq!(m.skipped_yellows, 0);
        assert!(m.yellow_to_green > 0);
        let wire = r.wire.unwrap();
        let host = r.host.unwrap();
        // About 10 % of the frames on the wire are lost...
        let lost = wire.lost as f64 / wire.transmitted as f64;
        assert!((0.08..0.12).contains(&lost), "lost {lost}");
        // ... so nodes step without their detector frame, and drivers hold lamps.
        assert!(host.detector_timeouts > 1000, "{host:?}");
        assert!(m.held > 1000, "{m:?}");
        assert!(m.detector_frames_missing > 0);
        // A lost lamp frame is noticed by the next one's alive counter.
        assert!(m.rx.lost > 0);
        assert!(out.summary.avg_speed > 0.0 && out.summary.trips > 0);
        // Deterministic: the same seed, the same run.
        let (again, r2) = run_virtual(&cfg, &args, false).unwrap();
        assert_eq!((out.summary, r.master), (again.summary, r2.master));
    }
}

#[test]
fn without_faults_nothing_is_lost_and_the_result_is_direct() {
    let cfg = config(Method::SotlRequest, 200);
    let (out, r) = run_virtual(&cfg, &BusArgs::default(), false).unwrap();
    assert_eq!(out.summary, run(&cfg, false).unwrap().summary);
    assert_eq!(r.dropped(), 0);
    assert_eq!(r.host.unwrap().detector_timeouts, 0);
}

#[test]
fn a_lost_master_sends_the_nodes_to_local_mode_and_they_come_back() {
    // With 60 % loss syncs go missing three periods in a row now and then.
    let cfg = config(Method::SotlPhase, 300);
    let args = BusArgs { frame_loss: 0.6, ..BusArgs::default() };
    let (_, r) = run_virtual(&cfg, &args, false).unwrap();
    let host = r.host.unwrap();
    assert!(host.local_steps > 0, "{host:?}");
    assert!(r.master.local_lamps > 0);
    assert!(r.master.sync_lost > 0);
    assert_eq!(r.master.conflicts, 0);
}

#[test]
fn restarted_nodes_go_dark_then_start_up_and_rejoin() {
    let cfg = config(Method::SotlPlatoon, 400);
    let restart: NodeRestart = "50:8".parse().unwrap();
    let args = BusArgs { node_restart: Some(restart), ..BusArgs::default() };
    let (_, r) = run_virtual(&cfg, &args, false).unwrap();
    let host = r.host.unwrap();
    let m = &r.master;
    assert_eq!(host.restarts, 7, "ticks 50, 100, ..., 350");
    // Down 8 ticks: 2 held by the driver, then 6 flashing. Back up, the node's first lamp frame
    // restarts its alive counter: the master's E2E check drops it (stale or repeated) unless the
    // new counter happens to follow the old one, and the driver flashes one tick more.
    let dropped_first = u64::from(m.rx.stale + m.rx.repeated);
    assert!((1..=7).contains(&dropped_first), "{:?}", m.rx);
    assert_eq!(m.held, 7 * 2);
    assert_eq!(m.driver_flash, 7 * 6 + dropped_first);
    assert_eq!(m.conflicts, 0);
    // The restarted nodes ran their start-up sequence: flashing red, then all red, then green.
    assert!(m.lamps_on_time < 400 * 100);
    // One given node at one tick.
    let once = BusArgs { node_restart: Some("42@100:5".parse().unwrap()), ..BusArgs::default() };
    let (_, r) = run_virtual(&cfg, &once, false).unwrap();
    let m = &r.master;
    assert_eq!(r.host.unwrap().restarts, 1);
    assert_eq!(m.held, 2);
    assert_eq!(m.driver_flash, 3 + u64::from(m.rx.stale + m.rx.repeated));
}
