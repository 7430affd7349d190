//! Errors of `avn-core`.

/// Errors from constructing core data types.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A sample rate of 0 Hz was given.
    #[error("sample rate must be positive, got {got} Hz")]
    ZeroSampleRate {
        /// The rejected rate.
        got: u32,
    },
    /// An audio buffer had no channels.
    #[error("an audio buffer needs at least one channel")]
    NoChannels,
    /// The channels of an audio buffer had different lengths.
    #[error("channel {channel} has {got} samples, channel 0 has {expected}")]
    RaggedChannels {
        /// Index of the first channel whose length differs.
        channel: usize,
        /// Length of channel 0.
        expected: usize,
        /// Length of the offending channel.
        got: usize,
    },
    /// A room has an invalid size.
    #[error("room {idx}: {reason}")]
    InvalidRoom {
        /// The room's index in the plan.
        idx: usize,
        /// What is wrong.
        reason: &'static str,
    },
    /// Two rooms overlap.
    #[error("rooms {a} and {b} overlap")]
    OverlappingRooms {
        /// One room.
        a: usize,
        /// The other.
        b: usize,
    },
    /// A door is not where a door can be.
    #[error("door {idx} {reason}")]
    InvalidDoor {
        /// The door's index in the plan.
        idx: usize,
        /// What is wrong.
        reason: &'static str,
    },
    /// A furniture box is invalid.
    #[error("furniture {idx} {reason}")]
    InvalidFurniture {
        /// The box's index in the plan.
        idx: usize,
        /// What is wrong.
        reason: &'static str,
    },
    /// A material name is in neither the plan nor the built-in table.
    #[error("unknown material {name:?}")]
    UnknownMaterial {
        /// The name.
        name: String,
    },
    /// A material's values are out of range.
    #[error("material {name:?}: {reason}")]
    InvalidMaterial {
        /// The name.
        name: String,
        /// What is wrong.
        reason: &'static str,
    },
    /// A wall type name is not built in.
    #[error("unknown wall type {name:?} (built in: stud, masonry)")]
    UnknownWallType {
        /// The name.
        name: String,
    },
    /// A position has a NaN or infinite coordinate.
    #[error("{what} position {position} is not finite")]
    NonFinitePosition {
        /// Which position ("source", "receiver").
        what: &'static str,
        /// The position, printed.
        position: String,
    },
    /// A position is outside every room.
    #[error("{what} position {position} is outside every room")]
    PositionOutside {
        /// Which position.
        what: &'static str,
        /// The position, printed.
        position: String,
    },
    /// A position is inside a wall (within the clearance of a room's boundary).
    #[error(
        "{what} position {position} is inside a wall, floor or ceiling (closer than {clearance_m} m)"
    )]
    PositionInWall {
        /// Which position.
        what: &'static str,
        /// The position, printed.
        position: String,
        /// The clearance required, metres.
        clearance_m: f64,
    },
    /// A plan file is not valid JSON for a plan.
    #[error("floor plan JSON: {reason}")]
    PlanJson {
        /// The parser's message.
        reason: String,
    },
}

/// `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
