//! The grid model of DESIGN.md section 2: cars, lights, detection zones, one tick at a time.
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

use sotl_firmware::detector::LoopSample;
use sotl_firmware::{ApproachDemand, Aspect, Demand, Instant, PerGroup};

use crate::cell_info::{CellInfo, NONE};
use crate::config::{Boundary, Detectors, RunConfig, SCALE};
use crate::control::{Readings, SignalControl};
use crate::error::SimError;
use crate::layout::{EXIT, Layout};
use crate::metrics::{TickMetrics, TickSums};
use crate::seed::{self, Pcg64Mcg, Stream};

/// Marks a free slot in the occupancy grid.
const EMPTY: u32 = u32::MAX;
/// Marks a car that left the world during this tick.
const GONE: u32 = u32::MAX;
/// Position of a new or placed car within its patch: the centre.
const CENTRE: u16 = (SCALE / 2) as u16;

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
    occ: Vec<u32>,
    order: Vec<u32>,
    demands: Vec<Demand>,
    samples: Vec<PerGroup<LoopSample>>,
    loop_slots: Vec<[u32; 4]>,
    blocked: Vec<bool>,
    gates: Vec<(u32, u64)>,
    order_rng: Pcg64Mcg,
    turn_rng: Pcg64Mcg,
    inflow_rng: Pcg64Mcg,
    tick: u32,
    accel: u16,
    omega: u32,
    p_turn: u64,
    turn_keep: u32,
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
            return Err(SimError::Control(format!(
                "controller side serves {} intersections, the grid has {n}",
                control.intersections()
            )));
        }
        let patches = layout.road_patches();
        if config.cars > patches {
            return Err(SimError::TooManyCars { cars: config.cars, patches });
        }
        let omega = u32::from(config.params.omega);
        let lambda = u32::from(config.params.lambda);
        let loop_slots = layout
            .approaches
            .iter()
            .map(|a| {
                let at = |d: u32| {
                    let len = u32::try_from(a.zone.len()).unwrap_or(u32::MAX);
                    if len == 0 { NONE } else { layout.slot[a.zone[(d.min(len) - 1) as usize] as usize] }
                };
                let len = u32::try_from(a.zone.len()).unwrap_or(u32::MAX);
                [at(len), at(omega), at(lambda), at(1)]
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
        let mut sim = Sim {
            occ: vec![EMPTY; patches as usize],
            cars: Vec::with_capacity(config.cars as usize),
            order: Vec::with_capacity(config.cars as usize),
            demands: vec![Demand::default(); n],
            samples: vec![PerGroup::default(); n],
            loop_slots,
            blocked: vec![true; 2 * n],
            gates,
            order_rng: seed::stream(config.seed, config.cars, Stream::Order),
            turn_rng: seed::stream(config.seed, config.cars, Stream::Turning),
            inflow_rng: seed::stream(config.seed, config.cars, Stream::Inflow),
            tick: 0,
            accel: config.grid.acceleration,
            omega,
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
        self.occ[self.layout.slot[car.cell as usize] as usize] = id;
        zone_enter(&mut self.demands, self.layout.info[car.cell as usize], car.speed == 0, self.omega);
        self.cars.push(car);
        self.order.push(id);
    }

    /// Runs one tick; returns its metrics.
    ///
    /// # Errors
    /// [`SimError::Control`] when the controller side fails or returns lamps for the wrong
    /// number of intersections.
    pub fn step(&mut self) -> Result<TickMetrics, SimError> {
        let now = Instant(self.tick);
        if let Some(every) = self.config.reset_every
            && self.tick > 0
            && self.tick.is_multiple_of(every)
        {
            self.control.reset(now).map_err(|e| SimError::Control(e.to_string()))?;
        }
        let readings = match self.config.detectors {
            Detectors::Ideal => Readings::Counts(&self.demands),
            Detectors::Loop => {
                self.sample_loops();
                Readings::Loops(&self.samples)
            }
        };
        let lamps = self.control.step(now, readings).map_err(|e| SimError::Control(e.to_string()))?;
        if lamps.len() != self.demands.len() {
            return Err(SimError::Control(format!(
                "{} lamps returned for {} intersections",
                lamps.len(),
                self.demands.len()
            )));
        }
        for (b, l) in self.blocked.chunks_exact_mut(2).zip(lamps) {
            b[0] = l.a != Aspect::Green;
            b[1] = l.b != Aspect::Green;
        }
        shuffle(&mut self.order, &mut self.order_rng);
        let sums = self.move_cars();
        if sums.left > 0 {
            self.remove_gone();
        }
        let entered = self.inflow();
        let metrics = sums.finish(self.tick, self.car_count(), entered);
        self.tick += 1;
        Ok(metrics)
    }

    fn sample_loops(&mut self) {
        let occ = &self.occ;
        let present = |s: u32| s != NONE && occ[s as usize] != EMPTY;
        for (sample, slots) in self.samples.iter_mut().zip(self.loop_slots.chunks_exact(2)) {
            for (s, l) in [&mut sample.a, &mut sample.b].into_iter().zip(slots) {
                *s = LoopSample {
                    entry: present(l[0]),
                    near: present(l[1]),
                    queue: present(l[2]),
                    stop: present(l[3]),
                };
            }
        }
    }

    /// The car procedure for every car, in this tick's order.
    fn move_cars(&mut self) -> TickSums {
        let mut sums = TickSums::default();
        let a = self.accel;
        let max = SCALE as u16;
        let layout = &self.layout;
        let (next_of, slot_of, info_of) = (&layout.next[..], &layout.slot[..], &layout.info[..]);
        let cars = &mut self.cars[..];
        let occ = &mut self.occ[..];
        let demands = &mut self.demands[..];
        let blocked = &self.blocked[..];
        let omega = self.omega;
        for &k in &self.order {
            let mut car = cars[k as usize];
            let mut info = info_of[car.cell as usize];
            if self.p_turn > 0 && info.is_intersection() && seed::chance(&mut self.turn_rng, self.p_turn) {
                let x = &layout.intersections[info.id() as usize];
                car.cell = if car.cell == x.h_cell { x.v_cell } else { x.h_cell };
                car.frac = CENTRE;
                car.speed = (u32::from(car.speed) * self.turn_keep / SCALE) as u16;
                info = info_of[car.cell as usize];
            }
            let was_stopped = car.speed == 0;
            let next = next_of[car.cell as usize];
            let mut room = max;
            let speed = if info.is_stop_line() && blocked[info.id() as usize] {
                0
            } else if next == EXIT {
                (car.speed + a).min(max)
            } else {
                let o = occ[slot_of[next as usize] as usize];
                if o == EMPTY {
                    (car.speed + a).min(max)
                } else {
                    let leader = cars[o as usize];
                    if leader.cell != next {
                        0 // a car of the crossing road
                    } else {
                        room = max - 1 - car.frac;
                        leader.speed.saturating_sub(a)
                    }
                }
            };
            let moved = speed.min(room);
            let frac = u32::from(car.frac) + u32::from(moved);
            sums.lost += u64::from(max - moved);
            car.speed = speed;
            let stopped = speed == 0;
            if frac >= SCALE {
                occ[slot_of[car.cell as usize] as usize] = EMPTY;
                zone_leave(demands, info, was_stopped, omega);
                if next == EXIT {
                    cars[k as usize] = Car { cell: GONE, ..car };
                    sums.left += 1;
                    continue;
                }
                car.cell = next;
                car.frac = (frac - SCALE) as u16;
                occ[slot_of[next as usize] as usize] = k;
                zone_enter(demands, info_of[next as usize], stopped, omega);
            } else {
                car.frac = frac as u16;
                if was_stopped != stopped && info.in_zone() {
                    let s = &mut approach_mut(demands, info.id()).stopped;
                    *s = if stopped { s.wrapping_add(1) } else { s.wrapping_sub(1) };
                }
            }
            car.wait = if stopped { car.wait.saturating_add(1) } else { 0 };
            sums.cars += 1;
            sums.speed += u64::from(speed);
            sums.stopped += u32::from(stopped);
            sums.wait += u64::from(car.wait);
            cars[k as usize] = car;
        }
        sums
    }

    /// Drops the cars that left; the last car takes each free index.
    fn remove_gone(&mut self) {
        let mut i = 0;
        while i < self.cars.len() {
            if self.cars[i].cell == GONE {
                self.cars.swap_remove(i);
                if let Some(moved) = self.cars.get(i)
                    && moved.cell != GONE
                {
                    self.occ[self.layout.slot[moved.cell as usize] as usize] =
                        u32::try_from(i).unwrap_or(EMPTY);
                }
            } else {
                i += 1;
            }
        }
        self.order.clear();
        self.order.extend(0..u32::try_from(self.cars.len()).unwrap_or(u32::MAX));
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
            if self.occ[self.layout.slot[cell as usize] as usize] != EMPTY {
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

    /// The exact zone counts of every intersection (what ideal detectors report).
    #[must_use]
    pub fn demands(&self) -> &[Demand] {
        &self.demands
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

    /// True when the light of approach `approach` (id `2 · intersection + group`) stops cars.
    #[must_use]
    pub fn blocked(&self, approach: usize) -> bool {
        self.blocked.get(approach).copied().unwrap_or(true)
    }

    /// Moves car `id` to `cell` at `frac` with `speed` (tests and scenario set-up: keeps the
    /// occupancy grid and zone counts consistent).
    ///
    /// # Errors
    /// [`SimError::Config`] when `id` or `cell` does not exist or the target patch is taken.
    pub fn set_car(&mut self, id: usize, cell: u32, frac: u16, speed: u16) -> Result<(), SimError> {
        let Some(&old) = self.cars.get(id) else {
            return Err(SimError::Config(format!("no car {id}")));
        };
        if cell as usize >= self.layout.cells() || u32::from(frac) >= SCALE || u32::from(speed) > SCALE {
            return Err(SimError::Config("cell, frac or speed out of range".into()));
        }
        let target = self.layout.slot[cell as usize] as usize;
        let own = self.layout.slot[old.cell as usize] as usize;
        if target != own && self.occ[target] != EMPTY {
            return Err(SimError::Config("target patch is occupied".into()));
        }
        zone_leave(&mut self.demands, self.layout.info[old.cell as usize], old.speed == 0, self.omega);
        self.occ[own] = EMPTY;
        self.occ[target] = u32::try_from(id).unwrap_or(EMPTY);
        zone_enter(&mut self.demands, self.layout.info[cell as usize], speed == 0, self.omega);
        self.cars[id] = Car { cell, frac, speed, wait: old.wait };
        Ok(())
    }

    /// Recounts every approach zone from the cars (a check of the incremental counts).
    #[must_use]
    pub fn recount(&self) -> Vec<Demand> {
        let mut d = vec![Demand::default(); self.demands.len()];
        for car in &self.cars {
            zone_enter(&mut d, self.layout.info[car.cell as usize], car.speed == 0, self.omega);
        }
        d
    }

    /// Which car stands on each road patch (`None`: free), by slot.
    #[must_use]
    pub fn occupancy(&self) -> Vec<Option<u32>> {
        self.occ.iter().map(|&o| (o != EMPTY).then_some(o)).collect()
    }
}

/// The zone counts of approach `id` (`2 · intersection + group index`).
#[inline]
fn approach_mut(demands: &mut [Demand], id: u32) -> &mut ApproachDemand {
    let d = &mut demands[(id >> 1) as usize];
    if id & 1 == 0 { &mut d.a } else { &mut d.b }
}

#[inline]
fn zone_enter(demands: &mut [Demand], info: CellInfo, stopped: bool, omega: u32) {
    if info.in_zone() {
        let z = approach_mut(demands, info.id());
        z.approaching = z.approaching.wrapping_add(1);
        z.near = z.near.wrapping_add(u16::from(info.dist() <= omega));
        z.stopped = z.stopped.wrapping_add(u16::from(stopped));
    }
}

#[inline]
fn zone_leave(demands: &mut [Demand], info: CellInfo, stopped: bool, omega: u32) {
    if info.in_zone() {
        let z = approach_mut(demands, info.id());
        z.approaching = z.approaching.wrapping_sub(1);
        z.near = z.near.wrapping_sub(u16::from(info.dist() <= omega));
        z.stopped = z.stopped.wrapping_sub(u16::from(stopped));
    }
}

/// A uniform Fisher–Yates shuffle; two 32-bit draws from each 64-bit output, each mapped to its
/// range by Lemire's multiply-shift (bias below `n / 2³²`, i.e. < 10⁻⁶ for the paper's sizes).
fn shuffle(order: &mut [u32], rng: &mut Pcg64Mcg) {
    use rand_core::Rng;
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
        use rand_core::Rng;
        self.next_u32() & 1 == 1
    }
}
