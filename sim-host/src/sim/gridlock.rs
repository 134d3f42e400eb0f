//! A gridlock no light can release, and the ticks after it without the car procedure.
//!
//! **When the grid is frozen.** After a tick, the grid is *frozen* when no car can turn
//! (`P_turn = 0`), every car stands (speed 0) and every car has a car on the patch ahead of
//! it (so none is at the world's open edge), and no gate has a free entry patch. The car
//! procedure (see [`super`]) then gives every car speed 0 again whatever its light shows: a
//! car of the crossing road ahead stops it, a car of its own road ahead gives it that car's
//! speed (0) minus the acceleration, not below 0. No car moves, so on the next tick the same
//! holds, and on every tick after: no light can ever release a frozen grid. (A car standing at
//! a red light with a free patch ahead is not frozen: the green releases it.)
//!
//! **The ticks after.** On a frozen grid each tick changes only the cars' `wait_time` (one
//! more) and the tick count: the tick's metrics are those of every car standing
//! ([`TickSums`] with speed 0, every car stopped, the ticks lost at full free flow), the same
//! sums the car procedure would add, in the same order, so the run's averages are the same
//! bits. Neither the controllers nor the car procedure run: nothing they would compute can
//! reach a car any more. Only runs whose lights nobody watches skip them
//! ([`Sim::skip_gridlock`]): `run` and the sweeps; the live view, the animations, the event
//! log and the bus runs (whose frames are their output) step every tick in full.

use sotl_grid::config::SCALE;
use sotl_grid::control::SignalControl;
use sotl_grid::layout::EXIT;

use super::{FREE, Sim};
use crate::metrics::{TickMetrics, TickSums};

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

    /// Whether no car can ever move again, whatever the lights show (the module docs).
    pub(super) fn is_frozen(&self) -> bool {
        let occupied = |cell: u32| self.cells.get(cell as usize).is_some_and(|c| c.occ != FREE);
        let blocked_ahead = |cell: u32| {
            let Some(info) = self.layout.info.get(cell as usize) else { return false };
            let next = if info.is_last() {
                self.layout.next.get(cell as usize).copied().unwrap_or(EXIT)
            } else {
                cell + 1
            };
            next != EXIT && occupied(next)
        };
        self.p_turn == 0
            && self.gates.iter().all(|&(cell, _)| occupied(cell))
            && self.cars.iter().all(|car| car.speed == 0 && blocked_ahead(car.cell))
    }

    /// One tick of a frozen grid: every car waits one tick more; the metrics of every car
    /// standing.
    pub(super) fn frozen_step(&mut self) -> TickMetrics {
        let mut wait = 0;
        for car in &mut self.cars {
            car.wait = car.wait.saturating_add(1);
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
