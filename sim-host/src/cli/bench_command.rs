//! `sotl-sim bench`: car-steps per second per core (medians of repeated runs) and the wall time
//! of the full reproduction.

#[allow(clippy::wildcard_imports)]
use super::*;

pub(super) fn cmd_bench(a: &BenchArgs) -> Result<()> {
    println!("single core: median of {} runs of {} cars x {} ticks", a.repeats, a.cars, a.ticks);
    for experiment in Experiment::ALL {
        for method in [Method::SotlPlatoon, Method::Marching] {
            let cfg = RunConfig::paper(experiment, method, a.cars, a.ticks, 1);
            let (wall, cpu) = rates(&cfg, a.repeats)?;
            println!(
                "  experiment {} {:<13} {:>7.1} M car-steps/s per core (wall), {cpu} M per CPU-second",
                experiment.name(),
                method.name(),
                wall / 1e6
            );
        }
    }
    if !a.grid.is_empty() {
        bench_grids(a)?;
    }
    if a.skip_full {
        return Ok(());
    }
    let threads = a.threads.unwrap_or_else(rayon::current_num_threads);
    println!(
        "full reproduction: A and B, 7 methods, cars 20:2000:20, {} ticks, 1 seed, {threads} threads",
        a.full_ticks
    );
    let mut total_steps = 0u64;
    let start = WallClock::now();
    let cpu0 = process_cpu_s();
    for experiment in Experiment::ALL {
        let model_start = WallClock::now();
        let model = bench_model(experiment, a.full_ticks);
        let spec = sweep_spec(&model, &[], "20:2000:20", 1, 1)?;
        let rows = run_sweep(&spec, Some(threads), &|_| {})?;
        let steps: u64 = rows.iter().map(|r| r.summary.car_steps).sum();
        total_steps += steps;
        let wall = model_start.elapsed().as_secs_f64();
        println!(
            "  experiment {}: {} runs, {:.1} s, {:.2e} car-steps, {:.1} M car-steps/s per core",
            experiment.name(),
            rows.len(),
            wall,
            steps as f64,
            steps as f64 / wall / threads as f64 / 1e6
        );
    }
    let wall = start.elapsed().as_secs_f64();
    let cpu = match (cpu0, process_cpu_s()) {
        (Some(c0), Some(c1)) => format!(
            ", {:.1} CPU-s, {:.1} M car-steps per CPU-second",
            c1 - c0,
            total_steps as f64 / (c1 - c0) / 1e6
        ),
        _ => String::new(),
    };
    println!(
        "  total: {wall:.1} s wall, {:.2e} car-steps, {:.1} M car-steps/s per core{cpu}",
        total_steps as f64,
        total_steps as f64 / wall / threads as f64 / 1e6
    );
    Ok(())
}

/// Square grids of `n × n` roads at the paper's density and block length: `r = 8n` (the paper's
/// 80 for 10 roads, blocks of about 16 patches) and `10 n²` cars (1000 on the paper's grid, about
/// 0.32 cars per road patch), each run `grid_ticks` ticks; car-steps per second per core (median
/// of the repeats) with the bytes per car of the tables the car update touches.
fn bench_grids(a: &BenchArgs) -> Result<()> {
    println!("grids: median of {} runs of {} ticks, r = 8 N, 10 N² cars", a.repeats, a.grid_ticks);
    for &n in &a.grid {
        for (experiment, method) in [
            (Experiment::A, Method::Marching),
            (Experiment::A, Method::SotlPlatoon),
            (Experiment::B, Method::Marching),
        ] {
            let mut grid = experiment.grid();
            (grid.rx, grid.ry) = (8 * n, 8 * n);
            (grid.vertical_roads, grid.horizontal_roads) = (n, n);
            let cars = 10 * u32::from(n) * u32::from(n);
            let cfg = RunConfig {
                grid,
                params: paper_params(method, &grid),
                ..RunConfig::paper(experiment, method, cars, a.grid_ticks, 1)
            };
            let sim = sotl_sim::Sim::new(&cfg, sotl_sim::local_control(&cfg)?)?;
            let per_car = sim.working_set_bytes() as f64 / f64::from(cars);
            let (wall, cpu) = rates(&cfg, a.repeats)?;
            println!(
                "  grid {n}x{n} ({cars} cars, {} cells) experiment {} {:<13} {:>6.1} M car-steps/s per core (wall), {cpu} M per CPU-second, {per_car:.1} bytes per car",
                sim.layout().cells(),
                experiment.name(),
                method.name(),
                wall / 1e6
            );
        }
    }
    Ok(())
}

/// The median wall-clock rate and (where the thread's CPU time is readable) the median
/// CPU-time rate, in car-steps per second, of `repeats` runs of `cfg`.
fn rates(cfg: &RunConfig, repeats: u32) -> Result<(f64, String)> {
    let (mut wall_rates, mut cpu_rates) = (Vec::new(), Vec::new());
    for _ in 0..repeats.max(1) {
        let (start, cpu0) = (WallClock::now(), thread_cpu_ns());
        // Every car of every tick: a rate of the car procedure, gridlocked cars included.
        let out = run_with(cfg, local_control(cfg)?, false)?;
        let wall = start.elapsed().as_secs_f64();
        wall_rates.push(out.summary.car_steps as f64 / wall);
        if let (Some(c0), Some(c1)) = (cpu0, thread_cpu_ns()) {
            cpu_rates.push(out.summary.car_steps as f64 / ((c1 - c0) as f64 / 1e9));
        }
    }
    let cpu =
        if cpu_rates.is_empty() { "n/a".to_owned() } else { format!("{:.1}", median(&cpu_rates) / 1e6) };
    Ok((median(&wall_rates), cpu))
}

fn bench_model(experiment: Experiment, ticks: u32) -> ModelArgs {
    let argv = ["sotl-sim", "sweep", "--experiment", experiment.name(), "--ticks", &ticks.to_string()];
    match Cli::parse_from(argv).command {
        Command::Sweep(s) => s.model,
        _ => unreachable!("the argv above is a sweep"),
    }
}
