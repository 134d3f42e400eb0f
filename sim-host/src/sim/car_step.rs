//! The car procedure of one tick ([`Step::drive`], see the module docs of [`super`]) and each
//! car's packed contribution to its cell's zone counts.

use core::hint::select_unpredictable;

use sotl_firmware::ApproachDemand;
use sotl_grid::cell_info::CellInfo;
use sotl_grid::config::SCALE;
use sotl_grid::layout::EXIT;
use sotl_grid::seed::{self, Pcg64Mcg};

use super::{
    APPROACH_TABLE, CACHED_TABLE, CELL_BITS, CELL_MASK, CENTRE, Car, Cell, FREE, GONE, PAIR_TABLE, occupant,
};

/// What the car update records besides the cars: the cars that left, the waits that ended.
pub(super) struct Record<'a> {
    pub(super) gone: &'a mut Vec<u32>,
    pub(super) waits: &'a mut [u64],
}

/// What the car update reads that does not change during a tick.
pub(super) struct Step<'a> {
    pub(super) next: &'a [u32],
    /// Per cell: the same patch's cell on the crossing road (itself off intersections); read
    /// on grids that fit the caches.
    pub(super) twin: &'a [u64],
    /// Per intersection id: the sum of its two cells, so `pairs[id] - cell` is the other one;
    /// read instead of `twin` on grids far larger than the caches (one cache line less a car).
    pub(super) pairs: &'a [u32],
    pub(super) blocked: &'a [u8],
    pub(super) a: u32,
    pub(super) omega: u32,
    pub(super) approach_d: u32,
    pub(super) p_turn: u64,
    pub(super) turn_keep: u32,
    /// How many places ahead in the order a car's cell is touched before its update (0: never).
    pub(super) ahead: usize,
}

/// The sums the car update gathers as it goes: distance moved by every car (in [`SCALE`]
/// units), and over the cars still in the world their speeds, how many stand, their waits.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct DriveSums {
    pub(super) moved: u64,
    pub(super) speed: u64,
    pub(super) stopped: u32,
    pub(super) wait: u64,
}

impl Step<'_> {
    /// Runs the car procedure for every car of `order`; returns its [`DriveSums`]. Cars that
    /// left the world are marked [`GONE`] and listed in `record.gone`; each wait that ends (a
    /// car moving after standing) is counted in `record.waits` by its length.
    ///
    /// The working set is small on purpose: a cell is one 8-byte record (what it is and who
    /// stands on it), so a cell and the one ahead share a cache line 7 times in 8; a car is 12
    /// bytes; on large grids an intersection's other cell comes from a table per intersection. The patch ahead
    /// is the next index except on a road's last cell; an intersection's two cells (one per
    /// road) hold the same occupant. Zone counts are 16-bit lanes of a `u64`, so a car's whole
    /// contribution is one add and one subtract (lanes never borrow: every count stays ≥ 0).
    ///
    /// With `PREFETCH` (grids far larger than the caches) the loop first asks the cache for the
    /// record of the car `2 · ahead` places further in the order and the cell of the one `ahead`
    /// places further, so their cache misses overlap with this car's update instead of
    /// following it. A prefetch instruction, not a load: a load that misses holds up the
    /// retirement of everything after it until its line arrives, a prefetch does not.
    ///
    /// Without `OPEN` (a torus: a road's last cell leads back to its first) no car
    /// leaves, and the loop has no exit checks.
    #[inline(never)]
    pub(super) fn drive<const TURN: bool, const PREFETCH: bool, const OPEN: bool>(
        &self,
        order: &[u32],
        cars: &mut [Car],
        cells: &mut [Cell],
        zones: &mut [u64],
        turn_rng: &mut Pcg64Mcg,
        record: Record<'_>,
    ) -> DriveSums {
        let Record { gone, waits } = record;
        let (a, max, omega, d) = (self.a, SCALE, self.omega, self.approach_d);
        let mut sums = DriveSums::default();
        // Every table is a power of two long and indexed through `m`: one length check here
        // instead of one per access (indices are below the table size anyway). Without
        // `PREFETCH` the length is `CACHED_TABLE`, so `m` is a constant of the code.
        let n = if PREFETCH { cells.len() } else { CACHED_TABLE };
        let m = n - 1;
        let cells = &mut cells[..n];
        let pairs = &self.pairs[..PAIR_TABLE];
        let twin_of = &self.twin[..n];
        let zones = &mut zones[..APPROACH_TABLE];
        let blocked = &self.blocked[..APPROACH_TABLE];
        let at = |x: u32| x as usize & m;
        // The other cell of `cell`'s patch: the crossing road's on an intersection, else itself.
        // On a grid in the caches the cell table's load is cheaper than the computation.
        let twin = |cell: u32, info: CellInfo| {
            if PREFETCH {
                select_unpredictable(
                    info.is_intersection(),
                    pairs[info.id_or_dist() as usize].wrapping_sub(cell),
                    cell,
                )
            } else {
                twin_of[at(cell)] as u32
            }
        };
        // A car's contribution to the zone counts of the cell it stood on (`old`) or stands on:
        // on a grid in the caches its lanes come with the twin from the same table entry.
        let delta = |cell: u32, info: CellInfo, stopped: bool| {
            if PREFETCH {
                zone_delta(info, stopped, omega, d)
            } else {
                (twin_of[at(cell)] >> 32) | (u64::from(stopped) << 32)
            }
        };
        for (i, &k) in order.iter().enumerate() {
            if PREFETCH {
                if let Some(&f) = order.get(i + 2 * self.ahead) {
                    prefetch(cars.as_ptr().wrapping_add(f as usize));
                }
                if let Some(car) = order.get(i + self.ahead).and_then(|&f| cars.get(f as usize)) {
                    prefetch(cells.as_ptr().wrapping_add(at(car.cell)));
                }
            }
            let Some(car) = cars.get_mut(k as usize) else { continue };
            let mut cell = car.cell;
            let mut info = cells[at(cell)].info;
            if TURN && info.is_intersection() && seed::chance(turn_rng, self.p_turn) {
                // Same patch, crossing road: both cells of the intersection now name the new one.
                let old = cell;
                cell = twin(cell, info);
                car.frac = CENTRE;
                car.speed = (u32::from(car.speed) * self.turn_keep / SCALE) as u16;
                let e = occupant(cell, u32::from(car.speed));
                cells[at(cell)].occ = e;
                cells[at(old)].occ = e;
                car.cell = cell;
                info = cells[at(cell)].info;
            }
            let v = u32::from(car.speed);
            let (next, ahead) = if info.is_last() {
                let n = self.next[cell as usize];
                (n, if OPEN && n == EXIT { FREE } else { cells[at(n)].occ })
            } else {
                (cell + 1, cells[at(cell + 1)].occ)
            };
            // Red or yellow at the stop line: stop. Else own road ahead: follow; crossing road
            // ahead: stop; nothing (or the open edge): speed up.
            let red = info.is_stop_line() & (blocked[info.approach() as usize] != 0);
            let own = ahead & CELL_MASK == next;
            // `select_unpredictable` (a conditional move), not branches: with cars in random
            // order, branches on the speed rule would be mispredicted often.
            let up = (v + a).min(max);
            let follow = (ahead >> CELL_BITS).saturating_sub(a);
            let speed = select_unpredictable(ahead == FREE, up, select_unpredictable(own, follow, 0));
            let speed = select_unpredictable(red, 0, speed);
            // Never into an occupied patch: a follower stops at the end of its own.
            let room = select_unpredictable(own, max - 1 - u32::from(car.frac), max);
            let moved = speed.min(room);
            let frac = u32::from(car.frac) + moved;
            sums.moved += u64::from(moved);
            let stopped = speed == 0;
            if !stopped
                && car.wait > 0
                && let Some(w) = waits.get_mut(car.wait as usize)
            {
                *w += 1;
            }
            car.speed = speed as u16;
            // A wait grows by one a tick, so it cannot reach 2³² within any run (4·10⁹ ticks).
            car.wait = select_unpredictable(stopped, car.wait.wrapping_add(1), 0);
            let cross = frac >= max;
            let old = delta(cell, info, v == 0);
            let here_twin = twin(cell, info);
            if OPEN && cross & (next == EXIT) {
                cells[at(cell)].occ = FREE;
                cells[at(here_twin)].occ = FREE;
                zones[info.approach() as usize] -= old;
                car.cell = GONE;
                gone.push(k);
                continue;
            }
            sums.speed += u64::from(speed);
            sums.stopped += u32::from(stopped);
            sums.wait += u64::from(car.wait);
            // Whether or not the car changes patch, the same stores run (selected by a mask):
            // a branch here would be mispredicted whenever speeds are mixed. Off intersections
            // a cell's twin is itself, so the twin stores repeat the plain ones.
            let new_cell = select_unpredictable(cross, next, cell);
            let new_info = cells[at(new_cell)].info;
            let e = occupant(new_cell, speed);
            cells[at(cell)].occ = FREE;
            cells[at(here_twin)].occ = FREE;
            cells[at(new_cell)].occ = e;
            cells[at(twin(new_cell, new_info))].occ = e;
            zones[info.approach() as usize] -= old;
            zones[new_info.approach() as usize] += delta(new_cell, new_info, stopped);
            car.cell = new_cell;
            car.frac = select_unpredictable(cross, frac.wrapping_sub(max), frac) as u16;
        }
        sums
    }
}

/// Asks the cache for the line holding `p` without waiting for it (nothing on targets without
/// a prefetch instruction); `p` is never read, so any address will do.
#[inline(always)]
#[allow(unsafe_code)]
fn prefetch<T>(p: *const T) {
    // SAFETY: a prefetch never reads or writes memory and cannot fault, whatever the address;
    // SSE, which the intrinsic needs, is part of every x86-64 target.
    #[cfg(target_arch = "x86_64")]
    unsafe {
        core::arch::x86_64::_mm_prefetch::<{ core::arch::x86_64::_MM_HINT_T0 }>(p.cast());
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = p;
}

/// The packed counts (16-bit lanes: approaching, near, stopped) as firmware demand.
#[inline]
pub(super) const fn demand_of(z: u64) -> ApproachDemand {
    ApproachDemand {
        approaching: z as u16,
        near: (z >> 16) as u16,
        stopped: (z >> 32) as u16,
        exit_stopped: 0,
        downstream: 0,
    }
}

/// A car's contribution to its cell's zone counts, packed as in [`demand_of`]: in the
/// `approaching` lane within `d` of the stop line (every zone cell for `d` =
/// [`DIST_LIMIT`](super::DIST_LIMIT), the paper's whole block). Outside zones it goes to the
/// table's [`NONE`](sotl_grid::cell_info::NONE) entry, which nobody reads.
#[inline]
pub(super) fn zone_delta(info: CellInfo, stopped: bool, omega: u32, d: u32) -> u64 {
    u64::from(info.is_near(d)) | (u64::from(info.is_near(omega)) << 16) | (u64::from(stopped) << 32)
}
