//! Lane variables, get `0xA3`: the vehicle number after the step (vehicles whose front is on
//! the lane), which tells a lane empty of vehicles in one get (`src/traci/quiet_lanes.rs`).

/// Get a lane variable.
pub const CMD_GET_LANE: u8 = 0xA3;
/// Vehicles on the lane after the last step (integer), the same variable id as a loop's.
pub const VAR_LAST_STEP_VEHICLE_NUMBER: u8 = 0x10;
