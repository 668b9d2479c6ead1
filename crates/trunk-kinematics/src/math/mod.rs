//! Elementary functions for the hot paths (FK, the geometric step) without the C library's
//! calls and branches: library calls on baseline x86-64, here inline and (but for rare
//! arguments) branch-free. Safe code only, and scalar: their lane forms over slices, which
//! reach the instruction set through a token, are in [`crate::simd`] (`sin_cos_into`,
//! `atan2_into`).
//!
//! - [`sincos`]: [`sin_cos`], its polynomial kernels and the library path for large arguments.
//! - [`atan`]: the function [`atan2`].
//! - Here: [`hypot`], [`round`], [`round_ties_even`], [`floor`].

pub(crate) mod atan;
pub(crate) mod sincos;

pub(crate) use atan::atan2;
pub(crate) use sincos::{LIMIT, kernel_plain, sin_cos, sin_cos_beyond_limit};

/// `sqrt(a^2 + b^2)` without the cost of `f64::hypot` (a library call), which it falls back to
/// only when the squares could lose precision to underflow or overflow. Within a rounding of
/// `a.hypot(b)`.
#[inline]
pub(crate) fn hypot(a: f64, b: f64) -> f64 {
    let h2 = a * a + b * b;
    if h2 > 1e-290 && h2 < 1e290 {
        h2.sqrt()
    } else {
        a.hypot(b)
    }
}

/// `x.round_ties_even()` (a library call on baseline x86-64) as the add and subtract of
/// `2^52`, which rounds to an integer in the current (nearest-even) mode; bit for bit the same.
#[inline]
pub(crate) fn round_ties_even(x: f64) -> f64 {
    // 2^52: from there on every f64 is an integer (and NaN and infinities fail the test).
    const TWO_52: f64 = 4503599627370496.0;
    if x.abs() < TWO_52 {
        let shift = TWO_52.copysign(x);
        ((x + shift) - shift).copysign(x)
    } else {
        x
    }
}

/// `x.floor()`, which on baseline x86-64 is a library call, from [`round`].
#[inline]
pub(crate) fn floor(x: f64) -> f64 {
    let r = round(x);
    if r > x { r - 1.0 } else { r }
}

/// `x.round()` (half away from zero), which on baseline x86-64 is a library call; this is the
/// same function, bit for bit, from an integer truncation.
#[inline]
pub(crate) fn round(x: f64) -> f64 {
    // 2^52: from there on every f64 is an integer (and NaN and infinities fail the test).
    if x.abs() < 4503599627370496.0 {
        let t = x as i64 as f64;
        let r = if (x - t).abs() >= 0.5 {
            t + 1.0f64.copysign(x)
        } else {
            t
        };
        r.copysign(x)
    } else {
        x
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A draw uniform in `[lo, hi)` from the SplitMix64 generator whose state is `state`
    /// ([`crate::data::SplitMix64`], the crate's one generator), for tests that keep their
    /// generator's state in a plain integer.
    pub(crate) fn uniform(state: &mut u64, lo: f64, hi: f64) -> f64 {
        let mut g = crate::data::SplitMix64::new(*state);
        let v = g.uniform(lo, hi);
        *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        v
    }

    /// Arguments for the rounding functions: signed zeros, halves and the values next to them,
    /// the edge of exact integers (2^52), huge, tiny and infinite values, and random values at
    /// several scales (with their halves and integer parts).
    fn rounding_cases() -> Vec<f64> {
        let mut xs = vec![
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            1.5,
            -1.5,
            2.5,
            -2.5,
            0.49999999999999994,
            -0.49999999999999994,
            4503599627370495.5,
            -4503599627370495.5,
            4503599627370496.0,
            1e300,
            -1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MIN_POSITIVE,
            1e-310,
            -1e-310,
        ];
        let mut state = 3;
        for (scale, factor) in [(20.0, 1e12), (2e6, 1e-6), (1e7, 1e-7)] {
            for _ in 0..100_000 {
                let x = uniform(&mut state, -scale, scale);
                xs.extend([x, (x * 2.0).round() / 2.0, x.trunc(), x * factor]);
            }
        }
        xs
    }

    /// `ours` is `std` bit for bit on [`rounding_cases`], and NaN stays NaN.
    fn same_bits(ours: fn(f64) -> f64, std: fn(f64) -> f64) {
        for x in rounding_cases() {
            assert_eq!(ours(x).to_bits(), std(x).to_bits(), "{x}");
        }
        assert!(ours(f64::NAN).is_nan());
    }

    #[test]
    fn round_is_std_round_bit_for_bit() {
        same_bits(round, f64::round);
    }

    #[test]
    fn round_ties_even_is_std_bit_for_bit() {
        same_bits(round_ties_even, f64::round_ties_even);
    }

    #[test]
    fn floor_is_std_floor_bit_for_bit() {
        same_bits(floor, f64::floor);
    }

    #[test]
    fn hypot_agrees_with_std() {
        let mut state = 5;
        for scale in [1e-200, 1e-150, 1e-10, 1.0, 1e10, 1e150, 1e200] {
            for _ in 0..20_000 {
                let (a, b) = (
                    uniform(&mut state, -scale, scale),
                    uniform(&mut state, -scale, scale),
                );
                let (h, h0) = (hypot(a, b), a.hypot(b));
                assert!(
                    (h - h0).abs() <= 2.3e-16 * h0,
                    "{a:e} {b:e}: {h:e} vs {h0:e}"
                );
            }
        }
        assert_eq!(hypot(0.0, 0.0), 0.0);
        assert_eq!(hypot(f64::INFINITY, f64::NAN), f64::INFINITY);
    }
}
