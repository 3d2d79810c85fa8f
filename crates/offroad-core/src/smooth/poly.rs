//! Real polynomials of low degree (coefficients in increasing powers) and
//! their sign-changing roots on `[0, 1]`: what the exact curvature maximum of
//! a cubic Bézier needs ([`super::cubic::CubicBezier::max_abs_curvature`]).
//!
//! The roots are isolated without sampling by the derivative cascade: between
//! two consecutive roots of `p'` (or an end of the interval) `p` is monotone,
//! so it has a root there exactly when its values at the two ends differ in
//! sign, and bisection finds it to the last bit. Roots where `p` touches zero
//! without changing sign are not reported (they are no extremum of anything
//! `p` is the derivative of).

/// `p(t)` by Horner's rule.
pub(crate) fn eval(p: &[f64], t: f64) -> f64 {
    p.iter().rev().fold(0.0, |acc, &c| acc * t + c)
}

/// The derivative of `p`.
pub(crate) fn derivative(p: &[f64]) -> Vec<f64> {
    p.iter().enumerate().skip(1).map(|(k, &c)| k as f64 * c).collect()
}

/// The product of `a` and `b`.
pub(crate) fn mul(a: &[f64], b: &[f64]) -> Vec<f64> {
    if a.is_empty() || b.is_empty() {
        return Vec::new();
    }
    let mut out = vec![0.0; a.len() + b.len() - 1];
    for (i, &x) in a.iter().enumerate() {
        for (j, &y) in b.iter().enumerate() {
            out[i + j] += x * y;
        }
    }
    out
}

/// `a·x + b·y` for polynomials `x`, `y` (of any lengths).
pub(crate) fn combine(a: f64, x: &[f64], b: f64, y: &[f64]) -> Vec<f64> {
    let n = x.len().max(y.len());
    (0..n).map(|k| a * x.get(k).copied().unwrap_or(0.0) + b * y.get(k).copied().unwrap_or(0.0)).collect()
}

/// The root of the monotone `p` between `lo` and `hi`, where `p(lo)` and
/// `p(hi)` have opposite signs, by bisection to the last representable bit.
fn bisect(p: &[f64], mut lo: f64, mut hi: f64) -> f64 {
    let negative_at_lo = eval(p, lo) < 0.0;
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        let v = eval(p, mid);
        if v == 0.0 {
            return mid;
        }
        if (v < 0.0) == negative_at_lo {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The roots of `p` in `(0, 1)`, ascending: every root where `p` changes
/// sign (to the last bit), and any exact zero at a root of `p'` (a multiple
/// root; harmless to the callers, which only evaluate candidates).
pub(crate) fn roots_01(p: &[f64]) -> Vec<f64> {
    let mut len = p.len();
    while len > 0 && p[len - 1] == 0.0 {
        len -= 1;
    }
    let p = &p[..len];
    if p.len() <= 1 {
        return Vec::new();
    }
    let crit = roots_01(&derivative(p));
    let mut knots = Vec::with_capacity(crit.len() + 2);
    knots.push(0.0);
    knots.extend(crit);
    knots.push(1.0);
    let mut out: Vec<f64> = Vec::new();
    for w in knots.windows(2) {
        let (u, v) = (w[0], w[1]);
        let (fu, fv) = (eval(p, u), eval(p, v));
        if fu == 0.0 {
            out.push(u);
        } else if fu * fv < 0.0 {
            out.push(bisect(p, u, v));
        }
    }
    out.retain(|&t| t > 0.0 && t < 1.0);
    out.dedup();
    out
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact values are the point
mod tests {
    use super::*;

    #[test]
    fn roots_of_products_of_linear_factors() {
        // (t − 0.2)(t − 0.5)(t − 0.9)
        let p = mul(&mul(&[-0.2, 1.0], &[-0.5, 1.0]), &[-0.9, 1.0]);
        let r = roots_01(&p);
        assert_eq!(r.len(), 3);
        for (got, want) in r.iter().zip([0.2, 0.5, 0.9]) {
            assert!((got - want).abs() < 1e-15, "{got} vs {want}");
        }
        // A double root does not change sign: (t − 0.3)² (t − 0.7) has one
        // sign change, and 0.3 is reported only if it is hit exactly.
        let q = mul(&mul(&[-0.3, 1.0], &[-0.3, 1.0]), &[-0.7, 1.0]);
        let r = roots_01(&q);
        assert!((r.last().unwrap() - 0.7).abs() < 1e-15, "{r:?}");
        assert!(r.iter().all(|t| (t - 0.3).abs() < 1e-7 || (t - 0.7).abs() < 1e-15), "{r:?}");
        // A triple root does: (t − 0.4)³
        let c = mul(&mul(&[-0.4, 1.0], &[-0.4, 1.0]), &[-0.4, 1.0]);
        let r = roots_01(&c);
        assert_eq!(r.len(), 1);
        assert!((r[0] - 0.4).abs() < 1e-5, "{r:?}");
        // Roots outside (0, 1), constants and the zero polynomial.
        assert!(roots_01(&[-2.0, 1.0]).is_empty());
        assert!(roots_01(&[3.0]).is_empty());
        assert!(roots_01(&[0.0, 0.0, 0.0]).is_empty());
        // Two close roots of a quintic: (t − 0.5)(t − 0.5 − 1e-6)(t² + 1)(t + 3)
        let p = mul(&mul(&mul(&[-0.5, 1.0], &[-0.500_001, 1.0]), &[1.0, 0.0, 1.0]), &[3.0, 1.0]);
        let r = roots_01(&p);
        assert_eq!(r.len(), 2, "{r:?}");
        assert!((r[0] - 0.5).abs() < 1e-9 && (r[1] - 0.500_001).abs() < 1e-9, "{r:?}");
    }

    #[test]
    fn helpers() {
        assert_eq!(eval(&[1.0, 2.0, 3.0], 2.0), 17.0);
        assert_eq!(derivative(&[1.0, 2.0, 3.0]), vec![2.0, 6.0]);
        assert_eq!(combine(2.0, &[1.0], -1.0, &[0.0, 1.0]), vec![2.0, -1.0]);
    }
}
