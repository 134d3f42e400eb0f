//! [`Session`]: one SUMO simulation in this process, through the C++ shim over libsumo
//! (`src/libsumo/shim.cpp`). The only module of the crate with `unsafe`: the calls into the
//! shim. Everything else is typed and safe.
//!
//! libsumo keeps its simulation in global state, so a process has at most one open: a second
//! [`Session::start`] while one is open is [`LibsumoError::Busy`]. A closed session's
//! simulation can be started again (runs in one process go one after the other, as `compare`
//! runs them). A session is tied to the thread that started it (it is not `Send`).

#![allow(unsafe_code)]

use std::ffi::c_char;
use std::marker::PhantomData;
use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use crate::libsumo_error::LibsumoError;

// SAFETY (of the declarations): these are the extern "C" functions of src/libsumo/shim.cpp,
// compiled and linked by build.rs with this feature, with these signatures (`size_t` is
// `usize`, `uint8_t` is `u8`, `int` is `i32` on the targets SUMO's wheels exist for). Each is
// `noexcept` and catches every exception, so none unwinds into Rust.
unsafe extern "C" {
    fn sotl_ls_error(len: *mut usize) -> *const c_char;
    fn sotl_ls_start(
        args: *const *const c_char,
        lens: *const usize,
        n: usize,
        log: *const c_char,
        log_len: usize,
    ) -> i32;
    fn sotl_ls_step(target: f64) -> i32;
    fn sotl_ls_set_state(
        light: *const c_char,
        light_len: usize,
        state: *const c_char,
        state_len: usize,
    ) -> i32;
    fn sotl_ls_define(
        ids: *const *const c_char,
        lens: *const usize,
        variables: *const u8,
        n: usize,
        table: *mut usize,
    ) -> i32;
    fn sotl_ls_read(table: usize, wanted: *const u8, values: *mut f64, n: usize) -> i32;
    fn sotl_ls_close() -> i32;
}

/// Set while a session is open.
static OPEN: AtomicBool = AtomicBool::new(false);
/// Numbers the sessions, so a table of reads is never used with another session's simulation.
static GENERATION: AtomicU64 = AtomicU64::new(0);

/// What one entry of a table of reads reads, after the step (the shim's codes).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Variable {
    /// A lane's vehicle number (vehicles whose front is on it).
    LaneVehicleNumber = 1,
    /// A loop's vehicle number (vehicles over it during the step).
    LoopVehicleNumber = 2,
    /// A loop's mean speed over the step, m/s (−1 without a vehicle).
    LoopMeanSpeed = 3,
}

/// A table of reads registered with a session: read it with [`Session::read`].
#[derive(Debug)]
pub struct Reads {
    generation: u64,
    table: usize,
    len: usize,
}

impl Reads {
    /// The number of entries.
    #[must_use]
    pub fn len(&self) -> usize {
        self.len
    }

    /// True without an entry.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

/// One open SUMO simulation in this process.
#[derive(Debug)]
pub struct Session {
    generation: u64,
    open: bool,
    /// libsumo's state is the process's, used from the thread that started it.
    _not_send: PhantomData<*const ()>,
}

/// The shim's message of its last failure, for `call`.
fn failure(call: &'static str) -> LibsumoError {
    let mut len = 0usize;
    // SAFETY: `len` is a valid place for the shim to write; the pointer it returns is its
    // message's bytes (`len` of them), valid until the next call into the shim, which cannot
    // come before they are copied here (a session is used from one thread).
    let message = unsafe {
        let ptr = sotl_ls_error(&raw mut len);
        if ptr.is_null() { Vec::new() } else { std::slice::from_raw_parts(ptr.cast::<u8>(), len).to_vec() }
    };
    LibsumoError::Call { call, message: String::from_utf8_lossy(&message).into_owned() }
}

fn check(status: i32, call: &'static str) -> Result<(), LibsumoError> {
    if status == 0 { Ok(()) } else { Err(failure(call)) }
}

impl Session {
    /// Starts SUMO in this process with `args` (as `sumo` would get them, without the program
    /// name), its console output into `log`, with `SUMO_HOME` set to `home` (SUMO finds its XML
    /// schemas there, as the TCP backend's `sumo` process does).
    ///
    /// # Errors
    /// [`LibsumoError::Busy`] while another session is open; [`LibsumoError::Call`] with SUMO's
    /// message when it refuses the arguments or the files.
    pub fn start(home: &Path, args: &[String], log: &Path) -> Result<Session, LibsumoError> {
        if OPEN.compare_exchange(false, true, Ordering::AcqRel, Ordering::Acquire).is_err() {
            return Err(LibsumoError::Busy);
        }
        if std::env::var_os("SUMO_HOME").as_deref() != Some(home.as_os_str()) {
            // SAFETY: std's own environment accesses hold its lock, so the only hazard is C code
            // reading the environment on another thread meanwhile: `sotl-sumo` runs no other
            // thread, and in a test binary the other threads are Rust tests (whose environment
            // reads and process spawns take std's lock). It is set once per value, before SUMO
            // starts.
            unsafe { std::env::set_var("SUMO_HOME", home) };
        }
        let session = Session {
            generation: GENERATION.fetch_add(1, Ordering::AcqRel) + 1,
            open: true,
            _not_send: PhantomData,
        };
        let ptrs: Vec<*const c_char> = args.iter().map(|a| a.as_ptr().cast::<c_char>()).collect();
        let lens: Vec<usize> = args.iter().map(String::len).collect();
        let log = log.as_os_str().as_encoded_bytes();
        // SAFETY: `ptrs` and `lens` hold `args.len()` entries, each pointing to the bytes of a
        // string of `args` (alive for the call) of that length; `log` is `log.len()` bytes. The
        // shim copies all of them before it returns.
        let status = unsafe {
            sotl_ls_start(ptrs.as_ptr(), lens.as_ptr(), args.len(), log.as_ptr().cast::<c_char>(), log.len())
        };
        // A failed start is closed (and OPEN cleared) when `session` drops.
        check(status, "Simulation.start")?;
        Ok(session)
    }

    /// Runs one simulation step (`target` 0), or steps up to `target` seconds.
    ///
    /// # Errors
    /// [`LibsumoError::Call`].
    pub fn step(&mut self, target: f64) -> Result<(), LibsumoError> {
        // SAFETY: no pointer is passed; the simulation is open (`self` exists).
        check(unsafe { sotl_ls_step(target) }, "Simulation.step")
    }

    /// Sets light `light`'s red-yellow-green state.
    ///
    /// # Errors
    /// [`LibsumoError::Call`] for an unknown light or a state of the wrong length.
    pub fn set_state(&mut self, light: &str, state: &[u8]) -> Result<(), LibsumoError> {
        // SAFETY: both pointers point to that many bytes of live slices, copied by the shim.
        let status = unsafe {
            sotl_ls_set_state(
                light.as_ptr().cast::<c_char>(),
                light.len(),
                state.as_ptr().cast::<c_char>(),
                state.len(),
            )
        };
        check(status, "TrafficLight.setRedYellowGreenState")
    }

    /// Registers the reads of variable `variables[i]` of object `ids[i]`, read together by
    /// [`read`](Self::read).
    ///
    /// # Errors
    /// [`LibsumoError::Table`] when `ids` and `variables` differ in length.
    pub fn define_reads(&mut self, ids: &[String], variables: &[Variable]) -> Result<Reads, LibsumoError> {
        if ids.len() != variables.len() {
            return Err(LibsumoError::Table(format!("{} ids with {} variables", ids.len(), variables.len())));
        }
        let ptrs: Vec<*const c_char> = ids.iter().map(|a| a.as_ptr().cast::<c_char>()).collect();
        let lens: Vec<usize> = ids.iter().map(String::len).collect();
        let codes: Vec<u8> = variables.iter().map(|&v| v as u8).collect();
        let mut table = 0usize;
        // SAFETY: `ptrs`, `lens` and `codes` hold `ids.len()` entries, each pointer to that
        // many bytes of a live string, copied by the shim; `table` is a valid place to write.
        let status = unsafe {
            sotl_ls_define(ptrs.as_ptr(), lens.as_ptr(), codes.as_ptr(), ids.len(), &raw mut table)
        };
        check(status, "define reads")?;
        Ok(Reads { generation: self.generation, table, len: ids.len() })
    }

    /// Reads `reads` of the step last run into `values`: every entry, or with `wanted` only
    /// those it marks (the others keep their value).
    ///
    /// # Errors
    /// [`LibsumoError::Table`] for a table of another session or buffers of the wrong length;
    /// [`LibsumoError::Call`] for an unknown loop or lane.
    pub fn read(
        &mut self,
        reads: &Reads,
        wanted: Option<&[bool]>,
        values: &mut [f64],
    ) -> Result<(), LibsumoError> {
        if reads.generation != self.generation {
            return Err(LibsumoError::Table("a table of reads of another simulation".to_owned()));
        }
        if values.len() != reads.len || wanted.is_some_and(|w| w.len() != reads.len) {
            return Err(LibsumoError::Table(format!(
                "buffers of {} values and {:?} wanted for {} reads",
                values.len(),
                wanted.map(<[bool]>::len),
                reads.len
            )));
        }
        let wanted = wanted.map_or(std::ptr::null(), |w| w.as_ptr().cast::<u8>());
        // SAFETY: `values` has `reads.len` entries to write, `wanted` is null or `reads.len`
        // bools (one byte each, 0 or 1, read as `uint8_t`); the table is this session's, of
        // `reads.len` entries (the shim checks it again).
        let status = unsafe { sotl_ls_read(reads.table, wanted, values.as_mut_ptr(), reads.len) };
        check(status, "read")
    }

    /// Ends the simulation: SUMO writes its outputs. The process may start another.
    ///
    /// # Errors
    /// [`LibsumoError::Call`] when SUMO fails to close.
    pub fn close(mut self) -> Result<(), LibsumoError> {
        self.open = false;
        let result = Session::end();
        OPEN.store(false, Ordering::Release);
        result
    }

    fn end() -> Result<(), LibsumoError> {
        // SAFETY: no pointer is passed; the shim's close is harmless without a simulation.
        check(unsafe { sotl_ls_close() }, "Simulation.close")
    }
}

impl Drop for Session {
    fn drop(&mut self) {
        if self.open {
            // A run that failed half-way: its simulation is closed all the same (its error is
            // the run's, already returned).
            let _ = Session::end();
            OPEN.store(false, Ordering::Release);
        }
    }
}
