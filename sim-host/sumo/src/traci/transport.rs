//! The TCP transport: sends one message and reads the whole reply message. All parsing is in the
//! sans-IO modules beside this one.

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::time::{Duration, Instant};

use crate::traci::error::TraciError;
use crate::traci::framing::{Request, message_body};

/// Largest reply accepted (a program definition of a large network is a few hundred kB).
const MAX_REPLY: usize = 64 << 20;

/// A TCP connection to SUMO's TraCI server.
#[derive(Debug)]
pub struct Transport {
    stream: TcpStream,
    /// The messages being sent and the last replies, reused from exchange to exchange.
    message: Vec<u8>,
    reply: Vec<u8>,
    second_reply: Vec<u8>,
}

impl Transport {
    /// Connects to `addr`, retrying until `wait` has passed (SUMO opens its port after loading
    /// the network).
    ///
    /// # Errors
    /// The last connection error once `wait` has passed.
    pub fn connect(addr: SocketAddr, wait: Duration) -> Result<Transport, TraciError> {
        let deadline = Instant::now() + wait;
        loop {
            match TcpStream::connect_timeout(&addr, Duration::from_secs(1)) {
                Ok(stream) => {
                    stream.set_nodelay(true)?;
                    return Ok(Transport {
                        stream,
                        message: Vec::new(),
                        reply: Vec::new(),
                        second_reply: Vec::new(),
                    });
                }
                Err(e) if Instant::now() >= deadline => return Err(e.into()),
                Err(_) => std::thread::sleep(Duration::from_millis(50)),
            }
        }
    }

    /// Sends `req` and returns the reply's body (its length prefix checked and removed).
    ///
    /// # Errors
    /// [`TraciError::Io`] when the socket fails or SUMO closes it, a framing error for a bad
    /// length.
    pub fn exchange(&mut self, req: &Request) -> Result<&[u8], TraciError> {
        req.write_to(&mut self.message)?;
        self.stream.write_all(&self.message)?;
        let n = read_reply(&mut self.stream, &mut self.reply)?;
        message_body(self.reply.get(..n).unwrap_or_default())
    }

    /// Sends `first` and `second` in one write and returns both replies' bodies: SUMO reads
    /// the second message only once it has answered the first, so a step and the reads of its
    /// result cost one round trip.
    ///
    /// # Errors
    /// As [`exchange`](Self::exchange).
    pub fn exchange_two(&mut self, first: &Request, second: &Request) -> Result<(&[u8], &[u8]), TraciError> {
        first.write_to(&mut self.message)?;
        second.append_to(&mut self.message)?;
        self.stream.write_all(&self.message)?;
        let n = read_reply(&mut self.stream, &mut self.reply)?;
        let m = read_reply(&mut self.stream, &mut self.second_reply)?;
        Ok((
            message_body(self.reply.get(..n).unwrap_or_default())?,
            message_body(self.second_reply.get(..m).unwrap_or_default())?,
        ))
    }
}

/// Reads one whole reply message, its length prefix included, into the start of `reply`, and
/// returns its length. `reply` grows to the largest reply and is reused as it is (bytes past
/// the reply are left from earlier ones, never zeroed again).
fn read_reply(stream: &mut TcpStream, reply: &mut Vec<u8>) -> Result<usize, TraciError> {
    let mut len = [0u8; 4];
    stream.read_exact(&mut len)?;
    let declared = i32::from_be_bytes(len);
    let total = usize::try_from(declared).ok().filter(|n| (4..=MAX_REPLY).contains(n)).ok_or_else(|| {
        TraciError::LengthMismatch { what: "reply message", declared: declared.max(0) as usize, actual: 4 }
    })?;
    if reply.len() < total {
        reply.resize(total, 0);
    }
    if let Some(prefix) = reply.get_mut(..4) {
        prefix.copy_from_slice(&len);
    }
    stream.read_exact(reply.get_mut(4..total).unwrap_or_default())?;
    Ok(total)
}
