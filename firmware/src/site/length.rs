//! Lengths on the ground: detector distances and pedestrian crossing lengths.

/// A length in centimetres, `0 ..= 655.35 m`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Centimetres(pub u16);
