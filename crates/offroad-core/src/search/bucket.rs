//! A bucket queue (a calendar queue with an exact heap for the current
//! bucket) for monotone searches on large grids: the priorities pushed lie
//! within a bounded *span* above the last one popped (Dijkstra / consistent
//! A* with bounded step costs), so they fall into a short window of buckets
//! of width `δ`. Push is O(1) (one multiply, one `Vec` push); only the
//! items of the current bucket (a few) are ordered, in a small binary heap.
//!
//! Exact: a bucket holds the keys of `[b·δ, (b+1)·δ)` and is ordered exactly
//! when it becomes current; keys below the current bucket go to its heap, so
//! a rounding ulp below the last popped key pops next (the caller re-opens).
//! The span is only a tuning hint: a key farther than the window wraps around
//! the circular array and waits there for its "year"; a long empty stretch is
//! skipped by jumping to the least bucket present. Among equal keys the last
//! pushed pops first (LIFO, which favours the deeper node on ties), exactly.

/// Buckets in the circular array (a power of two).
const BUCKETS: usize = 2048;
/// The window the span hint is spread over (half the array: wrap-arounds stay rare).
const WINDOW: f64 = (BUCKETS / 2) as f64;

/// One queued item as one integer: key bits (high 64), the complement of
/// the push number, the node (low 32). The least entry is the least key,
/// then the latest push.
type Entry = u128;

#[inline]
fn entry(key: u64, seq: u32, node: u32) -> Entry {
    (u128::from(key) << 64) | (u128::from(!seq) << 32) | u128::from(node)
}

#[inline]
fn key_of(e: Entry) -> f64 {
    f64::from_bits((e >> 64) as u64)
}

/// The bucket queue; see the module notes.
#[derive(Debug, Clone)]
pub(crate) struct BucketQueue {
    buckets: Vec<Vec<Entry>>,
    /// The current bucket, sorted in decreasing order (the least entry last).
    current: Vec<Entry>,
    /// `1/δ`; 0 puts every key in one bucket (a plain sorted list).
    inv: f64,
    /// Absolute index of the current bucket.
    cur: u64,
    /// Items in `buckets` (not in `current`).
    parked: usize,
    seq: u32,
    /// Some key was pushed a whole turn of the array ahead: buckets may hold
    /// later years, so loading one filters them (never set when the span
    /// hint holds).
    wrapped: bool,
}

/// Key bits of a non-negative priority (negative or NaN priorities map to 0;
/// for non-negative floats the IEEE-754 order is the unsigned integer order).
#[inline]
fn bits(f: f64) -> u64 {
    if f > 0.0 {
        f.to_bits()
    } else {
        0
    }
}

impl BucketQueue {
    /// An empty queue for priorities that exceed the last popped one by at
    /// most about `span` (a hint: any non-negative priority is handled).
    pub fn new(span: f64) -> Self {
        let inv = if span.is_finite() && span > 0.0 { WINDOW / span } else { 0.0 };
        Self {
            buckets: (0..BUCKETS).map(|_| Vec::new()).collect(),
            current: Vec::new(),
            inv,
            cur: 0,
            parked: 0,
            seq: 0,
            wrapped: false,
        }
    }

    /// Absolute bucket of a key (saturating for huge keys).
    #[inline]
    fn bucket(&self, key: f64) -> u64 {
        (key * self.inv) as u64
    }

    /// Queues `node` with priority `f`.
    // Measured (callgrind): with a plain `#[inline]` LLVM keeps this out of
    // line in the search loop, one call per push.
    #[allow(clippy::inline_always)]
    #[inline(always)]
    pub fn push(&mut self, f: f64, node: u32) {
        let key = bits(f);
        // Tie order only: wraps after 2^32 pushes, harmlessly.
        self.seq = self.seq.wrapping_add(1);
        let e = entry(key, self.seq, node);
        let b = self.bucket(f64::from_bits(key));
        if b > self.cur && b - self.cur < BUCKETS as u64 {
            self.buckets[b as usize % BUCKETS].push(e);
            self.parked += 1;
        } else {
            self.push_rare(e, b);
        }
    }

    /// A push into the current bucket (kept sorted; a few entries) or a
    /// whole turn ahead.
    #[cold]
    #[inline(never)]
    fn push_rare(&mut self, e: Entry, b: u64) {
        if self.parked == 0 && self.current.is_empty() {
            // An empty queue re-anchors at the key (the first push of a search).
            self.cur = b;
            self.current.push(e);
        } else if b <= self.cur {
            let at = self.current.partition_point(|&x| x > e);
            self.current.insert(at, e);
        } else {
            self.wrapped = true;
            self.buckets[b as usize % BUCKETS].push(e);
            self.parked += 1;
        }
    }

    /// The node [`BucketQueue::pop`] returns `n + 1` pops from now if
    /// nothing is pushed before, when it is in the current bucket (a hint
    /// for prefetching).
    #[inline]
    pub fn peek_ahead(&self, n: usize) -> Option<u32> {
        self.current.len().checked_sub(n + 1).map(|i| self.current[i] as u32)
    }

    /// Pops a node of least priority (the last pushed among equals).
    #[inline]
    pub fn pop(&mut self) -> Option<u32> {
        if self.current.is_empty() {
            if self.parked == 0 {
                return None;
            }
            self.advance();
        }
        self.current.pop().map(|e| e as u32)
    }

    /// Moves `cur` to the next bucket holding keys of its own year and
    /// makes them the sorted current bucket (`parked > 0`, `current` empty).
    fn advance(&mut self) {
        let mut empty_run = 0;
        loop {
            self.cur += 1;
            let slot = self.cur as usize % BUCKETS;
            if !self.buckets[slot].is_empty() {
                // Swap the (empty) current list with the bucket: no copy.
                std::mem::swap(&mut self.current, &mut self.buckets[slot]);
                let (cur, inv) = (self.cur, self.inv);
                if self.wrapped && self.current.iter().any(|&e| (key_of(e) * inv) as u64 > cur) {
                    // Keys of later years stay parked.
                    let later = &mut self.buckets[slot];
                    self.current.retain(|&e| {
                        let now = (key_of(e) * inv) as u64 <= cur;
                        if !now {
                            later.push(e);
                        }
                        now
                    });
                }
                self.parked -= self.current.len();
                if !self.current.is_empty() {
                    self.current.sort_unstable_by(|a, b| b.cmp(a));
                    return;
                }
            }
            empty_run += 1;
            if empty_run == BUCKETS {
                // A whole turn without a key of the current year: jump to the
                // least bucket present (its predecessor; the loop steps in).
                let least = self.buckets.iter().flatten().map(|&e| self.bucket(key_of(e))).min();
                self.cur = least.map_or(self.cur, |b| b - 1);
                empty_run = 0;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Pops in key order (LIFO among equal keys) against a sorted reference,
    /// for spans far below, near and far above the real one, with pushes
    /// below the last popped key and huge gaps.
    /// `peek_ahead(n)` names the node popped `n + 1` pops from now, within
    /// the current bucket, and nothing past it.
    #[test]
    fn peeks_ahead_within_the_current_bucket() {
        // Buckets about 0.01 wide: the first three keys share one, current
        // once the first pop reaches it; 9.0 waits in a later one.
        let mut q = BucketQueue::new(10.0);
        for (key, node) in [(1.0, 2), (1.002, 3), (1.001, 1), (9.0, 4)] {
            q.push(key, node);
        }
        assert_eq!(q.pop(), Some(2));
        let ahead: Vec<Option<u32>> = (0..4).map(|n| q.peek_ahead(n)).collect();
        assert_eq!(ahead, [Some(1), Some(3), None, None]);
        let popped: Vec<u32> = std::iter::from_fn(|| q.pop()).collect();
        assert_eq!(popped, [1, 3, 4]);
    }

    #[test]
    fn pops_in_key_order_for_any_span() {
        for span in [0.0, 1e-3, 0.5, 10.0, 1e6, f64::INFINITY] {
            let mut q = BucketQueue::new(span);
            // Reference: (key, push number), popped by least key, then latest push.
            let mut reference: Vec<(f64, u32)> = Vec::new();
            let mut s: u64 = 99;
            let mut last = 0.0f64;
            for round in 0..3000u32 {
                s = s.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
                let r = (s >> 11) as f64 / (1u64 << 53) as f64;
                if round % 3 != 2 {
                    // Mostly near `last`, sometimes equal, below it or far away.
                    let f = match round % 7 {
                        0 => last,
                        1 => (last - 1e-12).max(0.0),
                        2 => last + 1e5 * r,
                        _ => last + (10.0 * r).floor() / 4.0,
                    };
                    q.push(f, round);
                    reference.push((f, round));
                } else if let Some(node) = q.pop() {
                    let best = reference
                        .iter()
                        .enumerate()
                        .min_by(|a, b| a.1 .0.total_cmp(&b.1 .0).then(b.1 .1.cmp(&a.1 .1)))
                        .map(|(i, _)| i)
                        .unwrap();
                    let (f, want) = reference.swap_remove(best);
                    assert_eq!(node, want, "span {span}");
                    last = f;
                }
            }
            while let Some(node) = q.pop() {
                let best = reference
                    .iter()
                    .enumerate()
                    .min_by(|a, b| a.1 .0.total_cmp(&b.1 .0).then(b.1 .1.cmp(&a.1 .1)))
                    .map(|(i, _)| i)
                    .unwrap();
                assert_eq!(node, reference.swap_remove(best).1, "span {span}");
            }
            assert!(reference.is_empty());
        }
    }
}
