//! The AVX2 + FMA token's operations in intrinsics, through the x86-64-v3 token it holds
//! (pulp's wrappers of `core::arch`, safe to call with it). Each lane kernel is the scalar
//! algorithm of [`crate::math`], the same operations in the same order; the `L` registers of
//! a call go through each step together (each constant loaded once for all of them, and `L`
//! independent chains for the CPU to overlap). No closures with intrinsics (a closure is
//! compiled without the clone's features unless LLVM inlines it): helpers are
//! `#[inline(always)]` functions, and loops over registers are unrolled, every value a
//! register.
//!
//! Each kernel runs in a function compiled with the token's features (pulp's `vectorize`),
//! which inlines into the clone; a caller left out of line (a closure LLVM did not inline into
//! the clone) then makes one call to the kernel instead of one per intrinsic.

use std::arch::x86_64::{__m256d, _CMP_EQ_OQ, _CMP_GE_OQ, _CMP_GT_OQ, _CMP_LT_OQ};

use super::{Avx2Fma, Baseline, F4, Isa};
use crate::math::atan::{AT, ATAN_HI, ATAN_LO, PI_HI, PI_LO, PIO2_HI, PIO2_LO};
use crate::math::sincos::{
    C1, C2, C3, C4, C5, C6, INV_PIO2, PIO2_A, PIO2_B, PIO2_C, S1, S2, S3, S4, S5, S6, TO_INT,
};

/// Four lanes as a register (a move, no arithmetic).
#[inline(always)]
fn reg(v: F4) -> __m256d {
    bytemuck::cast(v)
}

/// A register as four lanes.
#[inline(always)]
fn lanes(v: __m256d) -> F4 {
    bytemuck::cast(v)
}

/// `v` in every lane.
#[inline(always)]
fn splat(simd: Avx2Fma, v: f64) -> __m256d {
    simd.0.avx._mm256_set1_pd(v)
}

/// The lanes of `chunk` (four values) whose `|v|` (`v & abs`) is below `limit`, as a mask.
#[inline(always)]
fn below(simd: Avx2Fma, chunk: &[f64], abs: __m256d, limit: __m256d) -> __m256d {
    let avx = simd.0.avx;
    let chunk: F4 = chunk.try_into().expect("four lanes");
    avx._mm256_cmp_pd::<_CMP_LT_OQ>(avx._mm256_and_pd(reg(chunk), abs), limit)
}

/// `only_mid ? m : high ? h : 0` lane by lane (the masks exclusive), by masks.
#[inline(always)]
fn pick(simd: Avx2Fma, only_mid: __m256d, high: __m256d, m: f64, h: f64) -> __m256d {
    let avx = simd.0.avx;
    avx._mm256_or_pd(
        avx._mm256_and_pd(only_mid, splat(simd, m)),
        avx._mm256_and_pd(high, splat(simd, h)),
    )
}

/// The polynomial `cs[0] + w (cs[1] + w (...))` in every register of `w`, unfused.
#[inline(always)]
#[allow(clippy::needless_range_loop)] // the registers of two arrays in lockstep
fn horner<const L: usize>(simd: Avx2Fma, cs: &[f64], w: &[__m256d; L]) -> [__m256d; L] {
    let avx = simd.0.avx;
    let mut p = [splat(simd, cs[cs.len() - 1]); L];
    for &c in cs[..cs.len() - 1].iter().rev() {
        let c = splat(simd, c);
        for l in 0..L {
            p[l] = avx._mm256_add_pd(c, avx._mm256_mul_pd(w[l], p[l]));
        }
    }
    p
}

impl Isa for Avx2Fma {
    #[inline(always)]
    fn fma(self, a: f64, b: f64, c: f64) -> f64 {
        // One `vfmadd` in the clone; the correctly rounded library `fma` (the same bits) if a
        // caller is not inlined into it.
        a.mul_add(b, c)
    }

    #[inline(always)]
    fn fma4(self, a: F4, b: f64, c: F4) -> F4 {
        let v = self.0;
        let b = v.avx._mm256_set1_pd(b);
        lanes(v.fma._mm256_fmadd_pd(reg(a), b, reg(c)))
    }

    #[inline(always)]
    fn all_below(self, x: &[f64], limit: f64) -> bool {
        if x.len() < 4 {
            return Baseline.all_below(x, limit);
        }
        struct Op<'a>(Avx2Fma, &'a [f64], f64);
        impl pulp::NullaryFnOnce for Op<'_> {
            type Output = bool;
            #[inline(always)]
            fn call(self) -> bool {
                all_below(self.0, self.1, self.2)
            }
        }
        self.0.vectorize(Op(self, x, limit))
    }

    #[inline(always)]
    fn sin_cos4<const L: usize>(self, x: [F4; L]) -> ([F4; L], [F4; L]) {
        struct Op<const L: usize>(Avx2Fma, [F4; L]);
        impl<const L: usize> pulp::NullaryFnOnce for Op<L> {
            type Output = ([F4; L], [F4; L]);
            #[inline(always)]
            fn call(self) -> Self::Output {
                sin_cos4(self.0, self.1)
            }
        }
        self.0.vectorize(Op(self, x))
    }

    #[inline(always)]
    fn atan2_4<const L: usize>(self, y: [F4; L], x: [F4; L]) -> [F4; L] {
        struct Op<const L: usize>(Avx2Fma, [F4; L], [F4; L]);
        impl<const L: usize> pulp::NullaryFnOnce for Op<L> {
            type Output = [F4; L];
            #[inline(always)]
            fn call(self) -> [F4; L] {
                atan2_4(self.0, self.1, self.2)
            }
        }
        self.0.vectorize(Op(self, y, x))
    }
}

/// [`Isa::all_below`] of at least four values.
#[inline(always)]
fn all_below(simd: Avx2Fma, x: &[f64], limit: f64) -> bool {
    let avx = simd.0.avx;
    // `|v|` as the bits of `v` without the sign; NaN compares false.
    let abs = splat(simd, f64::from_bits(!(1 << 63)));
    let limit = splat(simd, limit);
    // The last four values first, overlapping the last whole chunk (no copy of the rest),
    // then the whole chunks before the last value.
    let mut ok = below(simd, &x[x.len() - 4..], abs, limit);
    for chunk in x[..x.len() - 1].chunks_exact(4) {
        ok = avx._mm256_and_pd(ok, below(simd, chunk, abs, limit));
    }
    avx._mm256_movemask_pd(ok) == 0b1111
}

/// `math::kernel_fma` on `L` registers: one Cody–Waite reduction in three fused rounds, the
/// sine and cosine polynomials in Horner form, then the quadrant.
#[inline(always)]
#[allow(clippy::needless_range_loop)] // the registers of several arrays in lockstep
fn sin_cos4<const L: usize>(simd: Avx2Fma, x: [F4; L]) -> ([F4; L], [F4; L]) {
    let (avx, avx2, fma) = (simd.0.avx, simd.0.avx2, simd.0.fma);
    let zero = avx._mm256_setzero_pd();
    let (mut xv, mut t, mut y, mut z) = ([zero; L], [zero; L], [zero; L], [zero; L]);
    for l in 0..L {
        xv[l] = reg(x[l]);
    }
    let (inv_pio2, to_int) = (avx._mm256_set1_pd(INV_PIO2), avx._mm256_set1_pd(TO_INT));
    let (pio2_a, pio2_b, pio2_c) = (
        avx._mm256_set1_pd(PIO2_A),
        avx._mm256_set1_pd(PIO2_B),
        avx._mm256_set1_pd(PIO2_C),
    );
    for l in 0..L {
        t[l] = fma._mm256_fmadd_pd(xv[l], inv_pio2, to_int);
        let n = avx._mm256_sub_pd(t[l], to_int);
        let r = fma._mm256_fnmadd_pd(n, pio2_a, xv[l]);
        let r = fma._mm256_fnmadd_pd(n, pio2_b, r);
        y[l] = fma._mm256_fnmadd_pd(n, pio2_c, r);
        z[l] = avx._mm256_mul_pd(y[l], y[l]);
    }
    let (mut ps, mut pc) = ([avx._mm256_set1_pd(S6); L], [avx._mm256_set1_pd(C6); L]);
    for (sk, ck) in [(S5, C5), (S4, C4), (S3, C3), (S2, C2), (S1, C1)] {
        let (sk, ck) = (avx._mm256_set1_pd(sk), avx._mm256_set1_pd(ck));
        for l in 0..L {
            ps[l] = fma._mm256_fmadd_pd(ps[l], z[l], sk);
            pc[l] = fma._mm256_fmadd_pd(pc[l], z[l], ck);
        }
    }
    let (half, one) = (avx._mm256_set1_pd(0.5), avx._mm256_set1_pd(1.0));
    let (one_i, two_i) = (avx._mm256_set1_epi64x(1), avx._mm256_set1_epi64x(2));
    let (mut so, mut co) = ([[0.0; 4]; L], [[0.0; 4]; L]);
    for l in 0..L {
        let sv = fma._mm256_fmadd_pd(avx._mm256_mul_pd(z[l], y[l]), ps[l], y[l]);
        let cv = fma._mm256_fmadd_pd(
            avx._mm256_mul_pd(z[l], z[l]),
            pc[l],
            fma._mm256_fnmadd_pd(half, z[l], one),
        );
        // `math::quadrant`: the low bits of `t`'s mantissa are n mod 4.
        let q = avx._mm256_castpd_si256(t[l]);
        let swap = avx._mm256_castsi256_pd(
            avx2._mm256_sub_epi64(avx._mm256_setzero_si256(), avx2._mm256_and_si256(q, one_i)),
        );
        let sin = avx._mm256_blendv_pd(sv, cv, swap);
        let cos = avx._mm256_blendv_pd(cv, sv, swap);
        let sin_sign = avx2._mm256_slli_epi64::<62>(avx2._mm256_and_si256(q, two_i));
        let cos_sign = avx2
            ._mm256_slli_epi64::<62>(avx2._mm256_and_si256(avx2._mm256_add_epi64(q, one_i), two_i));
        so[l] = lanes(avx._mm256_xor_pd(sin, avx._mm256_castsi256_pd(sin_sign)));
        co[l] = lanes(avx._mm256_xor_pd(cos, avx._mm256_castsi256_pd(cos_sign)));
    }
    (so, co)
}

/// `math::atan2` on `L` registers: two chains of divisions per register, the range of `atan`
/// and the octant by masks; lanes with zeros on both sides, infinities or NaN are redone by
/// the library, as in `math::atan2`.
#[inline(always)]
#[allow(clippy::needless_range_loop)] // the registers of several arrays in lockstep
fn atan2_4<const L: usize>(simd: Avx2Fma, y: [F4; L], x: [F4; L]) -> [F4; L] {
    let (avx, fma) = (simd.0.avx, simd.0.fma);
    let zero = avx._mm256_setzero_pd();
    let (mut yv, mut xv) = ([zero; L], [zero; L]);
    for l in 0..L {
        (yv[l], xv[l]) = (reg(y[l]), reg(x[l]));
    }
    let sign = splat(simd, -0.0);
    let (mut ax, mut ay, mut steep, mut t) = ([zero; L], [zero; L], [zero; L], [zero; L]);
    for l in 0..L {
        (ax[l], ay[l]) = (
            avx._mm256_andnot_pd(sign, xv[l]),
            avx._mm256_andnot_pd(sign, yv[l]),
        );
        steep[l] = avx._mm256_cmp_pd::<_CMP_GT_OQ>(ay[l], ax[l]);
        // min / max: ax / ay when steep, else ay / ax (both non-negative; NaN lanes are
        // redone).
        t[l] = avx._mm256_div_pd(
            avx._mm256_min_pd(ax[l], ay[l]),
            avx._mm256_max_pd(ax[l], ay[l]),
        );
    }
    // `atan_unit(t)`, its three cases by masks instead of blends (a blend is three
    // micro-operations on the ports the arithmetic needs): `num = t a + b`, `den = t c + a`
    // with (a, b, c) = (1, 0, 0), (2, -1, 1), (1, -1, 1) for t below 0.4375, below 0.6875,
    // above. Each fused product is exact (t times 0, 1 or 2), so each is the scalar case's
    // one rounding: t, 2t - 1, t - 1 and 1, 2 + t, t + 1.
    let (one, minus_one, mid_from, high_from) = (
        splat(simd, 1.0),
        splat(simd, -1.0),
        splat(simd, 0.4375),
        splat(simd, 0.6875),
    );
    let (mut hi, mut lo, mut xr) = ([zero; L], [zero; L], [zero; L]);
    for l in 0..L {
        let mid = avx._mm256_cmp_pd::<_CMP_GE_OQ>(t[l], mid_from);
        let high = avx._mm256_cmp_pd::<_CMP_GE_OQ>(t[l], high_from);
        let only_mid = avx._mm256_andnot_pd(high, mid);
        let a_ = avx._mm256_add_pd(one, avx._mm256_and_pd(only_mid, one));
        let num = fma._mm256_fmadd_pd(t[l], a_, avx._mm256_and_pd(mid, minus_one));
        let den = fma._mm256_fmadd_pd(t[l], avx._mm256_and_pd(mid, one), a_);
        (hi[l], lo[l]) = (
            pick(simd, only_mid, high, ATAN_HI[0], ATAN_HI[1]),
            pick(simd, only_mid, high, ATAN_LO[0], ATAN_LO[1]),
        );
        xr[l] = avx._mm256_div_pd(num, den);
    }
    let (mut z, mut w) = ([zero; L], [zero; L]);
    for l in 0..L {
        z[l] = avx._mm256_mul_pd(xr[l], xr[l]);
        w[l] = avx._mm256_mul_pd(z[l], z[l]);
    }
    let p1 = horner(simd, &[AT[0], AT[2], AT[4], AT[6], AT[8], AT[10]], &w);
    let p2 = horner(simd, &[AT[1], AT[3], AT[5], AT[7], AT[9]], &w);
    let (pio2_hi, pio2_lo, pi_hi, pi_lo) = (
        splat(simd, PIO2_HI),
        splat(simd, PIO2_LO),
        splat(simd, PI_HI),
        splat(simd, PI_LO),
    );
    let (infinity, all_ones) = (splat(simd, f64::INFINITY), splat(simd, f64::from_bits(!0)));
    let mut out = [[0.0; 4]; L];
    let mut special = 0;
    for l in 0..L {
        let (s1, s2) = (
            avx._mm256_mul_pd(z[l], p1[l]),
            avx._mm256_mul_pd(w[l], p2[l]),
        );
        let a = avx._mm256_sub_pd(
            hi[l],
            avx._mm256_sub_pd(
                avx._mm256_sub_pd(avx._mm256_mul_pd(xr[l], avx._mm256_add_pd(s1, s2)), lo[l]),
                xr[l],
            ),
        );
        // The octant.
        let a = avx._mm256_blendv_pd(
            a,
            avx._mm256_add_pd(avx._mm256_sub_pd(pio2_hi, a), pio2_lo),
            steep[l],
        );
        let negative_x = avx._mm256_cmp_pd::<_CMP_LT_OQ>(xv[l], zero);
        let a = avx._mm256_blendv_pd(
            a,
            avx._mm256_add_pd(avx._mm256_sub_pd(pi_hi, a), pi_lo),
            negative_x,
        );
        let a = avx._mm256_or_pd(
            avx._mm256_andnot_pd(sign, a),
            avx._mm256_and_pd(sign, yv[l]),
        );
        out[l] = lanes(a);
        // Lanes the scalar version hands to the library: not both finite, or both zero.
        let finite = avx._mm256_and_pd(
            avx._mm256_cmp_pd::<_CMP_LT_OQ>(ax[l], infinity),
            avx._mm256_cmp_pd::<_CMP_LT_OQ>(ay[l], infinity),
        );
        let zeros = avx._mm256_and_pd(
            avx._mm256_cmp_pd::<_CMP_EQ_OQ>(ax[l], zero),
            avx._mm256_cmp_pd::<_CMP_EQ_OQ>(ay[l], zero),
        );
        let lanes =
            avx._mm256_movemask_pd(avx._mm256_or_pd(avx._mm256_andnot_pd(finite, all_ones), zeros));
        special |= lanes << (4 * l);
    }
    if special != 0 {
        for l in 0..L {
            for lane in 0..4 {
                if special & (1 << (4 * l + lane)) != 0 {
                    out[l][lane] = y[l][lane].atan2(x[l][lane]);
                }
            }
        }
    }
    out
}
