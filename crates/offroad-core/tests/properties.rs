//! Robustness properties of the whole core pipeline on random inputs:
//! "no path" exactly when start and goal are disconnected (an independent
//! 8-connected BFS with the corner rule of D4), every planner's path valid
//! on terrains built by `build_terrain` (random DEMs, masks, surfaces,
//! square and non-square cells), layer invariants (D2, D5), honest smoother
//! verdicts (D12), the ESRI ASCII grid parser's round trip and truncation,
//! and the regression inputs of the fuzz targets (`fuzz/`).

use std::collections::VecDeque;

use offroad_core::asc;
use offroad_core::grid::{Cell, CellSize, GridShape};
use offroad_core::params::Vehicle;
use offroad_core::planners::{plan, PlanOptions, PlannerKind};
use offroad_core::smooth::{smooth_path, FilterParams, SmoothParams, Smoother};
use offroad_core::{build_terrain, CostParams, OffroadError, Terrain, TerrainInput};
use proptest::prelude::*;

const ALL: [PlannerKind; 5] = [
    PlannerKind::Astar2d,
    PlannerKind::Astar3d,
    PlannerKind::TaAstar,
    PlannerKind::TaBvns,
    PlannerKind::Optimal,
];

/// A terrain of `rows × cols` cells of `dx × dy` metres from plain vectors
/// (row-major), with the default cost model.
fn terrain(
    (rows, cols): (usize, usize),
    (dx, dy): (f64, f64),
    z: &[f64],
    codes: &[u8],
    obst: &[bool],
    seed: u64,
) -> Terrain {
    let input = TerrainInput {
        shape: GridShape::new(rows, cols),
        cell: CellSize::new(dx, dy).unwrap(),
        elevation: z,
        surface: Some(codes),
        rolling_resistance: None,
        obstacles: Some(obst),
    };
    build_terrain(&input, &CostParams::default(), seed).unwrap()
}

/// rows, cols, dx, dy, heights, surface codes, obstacles, seed.
type MapInputs = (usize, usize, f64, f64, Vec<f64>, Vec<u8>, Vec<bool>, u64);

/// Random small-map inputs: shape, cell size (square or not), smooth-ish
/// heights, surface codes (water and obstacle codes included), obstacles.
fn map_inputs() -> impl Strategy<Value = MapInputs> {
    (2usize..9, 2usize..9, prop_oneof![Just(1.0), 0.5f64..4.0], any::<bool>()).prop_flat_map(
        |(rows, cols, dx, square)| {
            let n = rows * cols;
            let dy = if square { Just(dx).boxed() } else { (0.5f64..4.0).boxed() };
            (
                Just(rows),
                Just(cols),
                Just(dx),
                dy,
                proptest::collection::vec(0.0f64..1.5, n),
                proptest::collection::vec(prop_oneof![8 => 0u8..6, 1 => 6u8..8], n),
                proptest::collection::vec(proptest::bool::weighted(0.25), n),
                any::<u64>(),
            )
        },
    )
}

/// True when a move `a → a + (dr, dc)` of one cell is allowed: both ends
/// passable and, for a diagonal, both orthogonal cells too (D4).
fn step_ok(imp: &[bool], shape: GridShape, a: Cell, dr: isize, dc: isize) -> Option<Cell> {
    let (r, c) = (a.0 as isize + dr, a.1 as isize + dc);
    if !shape.contains(r, c) {
        return None;
    }
    let b = (r as usize, c as usize);
    let open = |x: Cell| !imp[shape.idx(x)];
    let corner = dr == 0 || dc == 0 || (open((a.0, b.1)) && open((b.0, a.1)));
    (open(b) && corner).then_some(b)
}

/// The cells reachable from `start`: BFS over the 8 neighbours with the
/// corner rule, written independently of the planners.
fn reachable(imp: &[bool], shape: GridShape, start: Cell) -> Vec<bool> {
    let mut seen = vec![false; shape.len()];
    if imp[shape.idx(start)] {
        return seen;
    }
    seen[shape.idx(start)] = true;
    let mut queue = VecDeque::from([start]);
    while let Some(a) = queue.pop_front() {
        for dr in -1..=1 {
            for dc in -1..=1 {
                if (dr, dc) == (0, 0) {
                    continue;
                }
                if let Some(b) = step_ok(imp, shape, a, dr, dc) {
                    if !seen[shape.idx(b)] {
                        seen[shape.idx(b)] = true;
                        queue.push_back(b);
                    }
                }
            }
        }
    }
    seen
}

/// Does the closed square of cell `(r, c)` meet the segment between the
/// centres of `(0, 0)` and `(dr, dc)`? (Liang–Barsky clip; corner touches count.)
fn square_meets_segment(r: isize, c: isize, dr: isize, dc: isize) -> bool {
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    let (dr, dc, r, c) = (dr as f64, dc as f64, r as f64, c as f64);
    for (p, q) in [(-dr, -(r - 0.5)), (dr, r + 0.5), (-dc, -(c - 0.5)), (dc, c + 0.5)] {
        if p == 0.0 {
            if q < 0.0 {
                return false;
            }
        } else if p < 0.0 {
            t0 = t0.max(q / p);
        } else {
            t1 = t1.min(q / p);
        }
    }
    t0 <= t1 + 1e-12
}

/// Every path invariant, checked without the planners' own move tables.
fn check_path(t: &Terrain, cells: &[Cell], start: Cell, goal: Cell, long: bool) {
    let shape = t.shape;
    assert_eq!(cells.first(), Some(&start));
    assert_eq!(cells.last(), Some(&goal));
    for w in cells.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (dr, dc) = (b.0 as isize - a.0 as isize, b.1 as isize - a.1 as isize);
        let step = dr.abs().max(dc.abs());
        assert!(step >= 1 && step <= if long { 2 } else { 1 }, "move {a:?} -> {b:?}");
        for r in dr.min(0)..=dr.max(0) {
            for c in dc.min(0)..=dc.max(0) {
                if square_meets_segment(r, c, dr, dc) {
                    let x = ((a.0 as isize + r) as usize, (a.1 as isize + c) as usize);
                    assert!(!t.impassable[shape.idx(x)], "move {a:?} -> {b:?} touches blocked {x:?}");
                }
            }
        }
    }
}

fn pick(free: &[usize], k: u64) -> usize {
    free[(k % free.len() as u64) as usize]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// Every planner: a valid path exactly when the BFS connects start and
    /// goal, `NoPath` exactly when it does not; `optimal` is never beaten.
    #[test]
    fn no_path_exactly_when_disconnected((rows, cols, dx, dy, z, codes, obst, seed) in map_inputs(), ks in any::<u64>(), kg in any::<u64>()) {
        let t = terrain((rows, cols), (dx, dy), &z, &codes, &obst, seed);
        let free: Vec<usize> = (0..t.shape.len()).filter(|&i| !t.impassable[i]).collect();
        prop_assume!(!free.is_empty());
        let (start, goal) = (t.shape.cell(pick(&free, ks)), t.shape.cell(pick(&free, kg)));
        let connected = reachable(&t.impassable, t.shape, start)[t.shape.idx(goal)];
        let mut js = Vec::new();
        for kind in ALL {
            let res = plan(&t.view(), start, goal, &PlanOptions { planner: kind, ..PlanOptions::default() });
            match res {
                Ok(r) => {
                    prop_assert!(connected, "{} found a path between disconnected cells", kind.name());
                    check_path(&t, &r.cells, start, goal, matches!(kind, PlannerKind::TaBvns | PlannerKind::Optimal));
                    js.push((kind, r.cost_j));
                }
                Err(OffroadError::NoPath(..)) => prop_assert!(!connected, "{} missed a path", kind.name()),
                Err(e) => prop_assert!(false, "{}: unexpected error {e}", kind.name()),
            }
        }
        if let Some(&(_, opt)) = js.iter().find(|(k, _)| *k == PlannerKind::Optimal) {
            for &(k, j) in &js {
                prop_assert!(opt <= j * (1.0 + 1e-12) + 1e-12, "{} J {j} beats optimal {opt}", k.name());
            }
        }
    }

    /// A constant added to the DEM changes no slope, σ, roughness or
    /// impassability (D2, D5): only differences of heights enter them.
    #[test]
    fn a_constant_offset_changes_no_layer((rows, cols, dx, dy, z, codes, obst, seed) in map_inputs(), offset in -500.0f64..500.0) {
        let a = terrain((rows, cols), (dx, dy), &z, &codes, &obst, seed);
        let shifted: Vec<f64> = z.iter().map(|v| v + offset).collect();
        let b = terrain((rows, cols), (dx, dy), &shifted, &codes, &obst, seed);
        for i in 0..z.len() {
            prop_assert!((a.slope_percent[i] - b.slope_percent[i]).abs() < 1e-9, "slope at {i}");
            prop_assert!((a.sigma[i] - b.sigma[i]).abs() < 1e-9, "sigma at {i}");
            prop_assert!((a.roughness[i] - b.roughness[i]).abs() < 1e-9, "roughness at {i}");
            prop_assert_eq!(a.impassable[i], b.impassable[i]);
        }
    }

    /// A 180° rotation of the DEM (and of every raster) rotates the slope,
    /// σ and roughness layers with it: the 3×3 window turns over, fx and fy
    /// change sign, and |∇z| does not change (D2, edges replicated alike).
    #[test]
    fn slope_and_sigma_follow_a_180_degree_rotation((rows, cols, dx, dy, z, codes, obst, seed) in map_inputs()) {
        let rev = |v: &[f64]| v.iter().rev().copied().collect::<Vec<f64>>();
        let a = terrain((rows, cols), (dx, dy), &z, &codes, &obst, seed);
        let codes_r: Vec<u8> = codes.iter().rev().copied().collect();
        let obst_r: Vec<bool> = obst.iter().rev().copied().collect();
        let b = terrain((rows, cols), (dx, dy), &rev(&z), &codes_r, &obst_r, seed);
        let n = z.len();
        for i in 0..n {
            let j = n - 1 - i;
            prop_assert!((a.slope_percent[i] - b.slope_percent[j]).abs() < 1e-9, "slope at {i}");
            prop_assert!((a.sigma[i] - b.sigma[j]).abs() < 1e-9, "sigma at {i}");
            prop_assert!((a.roughness[i] - b.roughness[j]).abs() < 1e-9, "roughness at {i}");
        }
    }

    /// A uniform ramp `z = a·y + b·x` has zero roughness everywhere inside
    /// and the exact slope `100·|∇z|` (D2: row difference over 6·dy, column
    /// difference over 6·dx); σ is the same at every interior cell.
    #[test]
    fn a_ramp_has_zero_roughness_and_the_exact_slope(rows in 3usize..9, cols in 3usize..9, dx in 0.5f64..4.0, dy in 0.5f64..4.0, gx in -0.2f64..0.2, gy in -0.2f64..0.2) {
        let n = rows * cols;
        // gx, gy are gradients in m/m: z rises gx per metre east and gy per metre north.
        let z: Vec<f64> = (0..n).map(|i| { let (r, c) = (i / cols, i % cols); gx * c as f64 * dx - gy * r as f64 * dy }).collect();
        let t = terrain((rows, cols), (dx, dy), &z, &vec![0; n], &vec![false; n], 1);
        let want = 100.0 * gx.hypot(gy);
        let centre = t.sigma[cols + 1];
        for r in 1..rows - 1 {
            for c in 1..cols - 1 {
                let i = r * cols + c;
                prop_assert!(t.roughness[i].abs() < 1e-9, "roughness {} at {i}", t.roughness[i]);
                prop_assert!((t.slope_percent[i] - want).abs() < 1e-9 * want.max(1.0), "slope {} vs {want}", t.slope_percent[i]);
                prop_assert!((t.sigma[i] - centre).abs() < 1e-9, "sigma differs at {i}");
            }
        }
    }

    /// Both smoothers on `optimal`'s paths: a result reported feasible has
    /// every sample on a passable cell, within κ_max, clear of impassable
    /// cell centres by one cell, and samples at most `sample_spacing_m` apart
    /// (the automatic spacing of the default `SmoothParams`).
    #[test]
    fn a_feasible_smoothed_path_passes_an_independent_recheck((rows, cols, dx, dy, z, codes, obst, seed) in map_inputs(), ks in any::<u64>(), kg in any::<u64>()) {
        let t = terrain((rows, cols), (dx, dy), &z, &codes, &obst, seed);
        let free: Vec<usize> = (0..t.shape.len()).filter(|&i| !t.impassable[i]).collect();
        prop_assume!(!free.is_empty());
        let (start, goal) = (t.shape.cell(pick(&free, ks)), t.shape.cell(pick(&free, kg)));
        let Ok(r) = plan(&t.view(), start, goal, &PlanOptions { planner: PlannerKind::Optimal, ..PlanOptions::default() }) else {
            return Ok(());
        };
        let vehicle = Vehicle::default();
        let blocked: Vec<Cell> = (0..t.shape.len()).filter(|&i| t.impassable[i]).map(|i| t.shape.cell(i)).collect();
        // The footprint: width/2 from every impassable cell's square (issue #10 item 6).
        let clearance = vehicle.required_clearance_m();
        for smoother in [Smoother::Bezier, Smoother::G2] {
            let sp = smooth_path(&t.view(), &r.cells, &vehicle, smoother, &FilterParams::default(), &SmoothParams::default()).unwrap();
            prop_assert_eq!(sp.feasible, sp.violations.is_empty());
            if !sp.feasible {
                continue;
            }
            for k in 0..sp.x.len() {
                prop_assert!(sp.curvature[k].abs() <= vehicle.max_curvature_per_m * (1.0 + 1e-9));
                // D1 written out: cell (r, c) owns c·dx ≤ x < (c+1)·dx and r·dy ≤ −y < (r+1)·dy.
                let (r, c) = ((-sp.y[k] / dy).floor(), (sp.x[k] / dx).floor());
                prop_assert!(r >= 0.0 && c >= 0.0 && (r as usize) < rows && (c as usize) < cols, "sample {k} outside");
                prop_assert!(!t.impassable[t.shape.idx((r as usize, c as usize))], "sample {k} on a blocked cell");
                for &(br, bc) in &blocked {
                    let (cx, cy) = ((bc as f64 + 0.5) * dx, -(br as f64 + 0.5) * dy);
                    let ex = ((sp.x[k] - cx).abs() - 0.5 * dx).max(0.0);
                    let ey = ((sp.y[k] - cy).abs() - 0.5 * dy).max(0.0);
                    prop_assert!(ex.hypot(ey) >= clearance - 1e-9, "sample {k} too close");
                }
                if k > 0 {
                    prop_assert!((sp.x[k] - sp.x[k - 1]).hypot(sp.y[k] - sp.y[k - 1]) <= sp.sample_spacing_m + 1e-9);
                }
            }
        }
    }

    /// Writing any grid as text and parsing it gives it back exactly;
    /// cutting the file before its last value is always an error.
    #[test]
    fn asc_round_trip_and_truncation(rows in 1usize..6, cols in 1usize..6, vals in proptest::collection::vec(-1e6f64..1e6, 36), cut in any::<u64>(), centre in any::<bool>()) {
        let values = &vals[..rows * cols];
        let corner = if centre { "xllcenter 10.5\nyllcenter -3.5" } else { "xllcorner 10\nyllcorner -4" };
        let mut text = format!("ncols {cols}\nnrows {rows}\n{corner}\ncellsize 1\nNODATA_value -9999\n");
        for r in 0..rows {
            let row: Vec<String> = values[r * cols..(r + 1) * cols].iter().map(|v| format!("{v:?}")).collect();
            text.push_str(&row.join(" "));
            text.push('\n');
        }
        let g = asc::parse(text.as_bytes()).unwrap();
        prop_assert_eq!((g.rows, g.cols), (rows, cols));
        prop_assert_eq!(&g.values[..], values);
        prop_assert_eq!(g.origin(), (10.0, -4.0 + rows as f64));
        let last = text.trim_end().rfind(char::is_whitespace).unwrap();
        let at = (cut % (last as u64 + 1)) as usize;
        prop_assert!(asc::parse(&text.as_bytes()[..at]).is_err(), "prefix of {at} bytes parsed");
    }
}

#[test]
fn the_bfs_reference_applies_the_corner_rule() {
    // Two passable cells touching only at a corner are not connected (D4).
    let imp = [false, true, true, false];
    let shape = GridShape::new(2, 2);
    assert!(!reachable(&imp, shape, (0, 0))[3]);
    let imp = [false, false, true, false];
    assert!(reachable(&imp, shape, (0, 0))[3]);
}

#[test]
fn diagonal_gap_is_no_path_for_every_planner() {
    // A 3×3 map whose only passage is a diagonal squeeze between two blocks:
    // every planner must report NoPath, none may squeeze through.
    let z = vec![0.0; 9];
    let mut obst = vec![false; 9];
    obst[1] = true; // (0, 1)
    obst[3] = true; // (1, 0): (0, 0) touches (1, 1) only at a corner
    let t = terrain((3, 3), (1.0, 1.0), &z, &[0; 9], &obst, 0);
    for kind in ALL {
        let r = plan(&t.view(), (0, 0), (2, 2), &PlanOptions { planner: kind, ..PlanOptions::default() });
        assert_eq!(r.unwrap_err(), OffroadError::NoPath((0, 0), (2, 2)), "{}", kind.name());
    }
}

/// Fuzz regression (`terrain_build`, input `[168, 3, 168, 3, 91, 0]`): an
/// 8 × 3 DEM with dy = 91·2⁻¹⁰⁷⁴ m (subnormal, positive, finite) made the
/// potential's kernel radius infinite and `build_terrain` never returned.
/// A cell size far below the potential radius is now refused up front.
#[test]
fn fuzz_regression_subnormal_cell_size_is_refused_not_a_hang() {
    let dy = f64::from_bits(91);
    assert!(dy > 0.0 && dy.is_finite());
    let n = 8 * 3;
    let input = TerrainInput {
        shape: GridShape::new(8, 3),
        cell: CellSize::new(10.25, dy).unwrap(),
        elevation: &vec![0.0; n],
        surface: None,
        rolling_resistance: None,
        obstacles: None,
    };
    let err = build_terrain(&input, &CostParams::default(), 0).unwrap_err();
    assert!(matches!(err, OffroadError::TooLarge(_)), "{err}");
    assert!(err.to_string().contains("potential radius of 20 m"), "{err}");
    // 20 m over 10 cm cells is 200 cells: accepted.
    let fine = TerrainInput { cell: CellSize::square(0.1).unwrap(), ..input };
    assert!(build_terrain(&fine, &CostParams::default(), 0).is_ok());
}

/// Fuzz regression (`terrain_build`, crash-16b07dfd…): a 2 × 2 DEM with one
/// height of −1.7·10³⁰⁸ m (finite) overflowed the slope window to NaN on a
/// passable cell. Such heights are now refused.
#[test]
fn fuzz_regression_absurd_finite_elevation_is_refused() {
    let z = [0.1, f64::from_le_bytes([0, 21, 115, 223, 255, 255, 239, 255]), 0.0, 0.0];
    assert!(z[1].is_finite() && z[1] < -1e300);
    let input = TerrainInput {
        shape: GridShape::new(2, 2),
        cell: CellSize::new(16.0, 14.25).unwrap(),
        elevation: &z,
        surface: None,
        rolling_resistance: None,
        obstacles: None,
    };
    let err = build_terrain(&input, &CostParams::default(), 0).unwrap_err();
    assert!(err.to_string().contains("not plausible"), "{err}");
    let fine = [0.1, -1e9, 0.0, 0.0]; // the bound itself is accepted
    assert!(build_terrain(&TerrainInput { elevation: &fine, ..input }, &CostParams::default(), 0).is_ok());
}

/// Fuzz regression (`smooth_polyline`, timeout-e8f42b2f…): a 2 × 2 map with
/// dy ≈ 1.5·10²³¹ m made the smoother sample 10²³² points (never returned).
/// The same happens with a sane map and a tiny `sample_spacing_m`. Both are
/// refused before sampling.
#[test]
fn fuzz_regression_too_many_samples_is_refused_not_a_hang() {
    let dy = f64::from_le_bytes([0, 0, 255, 111, 41, 45, 255, 111]);
    let t = terrain((2, 2), (16.0, dy), &[0.0; 4], &[0; 4], &[false; 4], 0);
    let cells = [(0, 0), (1, 0)];
    let err = smooth_path(
        &t.view(),
        &cells,
        &Vehicle::default(),
        Smoother::Bezier,
        &FilterParams::default(),
        &SmoothParams::default(),
    )
    .unwrap_err();
    assert!(matches!(err, OffroadError::TooLarge(_)), "{err}");
    let t = terrain((2, 2), (1.0, 1.0), &[0.0; 4], &[0; 4], &[false; 4], 0);
    let tiny = SmoothParams { sample_spacing_m: Some(1e-9), ..SmoothParams::default() };
    let err =
        smooth_path(&t.view(), &cells, &Vehicle::default(), Smoother::G2, &FilterParams::default(), &tiny)
            .unwrap_err();
    assert!(err.to_string().contains("samples"), "{err}");
}

/// Fuzz regression (`smooth_polyline`, timeout): a 16 m × 1.9e53 m cell made the
/// filter's cost integral take ~1e52 metre steps before the sample-count check;
/// the integral is now exact (one piece per cell crossed, D4), so the call returns
/// at once (the smoother then refuses the path as too long to sample).
#[test]
fn fuzz_regression_huge_anisotropic_cells_do_not_hang_the_filter() {
    let dy = f64::from_le_bytes([0, 7, 100, 111, 112, 33, 0, 75]);
    assert!(dy > 1e50);
    let t = terrain((2, 2), (16.0, dy), &[0.0; 4], &[0; 4], &[false; 4], 0);
    let cells = [(0, 0), (0, 1), (1, 1), (1, 0)];
    let started = std::time::Instant::now();
    for smoother in [Smoother::Bezier, Smoother::G2] {
        let err = smooth_path(
            &t.view(),
            &cells,
            &Vehicle::default(),
            smoother,
            &FilterParams::default(),
            &SmoothParams::default(),
        )
        .unwrap_err();
        assert!(matches!(err, OffroadError::TooLarge(_)), "{err}");
    }
    assert!(started.elapsed().as_secs() < 5, "the filter must not integrate metre by metre");
}

/// Fuzz regression (`smooth_polyline`, capacity-overflow panic): with a 3e231 m
/// cell the corner repair sampled trial curves before the sample-count check;
/// the check now runs on the grid path first, and sampling saturates.
#[test]
fn fuzz_regression_huge_cells_never_overflow_the_samples() {
    let dx = 3.008_004_448_531_006e231;
    let t =
        terrain((2, 2), (dx, 14.25), &[3.75, 3.75, 4.0, 7.5], &[0, 0, 0, 2], &[false, true, true, false], 46);
    for cells in [vec![(1, 0), (0, 0)], vec![(1, 1), (0, 0), (0, 1)], vec![(0, 0), (1, 1), (1, 0), (0, 1)]] {
        for smoother in [Smoother::Bezier, Smoother::G2] {
            let r = smooth_path(
                &t.view(),
                &cells,
                &Vehicle::default(),
                smoother,
                &FilterParams::default(),
                &SmoothParams::default(),
            );
            match r {
                Ok(r) => assert_eq!(r.feasible, r.violations.is_empty()),
                Err(e) => assert!(matches!(e, OffroadError::TooLarge(_)), "{e}"),
            }
        }
    }
}
