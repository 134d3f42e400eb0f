//! `sotl-hil`: plays scenario files against a device under test.
//!
//! ```text
//! sotl-hil run --device inproc|slcan:PATH|socketcan:IFACE [--boot CMD] [--junit FILE]
//!              [--verdicts FILE] [--log DIR] SCENARIO...
//! sotl-hil check SCENARIO...        parse and check scenario files, print their plans' sizes
//! sotl-hil node-args SCENARIO       the node's key=value configuration (to boot a board with)
//! sotl-hil serve --device socketcan:IFACE ARG...   the native node on a CAN interface
//! ```
//! `run` exits 0 when every scenario is correct (passed, or a must-fail scenario failed as
//! intended), 1 otherwise, 2 on bad usage.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use std::time::Duration;

use sotl_hil::device::socketcan::SocketCanLink;
use sotl_hil::report::{junit, terminal, verdicts};
use sotl_hil::scenario::Scenario;
use sotl_hil::site_scenario::{self, SiteScenario};
use sotl_hil::suite::{self, DeviceSpec, Options};

#[derive(Parser)]
#[command(name = "sotl-hil", about = "Hardware-in-the-loop harness for sotl controllers", version)]
struct Cli {
    #[command(subcommand)]
    command: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Play scenarios against a device and report pass/fail per scenario and expectation.
    Run {
        /// The device under test: `inproc`, `slcan:PATH` (unix socket or serial device),
        /// `socketcan:IFACE`.
        #[arg(long)]
        device: DeviceSpec,
        /// Shell command that boots a fresh device before each scenario (it gets
        /// SOTL_HIL_NODE_ARGS, SOTL_HIL_SCENARIO and, for slcan, SOTL_SLCAN_SOCK).
        #[arg(long)]
        boot: Option<String>,
        /// Write JUnit XML here.
        #[arg(long)]
        junit: Option<PathBuf>,
        /// Write the verdict list (one line per expectation) here.
        #[arg(long)]
        verdicts: Option<PathBuf>,
        /// Write each scenario's recording and boot output into this directory.
        #[arg(long)]
        log: Option<PathBuf>,
        /// Write each scenario's hi-resolution event log (the EventRecord frames received) as
        /// ATSPM CSV into this directory: NAME.csv, NAME.detectors.csv, NAME.annotations.csv.
        /// The in-process node logs; another device must have its own log on.
        #[arg(long, value_name = "DIR")]
        event_log: Option<PathBuf>,
        /// Scenario files.
        #[arg(required = true)]
        scenarios: Vec<PathBuf>,
    },
    /// Parse and check scenario files.
    Check {
        /// Scenario files.
        #[arg(required = true)]
        scenarios: Vec<PathBuf>,
    },
    /// Run the native node on a CAN interface until the master's end sync (a stand-in for
    /// `sotl-node`, to test the SocketCAN adapter on vcan0); creates $SOTL_HIL_READY when set,
    /// once it listens.
    Serve {
        /// `socketcan:IFACE`.
        #[arg(long)]
        device: DeviceSpec,
        /// The node's `key=value` arguments (`sotl-hil node-args SCENARIO`).
        args: Vec<String>,
    },
    /// Play site scenario files (`hil/site-scenarios/*.toml`): natively, or with `--boot` on a
    /// device that plays the story on the target and prints its verdict.
    Site {
        /// Boot command per scenario (its environment: `SOTL_HIL_SITE`, `SOTL_HIL_SITE_NAME`,
        /// `SOTL_HIL_SITE_ARGS`, `SOTL_HIL_SCENARIO`).
        #[arg(long)]
        boot: Option<String>,
        /// Write the verdict list here.
        #[arg(long)]
        verdicts: Option<PathBuf>,
        /// Site scenario files.
        #[arg(required = true)]
        scenarios: Vec<PathBuf>,
    },
    /// Print a scenario's node configuration as `key=value` arguments.
    NodeArgs {
        /// The scenario file.
        scenario: PathBuf,
    },
}

fn run(
    device: &DeviceSpec,
    options: &Options,
    junit_path: Option<&PathBuf>,
    verdicts_path: Option<&PathBuf>,
    files: &[PathBuf],
) -> Result<bool> {
    // Everything that would fail after minutes of running is checked before the first scenario.
    if let Some(dir) = &options.log_dir {
        suite::create_output_dir("--log", dir)?;
    }
    if let Some(dir) = &options.event_log_dir {
        suite::create_output_dir("--event-log", dir)?;
    }
    if let Some(p) = junit_path {
        suite::check_writable("--junit", p)?;
    }
    if let Some(p) = verdicts_path {
        suite::check_writable("--verdicts", p)?;
    }
    suite::check_device(device, options)?;
    let loaded: Vec<_> = files.iter().map(|path| (path, Scenario::load(path))).collect();
    suite::unique_names(loaded.iter().filter_map(|(p, s)| Some((p.as_path(), s.as_ref().ok()?))))?;
    let mut results = Vec::new();
    for (path, scenario) in &loaded {
        let result = match scenario {
            Ok(s) => suite::run_scenario(s, device, options),
            Err(e) => suite::load_failure(path, &e.to_string()),
        };
        print!("{}", terminal::scenario(&result));
        results.push(result);
    }
    let name = device.to_string();
    if let Some(p) = junit_path {
        std::fs::write(p, junit::render("sotl-hil", &name, &results))
            .with_context(|| format!("--junit {}", p.display()))?;
    }
    if let Some(p) = verdicts_path {
        std::fs::write(p, verdicts::render(&results))
            .with_context(|| format!("--verdicts {}", p.display()))?;
    }
    print!("{}", terminal::summary(&name, &results));
    Ok(results.iter().all(|r| r.verdict().ok()))
}

fn serve(device: &DeviceSpec, args: &[String]) -> Result<bool> {
    let DeviceSpec::SocketCan(iface) = device else {
        anyhow::bail!("serve runs on socketcan:IFACE only");
    };
    let config = sotl_firmware_node::args::parse(args.iter().map(String::as_str)).map_err(|(i, e)| {
        anyhow::Error::new(e).context(format!("argument {:?}", args.get(i).map_or("", String::as_str)))
    })?;
    let mut link = SocketCanLink::open(iface)?;
    if let Some(ready) = std::env::var_os("SOTL_HIL_READY") {
        std::fs::write(&ready, b"ready\n").with_context(|| format!("create {}", ready.to_string_lossy()))?;
    }
    let served = sotl_hil::serve::serve(&mut link, &config, Duration::from_secs(30))?;
    println!(
        "sotl-hil serve: node {} on {iface}: {} frames in, {} out",
        config.node.get(),
        served.received,
        served.sent
    );
    Ok(true)
}

/// `sotl-hil site`: every file loads and is checked before the first plays.
fn site(boot: Option<&str>, verdicts_path: Option<&PathBuf>, files: &[PathBuf]) -> Result<bool> {
    if let Some(p) = verdicts_path {
        suite::check_writable("--verdicts", p)?;
    }
    let loaded = files.iter().map(|p| SiteScenario::load(p)).collect::<Result<Vec<_>, _>>()?;
    let mut names = std::collections::HashMap::new();
    for (s, path) in loaded.iter().zip(files) {
        if let Some(first) = names.insert(s.name.as_str(), path) {
            anyhow::bail!(suite::SuiteError::DuplicateName {
                name: s.name.clone(),
                first: first.clone(),
                second: path.clone(),
            });
        }
    }
    let mut verdicts = Vec::new();
    for s in &loaded {
        let v = match boot {
            None => site_scenario::run_native(s),
            Some(cmd) => site_scenario::run_booted(s, cmd).with_context(|| format!("scenario {}", s.name))?,
        };
        println!(
            "{}  {}  (site {}, {}, figure {})",
            if v.passed { "PASS" } else { "FAIL" },
            terminal::printable(&s.name),
            s.site.name,
            v.story,
            v.figure
        );
        verdicts.push(v);
    }
    if let Some(p) = verdicts_path {
        std::fs::write(p, site_scenario::verdict_lines(&verdicts))
            .with_context(|| format!("--verdicts {}", p.display()))?;
    }
    let passed = verdicts.iter().filter(|v| v.passed).count();
    println!("sotl-hil site: {passed} passed, {} failed", verdicts.len() - passed);
    Ok(passed == verdicts.len())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let outcome = match cli.command {
        Cmd::Run { device, boot, junit, verdicts, log, event_log, scenarios } => {
            let options = Options { boot, log_dir: log, event_log_dir: event_log };
            run(&device, &options, junit.as_ref(), verdicts.as_ref(), &scenarios)
        }
        Cmd::Check { scenarios } => {
            let loaded: Vec<_> = scenarios.iter().map(|path| (path, Scenario::load(path))).collect();
            let mut ok = true;
            if let Err(e) =
                suite::unique_names(loaded.iter().filter_map(|(p, s)| Some((p.as_path(), s.as_ref().ok()?))))
            {
                ok = false;
                println!("FAIL {}", terminal::printable(&e.to_string()));
            }
            for (path, scenario) in &loaded {
                match scenario {
                    Ok(s) => println!(
                        "ok   {}: {} ticks, {} expectations, node {}{}",
                        terminal::printable(&path.display().to_string()),
                        s.run.ticks,
                        s.expectations.len(),
                        s.node.args.join(" "),
                        if s.must_fail { " (must-fail)" } else { "" }
                    ),
                    Err(e) => {
                        ok = false;
                        println!("FAIL {}", terminal::printable(&format!("{}: {e}", path.display())));
                    }
                }
            }
            Ok(ok)
        }
        Cmd::Serve { device, args } => serve(&device, &args),
        Cmd::Site { boot, verdicts, scenarios } => site(boot.as_deref(), verdicts.as_ref(), &scenarios),
        Cmd::NodeArgs { scenario } => match Scenario::load(&scenario) {
            Ok(s) => {
                println!("{}", s.node.args.join(" "));
                Ok(true)
            }
            Err(e) => Err(anyhow::Error::new(e).context(scenario.display().to_string())),
        },
    };
    match outcome {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::FAILURE,
        Err(e) => {
            eprintln!("sotl-hil: {}", terminal::printable(&format!("{e:#}")));
            ExitCode::from(2)
        }
    }
}
