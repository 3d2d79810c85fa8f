//! A radix heap (Ahuja, Mehlhorn, Orlin, Tarjan 1990) for monotone searches:
//! the keys popped never decrease, as in Dijkstra and in A* with a consistent
//! heuristic. Push is O(1) and pop amortised O(log key range), with far fewer
//! comparisons and cache misses than a binary heap on large maps.
//!
//! Keys are non-negative `f64` priorities, ordered through their bit patterns
//! (for non-negative floats the IEEE-754 order is the unsigned integer order).
//! A key below the last popped one (a consistent heuristic made inconsistent
//! by one rounding ulp) is raised to it; the search re-opens nodes, so the
//! result stays exact.

/// One queued item: key bits and node (16 bytes). No cost-to-come is kept:
/// with monotone priorities `f = g + h(node)` a node's cheapest entry pops
/// first, so "already closed" is the whole stale test, and a node is always
/// closed with the best `g` of its record.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Item {
    pub key: u64,
    pub node: u32,
}

/// The radix heap: bucket `b` holds the keys whose highest bit differing
/// from `last` is bit `b − 1` (bucket 0: equal to `last`).
#[derive(Debug, Clone)]
pub(crate) struct RadixHeap {
    buckets: Vec<Vec<Item>>,
    /// Bit `b` set = bucket `b` is not empty (finds the next bucket without a scan).
    nonempty: u128,
    last: u64,
    len: usize,
}

/// Key bits of a non-negative priority (negative or NaN priorities map to 0).
#[inline]
pub(crate) fn key_of(f: f64) -> u64 {
    if f > 0.0 {
        f.to_bits()
    } else {
        0
    }
}

#[inline]
fn bucket_of(key: u64, last: u64) -> usize {
    (64 - (key ^ last).leading_zeros()) as usize
}

impl RadixHeap {
    pub fn new() -> Self {
        Self { buckets: (0..65).map(|_| Vec::new()).collect(), nonempty: 0, last: 0, len: 0 }
    }

    #[inline]
    pub fn push(&mut self, mut item: Item) {
        item.key = item.key.max(self.last);
        let b = bucket_of(item.key, self.last);
        self.buckets[b].push(item);
        self.nonempty |= 1 << b;
        self.len += 1;
    }

    /// Pops an item of least key; among equal keys the last pushed (LIFO,
    /// which favours the deeper node on ties).
    #[inline]
    pub fn pop(&mut self) -> Option<Item> {
        if self.len == 0 {
            return None;
        }
        if self.nonempty & 1 == 0 {
            let b = self.nonempty.trailing_zeros() as usize;
            let items = std::mem::take(&mut self.buckets[b]);
            self.nonempty &= !(1 << b);
            self.last = items.iter().map(|it| it.key).min().unwrap_or(self.last);
            for it in &items {
                let nb = bucket_of(it.key, self.last);
                self.buckets[nb].push(*it);
                self.nonempty |= 1 << nb;
            }
            // Keep the emptied bucket's allocation for reuse.
            let mut items = items;
            items.clear();
            if self.buckets[b].is_empty() {
                self.buckets[b] = items;
            }
        }
        self.len -= 1;
        let it = self.buckets[0].pop();
        if self.buckets[0].is_empty() {
            self.nonempty &= !1;
        }
        it
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against a sorted reference on a monotone sequence of pushes and pops.
    #[test]
    fn pops_in_key_order() {
        let mut h = RadixHeap::new();
        let mut reference: Vec<f64> = Vec::new();
        let mut s: u64 = 12345;
        let mut last = 0.0f64;
        for round in 0..2000 {
            s = s.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            let r = (s >> 11) as f64 / (1u64 << 53) as f64;
            if round % 3 != 2 {
                let f = last + 10.0 * r;
                h.push(Item { key: key_of(f), node: round });
                reference.push(f);
            } else if let Some(it) = h.pop() {
                reference.sort_by(|a, b| b.total_cmp(a));
                let want = reference.pop().unwrap();
                assert_eq!(it.key, want.to_bits());
                last = want;
            }
        }
        while let Some(it) = h.pop() {
            reference.sort_by(|a, b| b.total_cmp(a));
            assert_eq!(it.key, reference.pop().unwrap().to_bits());
        }
        assert!(reference.is_empty());
    }
}
