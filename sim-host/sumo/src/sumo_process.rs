//! A `sumo` process serving TraCI on a free loopback port, killed when its guard drops (also
//! when a run fails half-way).

use std::fs::File;
use std::net::{Ipv4Addr, SocketAddr, TcpListener};
use std::path::{Path, PathBuf};
use std::process::{Child, Stdio};
use std::time::{Duration, Instant};

use crate::error::SumoError;
use crate::sumo_home::SumoHome;
use crate::traci::Client;

/// How long SUMO may take to load a network and open its port.
const CONNECT_WAIT: Duration = Duration::from_secs(60);
/// How long SUMO may take to write its outputs and exit after close.
const EXIT_WAIT: Duration = Duration::from_secs(60);

/// A running `sumo` and the guard that kills it.
#[derive(Debug)]
pub struct SumoProcess {
    child: Option<Child>,
    port: u16,
    log: PathBuf,
}

impl SumoProcess {
    /// Starts `sumo` with `args` and `--remote-port` on a free loopback port; its console output
    /// goes to `log`.
    ///
    /// # Errors
    /// [`SumoError::Io`] for the log, [`SumoError::Tool`] when `sumo` cannot start.
    pub fn start(sumo: &SumoHome, args: &[String], log: &Path) -> Result<SumoProcess, SumoError> {
        if let Some(dir) = log.parent() {
            std::fs::create_dir_all(dir).map_err(SumoError::io(dir))?;
        }
        let port = free_port().map_err(SumoError::io("127.0.0.1:0"))?;
        let out = File::create(log).map_err(SumoError::io(log))?;
        let err = out.try_clone().map_err(SumoError::io(log))?;
        let mut cmd = sumo.command("sumo");
        cmd.args(args)
            .arg("--remote-port")
            .arg(port.to_string())
            .stdin(Stdio::null())
            .stdout(out)
            .stderr(err);
        let command = format!("{cmd:?}");
        let child = cmd.spawn().map_err(|e| SumoError::Tool { command, detail: e.to_string() })?;
        Ok(SumoProcess { child: Some(child), port, log: log.to_owned() })
    }

    /// Connects a TraCI client, waiting for SUMO to open its port.
    ///
    /// # Errors
    /// [`SumoError::Traci`], or [`SumoError::Tool`] when SUMO exited first.
    pub fn connect(&mut self) -> Result<Client, SumoError> {
        let addr = SocketAddr::from((Ipv4Addr::LOCALHOST, self.port));
        let deadline = Instant::now() + CONNECT_WAIT;
        loop {
            if let Some(child) = self.child.as_mut()
                && let Ok(Some(status)) = child.try_wait()
            {
                return Err(SumoError::Tool {
                    command: "sumo".into(),
                    detail: format!("exited before TraCI connected: {status}"),
                });
            }
            match Client::connect(addr, Duration::from_millis(200)) {
                Ok(c) => return Ok(c),
                Err(e) if Instant::now() >= deadline => return Err(e.into()),
                Err(_) => {}
            }
        }
    }

    /// A TraCI `err` as SUMO's own failure when SUMO has exited (a refused option, a broken
    /// network), with the end of its log; any other error, or one while SUMO runs, unchanged.
    pub fn explain(&mut self, err: SumoError) -> SumoError {
        if !matches!(err, SumoError::Traci(_)) {
            return err;
        }
        std::thread::sleep(Duration::from_millis(100));
        let Some(Ok(Some(status))) = self.child.as_mut().map(Child::try_wait) else { return err };
        let log = std::fs::read_to_string(&self.log).unwrap_or_default();
        let tail: Vec<&str> = log.lines().rev().take(4).collect();
        let tail: Vec<&str> = tail.into_iter().rev().collect();
        SumoError::Tool {
            command: "sumo".into(),
            detail: format!("exited ({status}) while {err}; {}: {}", self.log.display(), tail.join(" | ")),
        }
    }

    /// CPU time SUMO has used so far (zero where `/proc` cannot be read).
    #[must_use]
    pub fn cpu(&self) -> Duration {
        self.child.as_ref().map_or(Duration::ZERO, |c| crate::cpu_time::of_process(Some(c.id()), false))
    }

    /// Waits for SUMO to exit after a TraCI close; kills it after a minute.
    ///
    /// # Errors
    /// [`SumoError::Tool`] for a failed exit or a timeout.
    pub fn wait(mut self) -> Result<(), SumoError> {
        let Some(mut child) = self.child.take() else { return Ok(()) };
        let deadline = Instant::now() + EXIT_WAIT;
        loop {
            match child.try_wait() {
                Ok(Some(status)) if status.success() => return Ok(()),
                Ok(Some(status)) => {
                    return Err(SumoError::Tool {
                        command: "sumo".into(),
                        detail: format!("exited with {status}"),
                    });
                }
                Ok(None) if Instant::now() < deadline => std::thread::sleep(Duration::from_millis(20)),
                Ok(None) | Err(_) => {
                    let _ = child.kill();
                    let _ = child.wait();
                    return Err(SumoError::Tool {
                        command: "sumo".into(),
                        detail: "did not exit after close".into(),
                    });
                }
            }
        }
    }
}

impl Drop for SumoProcess {
    fn drop(&mut self) {
        if let Some(mut child) = self.child.take() {
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}

/// A loopback port free now (the OS picks it; SUMO binds it a moment later).
fn free_port() -> std::io::Result<u16> {
    let listener = TcpListener::bind((Ipv4Addr::LOCALHOST, 0))?;
    Ok(listener.local_addr()?.port())
}
