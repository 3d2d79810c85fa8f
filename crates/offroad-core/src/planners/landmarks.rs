//! Landmarks (ALT: A*, landmarks, triangle inequality) for exact repeated
//! queries on one graph ([`super::router::Router`]).
//!
//! **Distances.** For each landmark `L` the forward distances `d(L, v)`
//! and backward distances `d(v, L)` over the same directed moves and step
//! costs `optimal` searches, each step rounded down to 13 mantissa bits (the
//! floods of `exact::StepTable`: exact distances of a graph whose every step
//! is at most 2⁻¹³ relative cheaper, so every bound below stays admissible and
//! consistent for the true costs; the exact node floods of `exact::Graph`
//! when the table's memory cannot be had). On a directed graph the triangle inequality gives, for every cell `v`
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
//! **Selection (around the map's border).** A seed: the passable cell
//! nearest the map centre whose forward flood reaches at least half the
//! passable cells (else, of the [`SEED_TRIES`] nearest, the one reaching
//! most: a seed in a pocket, or one whose moves the heading limits refuse,
//! would cover nothing); the cells its flood reaches are the component the
//! landmarks cover. Landmark `k` of `K` is the component cell nearest (in
//! cells; ties: lowest row-major index; not a landmark already) to the point
//! at `k/K` of the way around the map's border, clockwise from the top-left
//! corner: for 8, the four corners and the four edge midpoints. ALT's bounds
//! are tight for a query whose goal lies "behind" a landmark seen from its
//! start (`d(L,t) − d(L,v) ≈ d(v,t)`), so landmarks spread evenly around
//! the periphery serve every direction of query. This replaced the
//! farthest-point rule (each landmark the cell of largest `d(L,v) + d(v,L)`
//! to the landmarks before it), which on terrain with steep cones put
//! several landmarks on one summit (costly to reach from everywhere, so
//! "far", and useless as a landmark): on a 1024² DEM with 20 far-apart
//! queries, `h(start)/J*` went from median 0.918 (min 0.547) to 0.970 (min
//! 0.844). The rule needs only the seed's flood, and each landmark's floods
//! are independent of the others'.

use crate::error::{OffroadError, Result};
use crate::grid::{Cell, GridShape};
use crate::pages::Pages;
use crate::terrain::par::for_row_bands;

/// Seeds tried at most (nearest the centre first).
pub(super) const SEED_TRIES: usize = 8;

/// The largest finite value (0 when none).
fn largest_finite(dist: &[f32]) -> f32 {
    dist.iter().copied().filter(|d| d.is_finite()).fold(0.0f32, f32::max)
}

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
    /// Per cell, `capacity` forward then `capacity` backward distances; the
    /// columns of landmarks not computed yet are never read (zeros, left
    /// untouched until the landmark's floods are stored, so memory a build
    /// does not get to is never touched).
    dist: Pages<f32>,
    /// The component the landmarks are chosen in (from the seed's flood;
    /// empty before it and after a load: a loaded set is complete).
    component: Vec<bool>,
    /// The largest finite stored distance (0 when none), kept up to date.
    top: f32,
}

/// What a query keeps of its goal `t`: the terms of its bound, as (column
/// of a cell's row, goal value): forward `lower(d(L,t))` (minus the cell's
/// `d(L,v)↑`), backward `d(t,L)↑` (subtracted from the cell's `lower(d(v,L))`).
pub(super) struct GoalBounds {
    fwd: Vec<(usize, f64)>,
    bwd: Vec<(usize, f64)>,
}

impl Landmarks {
    /// An empty set for up to `capacity` landmarks on `shape`.
    ///
    /// # Errors
    /// [`crate::OffroadError::TooLarge`] when the memory of the distances
    /// cannot be mapped.
    pub(super) fn new(shape: GridShape, capacity: usize) -> Result<Self> {
        let dist = shape.len().checked_mul(2 * capacity).and_then(Pages::zeroed);
        let Some(dist) = dist else {
            return Err(OffroadError::TooLarge(format!(
                "no memory for {capacity} landmarks on {} x {} cells ({} bytes a cell)",
                shape.rows,
                shape.cols,
                8 * capacity
            )));
        };
        Ok(Self { shape, capacity, cells: Vec::new(), dist, component: Vec::new(), top: 0.0 })
    }

    /// A complete set read back from its parts (see `router_io`).
    ///
    /// # Errors
    /// [`crate::OffroadError::TooLarge`] when the memory of the distances
    /// cannot be mapped.
    pub(super) fn from_parts(shape: GridShape, cells: Vec<Cell>, dist: &[f32]) -> Result<Self> {
        assert_eq!(dist.len(), shape.len() * 2 * cells.len(), "2 distances a landmark and cell");
        let top = largest_finite(dist);
        let Some(dist) = Pages::from_slice(dist) else {
            return Err(OffroadError::TooLarge("no memory for the landmark distances".into()));
        };
        Ok(Self { shape, capacity: cells.len(), cells, dist, component: Vec::new(), top })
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
        let top = self.top;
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
        let d2 = |r: usize, c: usize| (r as f64 - cr).powi(2) + (c as f64 - cc).powi(2);
        // Squares around the centre, doubling: a square of half-side `half`
        // holds every cell within `half` of the centre, so its nearest cells
        // up to that distance are the map's nearest (ties too).
        let mut half = 8.0f64;
        loop {
            #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)] // clamped to the map
            let span = |centre: f64, len: usize| {
                let lo = (centre - half).floor().max(0.0) as usize;
                let hi = ((centre + half).ceil() as usize).min(len.saturating_sub(1));
                (lo, hi)
            };
            let ((r0, r1), (c0, c1)) = (span(cr, shape.rows), span(cc, shape.cols));
            let mut near: Vec<(f64, usize)> = Vec::new();
            for r in r0..=r1.max(r0) {
                for c in c0..=c1.max(c0) {
                    let i = shape.idx((r, c));
                    if i < shape.len() && passable(i) {
                        near.push((d2(r, c), i));
                    }
                }
            }
            near.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            let whole = r0 == 0 && c0 == 0 && r1 + 1 >= shape.rows && c1 + 1 >= shape.cols;
            let sure = near.iter().take_while(|(d, _)| *d <= half * half).count();
            if sure >= n || whole {
                near.truncate(if whole { n } else { n.min(sure) });
                return near.into_iter().map(|(_, i)| shape.cell(i)).collect();
            }
            half *= 2.0;
        }
    }

    /// The component of the selection: the cells reachable from the seed.
    pub(super) fn start_component(&mut self, from_seed: Vec<bool>) {
        self.component = from_seed;
    }

    /// The point (row, column, fractional) at `k/n` of the way around the
    /// border of `shape`, clockwise from the top-left corner.
    fn border_point(shape: GridShape, k: usize, n: usize) -> (f64, f64) {
        let (rows, cols) = ((shape.rows - 1) as f64, (shape.cols - 1) as f64);
        let t = 2.0 * (rows + cols) * k as f64 / n as f64;
        if t < cols {
            (0.0, t)
        } else if t < cols + rows {
            (t - cols, cols)
        } else if t < 2.0 * cols + rows {
            (rows, cols - (t - cols - rows))
        } else {
            (rows - (t - 2.0 * cols - rows), 0.0)
        }
    }

    /// The next landmark by the border rule of the module notes; `None`
    /// when the component is not known, the set is full or every component
    /// cell is a landmark.
    pub(super) fn next_cell(&self) -> Option<Cell> {
        if self.room() == 0 || self.component.is_empty() {
            return None;
        }
        let (tr, tc) = Self::border_point(self.shape, self.cells.len(), self.capacity);
        let taken: Vec<usize> = self.cells.iter().map(|&c| self.shape.idx(c)).collect();
        let mut best: Option<(f64, usize)> = None;
        for (i, _) in self.component.iter().enumerate().filter(|(_, &inside)| inside) {
            let (r, c) = self.shape.cell(i);
            let d2 = (r as f64 - tr).powi(2) + (c as f64 - tc).powi(2);
            if best.is_none_or(|(b, _)| d2 < b) && !taken.contains(&i) {
                best = Some((d2, i));
            }
        }
        best.map(|(_, i)| self.shape.cell(i))
    }

    /// Adds the landmark `cell` with its forward and backward distances per
    /// row-major cell, each already rounded up to `f32` ([`up`]).
    pub(super) fn push(&mut self, cell: Cell, fwd: &[f32], bwd: &[f32]) {
        assert!(self.room() > 0, "room for one more landmark");
        let (k, stride, cap) = (self.cells.len(), self.stride(), self.capacity);
        // Bands of cells on the threads there are: the first landmark's
        // columns are the first touch of the distances' memory.
        let top = std::sync::Mutex::new(self.top);
        for_row_bands(stride, &mut self.dist, |first, band| {
            let mut most = 0.0f32;
            for (o, row) in band.chunks_exact_mut(stride).enumerate() {
                let (uf, ub) = (fwd[first + o], bwd[first + o]);
                (row[k], row[cap + k]) = (uf, ub);
                for u in [uf, ub] {
                    if u.is_finite() && u > most {
                        most = u;
                    }
                }
            }
            let mut t = top.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
            *t = t.max(most);
        });
        self.top = top.into_inner().unwrap_or_else(std::sync::PoisonError::into_inner);
        self.cells.push(cell);
    }

    /// The goal's terms of the bounds, every landmark both ways.
    pub(super) fn goal(&self, t: usize) -> GoalBounds {
        let (k, base, cap) = (self.cells.len(), t * self.stride(), self.capacity);
        GoalBounds {
            fwd: (0..k).map(|i| (i, lower(self.dist[base + i]))).collect(),
            bwd: (0..k).map(|i| (cap + i, f64::from(self.dist[base + cap + i]))).collect(),
        }
    }

    /// The terms of the bounds of `d(s, v)` from the start `s` (for a search
    /// backward from the goal): `d(L, v) − d(L, s)` and `d(s, L) − d(v, L)`,
    /// each rounded down, in the form [`Landmarks::bound`] evaluates.
    pub(super) fn origin(&self, s: usize) -> GoalBounds {
        let (k, base, cap) = (self.cells.len(), s * self.stride(), self.capacity);
        GoalBounds {
            fwd: (0..k).map(|i| (cap + i, lower(self.dist[base + cap + i]))).collect(),
            bwd: (0..k).map(|i| (i, f64::from(self.dist[base + i]))).collect(),
        }
    }

    /// The largest finite stored distance (0 when none).
    pub(super) fn top(&self) -> f64 {
        f64::from(self.top)
    }

    /// The ALT lower bound of `d(v, t)` (≥ 0) for the goal of `goal` (or of
    /// `d(s, v)` for the start of [`Landmarks::origin`]).
    #[inline]
    pub(super) fn bound(&self, goal: &GoalBounds, v: usize) -> f64 {
        let base = v * self.stride();
        let row = &self.dist[base..base + self.stride()];
        let mut h = 0.0f64;
        for &(col, ft) in &goal.fwd {
            let fwd = ft - f64::from(row[col]);
            if fwd.is_finite() {
                h = h.max(fwd);
            }
        }
        for &(col, bt) in &goal.bwd {
            let bwd = lower(row[col]) - bt;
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
        let mut marks = Landmarks::new(shape, 3).unwrap();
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
        let inf = f32::INFINITY;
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
        // The largest finite distance, kept as landmarks come, equals a scan (and a reload's).
        assert_eq!((marks.top(), largest_finite(marks.raw())), (6.0, 6.0));
        let again = Landmarks::from_parts(shape, marks.cells().to_vec(), marks.raw()).unwrap();
        assert_eq!((again.top(), again.rounding_slack()), (6.0, marks.rounding_slack()));
    }

    /// The seeds, found in squares around the centre, are the passable cells
    /// nearest it over the whole map (ties: lowest index), as a sort of
    /// every cell gives them, on random masks from empty to full.
    #[test]
    fn seeds_equal_a_sort_of_every_cell() {
        let mut rng = crate::rng::SplitMix64::new(11);
        for (rows, cols) in [(1, 1), (1, 7), (40, 3), (37, 64), (100, 90)] {
            let shape = GridShape::new(rows, cols);
            for density in [0.0, 0.001, 0.05, 0.5, 1.0] {
                let open: Vec<bool> = (0..shape.len()).map(|_| rng.next_f64() < density).collect();
                let (cr, cc) = ((rows as f64 - 1.0) / 2.0, (cols as f64 - 1.0) / 2.0);
                let mut all: Vec<(f64, usize)> = (0..shape.len())
                    .filter(|&i| open[i])
                    .map(|i| {
                        let (r, c) = shape.cell(i);
                        ((r as f64 - cr).powi(2) + (c as f64 - cc).powi(2), i)
                    })
                    .collect();
                all.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                for n in [1, 4, 30] {
                    let want: Vec<Cell> = all.iter().take(n).map(|&(_, i)| shape.cell(i)).collect();
                    assert_eq!(Landmarks::seeds(shape, |i| open[i], n), want, "{rows}x{cols} {density} {n}");
                }
            }
        }
    }

    /// The seed is the passable cell nearest the centre; landmark `k` of
    /// `K` the component cell nearest the point `k/K` around the border.
    #[test]
    fn border_selection() {
        let shape = GridShape::new(1, 5);
        assert_eq!(Landmarks::seeds(shape, |i| i != 2, 2), vec![(0, 1), (0, 3)]);
        assert_eq!(Landmarks::seeds(shape, |_| true, 9).len(), 5);
        assert!(Landmarks::seeds(shape, |_| false, 3).is_empty());
        // A 5×9 map: the border is 2·(4 + 8) = 24 cells around; 8 landmarks
        // are 3 apart: the corners, the edge midpoints.
        let shape = GridShape::new(5, 9);
        let points: Vec<(f64, f64)> = (0..8).map(|k| Landmarks::border_point(shape, k, 8)).collect();
        let want =
            [(0.0, 0.0), (0.0, 3.0), (0.0, 6.0), (1.0, 8.0), (4.0, 8.0), (4.0, 5.0), (4.0, 2.0), (3.0, 0.0)];
        assert_eq!(points, want);
        let mut marks = Landmarks::new(shape, 8).unwrap();
        assert_eq!(marks.next_cell(), None, "no component yet");
        // The top-left corner and the rest of the top row's left half are
        // outside the component: the first landmark is the nearest inside.
        let reach: Vec<bool> = (0..shape.len()).map(|i| !(i < 3 || i == 9)).collect();
        marks.start_component(reach);
        assert_eq!(marks.next_cell(), Some((1, 1)), "√2 from the corner; (2, 0) is 2 away, (0, 3) 3");
        let row = vec![0.0; shape.len()];
        marks.push((1, 1), &row, &row);
        assert_eq!(marks.next_cell(), Some((0, 3)));
        marks.push((0, 3), &row, &row);
        assert_eq!(marks.next_cell(), Some((0, 6)));
        // A landmark is not chosen twice: on a 1×2 map the third point,
        // (0, 0.67), is nearest (0, 1), then (0, 0), both taken.
        let shape = GridShape::new(1, 2);
        let mut two = Landmarks::new(shape, 3).unwrap();
        two.start_component(vec![true, true]);
        for want in [(0, 0), (0, 1)] {
            assert_eq!(two.next_cell(), Some(want));
            two.push(want, &[0.0, 1.0], &[0.0, 1.0]);
        }
        assert_eq!(two.next_cell(), None);
    }
}
