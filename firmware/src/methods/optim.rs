//! optim: a fixed-time green wave to the south-east.
//!
//! Intersection `i` at `(x_i, y_i)` in a world of radius `r` switches when the global phase
//! equals `round((2r + x_i - y_i) / 4)`, its green turning yellow one tick earlier; the paper
//! uses `p = r + 3`.

use crate::methods::fixed_time::FixedTimePlan;
use crate::params::Params;
use crate::time::{Instant, Ticks};

/// Where an intersection stands in the paper's grid: patch coordinates `x, y ∈ [-r, r]`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Site {
    /// Patch column `x_i` (east positive).
    pub x: i16,
    /// Patch row `y_i` (north positive).
    pub y: i16,
    /// World radius `r`: the world spans `[-r, r]` on both axes.
    pub r: u16,
}

/// The optim offset `round((2r + x - y) / 4)`, halves rounded up as NetLogo's `round` does;
/// 0 for a site outside the world (where `2r + x - y < 0`).
#[must_use]
pub fn offset(site: Site) -> Ticks {
    let v = 2 * i32::from(site.r) + i32::from(site.x) - i32::from(site.y);
    Ticks(u32::try_from((v + 2).div_euclid(4)).unwrap_or(0))
}

/// The optim plan of `site`, starting at `epoch`.
#[must_use]
pub fn plan(params: &Params, site: Site, epoch: Instant) -> FixedTimePlan {
    FixedTimePlan::new(params, offset(site), epoch)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offsets_follow_the_formula() {
        let r = 80;
        assert_eq!(offset(Site { x: 0, y: 0, r }), Ticks(40));
        assert_eq!(offset(Site { x: -65, y: 65, r }), Ticks(8)); // (160 - 130) / 4 = 7.5 -> 8
        assert_eq!(offset(Site { x: 80, y: -80, r }), Ticks(80));
        assert_eq!(offset(Site { x: -80, y: 80, r }), Ticks(0));
        assert_eq!(offset(Site { x: 1, y: 0, r }), Ticks(40)); // 161 / 4 = 40.25
        assert_eq!(offset(Site { x: 2, y: 0, r }), Ticks(41)); // 162 / 4 = 40.5 -> 41
    }
}
