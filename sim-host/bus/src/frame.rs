//! A plain classic CAN 2.0 frame, for tests and for callers without a frame type of their own.
//!
//! The buses are generic over any [`embedded_can::Frame`]; the simulator uses the protocol crate's
//! frame type. This one exists so that the bus crate and its tests need neither the protocol crate
//! nor a socket.

use embedded_can::{Frame, Id};

/// A classic CAN 2.0 frame: an 11- or 29-bit identifier and 0 ..= 8 data bytes (or a remote
/// request with a DLC of 0 ..= 8). Plain data, `Copy`, 16 bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ClassicFrame {
    id: Id,
    remote: bool,
    dlc: u8,
    data: [u8; 8],
}

impl ClassicFrame {
    /// The data bytes as a fixed array (bytes past the DLC are zero).
    pub fn data_array(&self) -> [u8; 8] {
        self.data
    }
}

impl Frame for ClassicFrame {
    fn new(id: impl Into<Id>, data: &[u8]) -> Option<Self> {
        let dlc = u8::try_from(data.len()).ok().filter(|&n| n <= 8)?;
        let mut buf = [0u8; 8];
        buf.get_mut(..data.len())?.copy_from_slice(data);
        Some(ClassicFrame { id: id.into(), remote: false, dlc, data: buf })
    }

    fn new_remote(id: impl Into<Id>, dlc: usize) -> Option<Self> {
        let dlc = u8::try_from(dlc).ok().filter(|&n| n <= 8)?;
        Some(ClassicFrame { id: id.into(), remote: true, dlc, data: [0; 8] })
    }

    fn is_extended(&self) -> bool {
        matches!(self.id, Id::Extended(_))
    }

    fn is_remote_frame(&self) -> bool {
        self.remote
    }

    fn id(&self) -> Id {
        self.id
    }

    fn dlc(&self) -> usize {
        usize::from(self.dlc)
    }

    fn data(&self) -> &[u8] {
        if self.remote { &[] } else { self.data.get(..usize::from(self.dlc)).unwrap_or(&[]) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use embedded_can::{ExtendedId, StandardId};

    #[test]
    fn test_new_and_accessors() {
        let id = StandardId::new(0x123).unwrap();
        let f = ClassicFrame::new(id, &[1, 2, 3]).unwrap();
        assert_eq!(f.id(), Id::Standard(id));
        assert_eq!(f.dlc(), 3);
        assert_eq!(f.data(), &[1, 2, 3]);
        assert!(!f.is_extended() && !f.is_remote_frame());
        assert_eq!(f.data_array(), [1, 2, 3, 0, 0, 0, 0, 0]);
    }

    #[test]
    fn test_remote_and_extended() {
        let id = ExtendedId::new(0x1234_5678).unwrap();
        let f = ClassicFrame::new_remote(id, 5).unwrap();
        assert!(f.is_extended() && f.is_remote_frame());
        assert_eq!(f.dlc(), 5);
        assert!(f.data().is_empty());
    }

    #[test]
    fn test_impossible_len() {
        let id = StandardId::ZERO;
        assert!(ClassicFrame::new(id, &[0; 9]).is_none());
        assert!(ClassicFrame::new_remote(id, 9).is_none());
    }
}
