//! Grid moves: the 8 neighbours, the long moves of the 5×5 ring (D10), the
//! cells each move's segment crosses (supercover) and the D10 extra moves
//! toward a target.
//!
//! A move `(dr, dc)` goes from the centre of cell `(0, 0)` to the centre of
//! `(dr, dc)`. It is allowed when its end cell and every cell its segment
//! crosses are inside and passable; a segment through a cell corner crosses
//! all cells touching that corner, so a diagonal `(1, 1)` needs both
//! orthogonal cells (no corner cutting, D4) and `(2, 2)` needs five cells.

use crate::cost::{Links, MoveCells};
use crate::grid::{CellSize, GridShape};

/// The 8 neighbours, clockwise from north (row − 1).
pub const EIGHT: [(isize, isize); 8] = [(-1, 0), (-1, 1), (0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1)];

/// The 16 cells of the 5×5 ring: every long move D10 can use.
pub const RING16: [(isize, isize); 16] = [
    (-2, 0),
    (-2, 1),
    (-2, 2),
    (-1, 2),
    (0, 2),
    (1, 2),
    (2, 2),
    (2, 1),
    (2, 0),
    (2, -1),
    (2, -2),
    (1, -2),
    (0, -2),
    (-1, -2),
    (-2, -2),
    (-2, -1),
];

/// The cells (other than the two end cells) whose closed square the segment
/// between the centres of `(0, 0)` and `(dr, dc)` touches: a supercover in
/// which a segment through a corner takes every cell at that corner. Exact
/// integer arithmetic; ordered by row, then column.
pub fn crossed_cells(dr: isize, dc: isize) -> Vec<(isize, isize)> {
    let mut out = Vec::new();
    for r in dr.min(0)..=dr.max(0) {
        for c in dc.min(0)..=dc.max(0) {
            if (r, c) == (0, 0) || (r, c) == (dr, dc) {
                continue;
            }
            // In doubled coordinates the segment runs (0,0) → (2dr, 2dc) and the
            // cell is the square [2r−1, 2r+1] × [2c−1, 2c+1]. The bounding boxes
            // overlap (the cell lies in the move's box); the segment touches the
            // square iff its corners are not all strictly on one side of the line.
            let side = |pr: isize, pc: isize| dr * pc - dc * pr;
            let corners = [
                side(2 * r - 1, 2 * c - 1),
                side(2 * r - 1, 2 * c + 1),
                side(2 * r + 1, 2 * c - 1),
                side(2 * r + 1, 2 * c + 1),
            ];
            let lo = corners.iter().min().copied().unwrap_or(0);
            let hi = corners.iter().max().copied().unwrap_or(0);
            if lo <= 0 && hi >= 0 {
                out.push((r, c));
            }
        }
    }
    out
}

/// The D10 extra moves toward a target at `(tr, tc)` cells from the node: for
/// an axis-parallel vector the 3 cells two steps along it (11-neighbourhood),
/// otherwise the 5 ring cells of its quadrant (13-neighbourhood); none when
/// the target is the node itself.
pub fn vn_extra(tr: isize, tc: isize) -> &'static [(isize, isize)] {
    const N: [(isize, isize); 3] = [(-2, -1), (-2, 0), (-2, 1)];
    const S: [(isize, isize); 3] = [(2, -1), (2, 0), (2, 1)];
    const E: [(isize, isize); 3] = [(-1, 2), (0, 2), (1, 2)];
    const W: [(isize, isize); 3] = [(-1, -2), (0, -2), (1, -2)];
    // Quadrant (sr, sc): (2sr,0), (2sr,sc), (2sr,2sc), (sr,2sc), (0,2sc).
    const NE: [(isize, isize); 5] = [(-2, 0), (-2, 1), (-2, 2), (-1, 2), (0, 2)];
    const SE: [(isize, isize); 5] = [(2, 0), (2, 1), (2, 2), (1, 2), (0, 2)];
    const SW: [(isize, isize); 5] = [(2, 0), (2, -1), (2, -2), (1, -2), (0, -2)];
    const NW: [(isize, isize); 5] = [(-2, 0), (-2, -1), (-2, -2), (-1, -2), (0, -2)];
    match (tr.signum(), tc.signum()) {
        (-1, 0) => &N,
        (1, 0) => &S,
        (0, 1) => &E,
        (0, -1) => &W,
        (-1, 1) => &NE,
        (1, 1) => &SE,
        (1, -1) => &SW,
        (-1, -1) => &NW,
        _ => &[],
    }
}

/// A move compiled for one raster: offsets in row-major index space.
#[derive(Debug, Clone, PartialEq)]
pub struct Move {
    /// Row step.
    pub dr: isize,
    /// Column step.
    pub dc: isize,
    /// Metric length, metres.
    pub dist_m: f64,
    /// Index offset of the end cell.
    pub offset: isize,
    /// Index offsets of the crossed cells ([`crossed_cells`]).
    pub crossed: Vec<isize>,
    /// The D4 links of the move from its start ([`crate::cost::move_cost`]).
    pub links: Links,
    /// The D4 links of the reverse move, from the end cell back to the start
    /// (what a backward search charges: the vehicle drives end → start).
    pub back_links: Links,
}

impl Move {
    /// Compiles `(dr, dc)` for a raster of `shape` and cell size `cell`.
    pub fn new(dr: isize, dc: isize, shape: GridShape, cell: CellSize) -> Self {
        let cols = shape.cols as isize;
        Self {
            dr,
            dc,
            dist_m: cell.step_m(dr, dc),
            offset: dr * cols + dc,
            crossed: crossed_cells(dr, dc).into_iter().map(|(r, c)| r * cols + c).collect(),
            links: Links::new(&MoveCells::new(dr, dc, cell), shape.cols),
            back_links: Links::new(&MoveCells::new(-dr, -dc, cell), shape.cols),
        }
    }

    /// The end cell of this move from `(r, c)` when the move is allowed:
    /// inside the map, end and crossed cells passable (`blocked` is false).
    /// Crossed cells lie in the move's bounding box, so only the end is
    /// bounds-checked.
    #[inline]
    pub fn apply(&self, shape: GridShape, r: usize, c: usize, blocked: &[bool]) -> Option<usize> {
        if !shape.contains(r as isize + self.dr, c as isize + self.dc) {
            return None;
        }
        let i = (r * shape.cols + c) as isize;
        let j = (i + self.offset) as usize;
        if blocked[j] || self.crossed.iter().any(|&o| blocked[(i + o) as usize]) {
            return None;
        }
        Some(j)
    }
}

impl Move {
    /// As [`Move::apply`] from the cell at index `i`, for a caller that knows
    /// the end cell is inside the map (e.g. `i` is at least 2 cells from
    /// every edge): no bounds arithmetic on the hot path.
    #[inline]
    pub fn apply_inside(&self, i: usize, blocked: &[bool]) -> Option<usize> {
        let j = (i as isize + self.offset) as usize;
        if blocked[j] || self.crossed.iter().any(|&o| blocked[(i as isize + o) as usize]) {
            return None;
        }
        Some(j)
    }
}

/// `(row, col)` of a row-major index with a 32-bit division (indices of a
/// search fit `u32`), much cheaper than a 64-bit one on the hot path.
#[inline]
pub fn cell_of(i: usize, cols: usize) -> (usize, usize) {
    let (i, cols) = (i as u32, cols as u32);
    ((i / cols) as usize, (i % cols) as usize)
}

/// True when `(r, c)` is at least `margin` cells from every edge.
#[inline]
pub fn is_interior(shape: GridShape, r: usize, c: usize, margin: usize) -> bool {
    r >= margin && c >= margin && r + margin < shape.rows && c + margin < shape.cols
}

/// Compiles a list of moves for a raster.
pub fn compile(moves: &[(isize, isize)], shape: GridShape, cell: CellSize) -> Vec<Move> {
    moves.iter().map(|&(dr, dc)| Move::new(dr, dc, shape, cell)).collect()
}

/// True when the move `(dr, dc)` between the cells `a` and `b` of a path is
/// allowed: end cell and crossed cells inside and not `blocked`.
pub fn move_allowed(shape: GridShape, blocked: &[bool], a: (usize, usize), b: (usize, usize)) -> bool {
    let (dr, dc) = (b.0 as isize - a.0 as isize, b.1 as isize - a.1 as isize);
    let inside = |r: isize, c: isize| shape.contains(r, c);
    if !inside(b.0 as isize, b.1 as isize) || blocked[shape.idx(b)] {
        return false;
    }
    crossed_cells(dr, dc).into_iter().all(|(r, c)| {
        let (rr, cc) = (a.0 as isize + r, a.1 as isize + c);
        inside(rr, cc) && !blocked[shape.idx((rr as usize, cc as usize))]
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn neighbours_and_diagonals() {
        for (dr, dc) in [(-1, 0), (0, 1), (1, 0), (0, -1)] {
            assert!(crossed_cells(dr, dc).is_empty());
        }
        assert_eq!(crossed_cells(1, 1), vec![(0, 1), (1, 0)]);
        assert_eq!(crossed_cells(-1, 1), vec![(-1, 0), (0, 1)]);
    }

    #[test]
    fn long_moves_of_the_ring() {
        assert_eq!(crossed_cells(2, 0), vec![(1, 0)]);
        assert_eq!(crossed_cells(0, -2), vec![(0, -1)]);
        // (2, 1) crosses the row boundaries at c = 0.25 and 0.75 and the column
        // boundary at r = 1.
        assert_eq!(crossed_cells(2, 1), vec![(1, 0), (1, 1)]);
        assert_eq!(crossed_cells(-1, 2), vec![(-1, 1), (0, 1)]);
        // (2, 2) passes through two corners: all cells touching them.
        assert_eq!(crossed_cells(2, 2), vec![(0, 1), (1, 0), (1, 1), (1, 2), (2, 1)]);
        assert_eq!(crossed_cells(-2, -2), vec![(-2, -1), (-1, -2), (-1, -1), (-1, 0), (0, -1)]);
    }

    /// The supercover is symmetric: a move and its reverse cross the same cells.
    #[test]
    fn crossed_cells_are_symmetric() {
        for (dr, dc) in EIGHT.iter().chain(RING16.iter()).copied() {
            let fwd = crossed_cells(dr, dc);
            let mut back: Vec<_> =
                crossed_cells(-dr, -dc).into_iter().map(|(r, c)| (r + dr, c + dc)).collect();
            back.sort_unstable();
            assert_eq!(fwd, back, "move ({dr}, {dc})");
        }
    }

    #[test]
    fn extras_for_every_direction() {
        assert!(vn_extra(0, 0).is_empty());
        assert_eq!(vn_extra(-7, 0), &[(-2, -1), (-2, 0), (-2, 1)]);
        assert_eq!(vn_extra(3, 0), &[(2, -1), (2, 0), (2, 1)]);
        assert_eq!(vn_extra(0, 9), &[(-1, 2), (0, 2), (1, 2)]);
        assert_eq!(vn_extra(0, -1), &[(-1, -2), (0, -2), (1, -2)]);
        assert_eq!(vn_extra(-1, 5), &[(-2, 0), (-2, 1), (-2, 2), (-1, 2), (0, 2)]);
        assert_eq!(vn_extra(4, 4), &[(2, 0), (2, 1), (2, 2), (1, 2), (0, 2)]);
        assert_eq!(vn_extra(2, -9), &[(2, 0), (2, -1), (2, -2), (1, -2), (0, -2)]);
        assert_eq!(vn_extra(-3, -3), &[(-2, 0), (-2, -1), (-2, -2), (-1, -2), (0, -2)]);
        // Every extra is a ring cell.
        for (tr, tc) in [(-1, 0), (1, 0), (0, 1), (0, -1), (-1, 1), (1, 1), (1, -1), (-1, -1)] {
            assert!(vn_extra(tr, tc).iter().all(|m| RING16.contains(m)));
        }
    }

    #[test]
    fn crossed_cells_of_the_extras_in_all_8_directions() {
        type Cells = Vec<(isize, isize)>;
        let expect: [((isize, isize), Vec<Cells>); 8] = [
            ((-1, 0), vec![vec![(-1, -1), (-1, 0)], vec![(-1, 0)], vec![(-1, 0), (-1, 1)]]),
            ((1, 0), vec![vec![(1, -1), (1, 0)], vec![(1, 0)], vec![(1, 0), (1, 1)]]),
            ((0, 1), vec![vec![(-1, 1), (0, 1)], vec![(0, 1)], vec![(0, 1), (1, 1)]]),
            ((0, -1), vec![vec![(-1, -1), (0, -1)], vec![(0, -1)], vec![(0, -1), (1, -1)]]),
            (
                (-1, 1),
                vec![
                    vec![(-1, 0)],
                    vec![(-1, 0), (-1, 1)],
                    vec![(-2, 1), (-1, 0), (-1, 1), (-1, 2), (0, 1)],
                    vec![(-1, 1), (0, 1)],
                    vec![(0, 1)],
                ],
            ),
            (
                (1, 1),
                vec![
                    vec![(1, 0)],
                    vec![(1, 0), (1, 1)],
                    vec![(0, 1), (1, 0), (1, 1), (1, 2), (2, 1)],
                    vec![(0, 1), (1, 1)],
                    vec![(0, 1)],
                ],
            ),
            (
                (1, -1),
                vec![
                    vec![(1, 0)],
                    vec![(1, -1), (1, 0)],
                    vec![(0, -1), (1, -2), (1, -1), (1, 0), (2, -1)],
                    vec![(0, -1), (1, -1)],
                    vec![(0, -1)],
                ],
            ),
            (
                (-1, -1),
                vec![
                    vec![(-1, 0)],
                    vec![(-1, -1), (-1, 0)],
                    vec![(-2, -1), (-1, -2), (-1, -1), (-1, 0), (0, -1)],
                    vec![(-1, -1), (0, -1)],
                    vec![(0, -1)],
                ],
            ),
        ];
        for ((tr, tc), cells) in expect {
            let got: Vec<_> = vn_extra(tr, tc).iter().map(|&(dr, dc)| crossed_cells(dr, dc)).collect();
            assert_eq!(got, cells, "target direction ({tr}, {tc})");
        }
    }

    #[test]
    fn compiled_move_respects_bounds_and_blocks() {
        let shape = GridShape::new(3, 3);
        let cell = CellSize::square(1.0).unwrap();
        let mut blocked = vec![false; 9];
        let diag = Move::new(1, 1, shape, cell);
        assert_eq!(diag.apply(shape, 0, 0, &blocked), Some(4));
        assert_eq!(diag.apply(shape, 2, 2, &blocked), None);
        blocked[1] = true; // (0, 1): an orthogonal of the diagonal
        assert_eq!(diag.apply(shape, 0, 0, &blocked), None);
        assert!(!move_allowed(shape, &blocked, (0, 0), (1, 1)));
        assert!(move_allowed(shape, &blocked, (0, 0), (1, 0)));
        let long = Move::new(2, 2, shape, cell);
        blocked[1] = false;
        assert_eq!(long.apply(shape, 0, 0, &blocked), Some(8));
        blocked[5] = true; // (1, 2) touches the corner (1.5, 1.5)
        assert_eq!(long.apply(shape, 0, 0, &blocked), None);
        assert!((long.dist_m - 8f64.sqrt()).abs() < 1e-15);
    }
}
