//! [`LinkError`]: why the virtual CAN bus between the co-simulation and the lights' controllers
//! could not be built or failed in a step, naming the light or node and keeping the protocol's
//! or the bus's own error as the cause.

use sotl_bus::{BusError, EndpointId};
use sotl_protocol::{DecodeError, PageError, SequenceError};

/// Which of the two streams a frame belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stream {
    /// SiteDetectors pages, co-simulation to node.
    Detector,
    /// SiteLampState pages, node to co-simulation.
    Lamp,
}

impl core::fmt::Display for Stream {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            Stream::Detector => "detector",
            Stream::Lamp => "lamp",
        })
    }
}

/// An error of the virtual controller link.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LinkError {
    /// The bus had no endpoint left for the co-simulation or a light.
    #[error("no endpoint for {owner}")]
    NoEndpoint {
        /// `the co-simulation` or `` light `NAME` ``.
        owner: String,
    },
    /// More lights than a CAN bus addresses.
    #[error("light `{light}`: a CAN bus addresses at most 127 nodes, this network has {count}")]
    TooManyLights {
        /// The first light without a node id.
        light: String,
        /// The network's number of lights.
        count: usize,
    },
    /// A light with more loops than a SiteDetectors sample carries.
    #[error("light `{light}` has {loops} loops; a SiteDetectors sample carries at most {max}")]
    TooManyLoops {
        /// The light.
        light: String,
        /// Its loops.
        loops: usize,
        /// The most a sample carries.
        max: usize,
    },
    /// A light with more signal groups than a SiteLampState command carries.
    #[error("light `{light}` has {groups} signal groups; a SiteLampState command carries at most {max}")]
    TooManyGroups {
        /// The light.
        light: String,
        /// Its signal groups.
        groups: usize,
        /// The most a command carries.
        max: usize,
    },
    /// A detector frame a node received does not decode.
    #[error("node {node}: detector frame: {source}")]
    DetectorFrame {
        /// The receiving node.
        node: u8,
        /// The decoder's refusal.
        #[source]
        source: DecodeError,
    },
    /// A lamp frame the co-simulation received does not decode.
    #[error("lamp frame: {source}")]
    LampFrame {
        /// The decoder's refusal.
        #[source]
        source: DecodeError,
    },
    /// A lamp frame from a node the link does not hold.
    #[error("lamp frame from unknown node {node}")]
    UnknownNode {
        /// The node id in the frame.
        node: u8,
    },
    /// A frame out of its alive-counter sequence (repeated, lost or stale).
    #[error("node {node}: {stream} frame: {source}")]
    Sequence {
        /// The node of the stream.
        node: u8,
        /// The stream.
        stream: Stream,
        /// The E2E checker's refusal.
        #[source]
        source: SequenceError,
    },
    /// A page that does not fit the pages already held for its tick.
    #[error("node {node}: {stream} page: {source}")]
    Page {
        /// The node of the stream.
        node: u8,
        /// The stream.
        stream: Stream,
        /// The page set's refusal.
        #[source]
        source: PageError,
    },
    /// A node's pages of a step did not all arrive.
    #[error("node {node}: no complete {stream} pages for tick {tick}")]
    Incomplete {
        /// The node of the stream.
        node: usize,
        /// The stream.
        stream: Stream,
        /// The step's time in milliseconds.
        tick: u32,
    },
    /// The bus refused a frame.
    #[error("transmit on endpoint {endpoint}: {source}")]
    Transmit {
        /// The sending endpoint.
        endpoint: EndpointId,
        /// The bus's refusal.
        #[source]
        source: BusError,
    },
    /// A transmit queue was full (the link sizes them for one step's frames).
    #[error("transmit on endpoint {endpoint}: queue full")]
    QueueFull {
        /// The sending endpoint.
        endpoint: EndpointId,
    },
}
