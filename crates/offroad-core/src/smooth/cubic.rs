//! Cubic Bézier curves (D12): evaluation, derivatives, signed curvature, and
//! dense sampling; plus [`Track`], the growing list of output samples that both
//! smoothers append their pieces to.

use crate::geom::Point;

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

    /// Number of equal parameter steps that keeps consecutive samples at most
    /// `spacing_m` apart: the speed is bounded by `3·max |P_{i+1} − P_i|`.
    pub fn steps_for(&self, spacing_m: f64) -> usize {
        let leg = |i: usize| (self.p[i + 1].0 - self.p[i].0).hypot(self.p[i + 1].1 - self.p[i].1);
        let vmax = 3.0 * leg(0).max(leg(1)).max(leg(2));
        // Saturate far below usize::MAX: callers refuse paths with more than
        // MAX_SAMPLES samples before sampling, this only keeps a stray call finite.
        ((vmax / spacing_m).ceil().min(super::MAX_SAMPLES) as usize).max(1)
    }

    /// Samples at `t = j/n`, `j = 0..=n`, with `n` from [`CubicBezier::steps_for`].
    pub(crate) fn sample(&self, spacing_m: f64) -> Vec<Sample> {
        let n = self.steps_for(spacing_m);
        (0..=n)
            .map(|j| {
                let t = j as f64 / n as f64;
                Sample { p: self.point(t), heading: self.heading(t), kappa: self.curvature(t) }
            })
            .collect()
    }
}

/// One dense output sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Sample {
    pub p: Point,
    pub heading: f64,
    pub kappa: f64,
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
        Self { samples: vec![Sample { p, heading, kappa: 0.0 }], spans: Vec::new() }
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
