//! A single-producer, single-consumer ring of fixed-size byte slots in one allocation.
//!
//! The simulation thread writes each frame in place into the next free slot and publishes
//! it with one release store; the sender thread takes every published slot at once, as at
//! most two contiguous byte runs (the ring wraps), writes them to the socket straight from
//! the ring and releases them with one release store. Each side keeps its own position and
//! a cached copy of the other's, read again only when the copy says the ring is full
//! (producer) or empty (consumer): per frame, no cache line but the frame's own passes
//! between the cores, and no channel operation, lock or allocation happens.
//!
//! Safety rests on one invariant: the slots in `[tail, head)` belong to the consumer, the
//! others to the producer; each side moves only its own boundary, after it is done with
//! the slots it hands over (release), and reads the other's boundary before it touches the
//! slots that boundary hands it (acquire).

use std::cell::UnsafeCell;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

/// Keeps each side's boundary on its own cache lines (two, for the adjacent-line
/// prefetcher), so that publishing does not evict the other side's position.
#[repr(align(128))]
struct Padded(AtomicU64);

struct Ring {
    bytes: Box<[UnsafeCell<u8>]>,
    slot_len: usize,
    slots: u64,
    /// Slots published by the producer since the start.
    head: Padded,
    /// Slots released by the consumer since the start.
    tail: Padded,
}

// SAFETY: the bytes are only reached through a `Writer` or a `Reader`, which touch disjoint
// slots (module documentation); the boundaries are atomics.
unsafe impl Sync for Ring {}

impl Ring {
    fn base(&self) -> *mut u8 {
        UnsafeCell::raw_get(self.bytes.as_ptr())
    }
}

/// Builds a ring of `slots` slots of `slot_len` bytes each (zeroed), and its two ends.
pub(crate) fn ring(slots: usize, slot_len: usize) -> (Writer, Reader) {
    let slots = slots.max(1);
    let slot_len = slot_len.max(1);
    let ring = Arc::new(Ring {
        bytes: (0..slots * slot_len).map(|_| UnsafeCell::new(0)).collect(),
        slot_len,
        slots: slots as u64,
        head: Padded(AtomicU64::new(0)),
        tail: Padded(AtomicU64::new(0)),
    });
    (
        Writer {
            ring: ring.clone(),
            head: 0,
            tail_seen: 0,
            index: 0,
        },
        Reader {
            ring,
            tail: 0,
            head_seen: 0,
        },
    )
}

/// The producer's end.
pub(crate) struct Writer {
    ring: Arc<Ring>,
    head: u64,
    /// The consumer's boundary as last read (at most the true one: the producer may think
    /// the ring fuller than it is, never emptier).
    tail_seen: u64,
    /// `head % slots`, kept to spare a division per frame.
    index: usize,
}

impl Writer {
    /// Slots the producer may fill before it must read the consumer's boundary again.
    fn room_seen(&self) -> u64 {
        self.ring.slots - (self.head - self.tail_seen)
    }

    /// Whether a slot is free (reads the consumer's boundary when the cached one says full).
    pub(crate) fn has_room(&mut self) -> bool {
        if self.room_seen() == 0 {
            self.tail_seen = self.ring.tail.0.load(Ordering::Acquire);
        }
        self.room_seen() > 0
    }

    /// The next free slot (its previous contents are left as they were), or `None` when
    /// the ring is full.
    pub(crate) fn slot(&mut self) -> Option<&mut [u8]> {
        if !self.has_room() {
            return None;
        }
        let len = self.ring.slot_len;
        // SAFETY: the slot at `head` is outside `[tail, head)` (room > 0 with the tail read
        // by acquire), so the consumer has released it and will not read it before it is
        // published; `&mut self` makes this the only reference the producer hands out.
        Some(unsafe { std::slice::from_raw_parts_mut(self.ring.base().add(self.index * len), len) })
    }

    /// Publishes the slot last returned by [`Writer::slot`].
    pub(crate) fn publish(&mut self) {
        debug_assert!(self.room_seen() > 0, "publish without a slot");
        self.head += 1;
        self.index += 1;
        if self.index as u64 == self.ring.slots {
            self.index = 0;
        }
        self.ring.head.0.store(self.head, Ordering::Release);
    }

    /// Whether at least `n` slots are in flight; reads the consumer's boundary only when
    /// the cached one says so.
    pub(crate) fn in_flight_at_least(&mut self, n: u64) -> bool {
        if self.head - self.tail_seen < n {
            return false;
        }
        self.tail_seen = self.ring.tail.0.load(Ordering::Acquire);
        self.head - self.tail_seen >= n
    }

    /// The number of slots in the ring.
    pub(crate) fn slots(&self) -> u64 {
        self.ring.slots
    }
}

/// The consumer's end.
pub(crate) struct Reader {
    ring: Arc<Ring>,
    tail: u64,
    /// The producer's boundary as last read.
    head_seen: u64,
}

impl Reader {
    /// The slots published and not yet released: how many, and their bytes as one or two
    /// contiguous runs (the second one empty unless the ring wraps).
    pub(crate) fn published(&mut self) -> (u64, &[u8], &[u8]) {
        self.head_seen = self.ring.head.0.load(Ordering::Acquire);
        let n = self.head_seen - self.tail;
        let (slots, len) = (self.ring.slots, self.ring.slot_len);
        let start = (self.tail % slots) as usize;
        let first = (n as usize).min(slots as usize - start);
        let base = self.ring.base();
        // SAFETY: `[tail, head)` was published by release and read by acquire: the producer
        // is done with these slots and will not touch them before they are released.
        unsafe {
            (
                n,
                std::slice::from_raw_parts(base.add(start * len), first * len),
                std::slice::from_raw_parts(base, (n as usize - first) * len),
            )
        }
    }

    /// Hands the `n` oldest published slots back to the producer.
    pub(crate) fn release(&mut self, n: u64) {
        assert!(
            n <= self.head_seen - self.tail,
            "release of slots never published"
        );
        self.tail += n;
        self.ring.tail.0.store(self.tail, Ordering::Release);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slots_go_round_in_order_and_a_full_ring_takes_nothing() {
        let (mut w, mut r) = ring(3, 2);
        for k in 0..3u8 {
            w.slot().unwrap().copy_from_slice(&[k, k + 10]);
            w.publish();
        }
        assert!(w.slot().is_none(), "three slots, three published");
        assert!(w.in_flight_at_least(3) && !w.in_flight_at_least(4));
        let (n, a, b) = r.published();
        assert_eq!((n, a, b), (3, &[0, 10, 1, 11, 2, 12][..], &[][..]));
        r.release(2);
        assert!(!w.in_flight_at_least(2), "the release is seen");
        // Two free: the next two wrap around to the start.
        for k in 3..5u8 {
            w.slot().unwrap().copy_from_slice(&[k, k + 10]);
            w.publish();
        }
        assert!(w.slot().is_none());
        let (n, a, b) = r.published();
        assert_eq!((n, a, b), (3, &[2, 12][..], &[3, 13, 4, 14][..]));
        r.release(3);
        assert_eq!(r.published().0, 0);
    }

    #[test]
    #[should_panic(expected = "never published")]
    fn releasing_more_than_was_published_is_a_bug() {
        let (mut w, mut r) = ring(4, 1);
        w.slot().unwrap()[0] = 1;
        w.publish();
        r.published();
        r.release(2);
    }

    #[test]
    fn a_million_slots_cross_threads_intact() {
        // Small ring, fast sides: the producer often finds it full and the consumer empty.
        let (mut w, mut r) = ring(7, 16);
        const N: u64 = 1_000_000;
        let consumer = std::thread::spawn(move || {
            let mut next = 0u64;
            while next < N {
                let (n, a, b) = r.published();
                for s in a.chunks_exact(16).chain(b.chunks_exact(16)) {
                    let k = u64::from_le_bytes(s[..8].try_into().unwrap());
                    assert_eq!(k, next);
                    assert_eq!(s[8..], (!k).to_le_bytes());
                    next += 1;
                }
                r.release(n);
            }
            next
        });
        for k in 0..N {
            let s = loop {
                if w.has_room() {
                    break w.slot().unwrap();
                }
                std::hint::spin_loop();
            };
            s[..8].copy_from_slice(&k.to_le_bytes());
            s[8..].copy_from_slice(&(!k).to_le_bytes());
            w.publish();
        }
        assert_eq!(consumer.join().unwrap(), N);
    }
}
