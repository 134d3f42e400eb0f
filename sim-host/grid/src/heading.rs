//! [`Heading`]: the travel direction of a one-way road, and the signal group that serves it.

use sotl_firmware::Group;

/// Travel direction of a road.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Heading {
    /// Towards `+x`.
    East,
    /// Towards `-x`.
    West,
    /// Towards `-y`.
    South,
    /// Towards `+y`.
    North,
}

impl Heading {
    /// The signal group serving this heading: A for horizontal roads, B for vertical ones.
    #[must_use]
    pub const fn group(self) -> Group {
        match self {
            Heading::East | Heading::West => Group::A,
            Heading::South | Heading::North => Group::B,
        }
    }

    /// Lower-case name (`"east"`, ...).
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Heading::East => "east",
            Heading::West => "west",
            Heading::South => "south",
            Heading::North => "north",
        }
    }
}
