//! The stored form of a step cost in the landmark floods' tables
//! ([`super::StepTable`]): the greatest `f32` not above the cost with its
//! 10 lowest mantissa bits cleared — 21 bits (8 of exponent, 13 of
//! mantissa), three to a `u64` — so that a cell's 24 moves fill one 64-byte
//! line. Every stored step is at most 2⁻¹³ relative below its cost, never
//! above it; `inf` (a refused move) and `0` are stored exactly.

/// The greatest `f32` not above the step cost `c ≥ 0` (`inf` stays `inf`):
/// rounding to nearest, then one step down at most (for a positive `f32`
/// the next one down has the previous bit pattern).
#[inline]
pub(super) fn down(c: f64) -> f32 {
    debug_assert!(c >= 0.0, "a step cost");
    #[allow(clippy::cast_possible_truncation)] // rounding to f32 is the point
    let f = c as f32;
    if f64::from(f) <= c {
        f
    } else {
        // f > c ≥ 0, so f > 0 and finite or the first f32 above f32::MAX.
        f32::from_bits(f.to_bits() - 1)
    }
}

/// Bits kept of each stored step: an `f32` without its sign bit and its
/// [`DROPPED`] lowest mantissa bits (8 exponent bits and 13 of mantissa),
/// so that three steps fill a `u64` and the 24 of a cell one 64-byte line.
pub(super) const STEP_BITS: u32 = 21;
/// The `f32` mantissa bits a stored step drops (truncated: rounding down).
pub(super) const DROPPED: u32 = 31 - STEP_BITS;
/// Steps a `u64` word holds.
pub(super) const PER_WORD: usize = 3;
/// One stored step's bits.
pub(super) const STEP_MASK: u64 = (1 << STEP_BITS) - 1;
/// The stored form of a refused move (`inf`'s bits, which drop no ones).
pub(super) const REFUSED: u64 = (0x7F80_0000u32 >> DROPPED) as u64;

/// The stored step of cost `c ≥ 0`: the greatest `f32` not above it with its
/// [`DROPPED`] lowest mantissa bits cleared (`inf` stays `inf`, `0` stays
/// `0`; at most 2⁻¹³ relative below `c`).
#[inline]
pub(super) fn pack(c: f64) -> u64 {
    u64::from(down(c).to_bits() >> DROPPED)
}

/// The cost a stored step stands for (the bits of [`pack`], back in place).
#[inline]
pub(super) fn unpack(code: u64) -> f32 {
    #[allow(clippy::cast_possible_truncation)] // 21 bits, masked
    f32::from_bits(((code & STEP_MASK) as u32) << DROPPED)
}

/// The stored bits of the `s`-th step (`s < PER_WORD`) of a word.
#[inline]
pub(super) fn in_word(word: u64, s: usize) -> u64 {
    (word >> (STEP_BITS as usize * s)) & STEP_MASK
}

/// Step `k`'s stored bits in row `i` of a table of `words` words a row.
#[inline]
pub(super) fn code_of(table: &[u64], words: usize, i: usize, k: usize) -> u64 {
    in_word(table[i * words + k / PER_WORD], k % PER_WORD)
}

/// Stores `code` as step `k` of a row whose field `k` is still zero.
#[inline]
pub(super) fn put(row: &mut [u64], k: usize, code: u64) {
    row[k / PER_WORD] |= code << (STEP_BITS as usize * (k % PER_WORD));
}

/// A row of stored steps, packed (`N` steps in `StepTable::WORDS` words).
pub(super) fn pack_row<const N: usize>(steps: &[f64; N], row: &mut [u64]) {
    row.fill(0);
    for (k, &c) in steps.iter().enumerate() {
        put(row, k, pack(c));
    }
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact values on hand-checkable inputs
mod tests {
    use super::*;
    use crate::rng::SplitMix64;

    /// A stored step: the `f32` rounded down, its 10 lowest mantissa bits
    /// cleared; exact for `0`, `inf` and short mantissas; three to a word.
    #[test]
    fn packs_steps_rounded_down() {
        let mut rng = SplitMix64::new(7);
        for _ in 0..10_000 {
            let c = (rng.next_f64() * 60.0 - 30.0).exp2();
            let got = f64::from(unpack(pack(c)));
            assert!(got <= c && got >= c * (1.0 - 2f64.powi(-13)), "{c}: {got}");
        }
        for c in [0.0, 1.0, 0.75, 1.5 * 1024.0, f64::INFINITY] {
            assert_eq!(f64::from(unpack(pack(c))).to_bits(), c.to_bits());
        }
        assert_eq!(pack(f64::INFINITY), REFUSED);
        assert_eq!(unpack(pack(f64::MAX)).to_bits(), f32::MAX.to_bits() & !0x3FF, "finite past f32");
        let steps: [f64; 5] = [1.0, f64::INFINITY, 0.0, 3.25, 7.0];
        let mut row = [u64::MAX; 2];
        pack_row(&steps, &mut row);
        let back: Vec<f64> = (0..5).map(|k| f64::from(unpack(code_of(&row, 2, 0, k)))).collect();
        assert!(back.iter().zip(&steps).all(|(a, b)| a.to_bits() == b.to_bits()), "{back:?}");
    }

    #[test]
    fn rounds_down() {
        let x = 0.1f64;
        assert!(f64::from(down(x)) <= x && f64::from(f32::from_bits(down(x).to_bits() + 1)) > x);
        assert_eq!(down(0.5).to_bits(), 0.5f32.to_bits());
        assert_eq!(down(f64::INFINITY).to_bits(), f32::INFINITY.to_bits());
        assert_eq!(down(f64::MAX).to_bits(), f32::MAX.to_bits(), "past f32 goes to the largest f32");
    }
}
