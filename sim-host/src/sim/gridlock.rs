//! Cars no light can release, and the ticks after without their car procedure.
//!
//! **Stuck for good.** With no turning on a torus (experiment A), a car is *stuck for good*
//! when it stands (speed 0) with a car stuck for good on the patch ahead of it: the cars of a
//! ring of standing cars, each behind the next (a gridlock around a block), and every
//! standing car queued behind such a ring. The car procedure (see [`super`]) gives a stuck car
//! speed 0 again whatever its light shows: a car of the crossing road ahead stops it, a car of
//! its own road ahead gives it that car's speed (0) minus the acceleration, not below 0. So no
//! stuck car moves, the cars ahead of stuck cars stay stuck, and no light can ever release
//! them. (A car standing at a red light with a free patch ahead is not stuck: the green
//! releases it.) Such a car's update only adds one to its `wait_time` and counts it standing;
//! once found (every [`STUCK_EVERY`] ticks while half the cars stand), the tick runs the car
//! procedure over the other cars, in the same shuffled order with the stuck ones left out,
//! and adds the stuck cars' sums. Order matters only between cars that can move; the sums are
//! integer sums, so the tick's metrics are the same bits.
//!
//! **Frozen.** When after a tick no car can turn, every car stands and has a car on the patch
//! ahead of it (so none is at the world's open edge), and no gate has a free entry patch, the
//! whole grid is stuck for good: each tick then changes only the cars' `wait_time` and the tick
//! count, and its metrics are those of every car standing ([`TickSums`] with speed 0, every
//! car stopped, the ticks lost at full free flow). The grid is then stepped without the
//! controllers either: nothing they compute can reach a car any more.
//!
//! Only runs whose lights nobody watches skip this work ([`Sim::skip_gridlock`]): `run` and the
//! sweeps; the live view, the animations, the event log, the bus runs (whose frames are their
//! output) and `bench`'s per-method rates step every car of every tick in full; `bench`'s full
//! reproduction runs the sweeps as `sweep` does, so its car-steps count the skipped cars too.

use sotl_grid::config::{Boundary, SCALE};
use sotl_grid::control::SignalControl;
use sotl_grid::layout::EXIT;

use super::car_step::DriveSums;
use super::{CELL_MASK, FREE, Sim};
use crate::metrics::{TickMetrics, TickSums};

/// How often (in ticks) the cars stuck for good are looked for, while half the cars stand.
pub(super) const STUCK_EVERY: u32 = 64;

/// Where a car stands in the search for stuck cars.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Mark {
    Unknown,
    OnPath,
    Stuck,
    Free,
}

impl<C: SignalControl> Sim<C> {
    /// From now on, once the grid is frozen, step it without the controllers and the car
    /// procedure (the module docs say why the metrics are the same): for runs whose lights and
    /// frames nobody reads.
    pub fn skip_gridlock(&mut self) {
        self.skip_gridlock = true;
    }

    /// The tick from which the grid has been frozen and stepped without the car procedure
    /// (`None` while it is not, or when [`skip_gridlock`](Self::skip_gridlock) was not asked for).
    #[must_use]
    pub fn frozen_since(&self) -> Option<u32> {
        self.frozen_since
    }

    /// How many cars are stuck for good (0 until they are looked for).
    #[must_use]
    pub fn stuck_cars(&self) -> usize {
        self.stuck_count
    }

    /// The occupancy entry of the patch ahead of `cell` ([`FREE`] at the world's open edge).
    fn ahead_of(&self, cell: u32) -> u32 {
        let Some(info) = self.layout.info.get(cell as usize) else { return FREE };
        let next = if info.is_last() {
            self.layout.next.get(cell as usize).copied().unwrap_or(EXIT)
        } else {
            cell + 1
        };
        if next == EXIT { FREE } else { self.cells.get(next as usize).map_or(FREE, |c| c.occ) }
    }

    /// Whether no car can ever move again, whatever the lights show (the module docs).
    pub(super) fn is_frozen(&self) -> bool {
        let occupied = |cell: u32| self.cells.get(cell as usize).is_some_and(|c| c.occ != FREE);
        self.p_turn == 0
            && self.gates.iter().all(|&(cell, _)| occupied(cell))
            && self.cars.iter().all(|car| car.speed == 0 && self.ahead_of(car.cell) != FREE)
    }

    /// Whether the cars stuck for good are looked for after this tick: on a torus without
    /// turning (no car leaves, so ids stay), every [`STUCK_EVERY`] ticks while half the cars stand.
    pub(super) fn stuck_search_due(&self, stopped: u32) -> bool {
        self.skip_gridlock
            && self.p_turn == 0
            && self.config.grid.boundary == Boundary::Torus
            && self.tick.is_multiple_of(STUCK_EVERY)
            && 2 * u64::from(stopped) >= u64::from(self.car_count())
    }

    /// Marks the cars stuck for good (the module docs): each standing car points at the car on
    /// the patch ahead; a car is stuck when following the pointers from it reaches a ring.
    pub(super) fn find_stuck(&mut self) {
        let n = self.cars.len();
        let mut owner = vec![u32::MAX; self.cells.len()];
        for (id, car) in self.cars.iter().enumerate() {
            if let Some(o) = owner.get_mut(car.cell as usize) {
                *o = u32::try_from(id).unwrap_or(u32::MAX);
            }
        }
        let ahead: Vec<Option<usize>> = self
            .cars
            .iter()
            .map(|car| {
                let occ = self.ahead_of(car.cell);
                if car.speed != 0 || occ == FREE {
                    return None;
                }
                owner.get((occ & CELL_MASK) as usize).map(|&o| o as usize).filter(|&o| o < n)
            })
            .collect();
        let mut mark = vec![Mark::Unknown; n];
        let mut path = Vec::new();
        for start in 0..n {
            let mut car = start;
            let verdict = loop {
                match mark[car] {
                    Mark::Unknown => {
                        mark[car] = Mark::OnPath;
                        path.push(car);
                        match ahead[car] {
                            Some(next) => car = next,
                            None => break Mark::Free,
                        }
                    }
                    // Back on this path: a ring, and every car on the path leads into it.
                    Mark::OnPath | Mark::Stuck => break Mark::Stuck,
                    Mark::Free => break Mark::Free,
                }
            };
            for &p in &path {
                mark[p] = verdict;
            }
            path.clear();
        }
        self.stuck = mark.iter().map(|&m| m == Mark::Stuck).collect();
        self.stuck_count = self.stuck.iter().filter(|&&s| s).count();
    }

    /// This tick's order without the stuck cars (the order the car procedure runs in).
    pub(super) fn order_of_the_free(&mut self) {
        self.free_order.clear();
        let stuck = &self.stuck;
        self.free_order
            .extend(self.order.iter().filter(|&&k| !stuck.get(k as usize).copied().unwrap_or(false)));
    }

    /// The stuck cars' tick: one more tick of `wait_time` each, counted standing in `sums`.
    pub(super) fn stuck_cars_wait(&mut self, sums: &mut DriveSums) {
        for (car, _) in self.cars.iter_mut().zip(&self.stuck).filter(|(_, s)| **s) {
            car.wait = car.wait.wrapping_add(1);
            sums.stopped += 1;
            sums.wait += u64::from(car.wait);
        }
    }

    /// One tick of a frozen grid: every car waits one tick more; the metrics of every car
    /// standing.
    pub(super) fn frozen_step(&mut self) -> TickMetrics {
        let mut wait = 0;
        for car in &mut self.cars {
            car.wait = car.wait.wrapping_add(1);
            wait += u64::from(car.wait);
        }
        let cars = self.car_count();
        let sums = TickSums {
            cars,
            speed: 0,
            stopped: cars,
            wait,
            left: 0,
            lost: u64::from(cars) * u64::from(SCALE),
        };
        let metrics = sums.finish(self.tick, cars, 0);
        self.tick += 1;
        metrics
    }
}

#[cfg(test)]
mod tests {
    use sotl_firmware::Method;
    use sotl_grid::{Experiment, RunConfig};

    use crate::local_control;
    use crate::sim::Sim;

    fn placed(cars: u32) -> Sim<crate::LocalControl> {
        let cfg = RunConfig::paper(Experiment::A, Method::Marching, cars, 100, 1);
        Sim::new(&cfg, local_control(&cfg).unwrap()).unwrap()
    }

    #[test]
    fn cars_at_rest_with_room_ahead_are_not_frozen_and_a_full_ring_is() {
        // Placed cars stand at rest; with free patches ahead a light (or nothing) lets them go.
        assert!(!placed(100).is_frozen());
        // Every road patch taken: each car has a car ahead, nothing can ever move.
        let full = placed(placed(0).layout().road_patches());
        assert!(full.is_frozen());
    }
}
