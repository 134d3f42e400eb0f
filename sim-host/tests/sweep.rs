//! A short sweep writes results.csv and both plot formats; the CSV does not depend on threads.

use std::path::PathBuf;
use std::process::Command;

use sotl_firmware::Method;
use sotl_sim::Experiment;
use sotl_sim::sweep::{CSV_HEADER, CarsRange, SweepSpec, run_sweep, write_csv};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sotl-sim-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

#[test]
fn results_csv_is_byte_identical_for_any_thread_count() {
    let mut spec = SweepSpec::paper(Experiment::B, &CarsRange { from: 40, to: 120, step: 40 }, 300, 1, 2);
    spec.methods.truncate(3);
    spec.params.truncate(3);
    let csv = |threads| {
        let rows = run_sweep(&spec, Some(threads), &|_| {}).unwrap();
        let mut out = Vec::new();
        write_csv(&mut out, &rows).unwrap();
        out
    };
    let one = csv(1);
    assert_eq!(one, csv(2));
    assert_eq!(one, csv(3));
    let text = String::from_utf8(one).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), CSV_HEADER.join(","));
    assert_eq!(lines.count(), 3 * 3 * 2, "one row per (method, cars, seed)");
    assert!(text.contains("\nb,marching,40,1,"), "{text}");
}

#[test]
fn the_cli_sweep_writes_the_csv_and_png_and_svg_plots() {
    for (experiment, extra) in [("a", &["speed", "stopped", "wait"][..]), ("b", &["cars", "throughput"][..])]
    {
        let out = scratch(experiment);
        let status = Command::new(env!("CARGO_BIN_EXE_sotl-sim"))
            .args([
                "sweep",
                "--experiment",
                experiment,
                "--methods",
                "sotl-platoon,marching",
                "--cars",
                "20:100:40",
            ])
            .args(["--ticks", "200", "--seeds", "2", "--quiet", "--out"])
            .arg(&out)
            .status()
            .unwrap();
        assert!(status.success());
        let csv = std::fs::read_to_string(out.join("results.csv")).unwrap();
        assert_eq!(csv.lines().count(), 1 + 2 * 3 * 2);
        for stem in ["speed", "stopped", "wait"].iter().chain(extra) {
            let png = std::fs::read(out.join(format!("{stem}.png"))).unwrap();
            assert_eq!(&png[..4], b"\x89PNG", "{stem}.png");
            let svg = std::fs::read_to_string(out.join(format!("{stem}.svg"))).unwrap();
            assert!(svg.contains("<svg") && svg.contains("sotl-platoon"), "{stem}.svg");
        }
        // `plot` redraws the same figures from the CSV alone.
        let replot = out.join("replot");
        let status = Command::new(env!("CARGO_BIN_EXE_sotl-sim"))
            .arg("plot")
            .arg("--csv")
            .arg(out.join("results.csv"))
            .arg("--out")
            .arg(&replot)
            .status()
            .unwrap();
        assert!(status.success());
        assert_eq!(
            std::fs::read(out.join("speed.svg")).unwrap(),
            std::fs::read(replot.join("speed.svg")).unwrap(),
            "replotted from the CSV"
        );
        let _ = std::fs::remove_dir_all(&out);
    }
}

#[test]
fn the_cli_run_prints_a_summary_and_writes_the_series() {
    let out = scratch("run");
    std::fs::create_dir_all(&out).unwrap();
    let series = out.join("series.csv");
    let output = Command::new(env!("CARGO_BIN_EXE_sotl-sim"))
        .args([
            "run",
            "--experiment",
            "a",
            "--method",
            "cut-off",
            "--cars",
            "300",
            "--ticks",
            "250",
            "--seed",
            "9",
        ])
        .args(["--faulty", "0.2", "--reset-every", "100", "--series"])
        .arg(&series)
        .arg("--series-plot")
        .arg(out.join("over-time"))
        .output()
        .unwrap();
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let text = String::from_utf8(output.stdout).unwrap();
    assert!(text.contains("method            cut-off") && text.contains("avg_speed"), "{text}");
    let s = std::fs::read_to_string(&series).unwrap();
    assert_eq!(s.lines().count(), 1 + 250);
    let plot = std::fs::read_to_string(out.join("over-time.svg")).unwrap();
    assert!(plot.contains("reset every 100 ticks") && plot.contains("fraction stopped"));
    assert_eq!(&std::fs::read(out.join("over-time.png")).unwrap()[..4], b"\x89PNG");
    let bad =
        Command::new(env!("CARGO_BIN_EXE_sotl-sim")).args(["run", "--method", "nonsense"]).output().unwrap();
    assert!(!bad.status.success());
    let _ = std::fs::remove_dir_all(&out);
    let _ = Method::ALL;
}

#[test]
fn the_cli_faulty_sweep_plots_against_the_faulty_fraction() {
    let out = scratch("faulty");
    let status = Command::new(env!("CARGO_BIN_EXE_sotl-sim"))
        .args(["sweep", "--experiment", "a", "--methods", "sotl-platoon,marching", "--cars", "300"])
        .args(["--faulty-sweep", "0:1:0.5", "--ticks", "200", "--seeds", "1", "--quiet", "--out"])
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success());
    let csv = std::fs::read_to_string(out.join("results.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 2 * 3);
    assert!(csv.contains(",0.5000,ideal,") && csv.contains(",1.0000,ideal,"), "{csv}");
    let svg = std::fs::read_to_string(out.join("speed.svg")).unwrap();
    assert!(svg.contains("fraction of faulty intersections"));
    let both = Command::new(env!("CARGO_BIN_EXE_sotl-sim"))
        .args([
            "sweep",
            "--cars",
            "20:40:20",
            "--faulty-sweep",
            "0:1:0.5",
            "--ticks",
            "10",
            "--quiet",
            "--out",
        ])
        .arg(out.join("x"))
        .output()
        .unwrap();
    assert!(!both.status.success(), "a faulty sweep needs one cars value");
    let _ = std::fs::remove_dir_all(&out);
}
