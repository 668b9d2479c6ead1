//! Sine and cosine without the C library's call and branches: `f64::sin_cos` compiles to one
//! call of the C library's `sincos`, which dispatches on the size of the argument and so
//! cannot be vectorised. `crate::simd::sin_cos_into` evaluates four lanes at a time with the same
//! arithmetic in every lane, through the token's `Isa::sin_cos4`: in intrinsics with the
//! AVX2 + FMA token, written out for the compiler's vectoriser (SSE2, NEON) with the baseline.
//!
//! The method of FreeBSD's / musl's `sin` and `cos` (also the `libm` crate's `sincos`):
//! Cody–Waite reduction by `pi/2` in two rounds (good to 118 bits, the "medium" case of
//! `__rem_pio2`, exact for `|x| < 2^20 pi/2`), then the `__kernel_sin` and `__kernel_cos`
//! polynomials on `[-pi/4, pi/4]` with the reduction's tail. Both kernels are accurate to below
//! one ulp, so the results agree with the C library to about one ulp (`tests` checks a maximum
//! absolute difference of `1.2e-16` from `f64::sin_cos`, one ulp of values in `[0.5, 1)`; the
//! AVX2 + FMA clone's three-round reduction without the tail, `2.3e-16`). Arguments with
//! `|x| >= LIMIT`, infinities and NaN go to `f64::sin_cos`.

/// Largest `|x|` handled by the fast path (the reduction is exact up to `2^20 pi/2 ~ 1.6e6`).
pub(crate) const LIMIT: f64 = 1.0e6;

// The constants of FreeBSD's __rem_pio2 / __kernel_sin / __kernel_cos, as bit patterns (the
// decimal values are checked against them in the tests).
pub(crate) const TO_INT: f64 = 6755399441055744.0; // 1.5 * 2^52
pub(crate) const INV_PIO2: f64 = f64::from_bits(0x3FE4_5F30_6DC9_C883); // 2 / pi
const PIO2_1: f64 = f64::from_bits(0x3FF9_21FB_5440_0000); // first 33 bits of pi / 2
const PIO2_2: f64 = f64::from_bits(0x3DD0_B461_1A60_0000); // next 33 bits
const PIO2_2T: f64 = f64::from_bits(0x3BA3_198A_2E03_7073); // pi / 2 - PIO2_1 - PIO2_2
// pi / 2 as a sum of three doubles, for the FMA reduction (each the nearest double to the rest).
pub(crate) const PIO2_A: f64 = f64::from_bits(0x3FF9_21FB_5444_2D18);
pub(crate) const PIO2_B: f64 = f64::from_bits(0x3C91_A626_3314_5C07);
pub(crate) const PIO2_C: f64 = f64::from_bits(0xB91F_1976_B7ED_8FBC);

// __kernel_sin
pub(crate) const S1: f64 = f64::from_bits(0xBFC5_5555_5555_5549);
pub(crate) const S2: f64 = f64::from_bits(0x3F81_1111_1110_F8A6);
pub(crate) const S3: f64 = f64::from_bits(0xBF2A_01A0_19C1_61D5);
pub(crate) const S4: f64 = f64::from_bits(0x3EC7_1DE3_57B1_FE7D);
pub(crate) const S5: f64 = f64::from_bits(0xBE5A_E5E6_8A2B_9CEB);
pub(crate) const S6: f64 = f64::from_bits(0x3DE5_D93A_5ACF_D57C);

// __kernel_cos
pub(crate) const C1: f64 = f64::from_bits(0x3FA5_5555_5555_554C);
pub(crate) const C2: f64 = f64::from_bits(0xBF56_C16C_16C1_5177);
pub(crate) const C3: f64 = f64::from_bits(0x3EFA_01A0_19CB_1590);
pub(crate) const C4: f64 = f64::from_bits(0xBE92_7E4F_809C_52AD);
pub(crate) const C5: f64 = f64::from_bits(0x3E21_EE9E_BDB4_B1C4);
pub(crate) const C6: f64 = f64::from_bits(0xBDA8_FAE9_BE88_38D4);

/// `(sin x, cos x)` for `|x| < LIMIT`, no branches (the result is garbage outside): musl's
/// reduction and kernels, for targets without FMA (the baseline token's lanes).
#[inline(always)]
pub(crate) fn kernel_plain(x: f64) -> (f64, f64) {
    // n = rint(x / (pi/2)); its low bits are the low bits of `t`'s mantissa.
    let t = x * INV_PIO2 + TO_INT;
    let q = t.to_bits();
    let n = t - TO_INT;
    // y0 + y1 = x - n pi/2 (two Cody–Waite rounds; n * PIO2_1 and n * PIO2_2 are exact).
    let r1 = x - n * PIO2_1;
    let w = n * PIO2_2;
    let r = r1 - w;
    let w = n * PIO2_2T - ((r1 - r) - w);
    let y0 = r - w;
    let y1 = (r - y0) - w;

    // __kernel_sin(y0, y1, 1)
    let z = y0 * y0;
    let zz = z * z;
    let v = z * y0;
    let p = S2 + z * (S3 + z * S4) + z * zz * (S5 + z * S6);
    let s = y0 - ((z * (0.5 * y1 - v * p) - y1) - v * S1);
    // __kernel_cos(y0, y1)
    let p = z * (C1 + z * (C2 + z * C3)) + zz * zz * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let one_minus = 1.0 - hz;
    let c = one_minus + (((1.0 - one_minus) - hz) + (z * p - y0 * y1));

    quadrant(q, s, c)
}

/// The same with fused multiply-adds: one Cody–Waite reduction in three FMA rounds (`pi/2` as
/// the sum of three doubles), then the same `__kernel_sin` / `__kernel_cos` polynomials in
/// Horner form without the reduction's tail. About half the operations of [`kernel_plain`],
/// within two ulps of `f64::sin_cos`. The AVX2 + FMA token's lanes compute it in intrinsics
/// (`simd::avx2`); this scalar form is what the tests check them against, bit for bit.
#[cfg(test)]
#[inline(always)]
fn kernel_fma(x: f64) -> (f64, f64) {
    let t = x.mul_add(INV_PIO2, TO_INT);
    let q = t.to_bits();
    let n = t - TO_INT;
    let r = (-n).mul_add(PIO2_A, x);
    let r = (-n).mul_add(PIO2_B, r);
    let y = (-n).mul_add(PIO2_C, r);
    let z = y * y;
    let ps = S6
        .mul_add(z, S5)
        .mul_add(z, S4)
        .mul_add(z, S3)
        .mul_add(z, S2)
        .mul_add(z, S1);
    let s = (z * y).mul_add(ps, y);
    let pc = C6
        .mul_add(z, C5)
        .mul_add(z, C4)
        .mul_add(z, C3)
        .mul_add(z, C2)
        .mul_add(z, C1);
    let c = (z * z).mul_add(pc, (-0.5f64).mul_add(z, 1.0));
    quadrant(q, s, c)
}

/// `(sin, cos)` of `x = y + q pi/2` from those of `y`: quadrant `q mod 4` gives `(s, c)`,
/// `(c, -s)`, `(-s, -c)`, `(-c, s)`; selected with bit masks so that lanes vectorise.
#[inline(always)]
pub(crate) fn quadrant(q: u64, s: f64, c: f64) -> (f64, f64) {
    let swap = (q & 1).wrapping_neg();
    let (sb, cb) = (s.to_bits(), c.to_bits());
    let sin = (sb & !swap) | (cb & swap);
    let cos = (cb & !swap) | (sb & swap);
    let sin_sign = (q & 2) << 62;
    let cos_sign = (q.wrapping_add(1) & 2) << 62;
    (
        f64::from_bits(sin ^ sin_sign),
        f64::from_bits(cos ^ cos_sign),
    )
}

/// `(sin x, cos x)`, agreeing with `x.sin_cos()` to about one ulp.
#[inline]
pub(crate) fn sin_cos(x: f64) -> (f64, f64) {
    if x.abs() < LIMIT {
        kernel_plain(x)
    } else {
        x.sin_cos()
    }
}

/// `crate::simd::sin_cos_into`'s library path: the values of `x` with `|v| >= LIMIT` (or NaN) overwrite
/// their sine and cosine in `s` and `c` with `f64::sin_cos`'s.
#[cold]
pub(crate) fn sin_cos_beyond_limit(x: &[f64], s: &mut [f64], c: &mut [f64]) {
    for ((x, s), c) in x.iter().zip(s).zip(c) {
        if x.abs().partial_cmp(&LIMIT) != Some(std::cmp::Ordering::Less) {
            (*s, *c) = x.sin_cos();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::tests::uniform;
    use crate::simd::{Baseline, Isa, Kernel, dispatch, sin_cos_into, sin_cos_n, uses_avx2_fma};
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

    fn max_diff(xs: impl Iterator<Item = f64>) -> f64 {
        let mut worst = 0.0f64;
        for x in xs {
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            assert!(
                s.is_nan() == s0.is_nan() && c.is_nan() == c0.is_nan(),
                "{x}"
            );
            if s0.is_nan() {
                continue;
            }
            worst = worst.max((s - s0).abs()).max((c - c0).abs());
            // Never outside [-1, 1], and the identity to rounding.
            assert!(s.abs() <= 1.0 && c.abs() <= 1.0, "{x}");
            assert!((s * s + c * c - 1.0).abs() < 5e-16, "{x}");
        }
        worst
    }

    #[test]
    fn agrees_with_std_to_an_ulp() {
        let mut state = 7;
        let ranges = [(-PI, PI), (-10.0, 10.0), (-1e3, 1e3), (-LIMIT, LIMIT)];
        for (lo, hi) in ranges {
            let worst = max_diff((0..200_000).map(|_| uniform(&mut state, lo, hi)));
            assert!(worst <= 1.2e-16, "[{lo}, {hi}]: {worst:e}");
        }
        // Tiny arguments: sin x = x to rounding, also relative to the value.
        for k in 0..1100 {
            let x = 2f64.powi(-k);
            for x in [x, -x] {
                let (s, c) = sin_cos(x);
                let (s0, c0) = x.sin_cos();
                assert!(
                    (s - s0).abs() <= 1.2e-16 * s0.abs(),
                    "{x:e}: {s:e} vs {s0:e}"
                );
                assert!((c - c0).abs() <= 1.2e-16, "{x:e}");
            }
        }
    }

    #[test]
    fn quadrant_boundaries_and_multiples_of_pi() {
        let mut xs = vec![0.0, -0.0, FRAC_PI_4, -FRAC_PI_4];
        for k in -64..=64 {
            let b = k as f64 * FRAC_PI_2;
            for x in [b, b + FRAC_PI_4, b - FRAC_PI_4] {
                xs.extend([x, x.next_up(), x.next_down()]);
            }
        }
        assert!(max_diff(xs.iter().copied()) <= 1.2e-16);
        // Near a zero of sin or cos the result is accurate relative to the (tiny) value.
        for k in 1..64 {
            let x = k as f64 * PI;
            let (s, _) = sin_cos(x);
            let (s0, _) = x.sin_cos();
            assert!(
                (s - s0).abs() <= 1e-15 * s0.abs(),
                "{k} pi: {s:e} vs {s0:e}"
            );
        }
    }

    #[test]
    fn special_and_huge_arguments_take_the_library_path() {
        for x in [
            LIMIT,
            -LIMIT,
            1e300,
            f64::MAX,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ] {
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            assert!(
                s.to_bits() == s0.to_bits() && c.to_bits() == c0.to_bits(),
                "{x}"
            );
        }
    }

    /// Both clones' `sin_cos_into` on `x`, checked against `f64::sin_cos` to `tol`.
    fn check_into(x: &[f64], tol: f64) {
        let (mut s, mut c) = (vec![0.0; x.len()], vec![0.0; x.len()]);
        let check = |s: &[f64], c: &[f64]| {
            for k in 0..x.len() {
                let (s0, c0) = x[k].sin_cos();
                if s0.is_nan() {
                    assert!(s[k].is_nan() && c[k].is_nan(), "{}", x[k]);
                } else {
                    assert!(
                        (s[k] - s0).abs() <= tol && (c[k] - c0).abs() <= tol,
                        "{}",
                        x[k]
                    );
                }
            }
        };
        sin_cos_into(Baseline, x, &mut s, &mut c);
        check(&s, &c);
        if uses_avx2_fma() {
            s.fill(0.0);
            c.fill(0.0);
            dispatch(Into(x, &mut s, &mut c));
            check(&s, &c);
        }
    }

    /// `sin_cos_into` as work for `dispatch`.
    struct Into<'a>(&'a [f64], &'a mut [f64], &'a mut [f64]);
    impl Kernel for Into<'_> {
        type Output = ();
        #[inline(always)]
        fn run<S: Isa>(self, simd: S) {
            sin_cos_into(simd, self.0, self.1, self.2)
        }
    }

    #[test]
    fn fma_kernel_agrees_with_std_to_two_ulps() {
        if !uses_avx2_fma() {
            return;
        }
        let mut state = 11;
        for (lo, hi) in [(-PI, PI), (-10.0, 10.0), (-1e3, 1e3), (-LIMIT, LIMIT)] {
            let x: Vec<f64> = (0..200_003).map(|_| uniform(&mut state, lo, hi)).collect();
            check_into(&x, 2.3e-16);
        }
        let mut xs = vec![0.0, -0.0, 1e-300, -1e-300, 1e-8];
        for k in -64..=64 {
            let b = k as f64 * FRAC_PI_2;
            for x in [b, b + FRAC_PI_4, b - FRAC_PI_4] {
                xs.extend([x, x.next_up(), x.next_down()]);
            }
        }
        check_into(&xs, 2.3e-16);
        // The clone's lanes are `kernel_fma` bit for bit (intrinsics vs the scalar source).
        let (mut s, mut c) = (vec![0.0; xs.len()], vec![0.0; xs.len()]);
        dispatch(Into(&xs, &mut s, &mut c));
        for k in 0..xs.len() {
            let (s1, c1) = kernel_fma(xs[k]);
            assert_eq!(
                (s[k].to_bits(), c[k].to_bits()),
                (s1.to_bits(), c1.to_bits()),
                "{}",
                xs[k]
            );
        }
    }

    #[test]
    fn into_every_length_and_special_values() {
        let mut state = 13;
        for len in 0..23 {
            let mut x: Vec<f64> = (0..len).map(|_| uniform(&mut state, -7.0, 7.0)).collect();
            check_into(&x, 2.3e-16);
            if len > 0 {
                // A huge, infinite or NaN value anywhere takes the library path for it alone.
                for bad in [1e300, f64::INFINITY, f64::NAN] {
                    let k = len / 2;
                    let keep = x[k];
                    x[k] = bad;
                    check_into(&x, 2.3e-16);
                    x[k] = keep;
                }
            }
        }
    }

    #[test]
    fn batch_matches_scalar() {
        let x = [0.3, -2.0, f64::NAN, 1e7, 7.0, f64::INFINITY, -1e-300, 3.0];
        let (s, c) = sin_cos_n(x);
        for k in 0..x.len() {
            let (s1, c1) = sin_cos(x[k]);
            assert!(s[k].to_bits() == s1.to_bits() || (s[k].is_nan() && s1.is_nan()));
            assert!(c[k].to_bits() == c1.to_bits() || (c[k].is_nan() && c1.is_nan()));
        }
    }

    #[test]
    #[allow(clippy::excessive_precision, clippy::approx_constant)]
    fn constants_are_the_published_ones() {
        assert_eq!(INV_PIO2, 6.36619772367581382433e-01);
        assert_eq!(PIO2_1, 1.57079632673412561417e+00);
        assert_eq!(PIO2_2, 6.07710050630396597660e-11);
        assert_eq!(PIO2_2T, 2.02226624879595063154e-21);
        assert_eq!(S1, -1.66666666666666324348e-01);
        assert_eq!(S2, 8.33333333332248946124e-03);
        assert_eq!(S3, -1.98412698298579493134e-04);
        assert_eq!(S4, 2.75573137070700676789e-06);
        assert_eq!(S5, -2.50507602534068634195e-08);
        assert_eq!(S6, 1.58969099521155010221e-10);
        assert_eq!(C1, 4.16666666666666019037e-02);
        assert_eq!(C2, -1.38888888888741095749e-03);
        assert_eq!(C3, 2.48015872894767294178e-05);
        assert_eq!(C4, -2.75573143513906633035e-07);
        assert_eq!(C5, 2.08757232129817482790e-09);
        assert_eq!(C6, -1.13596475577881948265e-11);
        assert_eq!(INV_PIO2, std::f64::consts::FRAC_2_PI);
        assert_eq!(PIO2_A, std::f64::consts::FRAC_PI_2);
        assert_eq!(PIO2_B, 6.123233995736766e-17);
        assert_eq!(PIO2_C, -1.4973849048591698e-33);
        assert_eq!(PIO2_1 + (PIO2_2 + PIO2_2T), std::f64::consts::FRAC_PI_2);
    }
}
