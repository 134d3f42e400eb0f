//! The paper's grid model: cars, lights, detection zones, one tick at a time.
//!
//! Each tick, in this order:
//! 1. every `reset_every` ticks, the controller side is reset (the paper's reset experiment);
//! 2. the detector readings (ideal zone counts, or loop presence) go to the controller side,
//!    which returns every intersection's lamps;
//! 3. every car, in a fresh uniformly random order (a Fisher–Yates shuffle of the previous
//!    order), runs the car procedure below;
//! 4. cars that left an open world are removed; the gates create new cars;
//! 5. the tick's metrics are taken.
//!
//! The car procedure (NetLogo's Traffic Grid, as Gershenson's model runs it):
//! - *(turning, B)* on an intersection patch, with probability `P_turn`, the car turns into
//!   the crossing street's direction: it stays on its patch, is placed at the patch's centre
//!   on the new road (where NetLogo's turtle stands once its heading changes), and keeps
//!   [`crate::GridConfig::turn_keep`] of its speed (the paper only says it slows down). The
//!   paper's "a car turns only where it does not land on another car" always holds here,
//!   since a patch holds one car;
//! - on the patch before an intersection whose light for its group is red or yellow: speed 0;
//! - else it looks at the patch ahead: a car of the crossing road there: speed 0; a car of
//!   its own road there: that car's speed minus the acceleration (not below 0); nothing there
//!   (or the world's open edge): its speed plus the acceleration (not above 1);
//! - it moves forward by its speed, **except** that it never enters an occupied patch: when it
//!   follows a car whose patch it would reach (that car has not moved yet this tick, or stands),
//!   it stops at the end of its own patch. NetLogo lets the follower slide into, or past, the
//!   leader's patch; here one car per patch always holds, as the zone counts and loops assume.
//!   The speed variable keeps the rule's value;
//! - `wait_time` becomes 0 when its speed is above 0, else grows by one.
//!
//! Zone counts are kept incrementally: a car changes them only when it crosses into another
//! patch, stops, starts, turns, enters or leaves, so a tick costs nothing per approach.

use rand_core::Rng;

use sotl_firmware::detector::LoopSample;
use sotl_firmware::{Aspect, Demand, Instant, PerGroup};

use sotl_grid::cell_info::{CellInfo, NONE};
use sotl_grid::config::{Boundary, Detectors, RunConfig, SCALE};
use sotl_grid::control::{Readings, SignalControl};
use sotl_grid::layout::Layout;
use sotl_grid::seed::{self, Pcg64Mcg, Stream};
use sotl_node::ControlError;

mod beyond;
mod beyond_loops;
mod car_step;
mod gridlock;
mod inspect;

use beyond::Beyond;
use beyond_loops::BeyondLoops;
use car_step::{DriveSums, Record, Step, demand_of, zone_delta};

use crate::error::SimError;
use crate::loop_faults::LoopFaults;
use crate::metrics::{TickMetrics, TickSums};

/// Bits of a cell id in an occupancy entry; the speed takes the 10 bits above.
const CELL_BITS: u32 = 22;
const CELL_MASK: u32 = (1 << CELL_BITS) - 1;
/// Occupancy entry of a free cell (no cell id is all ones, see [`sotl_grid::layout::MAX_CELLS`]).
const FREE: u32 = CELL_MASK;
/// `cell` of a car that left the world during this tick.
const GONE: u32 = u32::MAX;
/// Position of a new or placed car within its patch: the centre.
const CENTRE: u16 = (SCALE / 2) as u16;
/// Size of the tables indexed by approach id: every id below [`NONE`], and [`NONE`] for "no zone".
const APPROACH_TABLE: usize = NONE as usize + 1;
/// Size of the table of intersection pairs: every value of [`CellInfo::id_or_dist`].
const PAIR_TABLE: usize = 1 << 15;
/// Cell tables at least this long (8 bytes an entry: 512 KB, a quarter of this machine's L2)
/// make the car update touch the cells of the cars ahead in the order first.
const PREFETCH_CELLS: usize = 1 << 16;
/// The length of the cell and twin tables of every grid whose tables would be shorter than
/// [`PREFETCH_CELLS`]: padded to this one length, their index mask is a constant of the car
/// update's code instead of a value it keeps in a register. The padding is never read, so it
/// costs its allocation (512 KB for the two tables) and no cache line.
const CACHED_TABLE: usize = PREFETCH_CELLS / 2;
/// How many places ahead in the order the car update touches a car's cell (its record twice
/// as far ahead): far enough to cover a miss to the last-level cache, near enough that the
/// touched lines are still there.
const PREFETCH_AHEAD: usize = 8;

/// One road cell as the car update reads it: what it is, and its occupant ([`occupant`] or
/// [`FREE`]). Eight bytes, so a cell and the one ahead of it share a cache line 7 times in 8.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(C, align(8))]
struct Cell {
    info: CellInfo,
    occ: u32,
}

/// The occupancy entry of a car on `cell` with `speed`: the cell tells its road, the speed is
/// what a follower reads, so the car table is not touched for the leader.
#[inline]
const fn occupant(cell: u32, speed: u32) -> u32 {
    cell | (speed << CELL_BITS)
}

/// One car: where it is and how fast it goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Car {
    /// Global cell index (see [`Layout`]).
    pub cell: u32,
    /// Position inside the patch, in `[0, SCALE)`, in the direction of travel.
    pub frac: u16,
    /// Speed in `[0, SCALE]` thousandths of a patch per tick.
    pub speed: u16,
    /// `wait_time`: ticks since the speed was last above 0.
    pub wait: u32,
}

/// One run's state, driving the controller side `C`.
#[derive(Debug)]
pub struct Sim<C: SignalControl> {
    layout: Layout,
    config: RunConfig,
    control: C,
    cars: Vec<Car>,
    /// Per global cell: what it is and its occupant; an intersection's two cells always hold
    /// the same occupant. Padded to a power of two entries, so the hot loop indexes it with a
    /// mask the compiler can check once.
    cells: Vec<Cell>,
    /// Per intersection id (the table [`PAIR_TABLE`] long): the sum of its two cells' ids.
    pairs: Vec<u32>,
    /// Per cell: its twin (`layout.twin`) in the low 32 bits, its zone lanes (a car's
    /// [`car_step::zone_delta`] there when moving) in the high ones; padded as `cells` is
    /// (padding cells are their own twins, outside every zone).
    twin: Vec<u64>,
    order: Vec<u32>,
    /// Ids of the cars that left during this tick (reused buffer).
    gone: Vec<u32>,
    zones: Vec<u64>,
    demands: Vec<Demand>,
    samples: Vec<PerGroup<LoopSample>>,
    /// Per approach: the cells of its entry, near, queue and stop-line loops ([`NONE`]: no zone).
    loop_cells: Vec<[u32; 4]>,
    /// The faulty loops (`--loop-faults`; none by default).
    loop_faults: LoopFaults,
    /// Per approach id: 1 while its light stops cars (red or yellow); entry [`NONE`] stays 0.
    blocked: Vec<u8>,
    gates: Vec<(u32, u64)>,
    order_rng: Pcg64Mcg,
    turn_rng: Pcg64Mcg,
    inflow_rng: Pcg64Mcg,
    tick: u32,
    accel: u16,
    omega: u32,
    /// The approach distance `d` the `approaching` count covers, in patches.
    approach_d: u32,
    p_turn: u64,
    turn_keep: u32,
    /// What the controllers read beyond the approach zones (only for the methods that use it).
    beyond: Beyond,
    /// The exit loops and downstream estimates of a loop-detection run (only for the methods
    /// that read them).
    beyond_loops: BeyondLoops,
    /// Completed waits by length (a car's `wait_time` when it moves again), for the tail of the
    /// wait distribution; index 0 unused.
    waits: Vec<u64>,
    /// Whether a frozen grid is stepped without the car procedure ([`Sim::skip_gridlock`]).
    skip_gridlock: bool,
    /// The tick from which the grid is frozen and so stepped (see `gridlock.rs`).
    frozen_since: Option<u32>,
    /// Per car id: stuck for good (see `gridlock.rs`); empty until looked for.
    stuck: Vec<bool>,
    /// How many entries of `stuck` are set.
    stuck_count: usize,
    /// This tick's order without the stuck cars (reused buffer).
    free_order: Vec<u32>,
}

impl<C: SignalControl> Sim<C> {
    /// A run of `config` whose lights `control` sets; places `config.cars` cars at random on
    /// empty road patches (on an intersection patch, on either road with equal chance), at rest.
    ///
    /// # Errors
    /// [`SimError`] for a bad configuration, too many cars, or a controller side that does not
    /// serve one controller per intersection.
    pub fn new(config: &RunConfig, control: C) -> Result<Sim<C>, SimError> {
        let config = config.validate()?;
        let layout = Layout::new(&config.grid)?;
        let n = layout.intersections.len();
        if control.intersections() != n {
            return Err(ControlError::Intersections { served: control.intersections(), grid: n }.into());
        }
        let patches = layout.road_patches();
        if config.cars > patches {
            return Err(SimError::TooManyCars { cars: config.cars, patches });
        }
        let omega = u32::from(config.params.omega);
        let lambda = u32::from(config.params.lambda);
        let approach_d = match config.params.approach_distance {
            0 => DIST_LIMIT,
            d => u32::from(d),
        };
        let beyond = Beyond::new(&layout, &config);
        let beyond_loops = BeyondLoops::new(&layout, &config);
        let loop_cells = layout
            .approaches
            .iter()
            .map(|a| {
                let at = |d: u32| {
                    let len = u32::try_from(a.zone.len()).unwrap_or(u32::MAX);
                    if len == 0 { NONE } else { a.zone[(d.min(len) - 1) as usize] }
                };
                let len = u32::try_from(a.zone.len()).unwrap_or(u32::MAX);
                [at(len.min(approach_d)), at(omega), at(lambda), at(1)]
            })
            .collect();
        let gates = if config.grid.inflow && config.grid.boundary == Boundary::Open {
            layout
                .roads
                .iter()
                .map(|r| (r.first, seed::threshold(config.grid.shares.of(r.heading))))
                .collect()
        } else {
            Vec::new()
        };
        // One spare entry past the last cell, rounded up to a power of two (and, below
        // `PREFETCH_CELLS`, up to `CACHED_TABLE`).
        let table = used_table(layout.cells());
        let table = if table < PREFETCH_CELLS { CACHED_TABLE } else { table };
        let mut sim = Sim {
            cells: {
                let mut cells: Vec<Cell> = layout.info.iter().map(|&info| Cell { info, occ: FREE }).collect();
                cells.resize(table, Cell { info: CellInfo::PLAIN, occ: FREE });
                cells
            },
            twin: {
                let lanes = |info| car_step::zone_delta(info, false, omega, approach_d) << 32;
                let mut twin: Vec<u64> = layout
                    .twin
                    .iter()
                    .zip(&layout.info)
                    .map(|(&t, &info)| u64::from(t) | lanes(info))
                    .collect();
                twin.extend((layout.cells() as u64)..(table as u64));
                twin
            },
            pairs: {
                let mut pairs = vec![0; PAIR_TABLE];
                for (p, x) in pairs.iter_mut().zip(&layout.intersections) {
                    *p = x.h_cell + x.v_cell;
                }
                pairs
            },
            zones: vec![0; APPROACH_TABLE],
            cars: Vec::with_capacity(config.cars as usize),
            order: Vec::with_capacity(config.cars as usize),
            gone: Vec::new(),
            demands: vec![Demand::default(); n],
            samples: vec![PerGroup::default(); n],
            loop_cells,
            loop_faults: LoopFaults::draw(config.loop_faults, 2 * n, config.seed, config.cars),
            blocked: vec![0; APPROACH_TABLE],
            gates,
            order_rng: seed::stream(config.seed, config.cars, Stream::Order),
            turn_rng: seed::stream(config.seed, config.cars, Stream::Turning),
            inflow_rng: seed::stream(config.seed, config.cars, Stream::Inflow),
            tick: 0,
            accel: config.grid.acceleration,
            omega,
            approach_d,
            beyond,
            beyond_loops,
            waits: vec![0; config.ticks as usize + 2],
            skip_gridlock: false,
            frozen_since: None,
            stuck: Vec::new(),
            stuck_count: 0,
            free_order: Vec::new(),
            p_turn: seed::threshold(config.grid.p_turn),
            turn_keep: (config.grid.turn_keep * f64::from(SCALE)).round() as u32,
            layout,
            config,
            control,
        };
        sim.place_cars();
        Ok(sim)
    }

    fn place_cars(&mut self) {
        let mut rng = seed::stream(self.config.seed, self.config.cars, Stream::Placement);
        let mut slots: Vec<u32> = (0..self.layout.road_patches()).collect();
        for k in 0..self.config.cars as usize {
            let rest = u32::try_from(slots.len() - k).unwrap_or(u32::MAX);
            let j = k + seed::below(&mut rng, rest) as usize;
            slots.swap(k, j);
            let cells = self.layout.slot_cells[slots[k] as usize];
            let cell = if cells[1] != NONE && rng.next_u32_bit() { cells[1] } else { cells[0] };
            self.add_car(Car { cell, frac: CENTRE, speed: 0, wait: 0 });
        }
    }

    fn add_car(&mut self, car: Car) {
        let id = u32::try_from(self.cars.len()).unwrap_or(u32::MAX);
        self.set_occ(car.cell, occupant(car.cell, u32::from(car.speed)));
        let info = self.layout.info[car.cell as usize];
        self.zones[info.approach() as usize] += zone_delta(info, car.speed == 0, self.omega, self.approach_d);
        self.cars.push(car);
        self.order.push(id);
    }

    /// Runs one tick; returns its metrics.
    ///
    /// # Errors
    /// [`SimError::Host`] when the controller side fails or returns lamps for the wrong
    /// number of intersections.
    pub fn step(&mut self) -> Result<TickMetrics, SimError> {
        if self.frozen_since.is_some() {
            return Ok(self.frozen_step());
        }
        let now = Instant(self.tick);
        if let Some(every) = self.config.reset_every
            && self.tick > 0
            && self.tick.is_multiple_of(every)
        {
            self.control.reset(now).map_err(|e| ControlError::Backend(Box::new(e)))?;
        }
        for (d, z) in self.demands.iter_mut().zip(self.zones.chunks_exact(2)) {
            // Each count is a 16-bit lane of the packed u64.
            *d = Demand::new(demand_of(z[0]), demand_of(z[1]));
        }
        self.sense_beyond();
        let readings = match self.config.detectors {
            Detectors::Ideal => Readings::Counts(&self.demands),
            Detectors::Loop => {
                self.sample_loops();
                self.sense_beyond_loops();
                Readings::Loops(&self.samples, &self.beyond_loops.samples)
            }
        };
        let lamps = self.control.step(now, readings).map_err(|e| ControlError::Backend(Box::new(e)))?;
        if lamps.len() != self.demands.len() {
            return Err(
                ControlError::LampCount { returned: lamps.len(), intersections: self.demands.len() }.into()
            );
        }
        for (b, l) in self.blocked.chunks_exact_mut(2).zip(lamps) {
            b[0] = u8::from(l.a != Aspect::Green);
            b[1] = u8::from(l.b != Aspect::Green);
        }
        shuffle(&mut self.order, &mut self.order_rng);
        let sums = self.move_cars();
        let entered = self.inflow();
        let metrics = sums.finish(self.tick, self.car_count(), entered);
        self.tick += 1;
        if self.skip_gridlock && sums.speed == 0 && self.is_frozen() {
            self.frozen_since = Some(self.tick);
        } else if self.stuck_search_due(sums.stopped) {
            self.find_stuck();
        }
        Ok(metrics)
    }

    /// Forgets the waits completed so far (the start of the measured window).
    pub fn reset_waits(&mut self) {
        self.waits.fill(0);
    }

    /// The 95th percentile and the maximum of the waits completed since
    /// [`reset_waits`](Self::reset_waits), with the waits of the cars standing now counted as
    /// they stand (so a gridlock shows as waits as long as the run); `(0, 0)` without a wait.
    #[must_use]
    pub fn wait_tail(&self) -> (u32, u32) {
        let mut hist = self.waits.clone();
        for car in &self.cars {
            if car.wait > 0
                && let Some(h) = hist.get_mut(car.wait as usize)
            {
                *h += 1;
            }
        }
        let total: u64 = hist.iter().sum();
        if total == 0 {
            return (0, 0);
        }
        let max = hist.iter().rposition(|&n| n > 0).unwrap_or(0);
        let rank = (total * 95).div_ceil(100);
        let mut seen = 0;
        let p95 = hist
            .iter()
            .position(|&n| {
                seen += n;
                seen >= rank
            })
            .unwrap_or(max);
        (u32::try_from(p95).unwrap_or(u32::MAX), u32::try_from(max).unwrap_or(u32::MAX))
    }

    fn sample_loops(&mut self) {
        let cells = &self.cells;
        let present = |c: u32| c != NONE && cells[c as usize].occ != FREE;
        for (sample, cells) in self.samples.iter_mut().zip(self.loop_cells.chunks_exact(2)) {
            for (s, l) in [&mut sample.a, &mut sample.b].into_iter().zip(cells) {
                *s = LoopSample {
                    entry: present(l[0]),
                    near: present(l[1]),
                    queue: present(l[2]),
                    stop: present(l[3]),
                };
            }
        }
        if !self.loop_faults.is_empty() {
            // Only approaches that have loops (a road entering on an intersection has none).
            for (i, sample) in self.samples.iter_mut().enumerate() {
                for (id, s) in [(2 * i, &mut sample.a), (2 * i + 1, &mut sample.b)] {
                    if self.loop_cells.get(id).is_some_and(|c| c[0] != NONE) {
                        *s = self.loop_faults.apply(id, *s);
                    }
                }
            }
        }
    }

    /// The car procedure for every car, in this tick's order; then the tick's sums.
    fn move_cars(&mut self) -> TickSums {
        let stuck = self.stuck_count > 0;
        if stuck {
            self.order_of_the_free();
        }
        let ahead = if self.cells.len() >= PREFETCH_CELLS { PREFETCH_AHEAD } else { 0 };
        debug_assert!(ahead > 0 || self.cells.len() == CACHED_TABLE);
        let step = Step {
            next: &self.layout.next,
            twin: &self.twin,
            pairs: &self.pairs,
            blocked: &self.blocked,
            a: u32::from(self.accel),
            omega: self.omega,
            approach_d: self.approach_d,
            p_turn: self.p_turn,
            turn_keep: self.turn_keep,
            ahead,
        };
        let mut gone = std::mem::take(&mut self.gone);
        let record = Record { gone: &mut gone, waits: &mut self.waits };
        let order = if stuck { &self.free_order } else { &self.order };
        let (cars, cells, zones, rng) =
            (&mut self.cars, &mut self.cells, &mut self.zones, &mut self.turn_rng);
        // Large grids keep the exit checks on the torus too: there the loop without them
        // compiled to more instructions a car (callgrind), not fewer.
        let open = self.config.grid.boundary == Boundary::Open;
        let mut drive = match (self.p_turn > 0, ahead > 0, open) {
            (false, false, false) => {
                step.drive::<false, false, false>(order, cars, cells, zones, rng, record)
            }
            (false, false, true) => step.drive::<false, false, true>(order, cars, cells, zones, rng, record),
            (false, true, _) => step.drive::<false, true, true>(order, cars, cells, zones, rng, record),
            (true, false, false) => step.drive::<true, false, false>(order, cars, cells, zones, rng, record),
            (true, false, true) => step.drive::<true, false, true>(order, cars, cells, zones, rng, record),
            (true, true, _) => step.drive::<true, true, true>(order, cars, cells, zones, rng, record),
        };
        if stuck {
            self.stuck_cars_wait(&mut drive);
        }
        let left = u32::try_from(gone.len()).unwrap_or(u32::MAX);
        if !gone.is_empty() {
            // Largest index first, so each swap brings in a car still in the world.
            gone.sort_unstable_by(|a, b| b.cmp(a));
            for &k in &gone {
                self.cars.swap_remove(k as usize);
            }
            gone.clear();
            self.order.clear();
            self.order.extend(0..u32::try_from(self.cars.len()).unwrap_or(u32::MAX));
        }
        self.gone = gone;
        let DriveSums { moved, speed, stopped, wait } = drive;
        let cars = self.car_count();
        let updated = u64::from(cars) + u64::from(left);
        TickSums { cars, speed, stopped, wait, left, lost: updated * u64::from(SCALE) - moved }
    }

    /// The gates: each is chosen with its direction's share; a chosen gate with a free entry
    /// patch creates a car at rest with probability `P_newc = 1 - c / c_max`.
    fn inflow(&mut self) -> u32 {
        let c_max = self.config.cars;
        let mut entered = 0;
        for g in 0..self.gates.len() {
            let (cell, share) = self.gates[g];
            if !seed::chance(&mut self.inflow_rng, share) {
                continue;
            }
            if self.cells[cell as usize].occ != FREE {
                continue;
            }
            let c = self.car_count();
            if seed::below(&mut self.inflow_rng, c_max) >= c {
                self.add_car(Car { cell, frac: CENTRE, speed: 0, wait: 0 });
                entered += 1;
            }
        }
        entered
    }

    /// Cars in the world.
    #[must_use]
    pub fn car_count(&self) -> u32 {
        u32::try_from(self.cars.len()).unwrap_or(u32::MAX)
    }

    /// The cars (ids are indices; they change when cars leave).
    #[must_use]
    pub fn cars(&self) -> &[Car] {
        &self.cars
    }

    /// The road network.
    #[must_use]
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// The run's configuration.
    #[must_use]
    pub fn config(&self) -> &RunConfig {
        &self.config
    }

    /// The next tick to run.
    #[must_use]
    pub fn tick(&self) -> u32 {
        self.tick
    }

    /// The exact zone counts of every intersection now (what ideal detectors report).
    #[must_use]
    pub fn demands(&self) -> Vec<Demand> {
        self.zones
            .chunks_exact(2)
            .take(self.demands.len())
            .map(|z| Demand::new(demand_of(z[0]), demand_of(z[1])))
            .collect()
    }

    /// The loop presence sampled for the last tick (loop detectors only).
    #[must_use]
    pub fn loop_samples(&self) -> &[PerGroup<LoopSample>] {
        &self.samples
    }

    /// The controller side.
    #[must_use]
    pub fn control(&self) -> &C {
        &self.control
    }

    /// Bytes of the tables the car update reads and writes every tick: per cell its record,
    /// successor and (on grids in the caches) twin, per intersection its pair (on larger grids), per car its record and its place in the order, per
    /// approach its zone counts and its light.
    #[must_use]
    pub fn working_set_bytes(&self) -> usize {
        // The padding of the tables past `used_table` is never touched.
        let table = used_table(self.layout.cells());
        let cells = table * size_of::<Cell>() + self.layout.next.len() * size_of::<u32>();
        // Small grids read the twin table, large ones the pairs (see `car_step::Step`).
        let pairs = if self.cells.len() >= PREFETCH_CELLS {
            self.layout.intersections.len() * size_of::<u32>()
        } else {
            table * size_of::<u64>()
        };
        let cars = self.cars.len() * (size_of::<Car>() + size_of::<u32>());
        let approaches = (self.layout.approaches.len() + 1) * (size_of::<u64>() + size_of::<u8>());
        cells + pairs + cars + approaches
    }

    /// True when the light of approach `approach` (id `2 · intersection + group`) stops cars.
    #[must_use]
    pub fn blocked(&self, approach: usize) -> bool {
        approach < 2 * self.demands.len() && self.blocked.get(approach).is_some_and(|&b| b != 0)
    }

    /// Writes `entry` to `cell` and, on an intersection, to its twin on the crossing road.
    fn set_occ(&mut self, cell: u32, entry: u32) {
        self.cells[cell as usize].occ = entry;
        self.cells[self.layout.twin[cell as usize] as usize].occ = entry;
    }
}

/// The cell table's length a grid of `cells` cells needs: one spare entry past the last cell,
/// rounded up to a power of two.
fn used_table(cells: usize) -> usize {
    (cells + 1).next_power_of_two()
}

/// An approach distance covering every zone cell (zone distances saturate at this value).
const DIST_LIMIT: u32 = 0x7FFF;

/// A uniform Fisher–Yates shuffle; two 32-bit draws from each 64-bit output, each mapped to its
/// range by Lemire's multiply-shift (bias below `n / 2³²`, i.e. < 10⁻⁶ for the paper's sizes).
fn shuffle(order: &mut [u32], rng: &mut Pcg64Mcg) {
    let mut i = order.len();
    while i > 1 {
        let r = rng.next_u64();
        let j = ((r & 0xFFFF_FFFF) * i as u64) >> 32;
        order.swap(i - 1, j as usize);
        i -= 1;
        if i > 1 {
            let j = ((r >> 32) * i as u64) >> 32;
            order.swap(i - 1, j as usize);
            i -= 1;
        }
    }
}

/// One random bit, for choosing a road at an intersection patch.
trait NextBit {
    fn next_u32_bit(&mut self) -> bool;
}

impl NextBit for Pcg64Mcg {
    fn next_u32_bit(&mut self) -> bool {
        self.next_u32() & 1 == 1
    }
}
