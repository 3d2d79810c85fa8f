//! Landmarks (ALT: A*, landmarks, triangle inequality) for exact repeated
//! queries on one graph ([`super::router::Router`]).
//!
//! **Distances.** For each landmark `L` the exact forward distances
//! `d(L, v)` and backward distances `d(v, L)` over the same directed moves
//! and step costs `optimal` searches (the engine's flood, `exact::Graph`).
//! On a directed graph the triangle inequality gives, for every cell `v`
//! and goal `t`, two lower bounds of `d(v, t)`:
//! `d(L, t) − d(L, v)` (forward) and `d(v, L) − d(t, L)` (backward). The
//! heuristic is their maximum over the landmarks (and 0, and `optimal`'s own
//! rate × Euclid bound): a maximum of admissible bounds is admissible, and
//! with exact distances each bound, hence the maximum, is consistent.
//!
//! **Rounding.** Distances are stored as `f32` *rounded up* ([`up`]: the
//! least `f32 ≥ d`), 4 bytes a landmark and direction (64 bytes a cell at 8
//! landmarks). A bound needs the term it subtracts from rounded up and the
//! term it subtracts rounded down: the down value of a stored `u` is the
//! `f32` just below it ([`lower`]), which is `≤ d` whether or not `d` was
//! representable. So the forward bound is `lower(d(L,t)) − d(L,v)↑` and the
//! backward one `lower(d(v,L)) − d(t,L)↑`: both ≤ the exact bound, hence
//! admissible. The rounding loses up to two `f32` ulps (~2.4e-7 relative
//! of the distances), so the heuristic can be *inconsistent* by that much
//! on a move; the engine re-opens a closed cell that gets a better label
//! (counted in `reopenings`), so A* stays exact (admissible + re-opening).
//! A non-finite term (a cell a landmark does not reach, or that does not
//! reach it) gives no bound.
//!
//! **Consistency.** The goal's terms are the same for every cell, so only
//! the cell's own rounded term varies: the bound of a cell `u` exceeds that
//! of its neighbour `v` by at most `c(u, v) + ε`, `ε` =
//! [`Landmarks::rounding_slack`] (two ulps of the largest stored
//! distance). That small inconsistency re-opened up to half the closed
//! cells on large maps with many near-equal paths (measured: 180,000 of
//! 330,000 on a 1024² DEM), so the router scales the heuristic by `1 − δ`,
//! `δ = ε / c_min` (`c_min` the least cost of a move): then `(1 − δ)(h(u) −
//! h(v)) ≤ (1 − δ)(c + ε) ≤ c` for every move of cost `c ≥ c_min`, the
//! heuristic is consistent again and stays admissible (it only shrinks).
//!
//! **Selection (farthest point).** A seed: the passable cell nearest the
//! map centre whose forward flood reaches at least half the passable cells
//! (else, of the [`SEED_TRIES`] nearest, the one reaching most: a seed in a
//! pocket, or one whose moves the heading limits refuse, would cover
//! nothing); its flood marks the passable component the landmarks cover
//! (the cells it reaches) and gives every cell a score `d(seed, v)`. Each next landmark is the candidate of largest score (ties:
//! lowest row-major index), and after its floods every score becomes
//! `min(score, d(L, v) + d(v, L))` (non-finite terms count 0). So each
//! landmark lies as far as the graph's own costs allow from the seed and
//! from every landmark before it: landmarks on the periphery, spread around
//! it, which is where ALT's bounds are tight (a goal "behind" a landmark
//! seen from the start gets `d(L,t) − d(L,v) ≈ d(v,t)`), and the rule needs
//! no parameter and only the distances already computed.

use crate::grid::{Cell, GridShape};

/// Seeds tried at most (nearest the centre first).
pub(super) const SEED_TRIES: usize = 8;

/// The least `f32` at or above the distance `d ≥ 0` (`inf` for `inf`).
pub(super) fn up(d: f64) -> f32 {
    debug_assert!(d >= 0.0, "a distance");
    // Rounding to nearest then stepping up once at most: the least f32 ≥ d
    // (for a non-negative f32 the next one up has the next bit pattern).
    #[allow(clippy::cast_possible_truncation)]
    let f = d as f32;
    if f64::from(f) >= d {
        f
    } else {
        f32::from_bits(f.to_bits() + 1)
    }
}

/// A value `≤` the distance whose [`up`] is `u` (the `f32` just below `u`;
/// 0 for 0, `inf` for `inf`).
pub(super) fn lower(u: f32) -> f64 {
    if u <= 0.0 {
        0.0
    } else if u.is_infinite() {
        f64::INFINITY
    } else {
        f64::from(f32::from_bits(u.to_bits() - 1))
    }
}

/// The landmarks of a graph: their cells and, per cell (row-major, a stride
/// of `2·capacity`), the forward distances from each landmark then the
/// backward distances to each, as `up` values (`inf` where none).
#[derive(Debug, Clone)]
pub struct Landmarks {
    shape: GridShape,
    capacity: usize,
    cells: Vec<Cell>,
    dist: Vec<f32>,
    /// The farthest-point scores while landmarks are added (empty after a
    /// load: a loaded set is complete).
    score: Vec<f64>,
}

/// What a query keeps of its goal `t`: per landmark `lower(d(L,t))` and `d(t,L)↑`.
pub(super) struct GoalBounds {
    fwd_lo: Vec<f64>,
    bwd_up: Vec<f64>,
}

impl Landmarks {
    /// An empty set for up to `capacity` landmarks on `shape`.
    pub(super) fn new(shape: GridShape, capacity: usize) -> Self {
        Self {
            shape,
            capacity,
            cells: Vec::new(),
            dist: vec![f32::INFINITY; shape.len() * 2 * capacity],
            score: Vec::new(),
        }
    }

    /// A complete set read back from its parts (see `router_io`).
    pub(super) fn from_parts(shape: GridShape, cells: Vec<Cell>, dist: Vec<f32>) -> Self {
        assert_eq!(dist.len(), shape.len() * 2 * cells.len(), "2 distances a landmark and cell");
        Self { shape, capacity: cells.len(), cells, dist, score: Vec::new() }
    }

    /// The map's shape.
    #[must_use]
    pub fn shape(&self) -> GridShape {
        self.shape
    }

    /// The landmark cells, in the order chosen.
    #[must_use]
    pub fn cells(&self) -> &[Cell] {
        &self.cells
    }

    /// The stored (rounded-up) distances of landmark `i`: from it to every
    /// cell, and from every cell to it (row-major); `None` past the last.
    #[must_use]
    pub fn distances(&self, i: usize) -> Option<(Vec<f32>, Vec<f32>)> {
        if i >= self.cells.len() {
            return None;
        }
        let (stride, cap) = (self.stride(), self.capacity);
        let fwd = (0..self.shape.len()).map(|v| self.dist[v * stride + i]).collect();
        let bwd = (0..self.shape.len()).map(|v| self.dist[v * stride + cap + i]).collect();
        Some((fwd, bwd))
    }

    /// `ε`: how much the rounding can make the bound of one cell exceed the
    /// bound of a neighbour beyond the move's cost (two `f32` ulps of the
    /// largest stored distance, plus a relative 1e-12 of it for the `f64`
    /// sums of the floods).
    #[must_use]
    pub fn rounding_slack(&self) -> f64 {
        let top = self.dist.iter().copied().filter(|d| d.is_finite()).fold(0.0f32, f32::max);
        if top == 0.0 {
            return 0.0;
        }
        let ulp = f64::from(f32::from_bits(top.to_bits() + 1)) - f64::from(top);
        2.0 * ulp + 1e-12 * f64::from(top)
    }

    /// How many more landmarks fit.
    pub(super) fn room(&self) -> usize {
        self.capacity - self.cells.len()
    }

    /// The stored distances (cell-major, stride `2·capacity`).
    pub(super) fn raw(&self) -> &[f32] {
        &self.dist
    }

    /// The stride per cell.
    pub(super) fn stride(&self) -> usize {
        2 * self.capacity
    }

    /// Bytes of the stored distances per cell.
    #[must_use]
    pub fn bytes_per_cell(&self) -> usize {
        self.stride() * size_of::<f32>()
    }

    /// Candidate seeds of the selection: the passable cells nearest the
    /// map centre (ties: lowest index), nearest first, at most `n`.
    pub(super) fn seeds(shape: GridShape, passable: impl Fn(usize) -> bool, n: usize) -> Vec<Cell> {
        let (cr, cc) = ((shape.rows as f64 - 1.0) / 2.0, (shape.cols as f64 - 1.0) / 2.0);
        let d2 = |i: usize| {
            let (r, c) = shape.cell(i);
            (r as f64 - cr).powi(2) + (c as f64 - cc).powi(2)
        };
        let mut all: Vec<(f64, usize)> =
            (0..shape.len()).filter(|&i| passable(i)).map(|i| (d2(i), i)).collect();
        let n = n.min(all.len());
        if n > 0 && n < all.len() {
            all.select_nth_unstable_by(n - 1, |a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        }
        all.truncate(n);
        all.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        all.into_iter().map(|(_, i)| shape.cell(i)).collect()
    }

    /// Starts the farthest-point scores from the seed's forward flood.
    pub(super) fn start_scores(&mut self, from_seed: Vec<f64>) {
        self.score = from_seed.into_iter().map(|d| if d.is_finite() { d } else { -1.0 }).collect();
    }

    /// The next landmark by the farthest-point rule: the candidate of
    /// largest positive score (ties: lowest index); `None` when the scores
    /// are not started, the set is full or every candidate is a landmark.
    pub(super) fn next_cell(&self) -> Option<Cell> {
        if self.room() == 0 {
            return None;
        }
        let mut best: Option<(f64, usize)> = None;
        for (i, &s) in self.score.iter().enumerate() {
            if s > 0.0 && best.is_none_or(|(b, _)| s > b) {
                best = Some((s, i));
            }
        }
        best.map(|(_, i)| self.shape.cell(i))
    }

    /// Adds the landmark `cell` with its forward and backward exact
    /// distances (per row-major cell) and updates the scores.
    pub(super) fn push(&mut self, cell: Cell, fwd: &[f64], bwd: &[f64]) {
        assert!(self.room() > 0, "room for one more landmark");
        let (k, stride, cap) = (self.cells.len(), self.stride(), self.capacity);
        for (v, (&f, &b)) in fwd.iter().zip(bwd).enumerate() {
            self.dist[v * stride + k] = up(f);
            self.dist[v * stride + cap + k] = up(b);
        }
        if !self.score.is_empty() {
            let fin = |d: f64| if d.is_finite() { d } else { 0.0 };
            for (s, (&f, &b)) in self.score.iter_mut().zip(fwd.iter().zip(bwd)) {
                if *s > 0.0 {
                    *s = s.min(fin(f) + fin(b));
                }
            }
        }
        self.cells.push(cell);
    }

    /// The goal's terms of the bounds.
    pub(super) fn goal(&self, t: usize) -> GoalBounds {
        let (k, base, cap) = (self.cells.len(), t * self.stride(), self.capacity);
        GoalBounds {
            fwd_lo: (0..k).map(|i| lower(self.dist[base + i])).collect(),
            bwd_up: (0..k).map(|i| f64::from(self.dist[base + cap + i])).collect(),
        }
    }

    /// The ALT lower bound of `d(v, t)` (≥ 0) for the goal of `goal`.
    #[inline]
    pub(super) fn bound(&self, goal: &GoalBounds, v: usize) -> f64 {
        let (base, cap) = (v * self.stride(), self.capacity);
        let row = &self.dist[base..base + self.stride()];
        let mut h = 0.0f64;
        for (i, (&ft, &bt)) in goal.fwd_lo.iter().zip(&goal.bwd_up).enumerate() {
            let fwd = ft - f64::from(row[i]);
            if fwd.is_finite() {
                h = h.max(fwd);
            }
            let bwd = lower(row[cap + i]) - bt;
            if bwd.is_finite() {
                h = h.max(bwd);
            }
        }
        h
    }
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact values on hand-checkable inputs
mod tests {
    use super::*;

    /// `up` is the least f32 at or above; `lower(up(d)) ≤ d` and is the
    /// f32 just below it; representable values step down one ulp.
    #[test]
    fn rounding_brackets_the_distance() {
        for d in [0.1f64, 1.0 / 3.0, 2.0, 12_345.678_9, 1e-30, 7e30] {
            let u = up(d);
            assert!(f64::from(u) >= d, "{d}");
            assert!(f64::from(f32::from_bits(u.to_bits() - 1)) < d, "{d}: the least f32 above");
            assert!(lower(u) <= d, "{d}");
        }
        assert_eq!(up(2.0), 2.0);
        assert_eq!(lower(2.0), f64::from(f32::from_bits(2.0f32.to_bits() - 1)));
        assert!(lower(2.0) < 2.0 && lower(2.0) > 2.0 - 1e-6);
        assert_eq!((up(0.0), lower(0.0)), (0.0, 0.0));
        assert_eq!((up(f64::INFINITY), lower(f32::INFINITY)), (f32::INFINITY, f64::INFINITY));
        assert_eq!(up(1e300), f32::INFINITY);
    }

    /// A 1×3 row `a b c` with directed costs by hand: east 1 a step, west 3.
    /// With the landmark at `a`: d(a,·) = 0, 1, 2 and d(·,a) = 0, 3, 6. The
    /// bound of `d(v, t)` never exceeds the true distance, for every pair,
    /// and is tight where the landmark lies behind.
    #[test]
    fn bounds_are_admissible_by_hand() {
        let shape = GridShape::new(1, 3);
        let truth = |v: usize, t: usize| if t >= v { (t - v) as f64 } else { 3.0 * (v - t) as f64 };
        let mut marks = Landmarks::new(shape, 3);
        marks.push((0, 0), &[0.0, 1.0, 2.0], &[0.0, 3.0, 6.0]);
        for t in 0..3 {
            let goal = marks.goal(t);
            for v in 0..3 {
                let h = marks.bound(&goal, v);
                assert!(h <= truth(v, t), "h({v}, {t}) = {h}");
                assert!(h >= 0.0);
            }
            assert_eq!(marks.bound(&goal, t), 0.0);
        }
        // a → c: the forward bound d(a,c) − d(a,a) = 2 just below (rounding).
        let h = marks.bound(&marks.goal(2), 0);
        assert!(h < 2.0 && h > 2.0 - 1e-6, "{h}");
        // c → a: the backward bound d(c,a) − d(a,a) = 6.
        let h = marks.bound(&marks.goal(0), 2);
        assert!(h < 6.0 && h > 6.0 - 1e-6, "{h}");
        // A second landmark at c (d(c,·) = 6, 3, 0; d(·,c) = 2, 1, 0), and a
        // third that reaches nothing: unreached terms give no bound.
        let inf = f64::INFINITY;
        marks.push((0, 2), &[6.0, 3.0, 0.0], &[2.0, 1.0, 0.0]);
        marks.push((0, 1), &[inf, 0.0, inf], &[inf, 0.0, inf]);
        for t in 0..3 {
            for v in 0..3 {
                let h = marks.bound(&marks.goal(t), v);
                assert!((0.0..=truth(v, t)).contains(&h), "h({v}, {t}) = {h}");
                assert!(h > truth(v, t) - 1e-5, "tight on a line: h({v}, {t}) = {h}");
            }
        }
        assert_eq!(marks.room(), 0);
        assert_eq!(marks.bytes_per_cell(), 24);
    }

    /// Farthest point: the seed is the passable cell nearest the centre; the
    /// first landmark the farthest from it; the next the farthest from both.
    #[test]
    fn farthest_point_selection() {
        let shape = GridShape::new(1, 5);
        assert_eq!(Landmarks::seeds(shape, |i| i != 2, 2), vec![(0, 1), (0, 3)]);
        assert_eq!(Landmarks::seeds(shape, |_| true, 9).len(), 5);
        assert!(Landmarks::seeds(shape, |_| false, 3).is_empty());
        let mut marks = Landmarks::new(shape, 3);
        assert_eq!(marks.next_cell(), None, "no scores yet");
        // From the seed (0, 2) on a symmetric unit row.
        marks.start_scores(vec![2.0, 1.0, 0.0, 1.0, 2.0]);
        assert_eq!(marks.next_cell(), Some((0, 0)), "ties: lowest index");
        marks.push((0, 0), &[0.0, 1.0, 2.0, 3.0, 4.0], &[0.0, 1.0, 2.0, 3.0, 4.0]);
        assert_eq!(marks.next_cell(), Some((0, 4)));
    }
}
