//! A TraCI client written for this project: a sans-IO codec (one file per layer and command
//! family) and a thin TCP transport.
//!
//! - [`reader`], [`value`]: bounds-checked reads and TraCI's typed values;
//! - [`framing`]: messages, commands and status replies;
//! - [`control`]: get version, simulation step, close;
//! - [`variable`]: the get/set variable family; [`traffic_light`], [`induction_loop`]: their
//!   variables and the structures they return;
//! - [`subscription`]: variable subscriptions, whose results come with every step reply;
//! - [`transport`], [`client`]: the socket, and one method per exchange.

pub mod client;
pub mod control;
pub mod error;
pub mod framing;
pub mod induction_loop;
pub mod lane;
pub mod quiet_lanes;
pub mod reader;
pub mod step_presence;
pub mod subscription;
pub mod traffic_light;
pub mod transport;
pub mod value;
pub mod variable;

pub use client::Client;
pub use error::TraciError;
