//! What a road cell is, packed in one word for the car update's hot loop.

/// Marks a field that names nothing.
pub const NONE: u32 = 0xFFFF;

const INTERSECTION: u32 = 1 << 31;
const DIST_MAX: u32 = 0x7FFF;

/// One road cell: an intersection, a cell of an approach zone, or plain road.
///
/// Bits 0–15 hold the intersection id (on an intersection) or the approach id (in an
/// approach zone, else [`NONE`]); bits 16–30 the distance `d` to the stop line (1 on the
/// patch just before the intersection, where the light stands; 0 outside zones); bit 31 marks
/// an intersection.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct CellInfo(u32);

impl CellInfo {
    /// Road that is neither an intersection nor in an approach zone.
    pub const PLAIN: CellInfo = CellInfo(NONE);

    /// The intersection with id `id` (< 0xFFFF).
    #[must_use]
    pub const fn intersection(id: u32) -> CellInfo {
        CellInfo(INTERSECTION | (id & NONE))
    }

    /// Cell `dist` patches upstream of the stop line of approach `approach` (< 0xFFFF).
    #[must_use]
    pub const fn zone(approach: u32, dist: u32) -> CellInfo {
        let d = if dist > DIST_MAX { DIST_MAX } else { dist };
        CellInfo((d << 16) | (approach & NONE))
    }

    /// True on an intersection patch.
    #[must_use]
    pub const fn is_intersection(self) -> bool {
        self.0 & INTERSECTION != 0
    }

    /// True on the patch before an intersection, where the light stands (`d = 1`).
    #[inline]
    #[must_use]
    pub const fn is_stop_line(self) -> bool {
        self.0 >> 16 == 1
    }

    /// True in an approach zone.
    #[inline]
    #[must_use]
    pub const fn in_zone(self) -> bool {
        !self.is_intersection() && self.0 & NONE != NONE
    }

    /// The intersection id or approach id (see the type's docs), or [`NONE`].
    #[inline]
    #[must_use]
    pub const fn id(self) -> u32 {
        self.0 & NONE
    }

    /// Distance to the stop line in patches (0 outside zones; saturates at 32767).
    #[inline]
    #[must_use]
    pub const fn dist(self) -> u32 {
        (self.0 >> 16) & DIST_MAX
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_round_trip() {
        let z = CellInfo::zone(17, 1);
        assert!(z.in_zone() && z.is_stop_line() && !z.is_intersection());
        assert_eq!((z.id(), z.dist()), (17, 1));
        let far = CellInfo::zone(3, 100_000);
        assert_eq!(far.dist(), DIST_MAX);
        assert!(!far.is_stop_line());
        let x = CellInfo::intersection(99);
        assert!(x.is_intersection() && !x.in_zone() && !x.is_stop_line());
        assert_eq!(x.id(), 99);
        assert!(!CellInfo::PLAIN.in_zone() && !CellInfo::PLAIN.is_intersection());
        assert_eq!(CellInfo::PLAIN.id(), NONE);
    }
}
