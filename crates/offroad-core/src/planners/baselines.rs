//! The paper's baseline planners, `astar-2d` and `astar-3d` (Fig. 5, Table 2):
//! A* with `f = g + Euclid(n, goal)` over the 8 neighbours on the generic
//! [`crate::search::best_first`]. Each step of length `d` costs at least `d`,
//! so the Euclidean heuristic is consistent and the first time the goal is
//! selected its `g` is the minimum of the planner's own cost.

use super::moves::{cell_of, compile, is_interior, Move, EIGHT};
use super::types::{PlanOptions, Searched};
use crate::cost::{charged_step_cost, driven_move_cost, sec};
use crate::error::Result;
use crate::grid::Cell;
use crate::heading::Heading;
use crate::search::{best_first, SearchConfig};
use crate::terrain::TerrainView;

/// A* over `moves` with step cost `step(a, b, d_m)` (at least `d_m`) and
/// heuristic `Euclid(n, goal)` in metres; closed nodes are not re-opened.
/// With `heading`, a move that breaks a heading limit is not made.
pub(super) fn grid_astar<F>(
    view: &TerrainView<'_>,
    (heading, moves): (Option<&Heading<'_>>, &[Move]),
    start: Cell,
    goal: Cell,
    mut step: F,
    opts: &PlanOptions,
) -> Result<Searched>
where
    F: FnMut(usize, usize, f64) -> f64,
{
    let shape = view.shape;
    let cell = view.cell;
    let blocked = view.impassable;
    let goal_i = shape.idx(goal);
    let limited = heading.filter(|h| h.limits.limits_on());
    let allowed =
        |i: usize, mv: &Move| limited.is_none_or(|h| driven_move_cost(view, Some(h), i, &mv.links).is_some());
    let out = best_first(
        shape.len(),
        shape.idx(start),
        |i, buf| {
            let (r, c) = cell_of(i, shape.cols);
            if is_interior(shape, r, c, 2) {
                for mv in moves {
                    if let Some(j) = mv.apply_inside(i, blocked) {
                        if allowed(i, mv) {
                            buf.push((j, step(i, j, mv.dist_m)));
                        }
                    }
                }
            } else {
                for mv in moves {
                    if let Some(j) = mv.apply(shape, r, c, blocked) {
                        if allowed(i, mv) {
                            buf.push((j, step(i, j, mv.dist_m)));
                        }
                    }
                }
            }
        },
        |m, g, _parent| g + cell.dist_m(cell_of(m, shape.cols), goal),
        |i| i == goal_i,
        // Consistent heuristic: popped priorities never decrease.
        SearchConfig { reopen: false, monotone: true },
        &opts.limits(),
    )?;
    Ok(Searched::from_unidirectional(&out, shape, opts.record_closed))
}

/// `astar-2d`: 8-connected, cost = metres, obstacles only (Fig. 5).
pub(super) fn astar_2d(
    view: &TerrainView<'_>,
    heading: Option<&Heading<'_>>,
    start: Cell,
    goal: Cell,
    opts: &PlanOptions,
) -> Result<Searched> {
    let moves = compile(&EIGHT, view.shape, view.cell);
    grid_astar(view, (heading, &moves), start, goal, |_, _, d| d, opts)
}

/// `astar-3d`: 8-connected, cost = `d·sec θ[b] + k0[b]·max(0, Δh)` (Table
/// 2's 3D-A*: the D4 move without the surface cost). `sec θ ≥ 1` and the
/// climb term is non-negative, so Euclid is consistent.
pub(super) fn astar_3d(
    view: &TerrainView<'_>,
    heading: Option<&Heading<'_>>,
    start: Cell,
    goal: Cell,
    opts: &PlanOptions,
) -> Result<Searched> {
    let moves = compile(&EIGHT, view.shape, view.cell);
    // D4 with a surface cost of 1: a metre costs sec θ.
    let step = |a: usize, b: usize, d: f64| {
        charged_step_cost(sec(view.theta[b]), d, view.slope_penalty[b], view.elevation[b] - view.elevation[a])
    };
    grid_astar(view, (heading, &moves), start, goal, step, opts)
}
