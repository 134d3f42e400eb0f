//! What the grid reports beyond its intersections: spillback within `e` (sotl-2012's rules 5
//! and 6) and the downstream queue on the next approach zone (max-pressure), and the tail of
//! the waits.

use sotl_firmware::Method;
use sotl_grid::config::Detectors;
use sotl_sim::{Experiment, LocalControl, RunConfig, Sim, local_control, run};

fn sim(experiment: Experiment, method: Method, cars: u32) -> Sim<LocalControl> {
    let mut cfg = RunConfig::paper(experiment, method, cars, 1000, 1);
    cfg.params = sotl_grid::paper_params(method, &cfg.grid);
    Sim::new(&cfg, local_control(&cfg).unwrap()).unwrap()
}

/// The `k`-th cell past the intersection patches after approach `a`'s stop line (from 1).
fn beyond(s: &Sim<LocalControl>, a: usize, k: usize) -> u32 {
    let l = s.layout();
    let mut c = l.next[l.approaches[a].zone[0] as usize];
    while l.info[c as usize].is_intersection() {
        c = l.next[c as usize];
    }
    for _ in 1..k {
        c = l.next[c as usize];
    }
    c
}

#[test]
fn a_car_standing_within_e_beyond_the_intersection_is_spillback_and_one_further_is_not() {
    // e = 3 (sotl-2012's profile): a standing car on the 3rd cell beyond intersection 0's
    // group A is spillback; on the 4th it is not, and a moving one on the 1st is not either.
    for (k, speed, expected) in [(3, 0, 1), (4, 0, 0), (1, 1000, 0)] {
        let mut s = sim(Experiment::A, Method::Sotl2012, 1);
        let cell = beyond(&s, 0, k);
        s.set_car(0, cell, 500, speed).unwrap();
        s.step().unwrap();
        let fed = s.control().last_demands()[0];
        assert_eq!((fed.a.exit_stopped, fed.b.exit_stopped), (expected, 0), "cell {k} beyond, speed {speed}");
    }
}

#[test]
fn the_downstream_queue_is_the_next_approach_zones_count_weighted_by_the_turn_ratio() {
    // Experiment A (no turns): intersection 0's group A feeds the next intersection's group A
    // zone on the same road; three cars there are its downstream queue.
    let mut s = sim(Experiment::A, Method::MaxPressure, 3);
    let next = s.layout().info[beyond(&s, 0, 1) as usize];
    let down = s.layout().approaches[next.approach() as usize].zone.clone();
    assert!(next.in_zone());
    for (id, k) in [5usize, 6, 7].into_iter().enumerate() {
        s.set_car(id, down[k], 500, 0).unwrap();
    }
    s.step().unwrap();
    assert_eq!(s.control().last_demands()[0].a.downstream, 3);
    // The paper's seven read nothing beyond the intersection.
    let mut s = sim(Experiment::A, Method::SotlPlatoon, 3);
    for (id, k) in [5usize, 6, 7].into_iter().enumerate() {
        s.set_car(id, down[k], 500, 0).unwrap();
    }
    s.step().unwrap();
    assert_eq!(s.control().last_demands()[0].a.downstream, 0);
}

#[test]
fn a_gridlocked_run_reports_waits_as_long_as_its_measured_window() {
    // sotl-platoon locks up in A at high density: cars stand for the whole window.
    let mut cfg = RunConfig::paper(Experiment::A, Method::SotlPlatoon, 1800, 3000, 1);
    cfg.warmup = 1000;
    let s = run(&cfg, false).unwrap().summary;
    assert!(s.max_wait >= 2000, "max wait {}", s.max_wait);
    // A few cars in free flow wait only at reds: marching's red lasts p = 83 ticks plus the
    // other group's yellow, and a car needs a tick to move again.
    let cfg = RunConfig::paper(Experiment::A, Method::Marching, 40, 3000, 1);
    let s = run(&cfg, false).unwrap().summary;
    assert!(s.p95_wait <= s.max_wait && s.max_wait <= 85, "p95 {} max {}", s.p95_wait, s.max_wait);
}

#[test]
fn sotl_2012_on_loops_keeps_its_gridlock_avoidance_in_a() {
    // The exit loop lies on the e-th cell past the intersection, where a queue spilling back
    // within e stands first: with it, loops see what the ideal count of the e cells sees. On
    // the first cell past the intersection (as before), this run fell to a mean speed of 0.12
    // against the ideal count's 0.23, and the ring locked up from about 1100 cars.
    let speed = |detectors| {
        let mut cfg = RunConfig::paper(Experiment::A, Method::Sotl2012, 1520, 3000, 1);
        cfg.params = sotl_grid::paper_params(Method::Sotl2012, &cfg.grid);
        cfg.detectors = detectors;
        run(&cfg, false).unwrap().summary.avg_speed
    };
    let (ideal, loops) = (speed(Detectors::Ideal), speed(Detectors::Loop));
    assert!(ideal > 0.2, "ideal counts: mean speed {ideal}");
    assert!((loops - ideal).abs() < 0.02, "loops {loops} against ideal counts {ideal}");
}
