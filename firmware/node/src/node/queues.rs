//! The node's two output queues: frames to send ([`TxQueue`]) and lamp states to drive
//! ([`LampQueue`]), each with a capacity in its type and a count of what it could not take.

use heapless::Deque;
use sotl_firmware::Lamps;
use sotl_protocol::CanFrame;

/// Frames queued for sending; a board drains them every loop turn.
pub const TX_QUEUE: usize = 8;

/// Lamp states queued for the outputs; a board drains them every loop turn. One received frame
/// steps at most two ticks (a late tick and a sync's own with local pins) and a read-back trip
/// adds one, so a board that drains after every call never finds it full.
pub const LAMP_QUEUE: usize = 4;

/// Frames to send, oldest first; when full, the oldest goes (the newest lamp state supersedes
/// it).
#[derive(Clone, Debug, Default)]
pub(super) struct TxQueue {
    frames: Deque<CanFrame, TX_QUEUE>,
    /// Frames dropped because the queue was full, wrapping.
    overflows: u32,
}

impl TxQueue {
    /// Queues `frame`, dropping the oldest when full.
    pub(super) fn send(&mut self, frame: CanFrame) {
        if self.frames.is_full() {
            let _ = self.frames.pop_front();
            self.overflows = self.overflows.wrapping_add(1);
        }
        let _ = self.frames.push_back(frame);
    }

    /// The oldest queued frame.
    pub(super) fn pop(&mut self) -> Option<CanFrame> {
        self.frames.pop_front()
    }

    /// Frames dropped because the queue was full, wrapping.
    pub(super) const fn overflows(&self) -> u32 {
        self.overflows
    }
}

/// Every stepped tick's lamps, oldest first, until the board drives them. Never drops one: the
/// node asks [`is_full`](Self::is_full) and refuses the step instead ([`refuse`](Self::refuse)).
#[derive(Clone, Debug, Default)]
pub(super) struct LampQueue {
    lamps: Deque<Lamps, LAMP_QUEUE>,
    /// Steps not taken because the queue was full, wrapping.
    refused_steps: u32,
}

impl LampQueue {
    /// True when a step's lamps would not fit.
    pub(super) fn is_full(&self) -> bool {
        self.lamps.is_full()
    }

    /// Counts a step not taken because the queue was full.
    pub(super) fn refuse(&mut self) {
        self.refused_steps = self.refused_steps.wrapping_add(1);
    }

    /// Queues a step's lamps (the caller checked [`is_full`](Self::is_full)).
    pub(super) fn push(&mut self, lamps: Lamps) {
        let _ = self.lamps.push_back(lamps);
    }

    /// Replaces everything not driven yet with `lamps` (a monitor trip's flashing red, safe
    /// after any of them).
    pub(super) fn replace_all(&mut self, lamps: Lamps) {
        self.lamps.clear();
        let _ = self.lamps.push_back(lamps);
    }

    /// The oldest lamps not driven yet.
    pub(super) fn pop(&mut self) -> Option<Lamps> {
        self.lamps.pop_front()
    }

    /// Steps refused because the queue was full, wrapping.
    pub(super) const fn refused_steps(&self) -> u32 {
        self.refused_steps
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use embedded_can::{Frame, StandardId};
    use sotl_firmware::Aspect::{FlashingRed as F, Green as G, Red as R};
    use sotl_firmware::PerGroup;

    fn frame(id: u16) -> CanFrame {
        CanFrame::new(StandardId::new(id).unwrap(), &[]).unwrap()
    }

    #[test]
    fn a_full_transmit_queue_drops_its_oldest_frame_and_counts_it() {
        let mut tx = TxQueue::default();
        for id in 0..=TX_QUEUE as u16 {
            tx.send(frame(id));
        }
        assert_eq!(tx.overflows(), 1);
        let ids: Vec<_> = core::iter::from_fn(|| tx.pop()).map(|f| f.id()).collect();
        assert_eq!(ids.len(), TX_QUEUE);
        assert_eq!(ids[0], frame(1).id(), "frame 0 went");
        assert_eq!(ids[TX_QUEUE - 1], frame(TX_QUEUE as u16).id());
    }

    #[test]
    fn lamps_come_out_in_order_and_a_trip_replaces_what_was_not_driven() {
        let mut q = LampQueue::default();
        q.push(PerGroup::new(G, R));
        q.push(PerGroup::new(R, G));
        assert_eq!(q.pop(), Some(PerGroup::new(G, R)));
        q.replace_all(PerGroup::splat(F));
        assert_eq!(q.pop(), Some(PerGroup::splat(F)));
        assert_eq!(q.pop(), None);
    }

    #[test]
    fn a_full_lamp_queue_says_so_and_counts_refused_steps() {
        let mut q = LampQueue::default();
        for _ in 0..LAMP_QUEUE {
            assert!(!q.is_full());
            q.push(PerGroup::splat(R));
        }
        assert!(q.is_full());
        q.refuse();
        assert_eq!(q.refused_steps(), 1);
    }
}
