//! Times `build_terrain` on a synthetic DEM and reports peak memory.
//!
//! `cargo run --release --example terrain_bench -- 4096 [runs]`
//! prints one line per run: side, wall and CPU seconds, peak RSS bytes per cell (Linux
//! `VmHWM`, which includes the DEM itself and the process baseline).

use offroad_core::rng::SplitMix64;
use offroad_core::{build_terrain, CellSize, CostParams, GridShape, TerrainInput};
use std::time::Instant;

fn peak_rss_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// User + system CPU seconds of this process so far (Linux `/proc/self/stat`,
/// 100 ticks per second).
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let after_name = stat.rsplit(')').next().unwrap_or("");
    let fields: Vec<&str> = after_name.split_whitespace().collect();
    let tick = |i: usize| fields.get(i).and_then(|f| f.parse::<f64>().ok()).unwrap_or(f64::NAN);
    // Fields 14 (utime) and 15 (stime) of stat(5); `after_name` starts at field 3.
    (tick(11) + tick(12)) / 100.0
}

fn main() {
    let mut args = std::env::args().skip(1);
    let side: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(1024);
    let runs: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(1);
    let shape = GridShape::new(side, side);
    let mut rng = SplitMix64::new(1);
    // Rolling hills (steep enough in places to be impassable) plus noise
    // (some cells undulating) and a sprinkle of obstacles.
    let elevation: Vec<f64> = (0..shape.len())
        .map(|i| {
            let (r, c) = ((i / side) as f64, (i % side) as f64);
            let rough = if (r / 200.0).sin() > 0.7 { 3.0 } else { 0.8 };
            8.0 * (r / 23.0).sin() * (c / 31.0).cos() + rough * rng.next_f64()
        })
        .collect();
    let obstacles: Vec<bool> = (0..shape.len()).map(|_| rng.next_f64() < 0.002).collect();
    let input = TerrainInput {
        shape,
        cell: CellSize::square(1.0).expect("valid cell"),
        elevation: &elevation,
        surface: None,
        rolling_resistance: None,
        obstacles: Some(&obstacles),
    };
    let params = CostParams::default();
    if std::env::var_os("STAGES").is_some() {
        stages(shape, input.cell, &elevation, &obstacles);
    }
    for _ in 0..runs {
        let (t0, c0) = (Instant::now(), cpu_seconds());
        let t = build_terrain(&input, &params, 7).expect("valid input");
        let secs = t0.elapsed().as_secs_f64();
        let cpu = cpu_seconds() - c0;
        let imp = t.impassable.iter().filter(|&&b| b).count();
        let und = t.undulating.iter().filter(|&&b| b).count();
        let rss = peak_rss_bytes().map_or(f64::NAN, |b| b as f64 / shape.len() as f64);
        println!(
            "side {side}: {secs:.3} s wall, {cpu:.2} s cpu, peak RSS {rss:.1} B/cell, impassable {imp}, undulating {und}, estimate {} B",
            offroad_core::terrain::estimate_bytes(shape)
        );
    }
}

/// Per-stage times (seconds) of the public building blocks, for profiling.
fn stages(shape: GridShape, cell: CellSize, elevation: &[f64], obstacles: &[bool]) {
    use offroad_core::terrain::{slope, undulation, PotentialMethod};
    let n = shape.len();
    let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
    let t0 = Instant::now();
    slope::compute_slope(shape, cell, elevation, offroad_core::SlopeMethod::Paper, &mut a, &mut b);
    let t1 = Instant::now();
    undulation::compute_undulation(shape, cell, elevation, &mut a, &mut b);
    let t2 = Instant::now();
    let und: Vec<bool> = a.iter().map(|&s| s > 0.5).collect();
    let t3 = Instant::now();
    offroad_core::terrain::compute_potential(
        shape,
        cell,
        obstacles,
        &und,
        &CostParams::default(),
        PotentialMethod::Auto,
        &mut a,
    );
    let t4 = Instant::now();
    println!(
        "stages: slope {:.3} s, undulation {:.3} s, masks {:.3} s, potential {:.3} s",
        (t1 - t0).as_secs_f64(),
        (t2 - t1).as_secs_f64(),
        (t3 - t2).as_secs_f64(),
        (t4 - t3).as_secs_f64()
    );
}
