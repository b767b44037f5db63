//! The pair search's priority queue: a bucketed max-queue for keys that are only
//! ever pushed at or below the current maximum.
//!
//! The search pops items in descending Q and pushes back refined bounds and exact
//! values, which never exceed what was popped. A binary heap over half a million
//! 40-byte items spends a cache miss on nearly every level of every pop (about a
//! tenth of the search's wall time went there). Here keys fall into buckets on a
//! log scale; the bucket holding the maximum is a small binary heap, the others
//! are plain vectors appended to, heapified only when the maximum reaches them.
//! Pops come out in exactly the order of one binary heap over all items, since
//! the order inside a bucket is the items' own `Ord` and every item of a higher
//! bucket is larger than every item of a lower one.

use std::collections::BinaryHeap;

/// Buckets per factor e of the key.
const BUCKETS_PER_E: f64 = 4096.0;
/// Keys below this share the lowest bucket.
const SMALLEST_KEY: f64 = 1e-9;

pub struct MonotoneQueue<T: Ord> {
    key: fn(&T) -> f64,
    buckets: Vec<Vec<T>>,
    /// Index of the bucket held in `top`; items at or above it go there.
    current: usize,
    top: BinaryHeap<T>,
    lowest_log: f64,
}

impl<T: Ord> MonotoneQueue<T> {
    /// A queue for keys in `[0, largest]` (larger keys share the top bucket).
    pub fn new(largest: f64, key: fn(&T) -> f64) -> Self {
        let lowest_log = SMALLEST_KEY.ln();
        let highest_log = largest.max(SMALLEST_KEY).ln();
        let count = (((highest_log - lowest_log) * BUCKETS_PER_E) as usize + 2).min(1 << 20);
        MonotoneQueue { key, buckets: (0..count).map(|_| Vec::new()).collect(), current: count - 1, top: BinaryHeap::new(), lowest_log }
    }

    fn bucket(&self, k: f64) -> usize {
        if !(k > SMALLEST_KEY) {
            return 0;
        }
        (((k.ln() - self.lowest_log) * BUCKETS_PER_E) as usize).min(self.buckets.len() - 1)
    }

    pub fn push(&mut self, item: T) {
        let b = self.bucket((self.key)(&item));
        if b >= self.current {
            self.top.push(item);
        } else {
            self.buckets[b].push(item);
        }
    }

    /// Move down to the highest non-empty bucket once the top one is empty.
    fn settle(&mut self) {
        while self.top.is_empty() && self.current > 0 {
            self.current -= 1;
            let items = std::mem::take(&mut self.buckets[self.current]);
            self.top = BinaryHeap::from(items);
        }
    }

    pub fn peek(&mut self) -> Option<&T> {
        self.settle();
        self.top.peek()
    }

    pub fn is_empty(&mut self) -> bool {
        self.peek().is_none()
    }

    pub fn pop(&mut self) -> Option<T> {
        self.settle();
        self.top.pop()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// Interleaved pops and pushes at or below the last pop come out exactly as
    /// from one binary heap.
    #[test]
    fn pops_in_binary_heap_order() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        let key = |x: &(u64, u32)| f64::from_bits(x.0);
        let mut q = MonotoneQueue::new(10.0, key);
        let mut reference = BinaryHeap::new();
        for i in 0..2000u32 {
            let v: f64 = rng.random_range(0.0..10.0);
            q.push((v.to_bits(), i));
            reference.push((v.to_bits(), i));
        }
        q.push((0.0f64.to_bits(), 9999));
        reference.push((0.0f64.to_bits(), 9999));
        let mut popped = 0;
        while let Some(x) = q.pop() {
            assert_eq!(Some(x), reference.pop());
            popped += 1;
            let top = key(&x);
            for _ in 0..rng.random_range(0..3) {
                // refined values: at most what was popped, sometimes equal
                let v = if rng.random_bool(0.1) { top } else { top * rng.random_range(0.0..1.0) };
                let item = (v.to_bits(), 10_000 + popped);
                q.push(item);
                reference.push(item);
            }
            if popped > 20_000 {
                break;
            }
        }
        assert!(popped > 2000);
    }
}
