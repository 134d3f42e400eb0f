//! [`SlotQueue`]: a fixed ring of `N` values that are written and read in their slots, the
//! site node's lamp and transmit queues. A lamp state or frame is built straight into its slot
//! ([`SlotQueue::push_with`]) and handed out by reference ([`SlotQueue::front`]), so no value
//! of a tick is built elsewhere and copied in, nor copied out to be read.

/// A first-in first-out ring of up to `N` values (`N ≥ 1`), fixed memory.
#[derive(Clone, Debug)]
pub(crate) struct SlotQueue<T, const N: usize> {
    slots: [T; N],
    /// The oldest value's slot, `< N`.
    head: usize,
    /// Values held, `≤ N`.
    len: usize,
}

impl<T: Copy, const N: usize> SlotQueue<T, N> {
    /// An empty queue whose slots hold `blank` until written.
    pub(crate) const fn new(blank: T) -> SlotQueue<T, N> {
        SlotQueue { slots: [blank; N], head: 0, len: 0 }
    }

    /// True when `N` values wait.
    pub(crate) const fn is_full(&self) -> bool {
        self.len >= N
    }

    /// Forgets every value.
    pub(crate) const fn clear(&mut self) {
        self.head = 0;
        self.len = 0;
    }

    /// Hands the slot after the newest value to `fill`, which writes the new value there;
    /// `None` (`fill` not called) when the queue is full.
    pub(crate) fn push_with<R>(&mut self, fill: impl FnOnce(&mut T) -> R) -> Option<R> {
        if self.len >= N {
            return None;
        }
        // `head < N` and `len < N`: one subtraction wraps the index.
        let i = self.head + self.len;
        let slot = self.slots.get_mut(if i >= N { i - N } else { i })?;
        let r = fill(slot);
        self.len += 1;
        Some(r)
    }

    /// The oldest value.
    pub(crate) fn front(&self) -> Option<&T> {
        if self.len == 0 { None } else { self.slots.get(self.head) }
    }

    /// The newest value.
    pub(crate) fn back(&self) -> Option<&T> {
        let i = (self.head + self.len).checked_sub(1)?;
        self.slots.get(if i >= N { i - N } else { i })
    }

    /// Drops the oldest value (nothing when empty).
    pub(crate) const fn pop_front(&mut self) {
        if self.len > 0 {
            self.len -= 1;
            self.head = if self.head + 1 >= N { 0 } else { self.head + 1 };
        }
    }

    /// Hands the oldest value to `read`, then drops it; `None` when empty.
    pub(crate) fn pop_with<R>(&mut self, read: impl FnOnce(&T) -> R) -> Option<R> {
        let r = read(self.front()?);
        self.pop_front();
        Some(r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_come_out_in_the_order_they_went_in_across_the_wrap() {
        let mut q: SlotQueue<u32, 3> = SlotQueue::new(0);
        let mut out = Vec::new();
        for v in 1..=10 {
            assert_eq!(q.push_with(|s| *s = v), Some(()));
            assert_eq!(q.back(), Some(&v));
            if v % 2 == 0 {
                while let Some(x) = q.pop_with(|x| *x) {
                    out.push(x);
                }
            }
        }
        assert_eq!(out, (1..=10).collect::<Vec<_>>());
        assert_eq!(q.front(), None);
    }

    #[test]
    fn a_full_queue_refuses_a_push_without_calling_the_filler() {
        let mut q: SlotQueue<u8, 2> = SlotQueue::new(0);
        q.push_with(|s| *s = 1);
        q.push_with(|s| *s = 2);
        assert!(q.is_full());
        let mut called = false;
        assert_eq!(q.push_with(|_| called = true), None);
        assert!(!called);
        q.pop_front();
        assert_eq!(q.front(), Some(&2));
        q.clear();
        assert_eq!(q.back(), None);
    }
}
