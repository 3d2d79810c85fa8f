//! Dial's bucket queue for Dijkstra floods whose every step costs at least
//! `δ` > 0: buckets of width `δ` hold bare node indices, unsorted, and a
//! bucket is processed last pushed first (the cells pushed last lie beside
//! the cells expanded last, whose lines are still in cache). Sorting each
//! bucket into memory order was measured slower (a 2000² cost raster 0.50
//! against 0.46 s, the landmark floods of a 1024² DEM 3.5 against 3.1 s):
//! the sort cost more than the locality it bought.
//!
//! **Why a flood stays exact.** Let bucket `b` (keys in `[bδ, (b+1)δ)`) be
//! current and every earlier bucket processed. A cell `u` popped from it is
//! open, so its label is in bucket `b` (a label only decreases, an earlier
//! bucket would have closed it). Any cell that could still improve `u` is
//! open with a key `≥ bδ`, and one step adds at least `δ`: its offer is
//! `≥ (b+1)δ > g(u)`. So `u`'s label is final when it is popped, in whatever
//! order the bucket is processed, and a Dijkstra on this queue settles
//! every cell with its exact cost (the same floating-point value as on an
//! exactly ordered queue: the minimum over the same offers; only the parent
//! chosen among equal offers may differ). A push below the current bucket
//! (which `δ ≤` the least step rules out, but rounding of a caller's `δ`
//! might not) goes into the current bucket and the caller's relaxation
//! kernel re-opens what it improves: still exact, only slower.
//!
//! Pops within a bucket are **not** in key order: a caller that stops at a
//! budget asks [`DialQueue::floor`], a lower bound of every key still queued.
//! Entries are 4 bytes (the sorted [`super::bucket::BucketQueue`]'s are 16).

/// The most buckets in the ring (a longer span/δ ratio keeps the sorted queue).
pub(crate) const MAX_BUCKETS: usize = 1 << 16;

/// The bucket queue of the module notes.
#[derive(Debug, Clone)]
pub(crate) struct DialQueue {
    /// The ring of buckets ahead of the current one (index = absolute bucket mod len).
    ring: Vec<Vec<u32>>,
    /// `ring.len() − 1` (a power of two).
    mask: u64,
    /// `1/δ`.
    inv: f64,
    /// `δ`.
    delta: f64,
    /// Absolute index of the current bucket.
    cur: u64,
    /// The current bucket (pops from the end: the last pushed first).
    current: Vec<u32>,
    /// Entries in `ring`.
    parked: usize,
    /// Entries a whole ring or more ahead: `(absolute bucket, node)`.
    far: Vec<(u64, u32)>,
    /// Least absolute bucket in `far` (`u64::MAX` when empty).
    far_min: u64,
    /// Least key pushed into the current bucket from below it (`inf` when none).
    below: f64,
}

impl DialQueue {
    /// A queue of buckets `delta` wide (`delta > 0`, finite) for keys that
    /// exceed the last popped one by at most about `span` (a hint: farther
    /// keys wait in a side list), or `None` when `span / delta` needs more
    /// than [`MAX_BUCKETS`] buckets.
    pub fn new(delta: f64, span: f64) -> Option<Self> {
        if !(delta.is_finite() && delta > 0.0 && span.is_finite() && span >= 0.0) {
            return None;
        }
        let want = (span / delta).ceil() + 2.0;
        if want > MAX_BUCKETS as f64 {
            return None;
        }
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)] // ≤ MAX_BUCKETS, positive
        let len = (want as usize).next_power_of_two().max(2);
        Some(Self {
            ring: (0..len).map(|_| Vec::new()).collect(),
            mask: len as u64 - 1,
            inv: 1.0 / delta,
            delta,
            cur: 0,
            current: Vec::new(),
            parked: 0,
            far: Vec::new(),
            far_min: u64::MAX,
            below: f64::INFINITY,
        })
    }

    /// Absolute bucket of a key (negative or NaN keys count as 0; saturating).
    #[inline]
    fn bucket(&self, key: f64) -> u64 {
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)] // saturating casts
        let b = (key * self.inv) as u64;
        b
    }

    /// Queues `node` with priority `key`.
    #[inline]
    pub fn push(&mut self, key: f64, node: u32) {
        let b = self.bucket(key);
        if b > self.cur && b - self.cur <= self.mask {
            self.ring[(b & self.mask) as usize].push(node);
            self.parked += 1;
        } else {
            self.push_rare(key, b, node);
        }
    }

    #[cold]
    #[inline(never)]
    fn push_rare(&mut self, key: f64, b: u64, node: u32) {
        if self.is_empty() {
            // An empty queue re-anchors at the key (the first push of a flood).
            self.cur = b;
            self.current.push(node);
        } else if b <= self.cur {
            self.current.push(node);
            if b < self.cur {
                self.below = self.below.min(key);
            }
        } else {
            self.far.push((b, node));
            self.far_min = self.far_min.min(b);
        }
    }

    fn is_empty(&self) -> bool {
        self.current.is_empty() && self.parked == 0 && self.far.is_empty()
    }

    /// The node popped `n + 1` pops from now if nothing is pushed before,
    /// when it is in the current bucket (a hint for prefetching further ahead).
    #[inline]
    pub fn peek_ahead(&self, n: usize) -> Option<u32> {
        self.current.len().checked_sub(n + 1).map(|i| self.current[i])
    }

    /// Pops a node of the least non-empty bucket (the last pushed first).
    #[inline]
    pub fn pop(&mut self) -> Option<u32> {
        if self.current.is_empty() && !self.advance() {
            return None;
        }
        self.current.pop()
    }

    /// A lower bound of the key of every entry still queued (the lower edge
    /// of the current bucket, or a key pushed below it).
    #[must_use]
    pub fn floor(&self) -> f64 {
        (self.cur as f64 * self.delta).min(self.below)
    }

    /// Makes the next non-empty bucket current (`false` when none is left).
    fn advance(&mut self) -> bool {
        loop {
            if self.parked == 0 {
                if self.far.is_empty() {
                    return false;
                }
                // Nothing in the ring: jump to the least far bucket.
                self.cur = self.far_min - 1;
            }
            self.cur += 1;
            if self.far_min <= self.cur + self.mask {
                self.take_far();
            }
            let slot = (self.cur & self.mask) as usize;
            if !self.ring[slot].is_empty() {
                std::mem::swap(&mut self.current, &mut self.ring[slot]);
                self.parked -= self.current.len();
                self.below = f64::INFINITY;
                return true;
            }
        }
    }

    /// Moves the far entries that now fit the ring into it.
    #[cold]
    fn take_far(&mut self) {
        let (cur, mask) = (self.cur, self.mask);
        let mut least = u64::MAX;
        let mut keep = Vec::new();
        for (b, node) in std::mem::take(&mut self.far) {
            if b <= cur + mask {
                // `b ≥ cur`: far entries are taken in before the ring passes them.
                self.ring[(b & mask) as usize].push(node);
                self.parked += 1;
            } else {
                least = least.min(b);
                keep.push((b, node));
            }
        }
        self.far = keep;
        self.far_min = least;
    }
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact keys
mod tests {
    use super::*;

    /// The peeks name the nodes the next pops of the current bucket return
    /// (last pushed first), and nothing beyond the bucket.
    #[test]
    fn peeks_ahead_in_the_current_bucket() {
        let mut q = DialQueue::new(1.0, 4.0).unwrap();
        q.push(0.5, 10);
        assert_eq!(q.pop(), Some(10));
        for (key, node) in [(1.2, 1), (1.5, 2), (1.9, 3), (2.5, 4)] {
            q.push(key, node);
        }
        assert_eq!(q.peek_ahead(0), None, "bucket 1 not current yet");
        assert_eq!(q.pop(), Some(3));
        assert_eq!((q.peek_ahead(0), q.peek_ahead(1), q.peek_ahead(2)), (Some(2), Some(1), None));
        assert_eq!((q.pop(), q.pop(), q.pop(), q.pop()), (Some(2), Some(1), Some(4), None));
    }

    /// Pops by bucket against a reference of (bucket, node) entries: spans
    /// far below and above the real one, pushes into the current bucket,
    /// gaps of many rings; a lower bound of the queued keys in `floor`.
    #[test]
    fn pops_by_bucket_then_index() {
        for (delta, span) in [(1.0, 0.0), (0.25, 3.0), (1.0, 100.0), (0.5, 1e4)] {
            let mut q = DialQueue::new(delta, span).unwrap();
            let mut reference: Vec<(u64, u32, f64)> = Vec::new();
            let mut s: u64 = 7;
            let mut last = 0u64;
            for round in 0..4000u32 {
                s = s.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
                let r = (s >> 11) as f64 / (1u64 << 53) as f64;
                if round % 3 != 2 {
                    let base = last as f64 * delta;
                    let key = match round % 5 {
                        0 => base + delta * (1.0 + 4.0 * r),
                        1 => base + 1e5 * r,
                        2 => base + 0.5 * delta * r, // the current bucket
                        _ => base + delta * (1.0 + (10.0 * r).floor()),
                    };
                    let node = (s >> 40) as u32;
                    q.push(key, node);
                    reference.push(((key / delta) as u64, node, key));
                } else if let Some(node) = q.pop() {
                    // An entry of the least bucket present.
                    let b = reference.iter().map(|e| e.0).min().unwrap();
                    let at = reference.iter().position(|e| (e.0, e.1) == (b, node)).unwrap_or_else(|| {
                        panic!("popped {node} not in the least bucket {b} (delta {delta}, span {span})")
                    });
                    let (_, _, key) = reference.swap_remove(at);
                    last = b;
                    assert!(q.floor() <= key, "floor {} over a popped key {key}", q.floor());
                    assert!(reference.iter().all(|e| q.floor() <= e.2), "floor over a queued key");
                }
            }
            let mut rest: Vec<(u64, u32, f64)> =
                std::iter::from_fn(|| q.pop().map(|n| (0, n, 0.0))).collect();
            assert_eq!(rest.len(), reference.len());
            rest.sort_unstable_by_key(|e| e.1);
            reference.sort_unstable_by_key(|e| e.1);
            assert!(rest.iter().zip(&reference).all(|(a, b)| a.1 == b.1));
        }
    }

    /// One bucket's entries pop last pushed first, then the next bucket's.
    #[test]
    fn a_bucket_pops_last_pushed_first() {
        let mut q = DialQueue::new(1.0, 4.0).unwrap();
        q.push(0.0, 50);
        assert_eq!(q.pop(), Some(50));
        for node in [9, 3, 7, 1] {
            q.push(1.5, node);
        }
        q.push(2.5, 0);
        let order: Vec<u32> = std::iter::from_fn(|| q.pop()).collect();
        assert_eq!(order, vec![1, 7, 3, 9, 0]);
        assert_eq!(q.floor(), 2.0);
    }

    /// Bad widths and ratios beyond the ring are refused.
    #[test]
    fn refuses_what_it_cannot_hold() {
        assert!(DialQueue::new(0.0, 1.0).is_none());
        assert!(DialQueue::new(f64::NAN, 1.0).is_none());
        assert!(DialQueue::new(1.0, f64::INFINITY).is_none());
        assert!(DialQueue::new(1e-9, 1.0).is_none());
        assert!(DialQueue::new(1.0, 1.0).is_some());
    }
}
