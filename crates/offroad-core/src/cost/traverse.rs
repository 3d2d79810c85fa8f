//! The exact traversal of a straight segment through the grid (D4): the
//! cells it crosses, in order, each with the length of the segment inside it.
//! Nothing is sampled: the parameters at which the segment meets the grid
//! lines are sorted and merged, and each piece between two of them lies in
//! one cell (the one under its midpoint).
//!
//! Two rules decide the degenerate cases, and are the ones of D4:
//! - a segment that runs exactly along a grid line (for a positive length)
//!   lies between two cells: each of its pieces is a [`Piece::Two`], charged
//!   half and half to the cells on either side (west or north first), or a
//!   [`Piece::One`] of the whole length when the other side is off the map;
//! - touching a cell at a single point (a corner) has zero length and does not
//!   make a crossed cell.
//!
//! Coordinates are "cell units" `(u, v)` (`u = x/dx`, `v = −y/dy`, in which
//! cell `(r, c)` is the closed square `[c, c+1] × [r, r+1]`, as in
//! [`crate::geom`]); lengths are in metres.

use crate::grid::{Cell, CellSize};

/// Tolerance on segment parameters (merging grid-line crossings) and on
/// "lies on a grid line" (relative to the coordinates' size).
pub(crate) const TOL: f64 = 1e-12;

/// A grid line: vertical `u = k` (`vertical`) or horizontal `v = k`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Line {
    /// True for a vertical line (a column boundary).
    pub vertical: bool,
    /// Its integer coordinate.
    pub k: isize,
}

/// One piece of a segment between two consecutive grid-line crossings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Piece {
    /// Inside one cell (signed row, col), `len_m` metres.
    One(isize, isize, f64),
    /// Along the grid line `line` between two cells (west or north first),
    /// `len_m` metres, half charged to each.
    Two((isize, isize), (isize, isize), f64, Line),
}

/// `k` when `x` lies within `TOL·scale` of the integer `k`.
fn near_int(x: f64, scale: f64) -> Option<isize> {
    let k = x.round();
    ((x - k).abs() <= TOL * scale).then_some(k as isize)
}

/// Pushes the parameters in `(TOL, 1 − TOL)` at which `a0 + t·(a1 − a0)` is
/// an integer; when the coordinate is constant, pushes nothing and returns
/// the grid line it lies on, if any (`Err` = constant but on no line).
fn axis_crossings(a0: f64, a1: f64, ts: &mut Vec<f64>) -> Result<(), Option<isize>> {
    let scale = 1f64.max(a0.abs()).max(a1.abs());
    if (a1 - a0).abs() <= TOL * scale {
        return Err(near_int(0.5 * (a0 + a1), scale));
    }
    let (lo, hi) = (a0.min(a1), a0.max(a1));
    let mut k = lo.ceil();
    while k <= hi {
        let t = (k - a0) / (a1 - a0);
        if t > TOL && t < 1.0 - TOL {
            ts.push(t);
        }
        k += 1.0;
    }
    Ok(())
}

/// Calls `f` for every piece of the segment `a → b` (cell units) of `len_m`
/// metres, in order from `a`; `inside(r, c)` says which cells are on the map.
/// Returns false (after the pieces before it) at the first piece with no
/// cell on the map; a zero-length segment has no piece.
pub(crate) fn pieces(
    a: (f64, f64),
    b: (f64, f64),
    len_m: f64,
    inside: impl Fn(isize, isize) -> bool,
    mut f: impl FnMut(Piece),
) -> bool {
    if len_m == 0.0 {
        return true;
    }
    if !len_m.is_finite() {
        return false;
    }
    let (du, dv) = (b.0 - a.0, b.1 - a.1);
    let mut ts = Vec::new();
    let col_line = axis_crossings(a.0, b.0, &mut ts).err();
    let row_line = axis_crossings(a.1, b.1, &mut ts).err();
    if col_line.is_some() && row_line.is_some() {
        // Shorter than TOL in both directions: no measurable length.
        return true;
    }
    ts.sort_unstable_by(f64::total_cmp);
    let mut prev = 0.0;
    let knots = ts.iter().copied().filter(|&t| {
        let keep = t - prev > TOL;
        if keep {
            prev = t;
        }
        keep
    });
    let mut ta = 0.0;
    for tb in knots.chain(std::iter::once(1.0)) {
        let tm = 0.5 * (ta + tb);
        let len = (tb - ta) * len_m;
        let c = (a.0 + tm * du).floor() as isize;
        let r = (a.1 + tm * dv).floor() as isize;
        let piece = match (col_line, row_line) {
            (Some(Some(k)), _) => two(&inside, (r, k - 1), (r, k), len, Line { vertical: true, k }),
            (_, Some(Some(k))) => two(&inside, (k - 1, c), (k, c), len, Line { vertical: false, k }),
            _ => inside(r, c).then_some(Piece::One(r, c, len)),
        };
        let Some(piece) = piece else { return false };
        f(piece);
        ta = tb;
    }
    true
}

/// The piece of `len` metres along `line` between the cells `w` and `e`: both
/// halves when both are on the map, all of it to the one that is, else none.
fn two(
    inside: &impl Fn(isize, isize) -> bool,
    w: (isize, isize),
    e: (isize, isize),
    len: f64,
    line: Line,
) -> Option<Piece> {
    match (inside(w.0, w.1), inside(e.0, e.1)) {
        (true, true) => Some(Piece::Two(w, e, len, line)),
        (true, false) => Some(Piece::One(w.0, w.1, len)),
        (false, true) => Some(Piece::One(e.0, e.1, len)),
        (false, false) => None,
    }
}

/// The traversal of the grid move `(dr, dc)` from the centre of `(0, 0)` to
/// the centre of `(dr, dc)` (D4): the cells `c_0 = (0, 0), …, c_m = (dr, dc)`
/// the segment crosses with a positive length, and the metres of the
/// segment inside each. A move between centres never runs along a grid line.
#[derive(Debug, Clone, PartialEq)]
pub struct MoveCells {
    /// `(dr, dc)` of `c_0 … c_m` relative to the start cell.
    pub cells: Vec<(isize, isize)>,
    /// `L_0 … L_m`, metres (they sum to the move's length).
    pub lengths_m: Vec<f64>,
    /// The move's length, metres.
    pub dist_m: f64,
    /// Its unit heading in the local frame (x east, y north; row +1 is south).
    pub heading: (f64, f64),
}

impl MoveCells {
    /// The traversal of the move `(dr, dc)` on cells of `cell` metres (the
    /// cells crossed do not depend on the cell size, only their lengths do).
    pub fn new(dr: isize, dc: isize, cell: CellSize) -> Self {
        let dist_m = cell.step_m(dr, dc);
        let (mut cells, mut lengths_m) = (Vec::new(), Vec::new());
        let a = (0.5, 0.5);
        let b = (dc as f64 + 0.5, dr as f64 + 0.5);
        let all = pieces(
            a,
            b,
            dist_m,
            |_, _| true,
            |p| {
                if let Piece::One(r, c, len) = p {
                    cells.push((r, c));
                    lengths_m.push(len);
                }
            },
        );
        debug_assert!(all && cells.len() == lengths_m.len());
        if cells.is_empty() {
            cells.push((0, 0));
            lengths_m.push(0.0);
        }
        let heading = crate::heading::move_heading(dr, dc, cell.dx, cell.dy);
        Self { cells, lengths_m, dist_m, heading }
    }

    /// The links `c_1 … c_m` with the metres charged on each: its own
    /// length, and on the end cell `c_m` also the start cell's share
    /// (`L_0 + L_m`; exactly the move's length for a one-cell move, so the
    /// float expression of the paper's D4 is kept to the bit).
    pub fn charged(&self) -> Vec<((isize, isize), f64)> {
        let m = self.cells.len() - 1;
        (1..=m)
            .map(|i| {
                let len = match (i == m, m) {
                    (true, 1) => self.dist_m,
                    (true, _) => self.lengths_m[0] + self.lengths_m[m],
                    (false, _) => self.lengths_m[i],
                };
                (self.cells[i], len)
            })
            .collect()
    }
}

/// The cell of the point `(u, v)` (cell units) for the start of a path's
/// climb: the one containing it, and for a point on a grid line (within
/// [`TOL`]) the one of smallest row, then smallest column, on the map.
pub(crate) fn first_cell(u: f64, v: f64, inside: impl Fn(isize, isize) -> bool) -> Option<Cell> {
    let pick = |x: f64| -> [isize; 2] {
        near_int(x, 1f64.max(x.abs())).map_or([x.floor() as isize; 2], |k| [k - 1, k])
    };
    if !(u.is_finite() && v.is_finite()) {
        return None;
    }
    let (rows, cols) = (pick(v), pick(u));
    rows.iter()
        .flat_map(|&r| cols.iter().map(move |&c| (r, c)))
        .find(|&(r, c)| inside(r, c))
        .map(|(r, c)| (r as usize, c as usize))
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact values on hand-checkable inputs
mod tests {
    use super::*;

    fn collect(a: (f64, f64), b: (f64, f64), len: f64, rows: isize, cols: isize) -> Option<Vec<Piece>> {
        let mut out = Vec::new();
        let ok = pieces(a, b, len, |r, c| r >= 0 && c >= 0 && r < rows && c < cols, |p| out.push(p));
        ok.then_some(out)
    }

    #[test]
    fn unit_and_straight_moves() {
        let cs = CellSize::new(2.0, 1.0).unwrap();
        let east = MoveCells::new(0, 1, cs);
        assert_eq!(east.cells, vec![(0, 0), (0, 1)]);
        assert_eq!(east.lengths_m, vec![1.0, 1.0]);
        assert_eq!(east.charged(), vec![((0, 1), 2.0)]);
        let two = MoveCells::new(2, 0, cs);
        assert_eq!(two.cells, vec![(0, 0), (1, 0), (2, 0)]);
        assert_eq!(two.lengths_m, vec![0.5, 1.0, 0.5]);
        assert_eq!(two.charged(), vec![((1, 0), 1.0), ((2, 0), 1.0)]);
        // The diagonal touches both orthogonal cells at one corner only.
        let diag = MoveCells::new(-1, 1, cs);
        assert_eq!(diag.cells, vec![(0, 0), (-1, 1)]);
        assert_eq!(diag.charged(), vec![((-1, 1), 5f64.sqrt())]);
    }

    /// The knight move (2, 1) on unit cells crosses v = 1 at u = 0.75, u = 1
    /// at v = 1.5 and v = 2 at u = 1.25: lengths d/4, d/4, d/4, d/4.
    #[test]
    fn knight_and_double_diagonal_by_hand() {
        let cs = CellSize::square(1.0).unwrap();
        let k = MoveCells::new(2, 1, cs);
        assert_eq!(k.cells, vec![(0, 0), (1, 0), (1, 1), (2, 1)]);
        let q = 5f64.sqrt() / 4.0;
        for l in &k.lengths_m {
            assert!((l - q).abs() < 1e-15);
        }
        // (2, 2) passes through two corners: cells (0,0), (1,1), (2,2) only.
        let dd = MoveCells::new(2, 2, cs);
        assert_eq!(dd.cells, vec![(0, 0), (1, 1), (2, 2)]);
        let s = 8f64.sqrt();
        assert!((dd.lengths_m[1] - s / 2.0).abs() < 1e-15);
        assert!((dd.charged()[1].1 - s / 2.0).abs() < 1e-15);
    }

    /// A segment along the vertical line u = 1 splits every piece between
    /// the cells west and east of it; at the map's edge all goes to the one
    /// cell on the map.
    #[test]
    fn boundary_runs_split_half_and_half() {
        let got = collect((1.0, 0.5), (1.0, 2.0), 1.5, 3, 3).unwrap();
        let line = Line { vertical: true, k: 1 };
        assert_eq!(got, vec![Piece::Two((0, 0), (0, 1), 0.5, line), Piece::Two((1, 0), (1, 1), 1.0, line)]);
        let edge = collect((0.0, 0.5), (0.0, 1.5), 1.0, 3, 3).unwrap();
        assert_eq!(edge, vec![Piece::One(0, 0, 0.5), Piece::One(1, 0, 0.5)]);
        let row = collect((0.5, 2.0), (1.5, 2.0), 1.0, 3, 3).unwrap();
        let line = Line { vertical: false, k: 2 };
        assert_eq!(row, vec![Piece::Two((1, 0), (2, 0), 0.5, line), Piece::Two((1, 1), (2, 1), 0.5, line)]);
        // Off the map: the pieces before it, then false.
        assert!(collect((2.5, 0.5), (3.5, 0.5), 1.0, 3, 3).is_none());
        assert_eq!(collect((0.5, 0.5), (0.5, 0.5), 0.0, 3, 3), Some(vec![]));
    }

    #[test]
    fn the_first_cell_of_a_point_on_a_line_is_the_north_west_one() {
        let inside = |r: isize, c: isize| r >= 0 && c >= 0 && r < 3 && c < 3;
        assert_eq!(first_cell(1.5, 0.5, inside), Some((0, 1)));
        assert_eq!(first_cell(1.0, 1.0, inside), Some((0, 0)));
        assert_eq!(first_cell(0.0, 2.5, inside), Some((2, 0)));
        assert_eq!(first_cell(3.5, 0.5, inside), None);
        assert_eq!(first_cell(f64::NAN, 0.5, inside), None);
    }
}
