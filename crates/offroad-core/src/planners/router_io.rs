//! A [`Router`]'s landmarks on disk, checked on load against the terrain
//! and the graph options they were computed for. Layout (version 1, all
//! little-endian):
//!
//! | offset | bytes | field |
//! |---|---|---|
//! | 0 | 8 | magic `OFFROADR` |
//! | 8 | 4 | version `u32` = 1 |
//! | 12 | 4 | landmark count `K` `u32` |
//! | 16 | 8 + 8 | rows, cols `u64` |
//! | 32 | 8 + 8 | cell size dx, dy `f64` (metres) |
//! | 48 | 8 | fingerprint of the six layers (and the gradient when heading limits are on) `u64` |
//! | 56 | 8 | fingerprint of the graph options below `u64` |
//! | 64 | 8 | `risk_weight` `f64` |
//! | 72 | 8 | move count (8 or 24) `u64` |
//! | 80 | 8 | `inflate_by_vehicle` 0/1 `u64` |
//! | 88 | 8 | required clearance, metres (0 without inflation) `f64` |
//! | 96 | 8 × 4 | max pitch up, max pitch down, max roll (percent, NaN = none), roll penalty `f64` |
//! | 128 | 8 | `B`: cells blocked by `Router::block` since construction `u64` |
//! | 136 | 16 K | landmark cells, (row, col) `u64` pairs |
//! | … | 8 B | blocked cells, row-major indices `u64` |
//! | … | 4 · rows · cols · 2K | distances `f32`, cell-major: per cell `d(L_i, v)` for `i < K`, then `d(v, L_i)`, each rounded up (see `landmarks`) |
//!
//! The fingerprints are 64-bit FNV-1a-style hashes over the 8-byte words of
//! the layers (bits of each `f64`, 0/1 of each mask cell) and of the option
//! fields; a load recomputes both and names the first field that differs.

use std::io::{BufReader, BufWriter, Read, Write};
use std::path::Path;

use super::landmarks::Landmarks;
use super::router::Router;
use super::types::{OptimalNeighbourhood, PlanOptions};
use crate::error::{invalid, Result};
use crate::heading::Gradient;
use crate::params::Vehicle;
use crate::terrain::TerrainView;

const MAGIC: &[u8; 8] = b"OFFROADR";
const VERSION: u32 = 1;

/// A word-wise FNV-1a hash.
struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
    fn word(&mut self, w: u64) {
        self.0 = (self.0 ^ w).wrapping_mul(0x0000_0100_0000_01b3);
    }
    fn floats(&mut self, v: &[f64]) {
        self.word(v.len() as u64);
        for x in v {
            self.word(x.to_bits());
        }
    }
}

/// The fingerprint of the layers a router's graph reads.
pub(super) fn layers_fingerprint(view: &TerrainView<'_>, gradient: Option<Gradient<'_>>) -> u64 {
    let mut h = Fnv::new();
    for layer in [view.elevation, view.theta, view.surface_cost, view.slope_penalty, view.potential] {
        h.floats(layer);
    }
    for &b in view.impassable {
        h.word(u64::from(b));
    }
    if let Some(g) = gradient {
        h.floats(g.east);
        h.floats(g.north);
    }
    h.0
}

/// The graph options as named words (what a load compares).
fn option_fields(opts: &PlanOptions, vehicle: &Vehicle) -> [(&'static str, u64); 8] {
    let lim = vehicle.heading_limits();
    let pct = |p: Option<f64>| p.unwrap_or(f64::NAN).to_bits();
    let clearance = if opts.inflate_by_vehicle { vehicle.required_clearance_m() } else { 0.0 };
    let moves = match opts.optimal_neighbourhood {
        OptimalNeighbourhood::TwentyFour => 24,
        OptimalNeighbourhood::Eight => 8,
    };
    [
        ("risk_weight", opts.risk_weight.to_bits()),
        ("optimal_neighbourhood", moves),
        ("inflate_by_vehicle", u64::from(opts.inflate_by_vehicle)),
        ("the vehicle's required clearance", clearance.to_bits()),
        ("max_pitch_up_percent", pct(lim.max_pitch_up_percent)),
        ("max_pitch_down_percent", pct(lim.max_pitch_down_percent)),
        ("max_roll_percent", pct(lim.max_roll_percent)),
        ("roll_penalty", lim.roll_penalty.to_bits()),
    ]
}

fn options_fingerprint(fields: &[(&str, u64)]) -> u64 {
    let mut h = Fnv::new();
    for &(_, w) in fields {
        h.word(w);
    }
    h.0
}

fn io(path: &Path, e: &std::io::Error) -> crate::OffroadError {
    invalid(format!("router file {}: {e}", path.display()))
}

impl Router {
    /// Writes the landmarks to `path` (the layout of the module notes; the
    /// caller makes it atomic).
    ///
    /// # Errors
    /// `InvalidInput` on an I/O error.
    pub fn save(&self, path: &Path) -> Result<()> {
        let file = std::fs::File::create(path).map_err(|e| io(path, &e))?;
        let mut w = BufWriter::with_capacity(1 << 20, file);
        let shape = self.layers.shape;
        let marks = self.landmarks();
        let k = marks.cells().len();
        let fields = option_fields(&self.opts, &self.vehicle);
        let mut head = Vec::with_capacity(136);
        head.extend_from_slice(MAGIC);
        head.extend_from_slice(&VERSION.to_le_bytes());
        head.extend_from_slice(&u32::try_from(k).map_err(|_| invalid("too many landmarks"))?.to_le_bytes());
        for word in [
            shape.rows as u64,
            shape.cols as u64,
            self.layers.cell.dx.to_bits(),
            self.layers.cell.dy.to_bits(),
        ] {
            head.extend_from_slice(&word.to_le_bytes());
        }
        head.extend_from_slice(&self.fingerprint().to_le_bytes());
        head.extend_from_slice(&options_fingerprint(&fields).to_le_bytes());
        for &(_, word) in &fields {
            head.extend_from_slice(&word.to_le_bytes());
        }
        head.extend_from_slice(&(self.blocked.len() as u64).to_le_bytes());
        let cells = marks.cells().iter().flat_map(|&(r, c)| [r as u64, c as u64]);
        let words: Vec<u64> = cells.chain(self.blocked.iter().map(|&o| o as u64)).collect();
        for x in &words {
            head.extend_from_slice(&x.to_le_bytes());
        }
        w.write_all(&head).map_err(|e| io(path, &e))?;
        let (stride, raw) = (marks.stride(), marks.raw());
        let mut buf = Vec::with_capacity(8 * k);
        for v in 0..shape.len() {
            buf.clear();
            let row = &raw[v * stride..(v + 1) * stride];
            let (fwd, bwd) = row.split_at(stride / 2);
            for x in fwd[..k].iter().chain(&bwd[..k]) {
                buf.extend_from_slice(&x.to_le_bytes());
            }
            w.write_all(&buf).map_err(|e| io(path, &e))?;
        }
        w.flush().map_err(|e| io(path, &e))
    }

    /// Reads a router saved by [`Router::save`] for the same terrain
    /// (`view`, `gradient`), options and vehicle, and re-applies the cells
    /// it had blocked.
    ///
    /// # Errors
    /// `InvalidInput` naming what differs (not a router file, version,
    /// shape, cell size, layers, an option), or a short file; as
    /// [`Router::new`].
    pub fn load(
        path: &Path,
        view: &TerrainView<'_>,
        gradient: Option<Gradient<'_>>,
        opts: &PlanOptions,
        vehicle: &Vehicle,
    ) -> Result<Router> {
        let file = std::fs::File::open(path).map_err(|e| io(path, &e))?;
        let mut r = BufReader::with_capacity(1 << 20, file);
        let mut word = || -> Result<u64> {
            let mut b = [0u8; 8];
            r.read_exact(&mut b).map_err(|e| io(path, &e))?;
            Ok(u64::from_le_bytes(b))
        };
        let head = word()?;
        if head.to_le_bytes() != *MAGIC {
            return Err(invalid(format!("{} is not an offroad router file (bad magic)", path.display())));
        }
        let vk = word()?;
        let (version, k) = ((vk & 0xffff_ffff) as u32, (vk >> 32) as usize);
        if version != VERSION {
            return Err(invalid(format!("router file version {version}, this offroad reads {VERSION}")));
        }
        let (rows, cols) = (word()? as usize, word()? as usize);
        if (rows, cols) != (view.shape.rows, view.shape.cols) {
            return Err(invalid(format!(
                "router file is for a map of {rows} x {cols} cells, the terrain has {} x {}",
                view.shape.rows, view.shape.cols
            )));
        }
        let (dx, dy) = (f64::from_bits(word()?), f64::from_bits(word()?));
        if dx.to_bits() != view.cell.dx.to_bits() || dy.to_bits() != view.cell.dy.to_bits() {
            return Err(invalid(format!(
                "router file is for cells of {dx} x {dy} m, the terrain's are {} x {} m",
                view.cell.dx, view.cell.dy
            )));
        }
        let grad = if vehicle.heading_limits().is_on() { gradient } else { None };
        let (layers_fp, options_fp) = (word()?, word()?);
        // The options first (a vehicle with heading limits also fingerprints the gradient).
        let fields = option_fields(opts, vehicle);
        for &(name, want) in &fields {
            if word()? != want {
                return Err(invalid(format!("router file was built with another {name}")));
            }
        }
        if options_fp != options_fingerprint(&fields) {
            return Err(invalid("router file: the options' fingerprint differs"));
        }
        if layers_fp != layers_fingerprint(view, grad) {
            return Err(invalid(
                "router file was built for other terrain layers (the layers' fingerprint differs)",
            ));
        }
        let b = word()? as usize;
        let n = view.shape.len();
        let mut cells = Vec::with_capacity(k);
        for _ in 0..k {
            cells.push((word()? as usize, word()? as usize));
        }
        let mut mask = vec![false; n];
        for _ in 0..b {
            let o = word()? as usize;
            *mask.get_mut(o).ok_or_else(|| invalid("router file: a blocked cell outside the map"))? = true;
        }
        if cells.iter().any(|&(r, c)| r >= rows || c >= cols) {
            return Err(invalid("router file: a landmark outside the map"));
        }
        let mut bytes = vec![0u8; 4 * n * 2 * k];
        r.read_exact(&mut bytes).map_err(|e| io(path, &e))?;
        let dist: Vec<f32> =
            bytes.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
        let mut router = Router::new(view, gradient, opts, vehicle, 0)?;
        router.marks = Landmarks::from_parts(view.shape, cells, &dist)?;
        (router.slack, router.top) = (router.marks.rounding_slack(), router.marks.top());
        if b > 0 {
            router.block(&mask)?;
        }
        Ok(router)
    }
}
