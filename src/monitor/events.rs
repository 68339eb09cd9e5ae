//! State transitions and slip warnings (rises of `slip_imminent`) as timestamped events in a
//! fixed-capacity queue the firmware drains; when it is full the oldest event is dropped and
//! counted, never silently lost.

use heapless::Deque;

use super::status::State;

/// One change of the debounced state (`from != to`), or a slip warning (`from == to`): the
/// judged sample at `t` raised `slip_imminent` (its fall is not queued; `Status` carries the
/// flag per sample).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Event {
    /// Time of the sample that caused the transition (µs).
    pub t: u32,
    /// State before.
    pub from: State,
    /// State after.
    pub to: State,
    /// ZMP of that sample (m; 0 without contact).
    pub zmp: [f32; 2],
    /// Coupled utilization of that sample.
    pub utilization: f32,
    /// Friction coefficient required by that sample.
    pub mu_required: f32,
}

/// A queue of at most `N ≥ 1` events (checked at compile time); overflow drops the oldest and counts it.
#[derive(Clone, Debug)]
pub struct EventQueue<const N: usize> {
    events: Deque<Event, N>,
    dropped: u32,
}

impl<const N: usize> Default for EventQueue<N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize> EventQueue<N> {
    /// An empty queue.
    pub const fn new() -> Self {
        Self {
            events: Deque::new(),
            dropped: 0,
        }
    }

    /// Appends `event`; if the queue is full the oldest event is dropped and counted.
    pub fn push(&mut self, event: Event) {
        if self.events.is_full() {
            let _ = self.events.pop_front();
            self.dropped = self.dropped.saturating_add(1);
        }
        // Cannot fail: there is room now (`N ≥ 1` is checked at compile time by heapless).
        let _ = self.events.push_back(event);
    }

    /// Removes and returns the oldest event.
    pub fn pop(&mut self) -> Option<Event> {
        self.events.pop_front()
    }

    /// Number of queued events.
    pub fn len(&self) -> usize {
        self.events.len()
    }

    /// `true` when no event is queued.
    pub fn is_empty(&self) -> bool {
        self.events.is_empty()
    }

    /// Events dropped because the queue was full (saturating at `u32::MAX`).
    pub fn dropped(&self) -> u32 {
        self.dropped
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ev(t: u32) -> Event {
        Event {
            t,
            from: State::NoContact,
            to: State::Stable,
            zmp: [0.0; 2],
            utilization: 0.0,
            mu_required: 0.0,
        }
    }

    #[test]
    fn fifo_order_and_overflow_drops_the_oldest() {
        let mut q = EventQueue::<3>::new();
        for t in 0..5 {
            q.push(ev(t));
        }
        assert_eq!(q.dropped(), 2);
        assert_eq!(q.len(), 3);
        let ts: [u32; 3] = core::array::from_fn(|_| q.pop().unwrap().t);
        assert_eq!(ts, [2, 3, 4]);
        assert!(q.is_empty() && q.pop().is_none());
    }
}
