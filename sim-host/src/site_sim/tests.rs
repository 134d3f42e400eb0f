//! Every shipped site, every method: served, within the rules, finite delays, repeatable.

use std::path::PathBuf;

use sotl_firmware::Method;

use super::experiment::shipped_sites_dir;
use super::*;

fn shipped_sites() -> Vec<PathBuf> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(shipped_sites_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    paths.sort();
    assert!(paths.len() >= 4, "the four shipped sites");
    paths
}

/// 1200 s of the site (a NEMA eight-phase fixed-time cycle is 8 × 83 s).
fn request(site: PathBuf, method: Method, seed: u64) -> SiteRunRequest {
    let tick_ms = sotl_site_file::read_path(&site).unwrap().intersection.tick().millis();
    SiteRunRequest {
        site,
        method: method.name().to_owned(),
        arrivals: "300".to_owned(),
        ped_arrivals: "60".to_owned(),
        seed,
        ticks: 1_200_000 / tick_ms,
        detection: "ideal".to_owned(),
        bus: "direct".to_owned(),
        candump: None,
    }
}

#[test]
fn a_site_run_over_the_virtual_bus_reports_exactly_what_the_direct_loop_run_does() {
    for site in shipped_sites() {
        for method in [Method::Marching, Method::NoCorr, Method::SotlPlatoon, Method::CutOff] {
            let name = format!("{} {}", site.display(), method.name());
            let loops = SiteRunRequest { detection: "loops".to_owned(), ..request(site.clone(), method, 3) };
            let short = SiteRunRequest { ticks: loops.ticks / 4, ..loops };
            let direct =
                SiteRun::prepare(&short).unwrap().run_with_bus().unwrap_or_else(|e| panic!("{name}: {e}"));
            let over_bus = SiteRun::prepare(&SiteRunRequest { bus: "virtual".to_owned(), ..short.clone() })
                .unwrap()
                .run_with_bus()
                .unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(direct.0.to_string(), over_bus.0.to_string(), "{name}");
            assert!(direct.1.is_none());
            let bus = over_bus.1.unwrap();
            assert_eq!(bus.syncs, u64::from(short.ticks), "{name}: one sync a tick");
            assert!(over_bus.0.total.served > 0, "{name}: the loops serve traffic");
        }
    }
}

#[test]
fn a_bus_run_on_ideal_counts_and_a_candump_without_a_bus_are_refused() {
    let site = shipped_sites().remove(0);
    let base = request(site, Method::SotlPhase, 1);
    let ideal_bus = SiteRunRequest { bus: "virtual".to_owned(), ..base.clone() };
    assert!(matches!(SiteRun::prepare(&ideal_bus), Err(SiteSimError::BusNeedsLoops)));
    let dump =
        SiteRunRequest { candump: Some("x.log".into()), detection: "loops".to_owned(), ..base.clone() };
    assert!(matches!(SiteRun::prepare(&dump), Err(SiteSimError::CandumpNeedsBus)));
    let typo = SiteRunRequest { detection: "loop".to_owned(), ..base };
    assert!(matches!(SiteRun::prepare(&typo), Err(SiteSimError::UnknownDetection(_))));
}

#[test]
fn every_method_on_every_shipped_site_serves_every_group_with_demand_within_the_rules() {
    for site in shipped_sites() {
        for method in Method::ALL {
            let name = format!("{} {}", site.display(), method.name());
            let report =
                SiteRun::prepare(&request(site.clone(), method, 1)).unwrap().run().unwrap_or_else(|e| {
                    panic!("{name}: {e}");
                });
            for g in &report.groups {
                let s = &g.summary;
                assert!(s.arrived > 0, "{name}: {} has demand", g.group);
                assert!(s.served > 0, "{name}: {} starved ({} arrived, none served)", g.group, s.arrived);
                let delay = s.mean_delay_s.unwrap();
                assert!(delay.is_finite() && delay >= 0.0, "{name}: {} delay {delay}", g.group);
            }
            let total = report.total.mean_delay_s.unwrap();
            assert!(total.is_finite(), "{name}: delay {total}");
            assert!(report.total.throughput_per_h > 0.0, "{name}");
        }
    }
}

#[test]
fn two_runs_with_one_seed_give_identical_output_and_another_seed_differs() {
    for site in shipped_sites() {
        for method in Method::ALL {
            let run = |seed| SiteRun::prepare(&request(site.clone(), method, seed)).unwrap().run().unwrap();
            let (first, second) = (run(3), run(3));
            assert_eq!(first, second, "{} {}", site.display(), method.name());
            assert_eq!(first.to_string(), second.to_string());
            assert_ne!(
                first.lanes,
                run(4).lanes,
                "{} {}: the seed drives the arrivals",
                site.display(),
                method.name()
            );
        }
    }
}

#[test]
fn the_csv_files_hold_a_row_per_group_and_per_lane() {
    let site = shipped_sites_dir().join("four-phase.toml");
    let report = SiteRun::prepare(&request(site, Method::SotlPlatoon, 1)).unwrap().run().unwrap();
    let dir = std::env::temp_dir().join(format!("sotl-site-csv-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    report.write_csv(&dir).unwrap();
    let groups = std::fs::read_to_string(dir.join("groups.csv")).unwrap();
    let lanes = std::fs::read_to_string(dir.join("lanes.csv")).unwrap();
    // Twelve groups and the `all` row; two lanes for each of four through groups, one per bay.
    assert_eq!(groups.lines().count(), 1 + 12 + 1, "{groups}");
    assert_eq!(lanes.lines().count(), 1 + 8 + 4, "{lanes}");
    assert!(groups.lines().next().unwrap().contains("delay_p95_s"));
    std::fs::remove_dir_all(&dir).unwrap();
}

fn refusal(edit: impl FnOnce(&mut SiteRunRequest)) -> SiteSimError {
    let mut r = request(shipped_sites_dir().join("four-phase.toml"), Method::SotlRequest, 1);
    edit(&mut r);
    SiteRun::prepare(&r).unwrap_err()
}

#[test]
fn bad_input_is_refused_with_a_typed_error_before_any_work() {
    assert!(matches!(refusal(|r| r.method = "sotl-fast".into()), SiteSimError::UnknownMethod { .. }));
    for bad in ["-5", "NaN", "inf", "N_T=-1", "X_Y=100", "P_N=100", "1,2,3"] {
        let e = refusal(|r| r.arrivals = bad.into());
        assert!(matches!(e, SiteSimError::BadRate { flag: "--arrivals", .. }), "{bad}: {e}");
    }
    for bad in ["fast", "N_T=slow"] {
        let e = refusal(|r| r.arrivals = bad.into());
        assert!(matches!(e, SiteSimError::RateNotANumber { flag: "--arrivals", .. }), "{bad}: {e}");
        assert!(std::error::Error::source(&e).is_some(), "{bad}: the parser's error is kept");
    }
    let e = refusal(|r| r.ped_arrivals = "N_T=5".into());
    assert!(matches!(e, SiteSimError::BadRate { flag: "--ped-arrivals", .. }), "{e}");
    assert!(matches!(refusal(|r| r.ticks = 0), SiteSimError::NoTicks));
}

#[test]
fn a_site_that_does_not_validate_is_refused_naming_the_file_and_line() {
    let text = std::fs::read_to_string(shipped_sites_dir().join("two-way-two-phase.toml")).unwrap();
    // The north group's opposing street made a permissive partner: phase NS then holds no
    // forbidden pair, but N is in conflict with E in both forbidden and permissive lists.
    let broken = text.replacen("permissive = [\"S\"]", "permissive = [\"S\", \"E\"]", 1);
    assert_ne!(broken, text);
    let path = std::env::temp_dir().join(format!("sotl-broken-site-{}.toml", std::process::id()));
    std::fs::write(&path, broken).unwrap();
    let e = refusal(|r| r.site = path.clone());
    std::fs::remove_file(&path).unwrap();
    assert!(matches!(e, SiteSimError::SiteFile(_)), "{e}");
    let message = e.to_string();
    assert!(message.contains("sotl-broken-site") && message.contains("line"), "{message}");
}
