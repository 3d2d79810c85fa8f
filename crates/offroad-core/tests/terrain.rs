//! Terrain layers (D1–D6): golden numbers on the paper's Fig. 1 DEM, planes,
//! an independent Horn implementation, the potential field against the
//! brute-force sum of Eq. (8), the impassable / undulating / surface rules and
//! every validation error.
#![allow(clippy::float_cmp)] // exact values are pinned on purpose

use offroad_core::params::{OBSTACLE_CODE, WATER_CODE};
use offroad_core::rng::SplitMix64;
use offroad_core::terrain::{compute_potential, estimate_bytes, PotentialMethod};
use offroad_core::{
    build_terrain, CellSize, CostParams, GridShape, OffroadError, SlopeMethod, Terrain, TerrainInput,
    UndulationMethod,
};
use proptest::prelude::*;

/// Fig. 1 of the paper, row 0 at the top (D1).
const FIG1: [f64; 16] = [102., 65., 84., 100., 90., 68., 68., 101., 85., 88., 72., 98., 79., 65., 76., 87.];

fn input(shape: GridShape, cell: CellSize, elevation: &[f64]) -> TerrainInput<'_> {
    TerrainInput { shape, cell, elevation, surface: None, rolling_resistance: None, obstacles: None }
}

fn build(shape: GridShape, cell: CellSize, elevation: &[f64], params: &CostParams) -> Terrain {
    build_terrain(&input(shape, cell, elevation), params, 1).unwrap()
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + b.abs())
}

fn random_dem(rows: usize, cols: usize, seed: u64, nan_share: f64) -> Vec<f64> {
    let mut rng = SplitMix64::new(seed);
    (0..rows * cols)
        .map(|_| if rng.next_f64() < nan_share { f64::NAN } else { 10.0 * rng.next_f64() })
        .collect()
}

#[test]
fn fig1_paper_slope_sigma_by_hand() {
    let shape = GridShape::new(4, 4);
    let t = build(shape, CellSize::square(1.0).unwrap(), &FIG1, &CostParams::default());
    // Interior (1, 1), window 102 65 84 / 90 68 68 / 85 88 72:
    // fx = (102+65+84 − 85−88−72)/6 = (251 − 245)/6 = 1
    // fy = (84+68+72 − 102−90−85)/6 = (224 − 277)/6 = −53/6
    // S = 100·sqrt(1 + 2809/36) = 100·sqrt(2845)/6, θ = atan(sqrt(2845)/6)
    let i = shape.idx((1, 1));
    assert!(close(t.slope_percent[i], 100.0 * 2845f64.sqrt() / 6.0, 1e-14));
    assert!(close(t.theta[i], (2845f64.sqrt() / 6.0).atan(), 1e-14));
    // σ: Σz = 722, Σz² = 59186, var = (9·59186 − 722²)/81 = 11390/81.
    assert!(close(t.sigma[i], 11390f64.sqrt() / 9.0, 1e-14));
    // Border (0, 0): rows (0, 0, 1), cols (0, 0, 1) replicated:
    // 102 102 65 / 102 102 65 / 90 90 68
    // fx = (102+102+65 − 90−90−68)/6 = 21/6 = 3.5, fy = (65+65+68 − 102−102−90)/6 = −16
    let j = shape.idx((0, 0));
    assert!(close(t.slope_percent[j], 100.0 * (3.5f64 * 3.5 + 256.0).sqrt(), 1e-14));
    assert!(close(t.theta[j], (268.25f64).sqrt().atan(), 1e-14));
    // σ over the in-map cells only: 102, 65, 90, 68, mean 81.25,
    // squared deviations 430.5625 + 264.0625 + 76.5625 + 175.5625 = 946.75, /4.
    assert!(close(t.sigma[j], (946.75f64 / 4.0).sqrt(), 1e-14));
    // Roughness of a 2×2 block: residual ±(102 − 65 − 90 + 68)/4 = ±3.75 on each cell.
    assert!(close(t.roughness[j], 3.75, 1e-12));
    // Every cell here is far steeper than 40 %: all impassable, none undulating.
    assert!(t.impassable.iter().all(|&b| b));
    assert!(t.undulating.iter().all(|&b| !b));
}

#[test]
fn fig1_horn_interior_by_hand() {
    let shape = GridShape::new(4, 4);
    let p = CostParams { slope_method: SlopeMethod::Horn, ..CostParams::default() };
    let t = build(shape, CellSize::square(1.0).unwrap(), &FIG1, &p);
    // fx = (102 + 2·65 + 84 − 85 − 2·88 − 72)/8 = (316 − 333)/8 = −17/8
    // fy = (84 + 2·68 + 72 − 102 − 2·90 − 85)/8 = (292 − 367)/8 = −75/8
    let g = ((17.0f64 / 8.0).powi(2) + (75.0f64 / 8.0).powi(2)).sqrt();
    assert!(close(t.slope_percent[shape.idx((1, 1))], 100.0 * g, 1e-14));
}

#[test]
fn planar_ramp_non_square_cells() {
    let (rows, cols) = (6, 7);
    let shape = GridShape::new(rows, cols);
    let cell = CellSize::new(2.0, 0.5).unwrap();
    let (a, b) = (0.1, -0.3);
    // z = a·x + b·y with x = c·dx (east) and y = r·dy (south), plus an offset.
    let e: Vec<f64> =
        (0..rows * cols).map(|i| 40.0 + a * (i % cols) as f64 * 2.0 + b * (i / cols) as f64 * 0.5).collect();
    for method in [SlopeMethod::Paper, SlopeMethod::Horn] {
        let p = CostParams { slope_method: method, ..CostParams::default() };
        let t = build(shape, cell, &e, &p);
        for r in 1..rows - 1 {
            for c in 1..cols - 1 {
                let i = shape.idx((r, c));
                // fx = −b (row difference / dy), fy = a (column difference / dx).
                assert!(close(t.slope_percent[i], 100.0 * (a * a + b * b).sqrt(), 1e-12));
                // σ² = (2/3)(a²dx² + b²dy²): each axis offset takes −1, 0, 1 evenly.
                let s = (2.0 / 3.0 * (a * a * 4.0 + b * b * 0.25)).sqrt();
                assert!(close(t.sigma[i], s, 1e-12));
            }
        }
        assert!(t.roughness.iter().all(|&q| q.abs() <= 1e-12), "roughness of a plane must be 0");
    }
}

/// Horn's method written out over a padded copy of the DEM.
fn horn_reference(rows: usize, cols: usize, cell: CellSize, e: &[f64]) -> Vec<f64> {
    let at = |r: isize, c: isize, centre: f64| {
        let rr = r.clamp(0, rows as isize - 1) as usize;
        let cc = c.clamp(0, cols as isize - 1) as usize;
        let v = e[rr * cols + cc];
        if v.is_nan() {
            centre
        } else {
            v
        }
    };
    let mut out = vec![f64::NAN; rows * cols];
    for r in 0..rows as isize {
        for c in 0..cols as isize {
            let z = e[r as usize * cols + c as usize];
            if z.is_nan() {
                continue;
            }
            let north = at(r - 1, c - 1, z) + 2.0 * at(r - 1, c, z) + at(r - 1, c + 1, z);
            let south = at(r + 1, c - 1, z) + 2.0 * at(r + 1, c, z) + at(r + 1, c + 1, z);
            let east = at(r - 1, c + 1, z) + 2.0 * at(r, c + 1, z) + at(r + 1, c + 1, z);
            let west = at(r - 1, c - 1, z) + 2.0 * at(r, c - 1, z) + at(r + 1, c - 1, z);
            let fx = (north - south) / (8.0 * cell.dy);
            let fy = (east - west) / (8.0 * cell.dx);
            out[r as usize * cols + c as usize] = 100.0 * (fx * fx + fy * fy).sqrt();
        }
    }
    out
}

#[test]
fn horn_matches_independent_implementation() {
    let (rows, cols) = (23, 17);
    let cell = CellSize::new(1.5, 0.8).unwrap();
    let e = random_dem(rows, cols, 11, 0.1);
    let p = CostParams { slope_method: SlopeMethod::Horn, ..CostParams::default() };
    let t = build(GridShape::new(rows, cols), cell, &e, &p);
    let reference = horn_reference(rows, cols, cell, &e);
    for (got, want) in t.slope_percent.iter().zip(&reference) {
        assert!(got.is_nan() == want.is_nan());
        assert!(want.is_nan() || close(*got, *want, 1e-12));
    }
}

/// Eq. (8) summed over every pair of cells.
fn brute_potential(shape: GridShape, cell: CellSize, imp: &[bool], und: &[bool], p: &CostParams) -> Vec<f64> {
    let mut out = vec![0.0; shape.len()];
    for (n, o) in out.iter_mut().enumerate() {
        for j in 0..shape.len() {
            let d = cell.dist_m(shape.cell(n), shape.cell(j));
            for (mask, rho) in [(imp, p.rho_obs_m), (und, p.rho_und_m)] {
                if mask[j] && d <= rho {
                    *o += 0.5 * p.k * (1.0 / (d + p.epsilon) - 1.0 / rho).powi(2);
                }
            }
        }
    }
    out
}

#[test]
fn potential_matches_brute_force() {
    let shape = GridShape::new(40, 37);
    let cases = [
        // (cell, rho_obs, rho_und, tile): kernel larger than the tile (it grows)
        // and larger than the map; then several tiles per axis; then tiny kernels.
        (CellSize::new(1.3, 0.7).unwrap(), 20.0, 8.0, 16),
        (CellSize::new(1.0, 1.0).unwrap(), 5.0, 3.0, 32),
        (CellSize::new(0.9, 1.6).unwrap(), 2.0, 1.0, 16),
    ];
    for (case, &(cell, rho_obs_m, rho_und_m, tile)) in cases.iter().enumerate() {
        let p = CostParams { rho_obs_m, rho_und_m, k: 1.7, ..CostParams::default() };
        let mut rng = SplitMix64::new(case as u64 + 100);
        let imp: Vec<bool> = (0..shape.len()).map(|_| rng.next_f64() < 0.05).collect();
        let und: Vec<bool> = imp.iter().map(|&b| !b && rng.next_f64() < 0.08).collect();
        let want = brute_potential(shape, cell, &imp, &und, &p);
        for method in [PotentialMethod::Fft { tile }, PotentialMethod::Direct, PotentialMethod::Auto] {
            let mut got = vec![f64::NAN; shape.len()];
            compute_potential(shape, cell, &imp, &und, &p, method, &mut got);
            for (i, (g, w)) in got.iter().zip(&want).enumerate() {
                assert!((g - w).abs() <= 1e-6, "case {case} {method:?} cell {i}: {g} vs {w}");
                assert!(*g >= 0.0);
            }
        }
    }
}

#[test]
fn potential_is_exactly_zero_out_of_reach() {
    // One obstacle at (2, 3): ρ_obs = 5 m, 1 m cells. Cells outside the
    // 11×11 bounding box must be exactly 0 from the FFT path too.
    let shape = GridShape::new(30, 33);
    let cell = CellSize::square(1.0).unwrap();
    let p = CostParams { rho_obs_m: 5.0, rho_und_m: 3.0, ..CostParams::default() };
    let mut imp = vec![false; shape.len()];
    imp[shape.idx((2, 3))] = true;
    let und = vec![false; shape.len()];
    let mut got = vec![f64::NAN; shape.len()];
    compute_potential(shape, cell, &imp, &und, &p, PotentialMethod::Fft { tile: 16 }, &mut got);
    let want = brute_potential(shape, cell, &imp, &und, &p);
    for (i, (g, w)) in got.iter().zip(&want).enumerate() {
        let (r, c) = shape.cell(i);
        if r > 7 || c > 8 {
            assert_eq!(*g, 0.0, "cell {r},{c}");
        }
        assert!((g - w).abs() <= 1e-9);
    }
    // On the hazard itself: ½(1/0.001 − 1/5)² = ½·999.8² = 499800.02.
    assert!(close(got[shape.idx((2, 3))], 0.5 * 999.8f64 * 999.8, 1e-12));
    // One cell east: d = 1, ½(1/1.001 − 0.2)².
    assert!(close(got[shape.idx((2, 4))], 0.5 * (1.0f64 / 1.001 - 0.2).powi(2), 1e-9));
}

#[test]
fn impassable_and_undulating_rules() {
    // 5×6 flat map at 10 m except one bump; 1 m cells.
    let shape = GridShape::new(5, 6);
    let cell = CellSize::square(1.0).unwrap();
    let mut e = vec![10.0; shape.len()];
    e[shape.idx((4, 5))] = f64::NAN; // nodata
    e[shape.idx((0, 0))] = 0.1; // below water level 0.2
    let mut obstacles = vec![false; shape.len()];
    obstacles[shape.idx((2, 2))] = true;
    let mut surface = vec![3u8; shape.len()];
    surface[shape.idx((1, 4))] = WATER_CODE;
    surface[shape.idx((3, 4))] = OBSTACLE_CODE;
    let inp = TerrainInput { surface: Some(&surface), obstacles: Some(&obstacles), ..input(shape, cell, &e) };
    let p = CostParams { water_level_m: Some(0.2), ..CostParams::default() };
    let t = build_terrain(&inp, &p, 3).unwrap();
    // (0,0) is 9.9 m below its neighbours: it and its neighbours are also too steep.
    for cellrc in [(0, 0), (2, 2), (1, 4), (3, 4), (4, 5)] {
        assert!(t.impassable[shape.idx(cellrc)], "{cellrc:?}");
    }
    assert!(t.slope_percent[shape.idx((4, 5))].is_nan() && t.sigma[shape.idx((4, 5))].is_nan());
    // A cell far from the pit, the obstacle codes and nodata is passable and flat.
    let free = shape.idx((3, 1));
    assert!(!t.impassable[free] && t.slope_percent[free] == 0.0 && t.sigma[free] == 0.0);
    // (1, 1) is next to the pit: σ > 0.5 m. Its slope: fx = (0.1 + 10 + 10 − 30)/6 = −1.65 → impassable.
    assert!(t.impassable[shape.idx((1, 1))]);
    assert!(t.undulating.iter().zip(&t.impassable).all(|(&u, &i)| !(u && i)));
    // Water and obstacle codes: f_r NaN, cost NaN, k0 = 0.
    let w = shape.idx((1, 4));
    assert!(t.rolling_resistance[w].is_nan() && t.surface_cost[w].is_nan() && t.slope_penalty[w] == 0.0);

    // Undulating: a 35 % plane on 2 m cells is passable, its σ is above
    // T = 0.5 m, so it is undulating under σ but not under roughness (0 on a plane).
    let shape = GridShape::new(6, 6);
    let plane: Vec<f64> = (0..36u32).map(|i| 0.35 * f64::from(i % 6) * 2.0).collect(); // 35 %, 2 m cells
    let cell2 = CellSize::square(2.0).unwrap();
    let t = build(shape, cell2, &plane, &CostParams { undulation_threshold_m: 0.5, ..CostParams::default() });
    // σ of an interior window: sqrt(2/3)·0.7 = 0.5715 > 0.5 → undulating under σ.
    let i = shape.idx((2, 2));
    assert!(!t.impassable[i] && t.undulating[i]);
    let p = CostParams { undulation_method: UndulationMethod::Roughness, ..CostParams::default() };
    let t = build(shape, cell2, &plane, &p);
    assert!(t.undulating.iter().all(|&u| !u));
    assert!(t.potential.iter().all(|&v| v == 0.0), "no hazard → potential exactly 0");
}

#[test]
fn sampled_rolling_resistance() {
    let shape = GridShape::new(8, 9);
    let cell = CellSize::square(1.0).unwrap();
    let e = vec![1.0; shape.len()];
    let surface: Vec<u8> = (0..shape.len()).map(|i| (i % 8) as u8).collect(); // 0..5, water, obstacle
    let inp = TerrainInput { surface: Some(&surface), ..input(shape, cell, &e) };
    let p = CostParams::default();
    let a = build_terrain(&inp, &p, 42).unwrap();
    let b = build_terrain(&inp, &p, 42).unwrap();
    let c = build_terrain(&inp, &p, 43).unwrap();
    let bits = |t: &Terrain| t.rolling_resistance.iter().map(|f| f.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&a), bits(&b));
    assert_ne!(bits(&a), bits(&c));
    let mut rng = SplitMix64::new(42);
    for (i, &code) in surface.iter().enumerate() {
        let u = rng.next_f64(); // one draw per cell, water and obstacle included
        let fr = a.rolling_resistance[i];
        if let Some(s) = p.surface(code) {
            assert_eq!(fr, s.fr_min + u * (s.fr_max - s.fr_min));
            assert!(fr >= s.fr_min && fr <= s.fr_max);
            assert_eq!(a.surface_cost[i], 100.0 * fr);
            assert_eq!(a.slope_penalty[i], s.k0);
        } else {
            assert!(fr.is_nan() && a.impassable[i] && a.slope_penalty[i] == 0.0);
        }
    }
    // Given f_r is used as is; default surface (firm dirt, k0 = 29) everywhere.
    let fr = vec![0.3; shape.len()];
    let t = build_terrain(&TerrainInput { rolling_resistance: Some(&fr), ..input(shape, cell, &e) }, &p, 0)
        .unwrap();
    assert!(t.surface.iter().all(|&s| s == 3) && t.slope_penalty.iter().all(|&k| k == 29.0));
    assert!(t.surface_cost.iter().all(|&s| close(s, 30.0, 1e-15)));
}

fn invalid_input(r: offroad_core::Result<Terrain>, needle: &str) {
    match r {
        Err(OffroadError::InvalidInput(m)) => assert!(m.contains(needle), "{m:?} lacks {needle:?}"),
        other => panic!("expected InvalidInput({needle}), got {other:?}"),
    }
}

#[test]
fn validation_errors() {
    let cell = CellSize::square(1.0).unwrap();
    let p = CostParams::default();
    let e = vec![1.0; 12];
    for (rows, cols) in [(0, 0), (1, 5), (5, 1)] {
        let z = vec![1.0; rows * cols];
        invalid_input(
            build_terrain(&input(GridShape::new(rows, cols), cell, &z), &p, 0),
            &format!("{rows} x {cols}"),
        );
    }
    let shape = GridShape::new(3, 4);
    invalid_input(build_terrain(&input(shape, cell, &e[..11]), &p, 0), "elevation has 11 cells");
    invalid_input(
        build_terrain(&input(shape, cell, &[f64::NAN; 12]), &p, 0),
        "the DEM has no finite elevation",
    );
    let mut inf = e.clone();
    inf[5] = f64::NEG_INFINITY;
    invalid_input(build_terrain(&input(shape, cell, &inf), &p, 0), "(1, 1)");
    let mut codes = vec![0u8; 12];
    codes[6] = 9;
    let inp = TerrainInput { surface: Some(&codes), ..input(shape, cell, &e) };
    invalid_input(build_terrain(&inp, &p, 0), "surface code 9 at cell (1, 2)");
    let short = vec![0u8; 3];
    invalid_input(
        build_terrain(&TerrainInput { surface: Some(&short), ..input(shape, cell, &e) }, &p, 0),
        "surface",
    );
    let obs = vec![false; 13];
    invalid_input(
        build_terrain(&TerrainInput { obstacles: Some(&obs), ..input(shape, cell, &e) }, &p, 0),
        "obstacles",
    );
    for bad in [0.0, 1.0, -0.1, f64::NAN, f64::INFINITY] {
        let mut fr = vec![0.1; 12];
        fr[7] = bad;
        let inp = TerrainInput { rolling_resistance: Some(&fr), ..input(shape, cell, &e) };
        invalid_input(build_terrain(&inp, &p, 0), "(1, 3)");
    }
    // NaN f_r is fine on water / obstacle codes and on nodata cells.
    let mut fr = vec![0.1; 12];
    fr[0] = f64::NAN;
    fr[1] = f64::NAN;
    fr[2] = f64::NAN;
    let mut codes = vec![1u8; 12];
    codes[0] = WATER_CODE;
    codes[1] = OBSTACLE_CODE;
    let mut z = e.clone();
    z[2] = f64::NAN;
    let inp = TerrainInput { surface: Some(&codes), rolling_resistance: Some(&fr), ..input(shape, cell, &z) };
    build_terrain(&inp, &p, 0).unwrap();
    let bad = CostParams { rho_und_m: 0.0, ..CostParams::default() };
    assert!(matches!(
        build_terrain(&input(shape, cell, &e), &bad, 0),
        Err(OffroadError::InvalidParameter(_))
    ));
}

#[test]
fn constant_offset_changes_nothing() {
    let (rows, cols) = (19, 21);
    let shape = GridShape::new(rows, cols);
    let cell = CellSize::new(0.7, 1.9).unwrap();
    let e = random_dem(rows, cols, 5, 0.05);
    let lifted: Vec<f64> = e.iter().map(|z| z + 1234.5).collect();
    let p = CostParams::default();
    let (a, b) = (build(shape, cell, &e, &p), build(shape, cell, &lifted, &p));
    for (x, y) in [(&a.slope_percent, &b.slope_percent), (&a.sigma, &b.sigma), (&a.roughness, &b.roughness)] {
        for (u, v) in x.iter().zip(y.iter()) {
            assert!(u.is_nan() == v.is_nan());
            assert!(u.is_nan() || (u - v).abs() <= 1e-9, "{u} vs {v}");
        }
    }
}

#[test]
fn memory_estimate_covers_the_layers() {
    let shape = GridShape::new(100, 50);
    assert!(estimate_bytes(shape) >= 75 * 5000);
    assert!(estimate_bytes(GridShape::new(4096, 4096)) <= 96 * 4096 * 4096);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]
    /// σ ≥ roughness ≥ 0 (a plane fits at least as well as a constant), and
    /// P ≥ 0, on random DEMs with nodata.
    #[test]
    fn undulation_invariants(rows in 2usize..9, cols in 2usize..9, seed in any::<u64>(), dx in 0.3f64..3.0, dy in 0.3f64..3.0) {
        let e = random_dem(rows, cols, seed, 0.15);
        prop_assume!(e.iter().any(|z| z.is_finite()));
        let t = build(GridShape::new(rows, cols), CellSize::new(dx, dy).unwrap(), &e, &CostParams::default());
        for (i, z) in e.iter().enumerate() {
            if z.is_nan() {
                prop_assert!(t.sigma[i].is_nan() && t.roughness[i].is_nan() && t.impassable[i]);
            } else {
                prop_assert!(t.roughness[i] >= 0.0 && t.roughness[i] <= t.sigma[i] + 1e-12);
            }
            prop_assert!(t.potential[i] >= 0.0);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    /// The FFT path agrees with the direct sum on random maps, cell sizes,
    /// radii and tile sizes (one tile, many tiles, kernel wider than a tile).
    #[test]
    fn fft_potential_matches_direct(
        rows in 2usize..45, cols in 2usize..45, seed in any::<u64>(),
        dx in 0.5f64..2.0, dy in 0.5f64..2.0, rho_obs_m in 0.5f64..12.0, rho_und_m in 0.5f64..6.0,
        tile_pow in 3u32..6, density in 0.0f64..0.2,
    ) {
        let shape = GridShape::new(rows, cols);
        let cell = CellSize::new(dx, dy).unwrap();
        let p = CostParams { rho_obs_m, rho_und_m, ..CostParams::default() };
        let mut rng = SplitMix64::new(seed);
        let imp: Vec<bool> = (0..shape.len()).map(|_| rng.next_f64() < density).collect();
        let und: Vec<bool> = imp.iter().map(|&b| !b && rng.next_f64() < density).collect();
        let (mut fast, mut slow) = (vec![f64::NAN; shape.len()], vec![f64::NAN; shape.len()]);
        compute_potential(shape, cell, &imp, &und, &p, PotentialMethod::Fft { tile: 1 << tile_pow }, &mut fast);
        compute_potential(shape, cell, &imp, &und, &p, PotentialMethod::Direct, &mut slow);
        for (f, s) in fast.iter().zip(&slow) {
            prop_assert!((f - s).abs() <= 1e-6 && *f >= 0.0, "{} vs {}", f, s);
        }
        if imp.iter().chain(&und).all(|&b| !b) {
            prop_assert!(fast.iter().all(|&v| v == 0.0));
        }
    }
}
