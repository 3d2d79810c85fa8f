//! Planners (DESIGN D4, D7–D10): exactness of `optimal` against a plain
//! Dijkstra, path validity of every planner, the D9/D10 mechanisms, golden
//! numbers on a hand-made map, errors and limits.

use offroad_core::cost::{climb_cost, MoveCells};
use offroad_core::planners::moves::{compile, crossed_cells, move_allowed, EIGHT};
use offroad_core::planners::{
    plan, plan_on_costmap, MoveMetric, OptimalNeighbourhood, PlanOptions, PlanResult, PlannerKind,
};
use offroad_core::search::{best_first, Limits, SearchConfig};
use offroad_core::{Cell, CellSize, GridShape, OffroadError, TerrainView};
use proptest::prelude::*;

/// Owned layers of a hand-made or random test map.
#[derive(Debug, Clone)]
struct Map {
    shape: GridShape,
    cell: CellSize,
    elev: Vec<f64>,
    theta: Vec<f64>,
    imp: Vec<bool>,
    surf: Vec<f64>,
    k0: Vec<f64>,
    pot: Vec<f64>,
}

impl Map {
    fn flat(rows: usize, cols: usize) -> Self {
        let n = rows * cols;
        Self {
            shape: GridShape::new(rows, cols),
            cell: CellSize::square(1.0).unwrap(),
            elev: vec![0.0; n],
            theta: vec![0.0; n],
            imp: vec![false; n],
            surf: vec![1.0; n],
            k0: vec![0.0; n],
            pot: vec![0.0; n],
        }
    }

    /// A random map from a seed (xorshift), with about `blocked` impassable.
    fn random(rows: usize, cols: usize, seed: u64, blocked: f64, dx: f64, dy: f64) -> Self {
        let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
        let mut next = move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut m = Self::flat(rows, cols);
        m.cell = CellSize::new(dx, dy).unwrap();
        for i in 0..rows * cols {
            m.elev[i] = 3.0 * next();
            m.theta[i] = 0.5 * next();
            m.imp[i] = next() < blocked;
            m.surf[i] = 0.5 + 4.0 * next();
            m.k0[i] = 20.0 * next();
            m.pot[i] = 2.0 * next();
        }
        m
    }

    fn view(&self) -> TerrainView<'_> {
        TerrainView {
            shape: self.shape,
            cell: self.cell,
            elevation: &self.elev,
            theta: &self.theta,
            impassable: &self.imp,
            surface_cost: &self.surf,
            slope_penalty: &self.k0,
            potential: &self.pot,
        }
    }

    fn i(&self, c: Cell) -> usize {
        self.shape.idx(c)
    }

    /// The cells the centre-to-centre segment `a → b` crosses with a
    /// positive length, each with that length, in driving order: the segment
    /// clipped to every cell of its bounding box (Liang–Barsky), written
    /// independently of the crate's traversal.
    fn crossed(&self, a: Cell, b: Cell) -> Vec<(Cell, f64)> {
        let (dx, dy) = (self.cell.dx, self.cell.dy);
        let centre = |c: Cell| ((c.1 as f64 + 0.5) * dx, (c.0 as f64 + 0.5) * dy);
        let (p, q) = (centre(a), centre(b));
        let d = (q.0 - p.0).hypot(q.1 - p.1);
        let mut out = Vec::new();
        for r in a.0.min(b.0)..=a.0.max(b.0) {
            for c in a.1.min(b.1)..=a.1.max(b.1) {
                let (mut t0, mut t1) = (0.0f64, 1.0f64);
                for (p0, dp, lo, hi) in [
                    (p.0, q.0 - p.0, c as f64 * dx, (c + 1) as f64 * dx),
                    (p.1, q.1 - p.1, r as f64 * dy, (r + 1) as f64 * dy),
                ] {
                    if dp == 0.0 {
                        if p0 < lo || p0 > hi {
                            t1 = -1.0;
                        }
                    } else {
                        let (ta, tb) = ((lo - p0) / dp, (hi - p0) / dp);
                        t0 = t0.max(ta.min(tb));
                        t1 = t1.min(ta.max(tb));
                    }
                }
                if (t1 - t0) * d > 1e-12 {
                    out.push((t0, (r, c), (t1 - t0) * d));
                }
            }
        }
        out.sort_by(|x, y| x.0.total_cmp(&y.0));
        out.into_iter().map(|(_, c, l)| (c, l)).collect()
    }

    /// The D4 terrain cost and risk of the grid move `a → b`, from
    /// [`Map::crossed`]: `(L_0 + L_m)·w(b) + Σ L_i·w(c_i) + Σ k0·max(0, ΔH)`
    /// over consecutive crossed cells, and the same lengths on `P`.
    fn d4(&self, a: Cell, b: Cell) -> (f64, f64) {
        let cells = self.crossed(a, b);
        let m = cells.len() - 1;
        assert_eq!((cells[0].0, cells[m].0), (a, b));
        let rate = |c: Cell| self.surf[self.i(c)] / self.theta[self.i(c)].cos();
        let charged = |k: usize| if k == m { cells[0].1 + cells[m].1 } else { cells[k].1 };
        let (mut terrain, mut risk) = (0.0, 0.0);
        for (k, &(c, _)) in cells.iter().enumerate().skip(1) {
            terrain += charged(k) * rate(c);
            risk += charged(k) * self.pot[self.i(c)];
            let prev = cells[k - 1].0;
            terrain += self.k0[self.i(c)] * (self.elev[self.i(c)] - self.elev[self.i(prev)]).max(0.0);
        }
        (terrain, risk)
    }
}

/// One-metre square cells.
fn unit() -> CellSize {
    CellSize::square(1.0).unwrap()
}

/// Either move set of `optimal`.
fn neighbourhood() -> impl Strategy<Value = OptimalNeighbourhood> {
    prop_oneof![Just(OptimalNeighbourhood::Eight), Just(OptimalNeighbourhood::TwentyFour)]
}

fn opts(planner: PlannerKind) -> PlanOptions {
    PlanOptions { planner, ..PlanOptions::default() }
}

const ALL: [PlannerKind; 5] = [
    PlannerKind::Astar2d,
    PlannerKind::Astar3d,
    PlannerKind::TaAstar,
    PlannerKind::TaBvns,
    PlannerKind::Optimal,
];

/// Plain Dijkstra (O(n²) selection) over `moves` with the directed cost
/// `D4 + risk_weight·risk` of every crossed cell ([`Map::d4`]): the
/// reference `optimal` must match.
fn dijkstra_j(m: &Map, start: Cell, goal: Cell, moves: &[(isize, isize)], rw: f64) -> Option<f64> {
    let n = m.shape.len();
    let mut dist = vec![f64::INFINITY; n];
    let mut done = vec![false; n];
    dist[m.i(start)] = 0.0;
    loop {
        let u = (0..n)
            .filter(|&i| !done[i] && dist[i].is_finite())
            .min_by(|&a, &b| dist[a].total_cmp(&dist[b]))?;
        if u == m.i(goal) {
            return Some(dist[u]);
        }
        done[u] = true;
        let a = m.shape.cell(u);
        for &(dr, dc) in moves {
            let (r, c) = (a.0 as isize + dr, a.1 as isize + dc);
            if !m.shape.contains(r, c) {
                continue;
            }
            let b = (r as usize, c as usize);
            if !move_allowed(m.shape, &m.imp, a, b) {
                continue;
            }
            let (terrain, risk) = m.d4(a, b);
            let w = terrain + rw * risk;
            if dist[u] + w < dist[m.i(b)] {
                dist[m.i(b)] = dist[u] + w;
            }
        }
    }
}

/// What a search found: path, accumulated cost, closed cells, pushes.
type Found = Option<(Vec<Cell>, f64, u64, u64)>;

/// The exact planners as they were before the padded engine: the generic
/// [`best_first`] (radix heap, re-opening) over compiled moves, with the same
/// step and priority expressions. Without exact priority ties both searches
/// pop the same cells in the same order, so everything must agree exactly.
fn generic_search(
    m: &Map,
    (start, goal): (Cell, Cell),
    moves: &[(isize, isize)],
    cell: CellSize,
    blocked: &[bool],
    step: impl Fn(usize, usize, f64) -> f64,
    h: impl Fn(Cell) -> f64,
) -> Found {
    let shape = m.shape;
    let compiled = compile(moves, shape, cell);
    let out = best_first(
        shape.len(),
        shape.idx(start),
        |i, buf: &mut Vec<(usize, f64)>| {
            let (r, c) = shape.cell(i);
            for mv in &compiled {
                if let Some(j) = mv.apply(shape, r, c, blocked) {
                    buf.push((j, step(i, j, mv.dist_m)));
                }
            }
        },
        |j, g, _| g + h(shape.cell(j)),
        |i| i == shape.idx(goal),
        SearchConfig { reopen: true, monotone: true },
        &Limits::default(),
    )
    .unwrap();
    let g = out.found?;
    let path = out.frontier.path_to(g).into_iter().map(|i| shape.cell(i)).collect();
    Some((path, out.frontier.g(g), out.frontier.counters.closed, out.frontier.counters.pushes))
}

/// `optimal` on the generic search: per-metre factors `surface·sec θ +
/// rw·P` charged along each move's crossed cells (the crate's
/// [`MoveCells::charged`], in the engine's order: end cell first, then the
/// others, then the climbs), heuristic `(min surface + rw·min P)·Euclid`.
fn generic_optimal(m: &Map, start: Cell, goal: Cell, neigh: OptimalNeighbourhood, rw: f64) -> Found {
    let per_m: Vec<f64> =
        (0..m.shape.len()).map(|i| m.surf[i] * (1.0 / m.theta[i].cos()) + rw * m.pot[i]).collect();
    let passable = || (0..m.shape.len()).filter(|&i| !m.imp[i]);
    let h_per_m = passable().map(|i| m.surf[i]).fold(f64::INFINITY, f64::min)
        + rw * passable().map(|i| m.pot[i]).fold(f64::INFINITY, f64::min);
    let step = |a: usize, b: usize, _d: f64| {
        let ((ar, ac), (br, bc)) = (m.shape.cell(a), m.shape.cell(b));
        let links = MoveCells::new(br as isize - ar as isize, bc as isize - ac as isize, m.cell).charged();
        let at = |(dr, dc): (isize, isize)| m.i(((ar as isize + dr) as usize, (ac as isize + dc) as usize));
        let (&(end, end_len), inner) = links.split_last().unwrap();
        let mut cost = per_m[at(end)] * end_len;
        for &(c, len) in inner {
            cost += per_m[at(c)] * len;
        }
        let mut prev = a;
        for &(c, _) in &links {
            let dh = m.elev[at(c)] - m.elev[prev];
            if dh > 0.0 {
                cost += m.k0[at(c)] * dh;
            }
            prev = at(c);
        }
        cost
    };
    // The engine's heuristic (optimal.rs `Bound`): the move set's norm at
    // the least rate plus the net climb at the least k0, same expressions.
    let metric = MoveMetric::new(&neigh.moves(), m.cell);
    let k0 = passable().map(|i| m.k0[i]).fold(f64::INFINITY, f64::min);
    let h = |c: Cell| {
        let h = h_per_m * metric.dist(c, goal);
        if k0 > 0.0 {
            h + climb_cost(k0, m.elev[m.i(goal)] - m.elev[m.i(c)])
        } else {
            h
        }
    };
    generic_search(m, (start, goal), &neigh.moves(), m.cell, &m.imp, step, h)
}

/// The old `plan_on_costmap` (unit cells): `d·(c_a/2 + c_b/2)`, heuristic
/// `min cost × octile`.
fn generic_costmap(m: &Map, cost: &[f64], start: Cell, goal: Cell, cut: bool) -> Found {
    let blocked: Vec<bool> = cost.iter().map(|c| !c.is_finite()).collect();
    let min = cost.iter().copied().filter(|c| c.is_finite()).fold(f64::INFINITY, f64::min);
    let step = |a: usize, b: usize, d: f64| d * (0.5 * cost[a] + 0.5 * cost[b]);
    let h = |c: Cell| {
        let (dr, dc) = (c.0.abs_diff(goal.0) as f64, c.1.abs_diff(goal.1) as f64);
        let (lo, hi) = if dr < dc { (dr, dc) } else { (dc, dr) };
        min * (hi - lo + 2f64.sqrt() * lo)
    };
    let unit = CellSize::square(1.0).unwrap();
    if cut {
        // Corner cutting: a move needs its end cell only.
        let shape = m.shape;
        let out = best_first(
            shape.len(),
            shape.idx(start),
            |i, buf: &mut Vec<(usize, f64)>| {
                let (r, c) = shape.cell(i);
                for &(dr, dc) in &EIGHT {
                    let (rr, cc) = (r as isize + dr, c as isize + dc);
                    if shape.contains(rr, cc) && !blocked[shape.idx((rr as usize, cc as usize))] {
                        let j = shape.idx((rr as usize, cc as usize));
                        buf.push((j, step(i, j, unit.step_m(dr, dc))));
                    }
                }
            },
            |j, g, _| g + h(shape.cell(j)),
            |i| i == shape.idx(goal),
            SearchConfig { reopen: true, monotone: true },
            &Limits::default(),
        )
        .unwrap();
        let g = out.found?;
        let path = out.frontier.path_to(g).into_iter().map(|i| shape.cell(i)).collect();
        return Some((path, out.frontier.g(g), out.frontier.counters.closed, out.frontier.counters.pushes));
    }
    generic_search(m, (start, goal), &EIGHT, unit, &blocked, step, h)
}

/// The result of a plan as a [`Found`] (`None` for `NoPath`).
fn found(r: Result<PlanResult, OffroadError>) -> Found {
    match r {
        Ok(res) => Some((res.cells, res.search_cost, res.search_nodes, res.pushes)),
        Err(OffroadError::NoPath(..)) => None,
        Err(e) => panic!("{e}"),
    }
}

/// Every path invariant: endpoints, allowed moves, passable and uncut cells,
/// crossed cells of long moves, and the re-summed D4 / risk / J.
fn check_path(m: &Map, res: &PlanResult, start: Cell, goal: Cell, moves: &[(isize, isize)], rw: f64) {
    assert_eq!(res.cells.first(), Some(&start));
    assert_eq!(res.cells.last(), Some(&goal));
    let (mut terrain, mut risk) = (0.0, 0.0);
    for w in res.cells.windows(2) {
        let (a, b) = (w[0], w[1]);
        let step = (b.0 as isize - a.0 as isize, b.1 as isize - a.1 as isize);
        assert!(moves.contains(&step), "move {step:?} not allowed");
        assert!(!m.imp[m.i(a)] && !m.imp[m.i(b)]);
        for (r, c) in crossed_cells(step.0, step.1) {
            let x = ((a.0 as isize + r) as usize, (a.1 as isize + c) as usize);
            assert!(!m.imp[m.i(x)], "move {a:?} -> {b:?} crosses blocked {x:?}");
        }
        let (t, r) = m.d4(a, b);
        terrain += t;
        risk += r;
    }
    let close = |x: f64, y: f64| (x - y).abs() <= 1e-9 * y.abs().max(1.0);
    assert!(close(res.terrain_cost, terrain), "{} vs {terrain}", res.terrain_cost);
    assert!(close(res.risk, risk));
    assert!(close(res.cost_j, terrain + rw * risk));
}

/// The error of a plan that must fail (without dumping a whole result).
fn err(r: Result<PlanResult, OffroadError>) -> OffroadError {
    match r {
        Ok(res) => panic!("expected an error, got a path of {} cells", res.cells.len()),
        Err(e) => e,
    }
}

fn moves_of(p: PlannerKind) -> Vec<(isize, isize)> {
    match p {
        PlannerKind::TaBvns | PlannerKind::Optimal => OptimalNeighbourhood::TwentyFour.moves(),
        _ => EIGHT.to_vec(),
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    /// `optimal` equals the reference Dijkstra; no planner beats it on J;
    /// every planner's path is valid and its costs re-sum.
    #[test]
    fn optimal_is_exact_and_unbeaten(
        rows in 3usize..11, cols in 3usize..11, seed in any::<u64>(),
        rw in prop_oneof![Just(0.0), 0.0f64..3.0], blocked in 0.0f64..0.35,
        dx in prop_oneof![Just(1.0), 0.5f64..2.0], neigh in neighbourhood(),
    ) {
        let mut m = Map::random(rows, cols, seed, blocked, dx, 1.0);
        let (start, goal) = ((0, 0), (rows - 1, cols - 1));
        let (si, gi) = (m.i(start), m.i(goal));
        m.imp[si] = false;
        m.imp[gi] = false;
        let base = PlanOptions { risk_weight: rw, optimal_neighbourhood: neigh, ..opts(PlannerKind::Optimal) };
        let reference = dijkstra_j(&m, start, goal, &neigh.moves(), rw);
        match (plan(&m.view(), start, goal, &base), reference) {
            (Ok(res), Some(j)) => {
                prop_assert!((res.cost_j - j).abs() <= 1e-9 * j.max(1.0), "optimal {} vs dijkstra {j}", res.cost_j);
                prop_assert!((res.search_cost - j).abs() <= 1e-9 * j.max(1.0));
                check_path(&m, &res, start, goal, &neigh.moves(), rw);
                // The 24 moves include the 8, and every move pays what it crosses
                // (D4): the 24-move optimum is never above the 8-move one.
                let other = if neigh == OptimalNeighbourhood::Eight {
                    OptimalNeighbourhood::TwentyFour
                } else {
                    OptimalNeighbourhood::Eight
                };
                let alt = plan(&m.view(), start, goal, &PlanOptions { optimal_neighbourhood: other, ..base.clone() }).unwrap();
                let (j24, j8) = if neigh == OptimalNeighbourhood::Eight { (alt.cost_j, res.cost_j) } else { (res.cost_j, alt.cost_j) };
                prop_assert!(j24 <= j8 * (1.0 + 1e-12), "24 moves {j24} above 8 moves {j8}");
                for p in ALL {
                    let o = PlanOptions { planner: p, ..base.clone() };
                    let other = plan(&m.view(), start, goal, &o).unwrap();
                    check_path(&m, &other, start, goal, &moves_of(p), rw);
                    if neigh == OptimalNeighbourhood::TwentyFour || !matches!(p, PlannerKind::TaBvns) {
                        prop_assert!(other.cost_j >= res.cost_j * (1.0 - 1e-9), "{p:?} beat optimal");
                    }
                    let closed = other.closed.iter().filter(|&&c| c != 0).count() as u64;
                    prop_assert!(closed <= other.search_nodes);
                }
            }
            (Err(OffroadError::NoPath(..)), None) => {
                for p in ALL {
                    let e = err(plan(&m.view(), start, goal, &opts(p)));
                    prop_assert!(matches!(e, OffroadError::NoPath(..)), "{p:?}: {e}");
                }
            }
            (got, want) => prop_assert!(false, "optimal {got:?} vs reference {want:?}"),
        }
    }

    /// `plan_on_costmap` equals a brute-force shortest path over
    /// `d·(c_a + c_b)/2`, `d` in metres of square or oblong cells.
    #[test]
    fn costmap_is_exact(
        rows in 2usize..10, cols in 2usize..10, seed in any::<u64>(), cut in any::<bool>(),
        dx in prop_oneof![Just(1.0), 0.25f64..4.0], dy in prop_oneof![Just(1.0), 0.25f64..4.0],
    ) {
        let m = Map::random(rows, cols, seed, 0.25, 1.0, 1.0);
        let cell = CellSize::new(dx, dy).unwrap();
        let cost: Vec<f64> = (0..rows * cols).map(|i| if m.imp[i] && i != 0 && i != rows * cols - 1 { f64::NAN } else { m.surf[i] }).collect();
        let blocked: Vec<bool> = cost.iter().map(|c| c.is_nan()).collect();
        let (start, goal) = ((0, 0), (rows - 1, cols - 1));
        // Reference: relax over the 8 moves until nothing changes (Bellman-Ford).
        let n = rows * cols;
        let mut dist = vec![f64::INFINITY; n];
        dist[0] = 0.0;
        for _ in 0..n {
            for u in 0..n {
                if !dist[u].is_finite() { continue; }
                let a = m.shape.cell(u);
                for (dr, dc) in EIGHT {
                    let (r, c) = (a.0 as isize + dr, a.1 as isize + dc);
                    if !m.shape.contains(r, c) { continue; }
                    let b = (r as usize, c as usize);
                    let ok = if cut { !blocked[m.i(b)] } else { move_allowed(m.shape, &blocked, a, b) };
                    if ok {
                        let d = ((dr as f64 * dy).powi(2) + (dc as f64 * dx).powi(2)).sqrt();
                        let w = d * 0.5 * (cost[u] + cost[m.i(b)]);
                        dist[m.i(b)] = dist[m.i(b)].min(dist[u] + w);
                    }
                }
            }
        }
        let want = dist[n - 1];
        match plan_on_costmap(&cost, m.shape, start, goal, cell, cut, &PlanOptions::default()) {
            Ok(res) => {
                prop_assert!((res.cost_j - want).abs() <= 1e-9 * want.max(1.0), "{} vs {want}", res.cost_j);
                prop_assert_eq!(res.cost_j.to_bits(), res.terrain_cost.to_bits());
            }
            Err(OffroadError::NoPath(..)) => prop_assert!(want.is_infinite()),
            Err(e) => prop_assert!(false, "{e}"),
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// The padded engine of `optimal` and `plan_on_costmap` against the
    /// generic search it replaced: same path, same cost to the bit, same
    /// closed cells and pushes (random real costs: no priority ties). Climbs
    /// up to 60 and costs up to 1e4 push priorities far past the bucket
    /// queue's window, so its wrap-around is exercised.
    #[test]
    fn exact_engine_matches_the_generic_search(
        rows in 2usize..14, cols in 2usize..14, seed in any::<u64>(), blocked in 0.0f64..0.3,
        dx in prop_oneof![Just(1.0), 0.5f64..2.0], rw in prop_oneof![Just(0.0), 0.0f64..2.0],
        neigh in neighbourhood(), cut in any::<bool>(), wild in any::<bool>(),
    ) {
        let mut m = Map::random(rows, cols, seed, blocked, dx, 1.0);
        let (start, goal) = ((0, 0), (rows - 1, cols - 1));
        let (si, gi) = (m.i(start), m.i(goal));
        m.imp[si] = false;
        m.imp[gi] = false;
        if wild {
            m.k0.iter_mut().for_each(|k| *k *= 3.0);
            m.surf.iter_mut().enumerate().for_each(|(i, s)| if i % 5 == 0 { *s *= 2e3 });
        }
        let o = PlanOptions { risk_weight: rw, optimal_neighbourhood: neigh, ..opts(PlannerKind::Optimal) };
        let fast = found(plan(&m.view(), start, goal, &o));
        prop_assert_eq!(fast, generic_optimal(&m, start, goal, neigh, rw));
        let cost: Vec<f64> = (0..rows * cols).map(|i| if m.imp[i] { f64::INFINITY } else { m.surf[i] }).collect();
        let fast = found(plan_on_costmap(&cost, m.shape, start, goal, unit(), cut, &PlanOptions::default()));
        prop_assert_eq!(fast, generic_costmap(&m, &cost, start, goal, cut));
    }
}

/// The golden map: 7×7, 1 m cells, a wall `#` the path must go around, an
/// elevation ramp rising to the east, surface cost 1 + (col mod 3), climbs
/// paying `k0 = 10`, θ = 0.05·row and a potential of 1 next to the wall.
///
/// ```text
///   0 1 2 3 4 5 6
/// 0 . . . . . . G
/// 1 . . . . . . .
/// 2 . # # # # # .
/// 3 . . . . . # .
/// 4 . . . . . # .
/// 5 . . . . . . .
/// 6 S . . . . . .
/// ```
fn golden_map() -> Map {
    let mut m = Map::flat(7, 7);
    for r in 0..7 {
        for c in 0..7 {
            let i = m.i((r, c));
            m.elev[i] = 0.25 * c as f64;
            m.theta[i] = 0.05 * r as f64;
            m.surf[i] = 1.0 + (c % 3) as f64;
            m.k0[i] = 10.0;
        }
    }
    for c in 1..6 {
        let i = m.i((2, c));
        m.imp[i] = true;
    }
    for r in 3..5 {
        let i = m.i((r, 5));
        m.imp[i] = true;
    }
    for i in 0..49 {
        let (r, c) = m.shape.cell(i);
        let near = (0..49).any(|j| {
            m.imp[j] && {
                let (a, b) = m.shape.cell(j);
                a.abs_diff(r) <= 1 && b.abs_diff(c) <= 1
            }
        });
        if near && !m.imp[i] {
            m.pot[i] = 1.0;
        }
    }
    m
}

/// Pinned: any change to a search (order, ties, moves, costs) shows here.
/// `astar-2d` is hand-checkable: around the wall's west end, 10 straight
/// moves and one diagonal, 10 + √2 m. With every crossed cell paid (D4),
/// `optimal` (32.43) is below every other planner, `astar-2d`'s 32.50
/// included (before, charging only the end cell of a long move, it reported
/// 28.29 for a path that hopped over cells).
#[test]
fn golden_numbers_on_the_hand_made_map() {
    let m = golden_map();
    let (start, goal) = ((6, 0), (0, 6));
    // (planner, search nodes, forward, backward, path cells, length m, J)
    let golden = [
        (PlannerKind::Astar2d, 30, 30, 0, 12, 10.0 + 2f64.sqrt(), 32.498_030),
        (PlannerKind::Astar3d, 36, 36, 0, 12, 10.0 + 2f64.sqrt(), 32.898_480),
        (PlannerKind::TaAstar, 23, 23, 0, 12, 10.0 + 2f64.sqrt(), 32.898_480),
        (PlannerKind::TaBvns, 21, 11, 10, 12, 14.307_136, 46.321_496),
        (PlannerKind::Optimal, 33, 33, 0, 7, 11.236_068, 32.431_111),
    ];
    if std::env::var("OFFROAD_PRINT_GOLDEN").is_ok() {
        for p in ALL {
            let res = plan(&m.view(), start, goal, &opts(p)).unwrap();
            let len: f64 = res.cells.windows(2).map(|w| m.cell.dist_m(w[0], w[1])).sum();
            let n = (res.search_nodes, res.forward_nodes, res.backward_nodes);
            println!("{p:?} {n:?} {} {len:.6} {:.6} {:?}", res.cells.len(), res.cost_j, res.cells);
        }
    }
    for (p, nodes, fwd, bwd, cells, len_m, j) in golden {
        let res = plan(&m.view(), start, goal, &opts(p)).unwrap();
        let len: f64 = res.cells.windows(2).map(|w| m.cell.dist_m(w[0], w[1])).sum();
        assert_eq!((res.search_nodes, res.forward_nodes, res.backward_nodes), (nodes, fwd, bwd), "{p:?}");
        assert_eq!(res.cells.len(), cells, "{p:?}");
        assert!((len - len_m).abs() < 1e-6, "{p:?}: length {len}");
        assert!((res.cost_j - j).abs() < 1e-6, "{p:?}: J {}", res.cost_j);
        check_path(&m, &res, start, goal, &moves_of(p), 0.0);
        assert_eq!(res.meeting_cell, if p == PlannerKind::TaBvns { Some((2, 0)) } else { None });
    }
    let astar = plan(&m.view(), start, goal, &opts(PlannerKind::Astar2d)).unwrap();
    assert_eq!(
        astar.cells,
        vec![(6, 0), (5, 0), (4, 0), (3, 0), (2, 0), (1, 0), (1, 1), (1, 2), (1, 3), (1, 4), (1, 5), (0, 6)]
    );
    let best = plan(&m.view(), start, goal, &opts(PlannerKind::Optimal)).unwrap();
    assert_eq!(best.cells, vec![(6, 0), (5, 0), (3, 0), (1, 0), (1, 2), (0, 4), (0, 6)]);
}

/// D9 on a 1×9 corridor: the searches alternate one expansion each and meet
/// in the middle; the backward search charges the directed cost of driving
/// start → goal, so on a ramp where climbing is expensive its accumulated
/// cost equals the forward D4 of the path, in both directions.
#[test]
fn bidirectional_meeting_and_directed_costs_on_a_ramp() {
    let mut m = Map::flat(1, 9);
    for c in 0..9 {
        m.elev[c] = 0.5 * c as f64;
        m.k0[c] = 10.0;
    }
    let o = opts(PlannerKind::TaBvns);
    // Uphill: 8 m of surface cost 1 plus 4 m of climb at k0 = 10.
    let up = plan(&m.view(), (0, 0), (0, 8), &o).unwrap();
    assert_eq!(up.meeting_cell, Some((0, 4)));
    assert_eq!((up.forward_nodes, up.backward_nodes, up.search_nodes), (5, 5, 10));
    assert!((up.terrain_cost - 48.0).abs() < 1e-12);
    assert!((up.search_cost - 48.0).abs() < 1e-12, "search accumulated {}", up.search_cost);
    assert_eq!(up.closed, vec![1, 1, 1, 1, 3, 2, 2, 2, 2]);
    // Downhill is free of climbs.
    let down = plan(&m.view(), (0, 8), (0, 0), &o).unwrap();
    assert!((down.terrain_cost - 8.0).abs() < 1e-12);
    assert!((down.search_cost - 8.0).abs() < 1e-12);
    let cells: Vec<Cell> = (0..9).rev().map(|c| (0, c)).collect();
    assert_eq!(down.cells, cells);
}

/// D10: on an open flat map, from the centre toward each of the 8 directions,
/// the variable neighbourhood takes the 2-cell moves along the target vector;
/// with it off only unit moves are used; a blocked neighbour disables it.
#[test]
fn variable_neighbourhood_goes_two_cells_toward_the_target() {
    let m = Map::flat(17, 17);
    let base =
        PlanOptions { bidirectional: false, exponential_weighting: false, ..opts(PlannerKind::TaBvns) };
    for (sr, sc) in EIGHT {
        let goal = ((8 + 8 * sr) as usize, (8 + 8 * sc) as usize);
        let res = plan(&m.view(), (8, 8), goal, &base).unwrap();
        let want: Vec<Cell> =
            (0..5).map(|k| ((8 + 2 * k * sr) as usize, (8 + 2 * k * sc) as usize)).collect();
        assert_eq!(res.cells, want, "direction ({sr}, {sc})");
        let off =
            plan(&m.view(), (8, 8), goal, &PlanOptions { variable_neighbourhood: false, ..base.clone() })
                .unwrap();
        assert_eq!(off.cells.len(), 9, "direction ({sr}, {sc}) without D10");
    }
    // A quadrant target off the diagonal: from (8, 8) toward (12, 10) the
    // (2, 1) move has f = 0.85·√5 = 1.90 and (2, 2) has 0.1·√8 + 0.75·2 = 1.78,
    // so the search takes (2, 2), then the axis move (2, 0).
    let res = plan(&m.view(), (8, 8), (12, 10), &base).unwrap();
    assert_eq!(res.cells, vec![(8, 8), (10, 10), (12, 10)]);
    // An obstacle south of the start: not all 8 neighbours are passable, so the
    // first move north is a unit move; the rest are 2-cell moves.
    let mut blocked = m.clone();
    let i = blocked.i((9, 8));
    blocked.imp[i] = true;
    let res = plan(&blocked.view(), (8, 8), (1, 8), &base).unwrap();
    assert_eq!(res.cells, vec![(8, 8), (7, 8), (5, 8), (3, 8), (1, 8)]);
}

#[test]
fn start_equals_goal_is_a_one_cell_path() {
    let m = golden_map();
    for p in ALL {
        let res = plan(&m.view(), (3, 3), (3, 3), &opts(p)).unwrap();
        assert_eq!(res.cells, vec![(3, 3)]);
        assert_eq!((res.cost_j, res.terrain_cost, res.risk, res.search_nodes), (0.0, 0.0, 0.0, 1));
    }
}

#[test]
fn errors_are_typed() {
    let m = golden_map();
    let v = m.view();
    let o = opts(PlannerKind::TaBvns);
    assert_eq!(err(plan(&v, (7, 0), (0, 0), &o)), OffroadError::StartOutsideMap((7, 0), 7, 7));
    assert_eq!(err(plan(&v, (0, 0), (0, 9), &o)), OffroadError::GoalOutsideMap((0, 9), 7, 7));
    assert_eq!(err(plan(&v, (2, 1), (0, 0), &o)), OffroadError::StartBlocked((2, 1)));
    assert_eq!(err(plan(&v, (0, 0), (3, 5), &o)), OffroadError::GoalBlocked((3, 5)));
    // A goal walled in: every planner reports NoPath.
    let mut walled = Map::flat(5, 5);
    for c in [(1, 2), (1, 3), (1, 4), (2, 2), (3, 2), (3, 3), (3, 4), (2, 4)] {
        let i = walled.i(c);
        walled.imp[i] = true;
    }
    for p in ALL {
        assert_eq!(err(plan(&walled.view(), (0, 0), (2, 3), &opts(p))), OffroadError::NoPath((0, 0), (2, 3)));
    }
    let bad = [
        PlanOptions { alpha: -0.1, ..o.clone() },
        PlanOptions { beta: f64::NAN, ..o.clone() },
        PlanOptions { w: f64::INFINITY, ..o.clone() },
        PlanOptions { g_balance: Some(-1.0), ..o.clone() },
        PlanOptions { max_time_ms: Some(0.0), ..o.clone() },
        PlanOptions { max_expansions: Some(0), ..o.clone() },
        PlanOptions { risk_weight: -1.0, ..o.clone() },
    ];
    for b in bad {
        assert!(matches!(plan(&v, (6, 0), (0, 6), &b), Err(OffroadError::InvalidParameter(_))), "{b:?}");
    }
    // A passable cell with a negative surface cost is unusable input.
    let mut neg = golden_map();
    neg.surf[0] = -1.0;
    assert!(matches!(plan(&neg.view(), (6, 0), (0, 6), &o), Err(OffroadError::InvalidInput(_))));
    let e = OptimalNeighbourhood::from_count(16).unwrap_err();
    assert_eq!(e, OffroadError::InvalidParameter("optimal_neighbourhood must be 8 or 24, got 16".into()));
    // A layer of the wrong length is unusable input, not a panic.
    let short = TerrainView { potential: &m.pot[..48], ..v };
    assert!(matches!(plan(&short, (6, 0), (0, 6), &o), Err(OffroadError::InvalidInput(_))));
    let shape = GridShape::new(2, 2);
    let e = err(plan_on_costmap(&[1.0, -1.0, 1.0, 1.0], shape, (0, 0), (1, 1), unit(), true, &o));
    assert!(matches!(e, OffroadError::InvalidInput(_)));
    let e = err(plan_on_costmap(&[1.0, 1.0, 1.0], shape, (0, 0), (1, 1), unit(), true, &o));
    assert!(matches!(e, OffroadError::InvalidInput(_)));
    let e = err(plan_on_costmap(&[f64::INFINITY, 1.0, 1.0, 1.0], shape, (0, 0), (1, 1), unit(), true, &o));
    assert_eq!(e, OffroadError::StartBlocked((0, 0)));
}

/// Lengths in metres: on a 5×5 raster of unit cost with 2 m cells the
/// corner-to-corner path is the diagonal, 4 moves of 2·√2 m; on 2 m × 1 m
/// cells across a 1×3 corridor, 2 moves of 2 m.
#[test]
fn costmap_lengths_are_metres() {
    let o = PlanOptions::default();
    let two = CellSize::square(2.0).unwrap();
    let res = plan_on_costmap(&[1.0; 25], GridShape::new(5, 5), (0, 0), (4, 4), two, false, &o).unwrap();
    assert_eq!(res.cells, vec![(0, 0), (1, 1), (2, 2), (3, 3), (4, 4)]);
    assert!((res.cost_j - 4.0 * 2.0 * 2f64.sqrt()).abs() < 1e-12, "{}", res.cost_j);
    assert_eq!(res.cost_j.to_bits(), res.terrain_cost.to_bits());
    let oblong = CellSize::new(2.0, 1.0).unwrap();
    let res =
        plan_on_costmap(&[3.0, 1.0, 5.0], GridShape::new(1, 3), (0, 0), (0, 2), oblong, false, &o).unwrap();
    // 2·(3 + 1)/2 + 2·(1 + 5)/2.
    assert_eq!(res.cost_j.to_bits(), 10f64.to_bits());
    // Straight down a column of 3 m rows: 3·(1 + 1)/2 per move.
    let tall = CellSize::new(1.0, 3.0).unwrap();
    let res = plan_on_costmap(&[1.0; 4], GridShape::new(4, 1), (0, 0), (3, 0), tall, false, &o).unwrap();
    assert_eq!((res.cost_j.to_bits(), res.cells.len()), (9f64.to_bits(), 4));
}

/// Corner cutting on a cost raster: two blocked orthogonals forbid the diagonal.
#[test]
fn costmap_corner_cutting_rule() {
    let nan = f64::NAN;
    let cost = [1.0, nan, 1.0, nan, 1.0, 1.0, 1.0, 1.0, 1.0];
    let shape = GridShape::new(3, 3);
    let o = PlanOptions::default();
    let cut = plan_on_costmap(&cost, shape, (0, 0), (1, 1), unit(), true, &o).unwrap();
    assert_eq!(cut.cells, vec![(0, 0), (1, 1)]);
    assert!((cut.cost_j - 2f64.sqrt()).abs() < 1e-12);
    let e = err(plan_on_costmap(&cost, shape, (0, 0), (1, 1), unit(), false, &o));
    assert_eq!(e, OffroadError::NoPath((0, 0), (1, 1)));
}

/// Limits are timeouts, never "no path".
#[test]
fn limits_are_timeouts() {
    let m = Map::flat(120, 120);
    for p in ALL {
        let o = PlanOptions { max_expansions: Some(1), ..opts(p) };
        let e = err(plan(&m.view(), (0, 0), (119, 119), &o));
        assert!(matches!(e, OffroadError::Timeout { expansions: 1, .. }), "{p:?}: {e}");
    }
    // A wall-clock limit, checked every 1024 expansions: one cheap cell makes
    // the optimal heuristic weak, so the search closes thousands of cells.
    let mut slow = Map::flat(120, 120);
    slow.surf.iter_mut().for_each(|s| *s = 10.0);
    slow.surf[5] = 1.0;
    let o = PlanOptions { max_time_ms: Some(1e-6), ..opts(PlannerKind::Optimal) };
    let e = err(plan(&slow.view(), (0, 0), (119, 119), &o));
    assert!(matches!(e, OffroadError::Timeout { expansions: 1024, .. }), "{e}");
    let cost = vec![1.0; 120 * 120];
    let o = PlanOptions { max_expansions: Some(5), ..PlanOptions::default() };
    let e = err(plan_on_costmap(&cost, GridShape::new(120, 120), (0, 0), (119, 119), unit(), false, &o));
    assert!(matches!(e, OffroadError::Timeout { expansions: 5, .. }));
}

/// Timing of full-map searches (a measurement, not a check; run with
/// `cargo test --release --test planners -- --ignored --nocapture`).
#[test]
#[ignore = "benchmark: run explicitly in release mode"]
fn full_map_timing() {
    let side: usize = std::env::var("OFFROAD_BENCH_SIDE").ok().and_then(|s| s.parse().ok()).unwrap_or(4000);
    let mut m = Map::random(side, side, 7, 0.1, 1.0, 1.0);
    let (start, goal) = ((0, 0), (side - 1, side - 1));
    let (si, gi) = (m.i(start), m.i(goal));
    m.imp[si] = false;
    m.imp[gi] = false;
    let cost: Vec<f64> = (0..side * side).map(|i| if m.imp[i] { f64::INFINITY } else { m.surf[i] }).collect();
    for corner in [false, true] {
        let t = std::time::Instant::now();
        let o = PlanOptions { record_closed: false, ..PlanOptions::default() };
        let res = plan_on_costmap(&cost, m.shape, start, goal, unit(), corner, &o).unwrap();
        println!(
            "plan_on_costmap {side}x{side} corner_cutting={corner}: {:.3} s total, search {:.3} s, closed {}, pushes {}",
            t.elapsed().as_secs_f64(),
            res.search_time_ms / 1e3,
            res.search_nodes,
            res.pushes
        );
    }
    let neighbourhoods: &[OptimalNeighbourhood] = if std::env::var("OFFROAD_BENCH_COSTMAP_ONLY").is_ok() {
        &[]
    } else {
        &[OptimalNeighbourhood::Eight, OptimalNeighbourhood::TwentyFour]
    };
    for &neigh in neighbourhoods {
        let t = std::time::Instant::now();
        let o =
            PlanOptions { record_closed: false, optimal_neighbourhood: neigh, ..opts(PlannerKind::Optimal) };
        let res = plan(&m.view(), start, goal, &o).unwrap();
        println!(
            "optimal/{} {side}x{side}: {:.3} s total, search {:.3} s, closed {}, pushes {}",
            neigh.count(),
            t.elapsed().as_secs_f64(),
            res.search_time_ms / 1e3,
            res.search_nodes,
            res.pushes
        );
    }
}
