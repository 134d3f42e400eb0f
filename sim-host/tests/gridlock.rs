//! A frozen gridlock (every car standing with a car on the patch ahead) stepped without the car
//! procedure gives the same run, bit for bit, as stepping it in full.

use sotl_firmware::Method;
use sotl_grid::config::Detectors;
use sotl_sim::{Experiment, RunConfig, RunProgress, RunSummary, TickMetrics, local_control, run_with};

/// A run's summary and every tick's metrics.
type Run = (RunSummary, Vec<TickMetrics>);

/// `cfg` stepped in full, and skipping its gridlock, with the tick the skipping run froze at
/// and how many of its cars were stuck for good at the end.
fn both(cfg: &RunConfig) -> (Run, Run, Option<u32>, usize) {
    let full = run_with(cfg, local_control(cfg).unwrap(), true).unwrap();
    let mut progress = RunProgress::new(cfg, local_control(cfg).unwrap()).unwrap().skipping_gridlock();
    let mut series = Vec::new();
    while !progress.is_finished() {
        series.push(progress.step().unwrap());
    }
    let (frozen, stuck) = (progress.sim().frozen_since(), progress.sim().stuck_cars());
    ((full.summary, full.series.unwrap()), (progress.summary(), series), frozen, stuck)
}

#[test]
fn a_frozen_gridlock_skipped_gives_the_same_run_as_stepped_in_full() {
    let mut froze = 0;
    for (method, cars, seed) in [
        (Method::SotlPlatoon, 1980, 1),
        (Method::SotlPlatoon, 1500, 2),
        (Method::NoCorr, 1800, 3),
        (Method::CutOff, 1700, 1),
        (Method::SotlRequest, 1900, 2),
        (Method::Sotl2012, 1980, 1),
    ] {
        for detectors in [Detectors::Ideal, Detectors::Loop] {
            let mut cfg = RunConfig::paper(Experiment::A, method, cars, 3000, seed);
            cfg.params = sotl_grid::paper_params(method, &cfg.grid);
            cfg.detectors = detectors;
            cfg.warmup = 500;
            let (full, skipped, frozen, _) = both(&cfg);
            assert_eq!(full, skipped, "{method:?} {cars} cars seed {seed} {detectors:?}");
            if let Some(t) = frozen {
                assert!(t < cfg.ticks, "froze at {t}");
                // The tick it froze at is one after which the full run's cars never moved.
                assert!(
                    full.1[t as usize..].iter().all(|m| m.mean_speed == 0.0 && m.lost == f64::from(m.cars))
                );
                froze += 1;
            }
        }
    }
    assert!(froze >= 4, "only {froze} of the dense runs froze: the skip is not exercised");
}

#[test]
fn cars_stuck_behind_a_ring_are_skipped_while_a_few_others_still_wait_at_reds() {
    // cut-off at 1 900 cars in A: from about tick 1 000 all but six cars stand stuck for good;
    // the six stand at red lights with room ahead, so the grid is never frozen.
    let mut cfg = RunConfig::paper(Experiment::A, Method::CutOff, 1900, 2000, 1);
    cfg.params = sotl_grid::paper_params(Method::CutOff, &cfg.grid);
    let (full, skipped, frozen, stuck) = both(&cfg);
    assert!(stuck > 1800 && stuck < 1900, "{stuck} cars stuck");
    assert_eq!(frozen, None);
    assert_eq!(full, skipped);
}

#[test]
fn a_grid_whose_cars_turn_never_freezes() {
    // In B cars turn (and leave): a standing car on an intersection may turn into a free
    // patch of the crossing road, so B is stepped in full even when it locks up.
    let mut cfg = RunConfig::paper(Experiment::B, Method::SotlPlatoon, 1500, 2000, 1);
    cfg.params = sotl_grid::paper_params(Method::SotlPlatoon, &cfg.grid);
    let (full, skipped, frozen, stuck) = both(&cfg);
    assert_eq!((frozen, stuck), (None, 0));
    assert_eq!(full, skipped);
}
