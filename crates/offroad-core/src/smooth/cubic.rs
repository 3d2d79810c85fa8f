//! Cubic Bézier curves (D12): evaluation, derivatives, signed curvature, its
//! exact maximum ([`CubicBezier::max_abs_curvature`]), and sampling; plus
//! [`Track`], the growing list of output samples that both smoothers append
//! their pieces to.
//!
//! A piece is sampled at parameters chosen so that consecutive samples are at
//! most `sample_spacing_m` apart *and* the tangent turns by at most
//! [`MAX_TURN_PER_SAMPLE_RAD`] between them, both bounded rigorously on each
//! step (so straight pieces get only the spacing, and curves as many samples
//! as their bending needs, where it bends).
//! Each sample also carries what the checks need to hold *between* samples:
//! the exact largest `|κ|` of the curve since the previous sample and a
//! bound on how far the curve strays from the chord between them.

use super::poly;
use crate::geom::Point;

/// Largest turn of the tangent between consecutive samples of a curve
/// piece, radians (2°): a curve of radius `R` is sampled at most `R·2°`
/// apart (0.23 m on the 6.7 m radius of the default vehicle's `κ_max`), the
/// chord then stays within about `step·0.0044` of the curve, and the
/// discrete curvature of the samples within 0.005 % of the curve's.
pub const MAX_TURN_PER_SAMPLE_RAD: f64 = std::f64::consts::PI / 90.0;

/// Most parts one interval is split into at a time, and (twice this) the
/// budget of extra samples the turn criterion may add to one piece: a piece
/// bending more sharply than that is refused by the curvature check anyway
/// (only cusps, never part of a feasible path, reach it).
const MAX_TURN_STEPS: f64 = 4096.0;

/// Deepest recursion of [`CubicBezier::sample`]'s splitting (each level at
/// least halves the intervals it splits; only the neighbourhood of a cusp
/// goes this deep).
const MAX_SPLIT_DEPTH: u32 = 24;

/// Where a cubic's `|κ|` can peak: the parameters in `(0, 1)` where `κ'`
/// changes sign, and whether the speed vanishes somewhere (a cusp, where
/// `|κ|` is unbounded).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Extrema {
    crit: Vec<f64>,
    cusp: Option<f64>,
    max: f64,
}

impl Extrema {
    /// The largest `|κ|` on `[0, 1]` (`∞` at a cusp).
    pub fn max(&self) -> f64 {
        self.max
    }
}

/// A planar cubic Bézier curve `B(t) = Σ C(3,i)·(1−t)^{3−i}·t^i·P_i`, `t ∈ [0, 1]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CubicBezier {
    /// Control points `P0…P3` in the local metric frame (metres).
    pub p: [Point; 4],
}

impl CubicBezier {
    /// The straight segment `a → b` at uniform speed (control points at thirds).
    pub fn line(a: Point, b: Point) -> Self {
        let at = |t: f64| (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
        Self { p: [a, at(1.0 / 3.0), at(2.0 / 3.0), b] }
    }

    /// The point `B(t)`.
    pub fn point(&self, t: f64) -> Point {
        let s = 1.0 - t;
        let w = [s * s * s, 3.0 * s * s * t, 3.0 * s * t * t, t * t * t];
        let [a, b, c, d] = self.p;
        (w[0] * a.0 + w[1] * b.0 + w[2] * c.0 + w[3] * d.0, w[0] * a.1 + w[1] * b.1 + w[2] * c.1 + w[3] * d.1)
    }

    /// The first derivative `B'(t)`.
    pub fn derivative(&self, t: f64) -> Point {
        let s = 1.0 - t;
        let [a, b, c, d] = self.p;
        let w = [3.0 * s * s, 6.0 * s * t, 3.0 * t * t];
        (
            w[0] * (b.0 - a.0) + w[1] * (c.0 - b.0) + w[2] * (d.0 - c.0),
            w[0] * (b.1 - a.1) + w[1] * (c.1 - b.1) + w[2] * (d.1 - c.1),
        )
    }

    /// The second derivative `B''(t)`.
    pub fn second_derivative(&self, t: f64) -> Point {
        let [a, b, c, d] = self.p;
        let s = 1.0 - t;
        (
            6.0 * s * (c.0 - 2.0 * b.0 + a.0) + 6.0 * t * (d.0 - 2.0 * c.0 + b.0),
            6.0 * s * (c.1 - 2.0 * b.1 + a.1) + 6.0 * t * (d.1 - 2.0 * c.1 + b.1),
        )
    }

    /// Signed curvature `κ = (x'y'' − y'x'') / |B'|³`, 1/m; positive turns left
    /// (counter-clockwise, x east and y north). 0 where the speed vanishes.
    pub fn curvature(&self, t: f64) -> f64 {
        let (d1, d2) = (self.derivative(t), self.second_derivative(t));
        let speed = d1.0.hypot(d1.1);
        if speed < 1e-12 {
            return 0.0;
        }
        (d1.0 * d2.1 - d1.1 * d2.0) / (speed * speed * speed)
    }

    /// Heading `atan2(y', x')`, radians (0 = east, π/2 = north).
    pub fn heading(&self, t: f64) -> f64 {
        let d = self.derivative(t);
        if d.0.hypot(d.1) < 1e-12 {
            let (a, b) = (self.p[0], self.p[3]);
            return (b.1 - a.1).atan2(b.0 - a.0);
        }
        d.1.atan2(d.0)
    }

    /// `3·max |P_{i+1} − P_i|`, an upper bound on the speed `|B'(t)|` (the
    /// hodograph lies in the convex hull of its control points).
    fn speed_bound(&self) -> f64 {
        let leg = |i: usize| (self.p[i + 1].0 - self.p[i].0).hypot(self.p[i + 1].1 - self.p[i].1);
        3.0 * leg(0).max(leg(1)).max(leg(2))
    }

    /// Number of equal parameter steps that keeps consecutive samples at most
    /// `spacing_m` apart: the speed is bounded by `3·max |P_{i+1} − P_i|`.
    pub fn steps_for(&self, spacing_m: f64) -> usize {
        // Saturate far below usize::MAX: callers refuse paths with more than
        // MAX_SAMPLES samples before sampling, this only keeps a stray call finite.
        ((self.speed_bound() / spacing_m).ceil().min(super::MAX_SAMPLES) as usize).max(1)
    }

    /// Number of parameter steps of [`CubicBezier::sample`]: as few as keep
    /// every step at most `spacing_m` long and its tangent turning by at most
    /// [`MAX_TURN_PER_SAMPLE_RAD`] (both bounded rigorously on each step from
    /// the hodograph's control points there, see [`CubicBezier::sample`]).
    pub fn sample_steps(&self, spacing_m: f64) -> usize {
        self.sample_params(spacing_m, self.max_abs_curvature()).len() - 1
    }

    /// The hodograph's control points on `[t0, t1]`: `B'` restricted to that
    /// interval is the quadratic Bézier of these three vectors (its blossom
    /// at `(t0, t0)`, `(t0, t1)`, `(t1, t1)`), so `B'(t)` lies in their convex
    /// hull there.
    fn hodograph_on(&self, t0: f64, t1: f64) -> [Point; 3] {
        let [p0, p1, p2, p3] = self.p;
        let h = |u: Point, v: Point| (3.0 * (v.0 - u.0), 3.0 * (v.1 - u.1));
        let (h0, h1, h2) = (h(p0, p1), h(p1, p2), h(p2, p3));
        let blossom = |u: f64, v: f64| {
            let (a, b, c) = ((1.0 - u) * (1.0 - v), (1.0 - u) * v + u * (1.0 - v), u * v);
            (a * h0.0 + b * h1.0 + c * h2.0, a * h0.1 + b * h1.1 + c * h2.1)
        };
        [blossom(t0, t0), blossom(t0, t1), blossom(t1, t1)]
    }

    /// The parameters `0 = t_0 < … < t_n = 1` of the samples: `[0, 1]` is
    /// split, recursively, into as many equal parts as the larger of two
    /// rigorous bounds asks for on it, (length bound) / `spacing_m` and
    /// (turn bound) / [`MAX_TURN_PER_SAMPLE_RAD`], until both hold on every
    /// part. On `[t0, t1]` the arc length is at most `(t1 − t0)·max |q_i|` and
    /// the tangent turns by at most the smaller of the angle the three
    /// hodograph control vectors `q_i` there span (when they lie in an open
    /// half-plane) and `max_kappa` times that length bound: so a
    /// straight piece gets its spacing, a curve the samples its bending needs
    /// where it bends. (A piece whose hodograph passes near 0, a cusp, has no
    /// finite turn bound; it gets the spacing alone, within a budget.)
    fn sample_params(&self, spacing_m: f64, max_kappa: f64) -> Vec<f64> {
        let budget = self.steps_for(spacing_m) + 2 * MAX_TURN_STEPS as usize;
        let mut out = vec![0.0];
        let limits = Split { spacing_m, max_kappa, budget };
        self.split(0.0, 1.0, &limits, 0, &mut out);
        out
    }

    fn split(&self, t0: f64, t1: f64, lim: &Split, depth: u32, out: &mut Vec<f64>) {
        let q = self.hodograph_on(t0, t1);
        let norm = |v: Point| v.0.hypot(v.1);
        let length = (t1 - t0) * norm(q[0]).max(norm(q[1])).max(norm(q[2]));
        // A relative 1e-12 off each count, so that a part of exactly the spacing
        // (or the turn) is not split again over rounding.
        let parts = |x: f64| (x * (1.0 - 1e-12)).ceil();
        let by_length = parts(length / lim.spacing_m);
        let turn = cone_angle(&q).min(lim.max_kappa * length);
        let by_turn = parts(turn / MAX_TURN_PER_SAMPLE_RAD);
        // No turn bound (the hodograph's hull reaches round the origin): halve.
        let k = if by_turn.is_finite() { by_length.max(by_turn) } else { by_length.max(2.0) };
        if k <= 1.0 {
            out.push(t1);
            return;
        }
        let refine = depth < MAX_SPLIT_DEPTH && out.len() + (k as usize) < lim.budget;
        // Out of refinement (a cusp, the budget spent): equal parts by length only.
        let k = if refine { k.min(MAX_TURN_STEPS) } else { by_length.clamp(1.0, super::MAX_SAMPLES) };
        let n = k as usize;
        for j in 0..n {
            let (a, b) = (t0 + (t1 - t0) * j as f64 / n as f64, t0 + (t1 - t0) * (j + 1) as f64 / n as f64);
            let b = if j + 1 == n { t1 } else { b };
            if refine {
                self.split(a, b, lim, depth + 1, out);
            } else {
                out.push(b);
            }
        }
    }

    /// The coefficients (increasing powers of `t`) of the hodograph
    /// `B'(t) = c + b·t + a·t²`, as `[c, b, a]`.
    fn hodograph(&self) -> [Point; 3] {
        let [p0, p1, p2, p3] = self.p;
        let h = |u: Point, v: Point| (3.0 * (v.0 - u.0), 3.0 * (v.1 - u.1));
        let (h0, h1, h2) = (h(p0, p1), h(p1, p2), h(p2, p3));
        [h0, (2.0 * (h1.0 - h0.0), 2.0 * (h1.1 - h0.1)), (h0.0 - 2.0 * h1.0 + h2.0, h0.1 - 2.0 * h1.1 + h2.1)]
    }

    /// Where `|κ|` can peak and how high it gets, exactly: `κ = N/D^{3/2}`
    /// with `N = B'×B''` (a quadratic) and `D = |B'|²` (a quartic), so the
    /// interior extrema of `κ` are the sign changes of the quintic
    /// `2N'D − 3ND'` ([`poly::roots_01`], no sampling); `|κ|` peaks at one
    /// of them or at an end. A speed below `1e-9` of [`Self::speed_bound`]
    /// anywhere is a cusp (`|κ|` unbounded there).
    pub(crate) fn extrema(&self) -> Extrema {
        let [c, b, a] = self.hodograph();
        let cross = |u: Point, v: Point| u.0 * v.1 - u.1 * v.0;
        let dot = |u: Point, v: Point| u.0 * v.0 + u.1 * v.1;
        let n = [cross(c, b), 2.0 * cross(c, a), -cross(a, b)];
        let d = [dot(c, c), 2.0 * dot(b, c), dot(b, b) + 2.0 * dot(a, c), 2.0 * dot(a, b), dot(a, a)];
        let vmax = self.speed_bound();
        // The slowest point: an end or a root of D'.
        let mut slow = (poly::eval(&d, 0.0), 0.0);
        for t in poly::roots_01(&poly::derivative(&d)).into_iter().chain([1.0]) {
            let v = poly::eval(&d, t);
            if v < slow.0 {
                slow = (v, t);
            }
        }
        if slow.0 <= (1e-9 * vmax).powi(2) {
            return Extrema { crit: Vec::new(), cusp: Some(slow.1), max: f64::INFINITY };
        }
        let p = poly::combine(
            2.0,
            &poly::mul(&poly::derivative(&n), &d),
            -3.0,
            &poly::mul(&n, &poly::derivative(&d)),
        );
        let crit = poly::roots_01(&p);
        let max = crit.iter().chain(&[0.0, 1.0]).map(|&t| self.curvature(t).abs()).fold(0.0, f64::max);
        Extrema { crit, cusp: None, max }
    }

    /// The largest `|κ(t)|` over `t ∈ [0, 1]`, exact to rounding (not
    /// sampled: see [`Self::extrema`]); `∞` when the speed vanishes.
    pub fn max_abs_curvature(&self) -> f64 {
        self.extrema().max
    }

    /// An upper bound on the distance between the curve on `[t0, t1]` and
    /// the chord `B(t0) → B(t1)`: `(t1 − t0)²/8 · max |B''|` (the error of
    /// linear interpolation; `|B''|` is linear in `t`, so its maximum is at
    /// an end).
    pub fn chord_deviation_bound(&self, t0: f64, t1: f64) -> f64 {
        let norm = |v: Point| v.0.hypot(v.1);
        let acc = norm(self.second_derivative(t0)).max(norm(self.second_derivative(t1)));
        (t1 - t0).powi(2) / 8.0 * acc
    }

    /// The samples: consecutive samples at most `spacing_m` apart along the
    /// curve, with the tangent turning by at most [`MAX_TURN_PER_SAMPLE_RAD`]
    /// between them ([`CubicBezier::sample_steps`]).
    pub(crate) fn sample(&self, spacing_m: f64) -> Vec<Sample> {
        self.sample_with(spacing_m, &self.extrema())
    }

    /// [`CubicBezier::sample`] with the curve's [`Extrema`] already known.
    pub(crate) fn sample_with(&self, spacing_m: f64, ext: &Extrema) -> Vec<Sample> {
        let params = self.sample_params(spacing_m, ext.max);
        let mut crit = ext.crit.iter().copied().peekable();
        let mut out = Vec::with_capacity(params.len());
        let mut prev_t = 0.0;
        let mut prev_kappa = 0.0f64;
        for (j, &t) in params.iter().enumerate() {
            let kappa = self.curvature(t);
            let (seg_kappa, dev) = if j == 0 {
                (kappa.abs(), 0.0)
            } else {
                let mut m = prev_kappa.abs().max(kappa.abs());
                while let Some(&c) = crit.peek() {
                    if c > t {
                        break;
                    }
                    m = m.max(self.curvature(c).abs());
                    crit.next();
                }
                if ext.cusp.is_some_and(|c| c >= prev_t && c <= t) {
                    m = f64::INFINITY;
                }
                (m, self.chord_deviation_bound(prev_t, t))
            };
            out.push(Sample { p: self.point(t), heading: self.heading(t), kappa, seg_kappa, dev });
            prev_t = t;
            prev_kappa = kappa;
        }
        out
    }
}

/// The limits of [`CubicBezier::sample`]'s splitting.
struct Split {
    spacing_m: f64,
    max_kappa: f64,
    budget: usize,
}

/// The angle spanned by the directions of `q` when they lie in an open
/// half-plane (then the convex hull of `q` misses the origin, and every
/// vector of that hull points within this angle); `∞` otherwise.
fn cone_angle(q: &[Point; 3]) -> f64 {
    let base = q[0];
    if base.0.hypot(base.1) == 0.0 {
        return f64::INFINITY;
    }
    let (mut lo, mut hi) = (0.0f64, 0.0f64);
    for v in &q[1..] {
        if v.0.hypot(v.1) == 0.0 {
            return f64::INFINITY;
        }
        let a = (base.0 * v.1 - base.1 * v.0).atan2(base.0 * v.0 + base.1 * v.1);
        lo = lo.min(a);
        hi = hi.max(a);
    }
    let span = hi - lo;
    if span < std::f64::consts::PI * (1.0 - 1e-9) {
        span
    } else {
        f64::INFINITY
    }
}

/// One output sample, with what the checks need between it and the previous
/// sample of its piece.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Sample {
    pub p: Point,
    pub heading: f64,
    pub kappa: f64,
    /// The largest `|κ|` of the curve from the previous sample to this one
    /// (both included), exact (0 on straight pieces; the sample's own `|κ|`
    /// on the first sample of a piece).
    pub seg_kappa: f64,
    /// Upper bound on the distance from the curve between the previous
    /// sample and this one to their chord, metres (0 on straight pieces).
    pub dev: f64,
}

/// A run of samples `first..=last` produced by one piece, with the cost per
/// metre of the polyline it replaces (the reference of the D12 cost check).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Span {
    pub first: usize,
    pub last: usize,
    pub ref_cost: f64,
}

/// Heading change below which two tangents count as equal (G1 joint).
pub(crate) const TANGENT_TOL_RAD: f64 = 1e-7;

/// Wraps an angle to `(−π, π]`.
pub(crate) fn wrap_angle(a: f64) -> f64 {
    let mut a = a % std::f64::consts::TAU;
    if a > std::f64::consts::PI {
        a -= std::f64::consts::TAU;
    } else if a <= -std::f64::consts::PI {
        a += std::f64::consts::TAU;
    }
    a
}

/// The output samples of a smoother, piece by piece.
#[derive(Debug, Clone, Default)]
pub(crate) struct Track {
    pub samples: Vec<Sample>,
    pub spans: Vec<Span>,
}

impl Track {
    /// A track holding the single start sample `p` with heading `heading`.
    pub fn start(p: Point, heading: f64) -> Self {
        Self { samples: vec![Sample { p, heading, kappa: 0.0, seg_kappa: 0.0, dev: 0.0 }], spans: Vec::new() }
    }

    /// Appends a piece whose first sample coincides with the current last one.
    /// The joint keeps the incoming piece's values; if the tangent jumps there
    /// the joint is a sharp corner and its curvature becomes `±∞` (D12: an
    /// unsmoothed corner is reported, never hidden).
    pub fn push(&mut self, piece: &[Sample], ref_cost: f64) {
        let Some(first) = piece.first() else { return };
        let joint = self.samples.len() - 1;
        let turn = wrap_angle(first.heading - self.samples[joint].heading);
        if turn.abs() > TANGENT_TOL_RAD {
            self.samples[joint].kappa = f64::INFINITY.copysign(turn);
        }
        self.samples.extend_from_slice(&piece[1..]);
        self.spans.push(Span { first: joint, last: self.samples.len() - 1, ref_cost });
    }

    /// The points of the samples `first..=last`.
    pub fn points(&self, first: usize, last: usize) -> Vec<Point> {
        self.samples[first..=last].iter().map(|s| s.p).collect()
    }
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact values are the point
mod tests {
    use super::*;
    use crate::rng::SplitMix64;

    /// `max |κ|` on a fine parameter grid, refined by a second grid around the
    /// best point of the first (a lower bound of the true maximum).
    fn dense_max(c: &CubicBezier, steps: u32) -> f64 {
        let h = 1.0 / f64::from(steps);
        let (mut best, mut at) = (0.0f64, 0.0);
        for j in 0..=steps {
            let t = f64::from(j) * h;
            let k = c.curvature(t).abs();
            if k > best {
                (best, at) = (k, t);
            }
        }
        for j in 0..=steps {
            let t = (at - h + 2.0 * h * f64::from(j) / f64::from(steps)).clamp(0.0, 1.0);
            best = best.max(c.curvature(t).abs());
        }
        best
    }

    fn random_cubic(rng: &mut SplitMix64, scale: f64) -> CubicBezier {
        let mut p = [(0.0, 0.0); 4];
        for q in &mut p {
            *q = (scale * rng.next_f64(), scale * rng.next_f64());
        }
        CubicBezier { p }
    }

    #[test]
    fn the_exact_maximum_is_attained_and_never_exceeded_by_a_dense_scan() {
        let mut rng = SplitMix64::new(11);
        let mut interior = 0;
        for _ in 0..400 {
            let c = random_cubic(&mut rng, 10.0);
            let ext = c.extrema();
            if ext.cusp.is_some() {
                continue;
            }
            let dense = dense_max(&c, 20_000);
            // The maximum is a value of |κ| at a candidate (so never above the truth)
            // and no finer scan finds more (so it is the truth, to rounding).
            assert!(dense <= ext.max() * (1.0 + 1e-9), "dense {dense} above exact {}", ext.max());
            assert!(ext.max() <= dense * (1.0 + 1e-7), "exact {} far above dense {dense}", ext.max());
            let ends = c.curvature(0.0).abs().max(c.curvature(1.0).abs());
            if ext.max() > ends * (1.0 + 1e-6) {
                interior += 1;
            }
        }
        assert!(interior > 50, "only {interior} cubics peak inside (0, 1)");
    }

    #[test]
    fn lines_have_no_curvature_and_a_cusp_is_unbounded() {
        let line = CubicBezier::line((0.0, 0.0), (30.0, -40.0));
        let ext = line.extrema();
        assert!(ext.max() < 1e-15 && ext.cusp.is_none(), "{ext:?}");
        // A cusp: the hodograph passes through 0 at t = 1/2.
        let cusp = CubicBezier { p: [(0.0, 0.0), (2.0, 2.0), (0.0, 2.0), (2.0, 0.0)] };
        assert_eq!(cusp.max_abs_curvature(), f64::INFINITY);
    }

    #[test]
    fn the_chord_deviation_bound_holds_on_random_cubics() {
        let mut rng = SplitMix64::new(5);
        for _ in 0..200 {
            let c = random_cubic(&mut rng, 20.0);
            let (t0, t1) = (0.5 * rng.next_f64(), 0.5 + 0.5 * rng.next_f64());
            let bound = c.chord_deviation_bound(t0, t1);
            let (a, b) = (c.point(t0), c.point(t1));
            let (ux, uy) = (b.0 - a.0, b.1 - a.1);
            let len2 = ux * ux + uy * uy;
            for j in 0..=200 {
                let p = c.point(t0 + (t1 - t0) * f64::from(j) / 200.0);
                let s = (((p.0 - a.0) * ux + (p.1 - a.1) * uy) / len2).clamp(0.0, 1.0);
                let d = (p.0 - a.0 - s * ux).hypot(p.1 - a.1 - s * uy);
                assert!(d <= bound * (1.0 + 1e-12) + 1e-12, "curve {d} m from its chord, bound {bound}");
            }
        }
    }

    #[test]
    fn samples_keep_the_spacing_and_the_turn_and_carry_the_peak_between_them() {
        let mut rng = SplitMix64::new(8);
        for _ in 0..100 {
            let c = random_cubic(&mut rng, 10.0);
            let ext = c.extrema();
            if ext.cusp.is_some() || ext.max() > 5.0 {
                continue; // the turn criterion is capped on such curves
            }
            let spacing = 0.5 + 3.0 * rng.next_f64();
            let s = c.sample_with(spacing, &ext);
            let params = c.sample_params(spacing, ext.max());
            let n = s.len() - 1;
            assert_eq!(params.len(), s.len());
            assert!(params[0] == 0.0 && params[n] == 1.0 && params.windows(2).all(|w| w[0] < w[1]));
            for j in 1..=n {
                let (a, b) = (s[j - 1], s[j]);
                let (t0, t1) = (params[j - 1], params[j]);
                assert_eq!(b.p, c.point(t1));
                // At most the spacing along the curve (so along the chord too).
                let arc: f64 = (1..=50)
                    .map(|k| {
                        let (u, v) =
                            (t0 + (t1 - t0) * f64::from(k - 1) / 50.0, t0 + (t1 - t0) * f64::from(k) / 50.0);
                        let (p, q) = (c.point(u), c.point(v));
                        (q.0 - p.0).hypot(q.1 - p.1)
                    })
                    .sum();
                assert!(arc <= spacing * (1.0 + 1e-9), "{arc} m between samples");
                assert!((b.p.0 - a.p.0).hypot(b.p.1 - a.p.1) <= spacing + 1e-12);
                // The tangent turns at most 2° between samples.
                let turn: f64 = (1..=50)
                    .map(|k| {
                        let (u, v) =
                            (t0 + (t1 - t0) * f64::from(k - 1) / 50.0, t0 + (t1 - t0) * f64::from(k) / 50.0);
                        wrap_angle(c.heading(v) - c.heading(u)).abs()
                    })
                    .sum();
                assert!(turn <= MAX_TURN_PER_SAMPLE_RAD * (1.0 + 1e-6), "turn {turn} between samples");
                // seg_kappa is the largest |κ| between the two samples.
                let scan = (0..=200)
                    .map(|k| c.curvature(t0 + (t1 - t0) * f64::from(k) / 200.0).abs())
                    .fold(0.0, f64::max);
                assert!(scan <= b.seg_kappa * (1.0 + 1e-9) && b.seg_kappa <= scan * (1.0 + 1e-3) + 1e-12);
                assert!(b.dev >= 0.0 && b.dev == c.chord_deviation_bound(t0, t1));
            }
            assert!(
                (s.iter().map(|x| x.seg_kappa).fold(0.0, f64::max) - ext.max()).abs() <= 1e-12 * ext.max()
            );
        }
    }

    #[test]
    fn samples_go_where_the_curve_bends() {
        // A line: exactly the spacing (uniform speed).
        let line = CubicBezier::line((0.0, 0.0), (100.0, 0.0));
        assert_eq!(line.sample_steps(2.0), 50);
        // A long piece that turns 90° near its start (the paper cubic of a corner):
        // the samples crowd where the tangent turns and thin out on the rest.
        let c = CubicBezier { p: [(0.0, 0.0), (40.0, 0.0), (0.0, 60.0), (0.0, 100.0)] };
        let s = c.sample(10.0);
        let gaps: Vec<f64> = s.windows(2).map(|w| (w[1].p.0 - w[0].p.0).hypot(w[1].p.1 - w[0].p.1)).collect();
        let (short, long) =
            (gaps.iter().copied().fold(f64::INFINITY, f64::min), gaps.iter().copied().fold(0.0, f64::max));
        assert!(long > 2.0 && short < long / 4.0, "gaps {short}..{long}");
        // Fewer than the uniform steps that the peak turn rate would need everywhere.
        let uniform =
            (c.max_abs_curvature() * 3.0 * 60f64.hypot(40.0) / MAX_TURN_PER_SAMPLE_RAD).ceil() as usize;
        assert!(s.len() - 1 < uniform / 2, "{} samples vs {uniform}", s.len() - 1);
    }

    #[test]
    fn a_peak_between_the_old_samples_is_caught() {
        // A flat S-bend whose quarter points (what equal-step sampling of a
        // short piece gives) turn gently while the curve bends 30 times harder
        // between them: |κ| ≤ 0.21 at t = 0, 1/4, …, 1, but 6.42 near t = 0.424.
        let c = CubicBezier { p: [(0.0, 0.0), (10.0, 0.0), (0.0, 1.0), (10.0, 1.0)] };
        let quarters = (0..=4).map(|j| c.curvature(f64::from(j) / 4.0).abs()).fold(0.0, f64::max);
        let exact = c.max_abs_curvature();
        assert!(quarters < 0.21 && (exact - 6.4237).abs() < 1e-3, "exact {exact}, quarters {quarters}");
        // Sampled at any spacing, the samples carry the peak between them.
        for spacing in [0.1, 2.5, 40.0] {
            let s = c.sample(spacing);
            let carried = s.iter().map(|x| x.seg_kappa).fold(0.0, f64::max);
            assert!((carried - exact).abs() <= 1e-12 * exact, "spacing {spacing}: {carried}");
        }
    }
}
