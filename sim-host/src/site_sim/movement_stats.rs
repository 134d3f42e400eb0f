//! Per-movement measures of a single-intersection run: delay per vehicle, queue length and
//! throughput, gathered per car step and summarised at the end.

/// What is gathered for one lane, one group or one pedestrian crossing during a run.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct MovementTally {
    /// Delay of every vehicle (or pedestrian) served, in car steps (seconds).
    pub delays: Vec<u64>,
    /// Vehicles that crossed the stop line.
    pub crossed: u64,
    /// Vehicles (pedestrians) that arrived.
    pub arrived: u64,
    /// Σ queue over the car steps.
    pub queue_sum: u64,
    /// The longest queue seen.
    pub queue_max: u32,
}

impl MovementTally {
    /// Adds one car step's queue.
    pub fn record_queue(&mut self, queue: u32) {
        self.queue_sum += u64::from(queue);
        self.queue_max = self.queue_max.max(queue);
    }

    /// The summary over `steps` car steps of one second each.
    #[must_use]
    pub fn summary(&self, steps: u64) -> MovementSummary {
        let mut sorted = self.delays.clone();
        sorted.sort_unstable();
        let served = sorted.len() as u64;
        let mean_delay_s = (served > 0).then(|| sorted.iter().sum::<u64>() as f64 / served as f64);
        // Nearest rank: the smallest delay with at least 95 % of the delays at or below it.
        let p95_delay_s =
            sorted.get((served * 95).div_ceil(100).saturating_sub(1) as usize).map(|&d| d as f64);
        let hours = steps as f64 / 3600.0;
        MovementSummary {
            arrived: self.arrived,
            served,
            mean_delay_s,
            p95_delay_s,
            max_queue: self.queue_max,
            mean_queue: if steps == 0 { 0.0 } else { self.queue_sum as f64 / steps as f64 },
            throughput_per_h: if steps == 0 { 0.0 } else { self.crossed as f64 / hours },
        }
    }
}

/// The measures of one movement over a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MovementSummary {
    /// Vehicles (pedestrians) that arrived.
    pub arrived: u64,
    /// Vehicles that left the box (pedestrians whose walk began).
    pub served: u64,
    /// Mean delay per served vehicle, seconds (none served: `None`).
    pub mean_delay_s: Option<f64>,
    /// 95th percentile of the delay, seconds.
    pub p95_delay_s: Option<f64>,
    /// Longest queue, vehicles (pedestrians waiting).
    pub max_queue: u32,
    /// Mean queue over the car steps.
    pub mean_queue: f64,
    /// Vehicles over the stop line per hour.
    pub throughput_per_h: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_95th_percentile_is_the_nearest_rank() {
        let tally = MovementTally { delays: (1..=20).collect(), crossed: 20, ..Default::default() };
        let s = tally.summary(3600);
        assert_eq!(s.p95_delay_s, Some(19.0));
        assert_eq!(s.mean_delay_s, Some(10.5));
        assert_eq!(s.throughput_per_h, 20.0);
    }

    #[test]
    fn nothing_served_has_no_delay() {
        let s = MovementTally::default().summary(100);
        assert_eq!((s.mean_delay_s, s.p95_delay_s), (None, None));
    }
}
