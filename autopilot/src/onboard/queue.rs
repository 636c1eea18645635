//! A bounded queue between threads that never blocks its producer and never drops silently:
//! what finds it full is dropped and counted, and the count is reported over MAVLink
//! (`crate::gcs::health::QueueDrops`). The link threads use it to hand readings to the control
//! loop and the loop to hand thruster commands to the boat link.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, SyncSender, TrySendError};
use std::sync::Arc;

/// The receiving side hung up: the producer should stop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("the queue's receiver is gone")]
pub struct Disconnected;

/// How many items a queue dropped, readable from any thread.
#[derive(Debug, Clone, Default)]
pub struct Drops(Arc<AtomicU64>);

impl Drops {
    /// Items dropped so far.
    #[must_use]
    pub fn get(&self) -> u64 {
        self.0.load(Ordering::Relaxed)
    }
}

/// The producing side of a bounded queue.
#[derive(Debug)]
pub struct Sender<T> {
    tx: SyncSender<T>,
    drops: Drops,
}

impl<T> Clone for Sender<T> {
    fn clone(&self) -> Self {
        Self {
            tx: self.tx.clone(),
            drops: self.drops.clone(),
        }
    }
}

/// A queue of at most `depth` items (at least 1): its sender and receiver.
#[must_use]
pub fn bounded<T>(depth: usize) -> (Sender<T>, Receiver<T>) {
    let (tx, rx) = std::sync::mpsc::sync_channel(depth.max(1));
    (
        Sender {
            tx,
            drops: Drops::default(),
        },
        rx,
    )
}

impl<T> Sender<T> {
    /// The queue's drop counter (shared by every clone of the sender).
    #[must_use]
    pub fn drops(&self) -> Drops {
        self.drops.clone()
    }

    /// Queues `item`, or drops and counts it when the queue is full.
    ///
    /// # Errors
    /// [`Disconnected`] when the receiver is gone.
    pub fn send(&self, item: T) -> Result<(), Disconnected> {
        match self.tx.try_send(item) {
            Ok(()) => Ok(()),
            Err(TrySendError::Full(_)) => {
                self.drops.0.fetch_add(1, Ordering::Relaxed);
                Ok(())
            }
            Err(TrySendError::Disconnected(_)) => Err(Disconnected),
        }
    }

    /// Queues `item`, waiting for room: for the rare items that must not be lost (a link
    /// changing state); the consumer drains the queue every control cycle.
    ///
    /// # Errors
    /// [`Disconnected`] when the receiver is gone.
    pub fn send_waiting(&self, item: T) -> Result<(), Disconnected> {
        self.tx.send(item).map_err(|_| Disconnected)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_full_queue_drops_and_counts_and_keeps_what_it_holds() {
        let (tx, rx) = bounded::<u32>(4);
        let drops = tx.drops();
        for i in 0..10 {
            assert_eq!(tx.send(i), Ok(()));
        }
        assert_eq!(drops.get(), 6, "10 sent into a queue of 4");
        let kept: Vec<u32> = rx.try_iter().collect();
        assert_eq!(kept, [0, 1, 2, 3], "the oldest are kept, in order");
        // Room again: nothing more is dropped.
        tx.send(10).unwrap();
        assert_eq!(rx.try_recv(), Ok(10));
        assert_eq!(drops.get(), 6);
        // A clone counts into the same counter.
        let tx2 = tx.clone();
        for i in 0..5 {
            tx2.send(i).unwrap();
        }
        assert_eq!(drops.get(), 7);
        drop(rx);
        assert_eq!(tx.send(0), Err(Disconnected));
        assert_eq!(tx.send_waiting(0), Err(Disconnected));
    }

    #[test]
    fn waiting_sends_wait_for_room_and_lose_nothing() {
        let (tx, rx) = bounded::<u32>(1);
        let drops = tx.drops();
        let t = std::thread::spawn(move || {
            for i in 0..100 {
                tx.send_waiting(i).unwrap();
            }
        });
        let got: Vec<u32> = rx.iter().take(100).collect();
        t.join().unwrap();
        assert_eq!(got, (0..100).collect::<Vec<_>>());
        assert_eq!(drops.get(), 0);
        assert_eq!(bounded::<u8>(0).0.send(1), Ok(()), "depth 0 is taken as 1");
    }
}
