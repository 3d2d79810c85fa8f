//! Generic best-first search over dense arrays (like the `pathfinding` crate):
//! nodes are `usize` indices `0..n`, a
//! successors callback fills a reusable `Vec<(node, step_cost)>`, a priority
//! callback gives the priority of a node when it is pushed or improved (from
//! its `g` and its parent), and a goal test ends the search. The search never
//! knows about rasters.
//!
//! Memory: per node an `f64` cost-to-come whose sign bit marks the node
//! closed, and a `u32` parent: **12 bytes per node** for one search (24 for
//! the two of [`bidirectional`]), plus the open list (24 bytes per live
//! entry; 16 in the radix heap). Indices are stored as `u32`, so a search handles at most
//! `u32::MAX - 1` nodes.
//!
//! The open list is a [`std::collections::BinaryHeap`] with lazy deletion: an
//! improved node is pushed again and the stale entry is skipped when popped.
//! Monotone searches (Dijkstra, A* with a consistent heuristic: the popped
//! priorities never decrease) may use a radix heap instead
//! ([`SearchConfig::monotone`]), several times faster on large maps. The
//! exact raster planners (`optimal`, `plan_on_costmap`) use their own padded
//! engine (`planners/exact/`) with the crate's bucket queue (`bucket`, exact,
//! O(1) pushes for bounded step costs). [`bidirectional`] is the paper's
//! alternating search of D9 (`ta-bvns`), not that engine's search from both
//! ends on two threads.
//!
//! ```
//! use offroad_core::search::{best_first, Limits, SearchConfig};
//! // A line graph 0 - 1 - 2 - 3 with unit steps; Dijkstra (priority = g).
//! let out = best_first(
//!     4,
//!     0,
//!     |i, buf: &mut Vec<(usize, f64)>| {
//!         if i > 0 { buf.push((i - 1, 1.0)); }
//!         if i < 3 { buf.push((i + 1, 1.0)); }
//!     },
//!     |_node, g, _parent| g,
//!     |i| i == 3,
//!     SearchConfig::default(),
//!     &Limits::default(),
//! )
//! .unwrap();
//! assert_eq!(out.found, Some(3));
//! assert_eq!(out.frontier.path_to(3), vec![0, 1, 2, 3]);
//! assert_eq!(out.frontier.g(3), 3.0);
//! ```

mod bidirectional;
pub(crate) mod bucket;
pub mod cancel;
pub(crate) mod dial;
pub(crate) mod radix;

pub use bidirectional::{bidirectional, BiOutcome, Side};

use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::time::Instant;

use crate::error::{OffroadError, Result};
use radix::{key_of, Item, RadixHeap};

/// Parent value of a root node (and of a node never reached).
pub const NO_PARENT: u32 = u32::MAX;

/// How often (in closed nodes) the wall clock is read.
const CLOCK_EVERY: u64 = 1024;

/// Search limits; hitting one is an [`OffroadError::Timeout`], never "no path".
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Limits {
    /// At most this many nodes are closed (all searches together).
    pub max_expansions: Option<u64>,
    /// At most this much wall time, checked every 1024 closed nodes.
    pub max_time_ms: Option<f64>,
}

/// How a search treats its open list.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SearchConfig {
    /// Re-open a closed node when a cheaper `g` reaches it.
    pub reopen: bool,
    /// The priority is `g + h(node)` with a consistent, non-negative `h`
    /// (Dijkstra, consistent A*), so popped priorities never decrease and a
    /// node's cheapest entry pops first: use the radix heap. Ties then pop last
    /// pushed first instead of deepest first. A priority that falls below the
    /// last popped one by rounding is raised to it; pair with `reopen`.
    pub monotone: bool,
}

/// Counters of one search.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Counters {
    /// Nodes closed (selected from the open list).
    pub closed: u64,
    /// Heap pushes (first reach and every improvement).
    pub pushes: u64,
    /// Closed nodes re-opened because a cheaper `g` was found.
    pub reopenings: u64,
}

/// Enforces [`Limits`] over one or several searches, and polls the
/// cancellation flag ([`cancel`]).
#[derive(Debug, Clone)]
pub struct Limiter {
    limits: Limits,
    started: Instant,
}

impl Limiter {
    /// Starts the clock.
    pub fn new(limits: Limits) -> Self {
        Self { limits, started: Instant::now() }
    }

    /// Milliseconds since [`Limiter::new`].
    pub fn elapsed_ms(&self) -> f64 {
        self.started.elapsed().as_secs_f64() * 1e3
    }

    /// Call before closing one more node, with the number closed so far.
    ///
    /// # Errors
    /// [`OffroadError::Timeout`] when `closed` reached `max_expansions`, or
    /// (checked every 1024 nodes) the wall time exceeds `max_time_ms`;
    /// [`OffroadError::Cancelled`] (polled every [`cancel::CANCEL_EVERY`]
    /// nodes) once the work was cancelled.
    #[inline]
    pub fn check(&self, closed: u64) -> Result<()> {
        if closed % cancel::CANCEL_EVERY == 0 && cancel::cancelled() {
            return Err(OffroadError::Cancelled);
        }
        if let Some(max) = self.limits.max_expansions {
            if closed >= max {
                return Err(self.timeout(closed, format!("max_expansions={max}")));
            }
        }
        if let Some(ms) = self.limits.max_time_ms {
            if closed % CLOCK_EVERY == 0 && closed > 0 && self.elapsed_ms() > ms {
                return Err(self.timeout(closed, format!("max_time_ms={ms}")));
            }
        }
        Ok(())
    }

    /// The next closed count at which [`Limiter::check`] can fail after
    /// `closed` (a caller may skip the calls in between): the expansion
    /// limit, the next clock reading or the next cancellation poll,
    /// whichever comes first.
    #[inline]
    pub fn next_check(&self, closed: u64) -> u64 {
        let by_count = self.limits.max_expansions.filter(|&m| m > closed).unwrap_or(u64::MAX);
        let by_clock = if self.limits.max_time_ms.is_some() {
            (closed / CLOCK_EVERY + 1) * CLOCK_EVERY
        } else {
            u64::MAX
        };
        let by_cancel = (closed / cancel::CANCEL_EVERY + 1) * cancel::CANCEL_EVERY;
        by_count.min(by_clock).min(by_cancel)
    }

    fn timeout(&self, expansions: u64, limit: String) -> OffroadError {
        OffroadError::Timeout { expansions, elapsed_ms: self.elapsed_ms(), limit }
    }
}

/// One heap entry: ordered by smallest priority, then largest `g` (deeper
/// first), then smallest node index, so that every search is deterministic.
#[derive(Debug, Clone, Copy)]
struct Entry {
    f: f64,
    g: f64,
    node: u32,
}

impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        // BinaryHeap is a max-heap: "greater" pops first.
        other
            .f
            .total_cmp(&self.f)
            .then_with(|| self.g.total_cmp(&other.g))
            .then_with(|| other.node.cmp(&self.node))
    }
}

impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl PartialEq for Entry {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}

impl Eq for Entry {}

/// The state of one best-first search: dense `g`, parent and open/closed
/// arrays indexed by node, and the open list. Drive it with
/// [`Frontier::seed`], [`Frontier::pop`] and [`Frontier::expand`], or let
/// [`best_first`] do it.
#[derive(Debug, Clone)]
pub struct Frontier {
    /// Cost-to-come (`inf` = never reached); the sign bit set = closed (the
    /// magnitude stays the cost), so the closed test reads the line the
    /// cost update needs anyway.
    g: Vec<f64>,
    parent: Vec<u32>,
    heap: BinaryHeap<Entry>,
    radix: Option<RadixHeap>,
    reopen: bool,
    buf: Vec<(usize, f64)>,
    /// What this search did so far.
    pub counters: Counters,
}

impl Frontier {
    /// An empty search over `n` nodes; `reopen` lets a closed node be
    /// re-opened when a cheaper `g` reaches it.
    ///
    /// # Errors
    /// [`OffroadError::TooLarge`] when `n` does not fit the `u32` indices.
    pub fn new(n: usize, reopen: bool) -> Result<Self> {
        Self::with_config(n, SearchConfig { reopen, monotone: false })
    }

    /// An empty search over `n` nodes with the given open-list behaviour.
    ///
    /// # Errors
    /// [`OffroadError::TooLarge`] when `n` does not fit the `u32` indices.
    pub fn with_config(n: usize, config: SearchConfig) -> Result<Self> {
        if n >= NO_PARENT as usize {
            return Err(OffroadError::TooLarge(format!(
                "a search handles at most {} nodes, got {n}",
                NO_PARENT - 1
            )));
        }
        Ok(Self {
            g: vec![f64::INFINITY; n],
            parent: vec![NO_PARENT; n],
            heap: BinaryHeap::new(),
            radix: config.monotone.then(RadixHeap::new),
            reopen: config.reopen,
            buf: Vec::with_capacity(32),
            counters: Counters::default(),
        })
    }

    /// Makes `node` a root with `g = 0` and the given priority.
    pub fn seed(&mut self, node: usize, priority: f64) {
        self.g[node] = 0.0;
        self.parent[node] = NO_PARENT;
        self.push(priority, 0.0, node);
    }

    #[inline]
    fn push(&mut self, f: f64, g: f64, node: usize) {
        match &mut self.radix {
            Some(r) => r.push(Item { key: key_of(f), node: node as u32 }),
            None => self.heap.push(Entry { f, g, node: node as u32 }),
        }
        self.counters.pushes += 1;
    }

    #[inline]
    fn pop_entry(&mut self) -> Option<(f64, u32)> {
        match &mut self.radix {
            // The closed test alone (see `radix::Item`): report no stale g.
            Some(r) => r.pop().map(|it| (f64::NEG_INFINITY, it.node)),
            None => self.heap.pop().map(|e| (e.g, e.node)),
        }
    }

    /// Selects the open node of least priority, closes it and returns it;
    /// `None` when the open list is empty.
    pub fn pop(&mut self) -> Option<usize> {
        while let Some((g, node)) = self.pop_entry() {
            let i = node as usize;
            let gi = self.g[i];
            if gi.is_sign_negative() || g > gi {
                continue; // lazy deletion: closed, or a stale entry
            }
            self.g[i] = -gi;
            self.counters.closed += 1;
            return Some(i);
        }
        None
    }

    /// Expands `node`: asks `successors` for `(next, step_cost)` pairs and
    /// pushes every `next` whose `g` improves, with priority
    /// `priority(next, g_next, node)`. Closed nodes are skipped unless the
    /// frontier re-opens.
    pub fn expand<S, P>(&mut self, node: usize, mut successors: S, mut priority: P)
    where
        S: FnMut(usize, &mut Vec<(usize, f64)>),
        P: FnMut(usize, f64, usize) -> f64,
    {
        let mut buf = std::mem::take(&mut self.buf);
        buf.clear();
        successors(node, &mut buf);
        let g0 = self.g[node].abs();
        for &(m, step) in &buf {
            let old = self.g[m];
            let closed = old.is_sign_negative();
            if closed && !self.reopen {
                continue;
            }
            let gm = g0 + step;
            if gm < old.abs() {
                if closed {
                    self.counters.reopenings += 1;
                }
                self.g[m] = gm;
                self.parent[m] = node as u32;
                let f = priority(m, gm, node);
                self.push(f, gm, m);
            }
        }
        self.buf = buf;
    }

    /// Cost-to-come of a node (`inf` when never reached).
    #[inline]
    pub fn g(&self, node: usize) -> f64 {
        self.g[node].abs()
    }

    /// Parent of a node, `None` for a root or an unreached node.
    #[inline]
    pub fn parent(&self, node: usize) -> Option<usize> {
        let p = self.parent[node];
        (p != NO_PARENT).then_some(p as usize)
    }

    /// True when the node is closed.
    #[inline]
    pub fn is_closed(&self, node: usize) -> bool {
        self.g[node].is_sign_negative()
    }

    /// The chain of parents from the root to `node`, root first.
    pub fn path_to(&self, node: usize) -> Vec<usize> {
        let mut path = vec![node];
        let mut cur = node;
        while let Some(p) = self.parent(cur) {
            path.push(p);
            cur = p;
        }
        path.reverse();
        path
    }
}

/// What [`best_first`] returns: the search state and the goal node found.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The search state (g, parents, closed set, counters).
    pub frontier: Frontier,
    /// The first node selected that passed the goal test; `None` when the
    /// open list ran empty.
    pub found: Option<usize>,
}

/// Best-first search from `start` over `n` nodes until a selected node passes
/// `is_goal`. With `priority = g + h` and a consistent `h` this is A*; with
/// `priority = g` it is Dijkstra. `config` chooses re-opening and the queue.
///
/// # Errors
/// [`OffroadError::Timeout`] when a limit is hit first,
/// [`OffroadError::TooLarge`] when `n` does not fit `u32` indices.
pub fn best_first<S, P, G>(
    n: usize,
    start: usize,
    mut successors: S,
    mut priority: P,
    mut is_goal: G,
    config: SearchConfig,
    limits: &Limits,
) -> Result<Outcome>
where
    S: FnMut(usize, &mut Vec<(usize, f64)>),
    P: FnMut(usize, f64, usize) -> f64,
    G: FnMut(usize) -> bool,
{
    let limiter = Limiter::new(*limits);
    let mut frontier = Frontier::with_config(n, config)?;
    frontier.seed(start, 0.0);
    loop {
        limiter.check(frontier.counters.closed)?;
        let Some(node) = frontier.pop() else {
            return Ok(Outcome { frontier, found: None });
        };
        if is_goal(node) {
            return Ok(Outcome { frontier, found: Some(node) });
        }
        frontier.expand(node, &mut successors, &mut priority);
    }
}
