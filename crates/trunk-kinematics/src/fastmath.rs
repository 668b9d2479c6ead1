//! Elementary functions for the hot paths (FK, the geometric step) without the C library's
//! calls and branches, and the run-time dispatch of those paths to an AVX2 + FMA clone.
//!
//! - [`dispatch`] runs a [`Kernel`] compiled twice, for the baseline target and for CPUs with
//!   AVX2 and FMA; `FMA` tells the code which clone it is in ([`fma4`], the sin/cos kernel).
//! - Sine and cosine: `f64::sin_cos` compiles to one call of the C library's `sincos`, which
//!   dispatches on the size of the argument and so cannot be vectorised. [`sin_cos_into`]
//!   evaluates four lanes at a time with the same arithmetic in every lane: in intrinsics in the
//!   FMA clone, written out for the compiler's vectoriser (SSE2, NEON) elsewhere.
//! - [`atan2`], [`hypot`], [`round`], [`round_ties_even`], [`floor`]: library calls on
//!   baseline x86-64, here inline and (but for rare arguments) branch-free.
//!
//! The sine and cosine are the method of FreeBSD's / musl's `sin` and `cos` (also the `libm`
//! crate's `sincos`): Cody–Waite reduction by `pi/2` in two rounds (good to 118 bits, the
//! "medium" case of `__rem_pio2`, exact for `|x| < 2^20 pi/2`), then the `__kernel_sin` and
//! `__kernel_cos` polynomials on `[-pi/4, pi/4]` with the reduction's tail. Both kernels are
//! accurate to below one ulp, so the results agree with the C library to about one ulp
//! (`tests` checks a maximum absolute difference of `1.2e-16` from `f64::sin_cos`, one ulp of
//! values in `[0.5, 1)`; the FMA clone's three-round reduction without the tail, `2.3e-16`).
//! Arguments with `|x| >= LIMIT`, infinities and NaN go to `f64::sin_cos`.

/// Largest `|x|` handled by the fast path (the reduction is exact up to `2^20 pi/2 ~ 1.6e6`).
const LIMIT: f64 = 1.0e6;

// The constants of FreeBSD's __rem_pio2 / __kernel_sin / __kernel_cos, as bit patterns (the
// decimal values are checked against them in the tests).
const TO_INT: f64 = 6755399441055744.0; // 1.5 * 2^52
const INV_PIO2: f64 = f64::from_bits(0x3FE4_5F30_6DC9_C883); // 2 / pi
const PIO2_1: f64 = f64::from_bits(0x3FF9_21FB_5440_0000); // first 33 bits of pi / 2
const PIO2_2: f64 = f64::from_bits(0x3DD0_B461_1A60_0000); // next 33 bits
const PIO2_2T: f64 = f64::from_bits(0x3BA3_198A_2E03_7073); // pi / 2 - PIO2_1 - PIO2_2
// pi / 2 as a sum of three doubles, for the FMA reduction (each the nearest double to the rest).
const PIO2_A: f64 = f64::from_bits(0x3FF9_21FB_5444_2D18);
const PIO2_B: f64 = f64::from_bits(0x3C91_A626_3314_5C07);
const PIO2_C: f64 = f64::from_bits(0xB91F_1976_B7ED_8FBC);

// __kernel_sin
const S1: f64 = f64::from_bits(0xBFC5_5555_5555_5549);
const S2: f64 = f64::from_bits(0x3F81_1111_1110_F8A6);
const S3: f64 = f64::from_bits(0xBF2A_01A0_19C1_61D5);
const S4: f64 = f64::from_bits(0x3EC7_1DE3_57B1_FE7D);
const S5: f64 = f64::from_bits(0xBE5A_E5E6_8A2B_9CEB);
const S6: f64 = f64::from_bits(0x3DE5_D93A_5ACF_D57C);

// __kernel_cos
const C1: f64 = f64::from_bits(0x3FA5_5555_5555_554C);
const C2: f64 = f64::from_bits(0xBF56_C16C_16C1_5177);
const C3: f64 = f64::from_bits(0x3EFA_01A0_19CB_1590);
const C4: f64 = f64::from_bits(0xBE92_7E4F_809C_52AD);
const C5: f64 = f64::from_bits(0x3E21_EE9E_BDB4_B1C4);
const C6: f64 = f64::from_bits(0xBDA8_FAE9_BE88_38D4);

/// `(sin x, cos x)` for `|x| < LIMIT`, no branches (the result is garbage outside): musl's
/// reduction and kernels, for targets without FMA.
#[inline(always)]
fn kernel_plain(x: f64) -> (f64, f64) {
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

/// The same with fused multiply-adds (only called where the CPU has them): one Cody–Waite
/// reduction in three FMA rounds (`pi/2` as the sum of three doubles), then the same
/// `__kernel_sin` / `__kernel_cos` polynomials in Horner form without the reduction's tail.
/// About half the operations of [`kernel_plain`], within two ulps of `f64::sin_cos`.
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
fn quadrant(q: u64, s: f64, c: f64) -> (f64, f64) {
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

/// [`kernel`] of four lanes: in the FMA clone one AVX register ([`kernel_fma`] lane by lane,
/// in intrinsics), else written out so that the compiler may vectorise it.
#[inline(always)]
fn kernel4<const FMA: bool>(x: F4) -> (F4, F4) {
    #[cfg(target_arch = "x86_64")]
    if FMA {
        // SAFETY: `FMA` is only true inside `run_avx2_fma` (see `fma4`).
        return unsafe { kernel4_avx2(x) };
    }
    let (s0, c0) = kernel::<FMA>(x[0]);
    let (s1, c1) = kernel::<FMA>(x[1]);
    let (s2, c2) = kernel::<FMA>(x[2]);
    let (s3, c3) = kernel::<FMA>(x[3]);
    ([s0, s1, s2, s3], [c0, c1, c2, c3])
}

/// [`kernel_fma`] on four lanes in AVX2 + FMA intrinsics, the same operations in the same order
/// ([`kernel4n_avx2`] of one register).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
fn kernel4_avx2(x: F4) -> (F4, F4) {
    let ([s], [c]) = kernel4n_avx2::<1>([x]);
    (s, c)
}

/// [`kernel_fma`] when `FMA` (compiled inside [`dispatch`]'s FMA clone), else [`kernel_plain`].
#[inline(always)]
fn kernel<const FMA: bool>(x: f64) -> (f64, f64) {
    if FMA { kernel_fma(x) } else { kernel_plain(x) }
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

/// Sines and cosines of `N` angles at once (vectorised), each as [`sin_cos`].
#[inline]
pub(crate) fn sin_cos_n<const N: usize>(x: [f64; N]) -> ([f64; N], [f64; N]) {
    let mut s = [0.0; N];
    let mut c = [0.0; N];
    sin_cos_into::<false>(&x, &mut s, &mut c);
    (s, c)
}

/// Sines and cosines of every element of `x` into `s` and `c` (the shortest of the three
/// lengths), four lanes at a time; with `FMA` (inside [`dispatch`]) within two ulps of
/// `f64::sin_cos`, else within one.
#[inline(always)]
pub(crate) fn sin_cos_into<const FMA: bool>(x: &[f64], s: &mut [f64], c: &mut [f64]) {
    const LANES: usize = 4;
    let len = x.len().min(s.len()).min(c.len());
    let (x, s, c) = (&x[..len], &mut s[..len], &mut c[..len]);
    let mut done = 0;
    while done + LANES <= len {
        let lanes: F4 = x[done..done + LANES].try_into().expect("four lanes");
        let (ls, lc) = kernel4::<FMA>(lanes);
        s[done..done + LANES].copy_from_slice(&ls);
        c[done..done + LANES].copy_from_slice(&lc);
        done += LANES;
    }
    if done < len && len >= LANES {
        // The last lanes overlap the previous chunk (recomputing a few values, no copy).
        let from = len - LANES;
        let (ls, lc) = kernel4::<FMA>(x[from..].try_into().expect("four lanes"));
        s[from..].copy_from_slice(&ls);
        c[from..].copy_from_slice(&lc);
    } else if done < len {
        let mut lanes = [0.0; LANES];
        lanes[..len].copy_from_slice(x);
        let (ls, lc) = kernel4::<FMA>(lanes);
        s.copy_from_slice(&ls[..len]);
        c.copy_from_slice(&lc[..len]);
    }
    // Rare: huge, infinite or NaN arguments take the library path.
    if !all_below_limit::<FMA>(x) {
        sin_cos_beyond_limit(x, s, c);
    }
}

/// [`sin_cos_into`]'s parts for a caller that lays out its own lanes (the FK walk): whether
/// every value of `x` is in the fast path's range (`|v| < LIMIT`, so also finite), checked
/// four lanes at a time.
#[inline(always)]
pub(crate) fn all_below_limit<const FMA: bool>(x: &[f64]) -> bool {
    #[cfg(target_arch = "x86_64")]
    if FMA && x.len() >= 4 {
        use std::arch::x86_64::*;
        // SAFETY: `FMA` is only true inside `run_avx2_fma` (see `fma4`); every load is of
        // four values inside `x`.
        unsafe {
            // (No closure: it would not be compiled with the clone's features.) `|v|` as the
            // bits of `v` without the sign; NaN compares false.
            let abs = _mm256_set1_pd(f64::from_bits(!(1 << 63)));
            let limit = _mm256_set1_pd(LIMIT);
            // The last four values first, overlapping the last whole chunk (no copy of the rest).
            let v = _mm256_and_pd(_mm256_loadu_pd(x.as_ptr().add(x.len() - 4)), abs);
            let mut ok = _mm256_cmp_pd::<_CMP_LT_OQ>(v, limit);
            let mut at = 0;
            while at + 4 < x.len() {
                let v = _mm256_and_pd(_mm256_loadu_pd(x.as_ptr().add(at)), abs);
                ok = _mm256_and_pd(ok, _mm256_cmp_pd::<_CMP_LT_OQ>(v, limit));
                at += 4;
            }
            return _mm256_movemask_pd(ok) == 0b1111;
        }
    }
    x.iter().fold(true, |ok, v| ok & (v.abs() < LIMIT))
}

/// Whether every value of `x` is finite, four lanes at a time in the clone's registers (where
/// the check costs a fifth of a scalar one): `v 0` is zero for a finite `v`, NaN else.
#[inline(always)]
pub(crate) fn all_finite<const FMA: bool>(x: &[f64]) -> bool {
    if x.len() < 4 {
        return x.iter().all(|v| v.is_finite());
    }
    let mut zero: F4 = [0.0; 4];
    let mut chunks = x.chunks_exact(4);
    for chunk in &mut chunks {
        zero = fma4::<FMA>(chunk.try_into().expect("four lanes"), 0.0, zero);
    }
    if !chunks.remainder().is_empty() {
        // The last four values, overlapping the last chunk (no copy of the rest).
        let last = x[x.len() - 4..].try_into().expect("four lanes");
        zero = fma4::<FMA>(last, 0.0, zero);
    }
    zero[0] + zero[1] + zero[2] + zero[3] == 0.0
}

/// The sines and cosines of `L` times four lanes, as [`sin_cos_into`] computes them, for
/// `|x| < LIMIT` only (see [`all_below_limit`]; other lanes need [`sin_cos_beyond_limit`]).
#[inline(always)]
pub(crate) fn sin_cos4<const FMA: bool, const L: usize>(x: [F4; L]) -> ([F4; L], [F4; L]) {
    #[cfg(target_arch = "x86_64")]
    if FMA {
        // SAFETY: `FMA` is only true inside `run_avx2_fma` (see `fma4`).
        return unsafe { kernel4n_avx2(x) };
    }
    let (mut s, mut c) = ([[0.0; 4]; L], [[0.0; 4]; L]);
    for ((s, c), x) in s.iter_mut().zip(&mut c).zip(x) {
        (*s, *c) = kernel4::<FMA>(x);
    }
    (s, c)
}

/// [`kernel_fma`] on `L` registers of four lanes at once in AVX2 + FMA intrinsics, step by
/// step (each constant loaded once for all of them, and `L` independent chains for the CPU to
/// overlap); the same operations in the same order.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
#[allow(clippy::needless_range_loop)] // the registers of several arrays in lockstep
fn kernel4n_avx2<const L: usize>(x: [F4; L]) -> ([F4; L], [F4; L]) {
    use std::arch::x86_64::*;
    // (Loops over the registers, no closures: every loop is unrolled, every value a register.)
    let zero = _mm256_setzero_pd();
    let (mut xv, mut t, mut y, mut z) = ([zero; L], [zero; L], [zero; L], [zero; L]);
    for l in 0..L {
        xv[l] = unsafe { _mm256_loadu_pd(x[l].as_ptr()) };
    }
    let (inv_pio2, to_int) = (_mm256_set1_pd(INV_PIO2), _mm256_set1_pd(TO_INT));
    let (pio2_a, pio2_b, pio2_c) = (
        _mm256_set1_pd(PIO2_A),
        _mm256_set1_pd(PIO2_B),
        _mm256_set1_pd(PIO2_C),
    );
    for l in 0..L {
        t[l] = _mm256_fmadd_pd(xv[l], inv_pio2, to_int);
        let n = _mm256_sub_pd(t[l], to_int);
        let r = _mm256_fnmadd_pd(n, pio2_a, xv[l]);
        let r = _mm256_fnmadd_pd(n, pio2_b, r);
        y[l] = _mm256_fnmadd_pd(n, pio2_c, r);
        z[l] = _mm256_mul_pd(y[l], y[l]);
    }
    let (mut ps, mut pc) = ([_mm256_set1_pd(S6); L], [_mm256_set1_pd(C6); L]);
    for (sk, ck) in [(S5, C5), (S4, C4), (S3, C3), (S2, C2), (S1, C1)] {
        let (sk, ck) = (_mm256_set1_pd(sk), _mm256_set1_pd(ck));
        for l in 0..L {
            ps[l] = _mm256_fmadd_pd(ps[l], z[l], sk);
            pc[l] = _mm256_fmadd_pd(pc[l], z[l], ck);
        }
    }
    let (half, one) = (_mm256_set1_pd(0.5), _mm256_set1_pd(1.0));
    let (one_i, two_i) = (_mm256_set1_epi64x(1), _mm256_set1_epi64x(2));
    let (mut so, mut co) = ([[0.0; 4]; L], [[0.0; 4]; L]);
    for l in 0..L {
        let sv = _mm256_fmadd_pd(_mm256_mul_pd(z[l], y[l]), ps[l], y[l]);
        let cv = _mm256_fmadd_pd(
            _mm256_mul_pd(z[l], z[l]),
            pc[l],
            _mm256_fnmadd_pd(half, z[l], one),
        );
        // quadrant(): the low bits of `t`'s mantissa are n mod 4.
        let q = _mm256_castpd_si256(t[l]);
        let swap = _mm256_castsi256_pd(_mm256_sub_epi64(
            _mm256_setzero_si256(),
            _mm256_and_si256(q, one_i),
        ));
        let sin = _mm256_blendv_pd(sv, cv, swap);
        let cos = _mm256_blendv_pd(cv, sv, swap);
        let sin_sign = _mm256_slli_epi64::<62>(_mm256_and_si256(q, two_i));
        let cos_sign = _mm256_slli_epi64::<62>(_mm256_and_si256(_mm256_add_epi64(q, one_i), two_i));
        unsafe {
            _mm256_storeu_pd(
                so[l].as_mut_ptr(),
                _mm256_xor_pd(sin, _mm256_castsi256_pd(sin_sign)),
            );
            _mm256_storeu_pd(
                co[l].as_mut_ptr(),
                _mm256_xor_pd(cos, _mm256_castsi256_pd(cos_sign)),
            );
        }
    }
    (so, co)
}

/// [`sin_cos_into`]'s library path: the values of `x` with `|v| >= LIMIT` (or NaN) overwrite
/// their sine and cosine in `s` and `c` with `f64::sin_cos`'s.
#[cold]
pub(crate) fn sin_cos_beyond_limit(x: &[f64], s: &mut [f64], c: &mut [f64]) {
    for ((x, s), c) in x.iter().zip(s).zip(c) {
        if x.abs().partial_cmp(&LIMIT) != Some(std::cmp::Ordering::Less) {
            (*s, *c) = x.sin_cos();
        }
    }
}

/// Four `f64` lanes: one AVX register in the FMA clone, plain arrays elsewhere.
pub(crate) type F4 = [f64; 4];

/// `a * b + c` lane by lane, `b` broadcast: one `vfmadd` in the FMA clone.
#[inline(always)]
pub(crate) fn fma4<const FMA: bool>(a: F4, b: f64, c: F4) -> F4 {
    #[cfg(target_arch = "x86_64")]
    if FMA {
        use std::arch::x86_64::{
            _mm256_fmadd_pd, _mm256_loadu_pd, _mm256_set1_pd, _mm256_storeu_pd,
        };
        let mut out = [0.0; 4];
        // SAFETY: `FMA` is only true inside `run_avx2_fma`, which runs where the CPU has AVX2
        // and FMA; the pointers are to four-element arrays.
        unsafe {
            let r = _mm256_fmadd_pd(
                _mm256_loadu_pd(a.as_ptr()),
                _mm256_set1_pd(b),
                _mm256_loadu_pd(c.as_ptr()),
            );
            _mm256_storeu_pd(out.as_mut_ptr(), r);
        }
        return out;
    }
    [
        a[0] * b + c[0],
        a[1] * b + c[1],
        a[2] * b + c[2],
        a[3] * b + c[3],
    ]
}

/// `a * b` lane by lane, `b` broadcast.
#[inline(always)]
pub(crate) fn mul4(a: F4, b: f64) -> F4 {
    [a[0] * b, a[1] * b, a[2] * b, a[3] * b]
}

/// `a + b` lane by lane.
#[inline(always)]
pub(crate) fn add4(a: F4, b: F4) -> F4 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3]]
}

/// Work compiled twice, for the baseline target and for CPUs with AVX2 and FMA, chosen by
/// [`dispatch`] at run time. `run` must be `#[inline(always)]` so that its body (and what it
/// inlines) is compiled with the features of the clone that calls it.
pub(crate) trait Kernel {
    /// What the work returns.
    type Output;
    /// Do the work; `FMA` says whether fused multiply-adds (and AVX2) are available.
    fn run<const FMA: bool>(self) -> Self::Output;
}

/// Run `work` in the clone compiled for this CPU: with AVX2 and FMA on x86-64 CPUs that have
/// them (detected once and cached by the standard library), else for the baseline target.
/// Results of the two clones agree to rounding, not bit for bit. The environment variable
/// `TRUNK_KINEMATICS_BASELINE=1` (read once) forces the baseline clone, to reproduce another
/// CPU's results or to test that clone (CI runs the core's tests both ways).
///
/// Inlined into its caller, and each clone a function of its own: the call costs one load, a
/// branch and the clone's own frame (with the baseline clone inlined here, every call also
/// paid for that clone's frame, which is far larger).
#[inline(always)]
pub(crate) fn dispatch<K: Kernel>(work: K) -> K::Output {
    #[cfg(target_arch = "x86_64")]
    if use_fma() {
        // SAFETY: the CPU has the features the clone is compiled for.
        return unsafe { run_avx2_fma(work) };
    }
    run_baseline(work)
}

#[inline(never)]
fn run_baseline<K: Kernel>(work: K) -> K::Output {
    work.run::<false>()
}

/// Whether [`dispatch`] runs the AVX2 + FMA clone: the CPU has both and the baseline is not
/// forced. Decided once; afterwards one relaxed load (every FK call and geometric step goes
/// through here).
#[inline]
#[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
pub(crate) fn use_fma() -> bool {
    use std::sync::atomic::{AtomicU8, Ordering};
    // 0: not decided yet, 1: baseline, 2: AVX2 + FMA.
    static CLONE: AtomicU8 = AtomicU8::new(0);
    match CLONE.load(Ordering::Relaxed) {
        2 => true,
        1 => false,
        _ => {
            let fma = decide_fma();
            CLONE.store(if fma { 2 } else { 1 }, Ordering::Relaxed);
            fma
        }
    }
}

#[cold]
fn decide_fma() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        !forced_baseline()
            && std::arch::is_x86_feature_detected!("avx2")
            && std::arch::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    false
}

/// Whether `TRUNK_KINEMATICS_BASELINE` is set (to anything but `0` or empty); read once, by
/// [`use_fma`].
#[cfg(target_arch = "x86_64")]
fn forced_baseline() -> bool {
    std::env::var_os("TRUNK_KINEMATICS_BASELINE").is_some_and(|v| !v.is_empty() && v != "0")
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn run_avx2_fma<K: Kernel>(work: K) -> K::Output {
    work.run::<true>()
}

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

// musl's / FreeBSD's atan: atan(0.5), atan(1) split in high and low parts, and the polynomial.
#[allow(clippy::excessive_precision, clippy::approx_constant)]
const ATAN_HI: [f64; 2] = [4.63647609000806093515e-01, 7.85398163397448278999e-01];
#[allow(clippy::excessive_precision, clippy::approx_constant)]
const ATAN_LO: [f64; 2] = [2.26987774529616870924e-17, 3.06161699786838301793e-17];
#[allow(clippy::excessive_precision, clippy::approx_constant)]
const AT: [f64; 11] = [
    3.33333333333329318027e-01,
    -1.99999999998764832476e-01,
    1.42857142725034663711e-01,
    -1.11111104054623557880e-01,
    9.09088713343650656196e-02,
    -7.69187620504482999495e-02,
    6.66107313738753120669e-02,
    -5.83357013379057348645e-02,
    4.97687799461593236017e-02,
    -3.65315727442169155270e-02,
    1.62858201153657823623e-02,
];
#[allow(clippy::excessive_precision, clippy::approx_constant)]
const PIO2_HI: f64 = 1.57079632679489655800e+00;
#[allow(clippy::excessive_precision, clippy::approx_constant)]
const PIO2_LO: f64 = 6.12323399573676603587e-17;
#[allow(clippy::excessive_precision, clippy::approx_constant)]
const PI_HI: f64 = 3.14159265358979311600e+00;
#[allow(clippy::excessive_precision, clippy::approx_constant)]
const PI_LO: f64 = 1.2246467991473531772e-16;

/// `atan t` for `t` in `[0, 1]`: musl's `atan` for its first three argument ranges (the only
/// ones in `[0, 1]`), the range chosen by selects instead of branches.
#[inline(always)]
fn atan_unit(t: f64) -> f64 {
    let (mid, high) = (t >= 0.4375, t >= 0.6875);
    // id -1: t; id 0: (2t - 1) / (2 + t) around atan(1/2); id 1: (t - 1) / (t + 1) around pi/4.
    let num = if high {
        t - 1.0
    } else if mid {
        2.0 * t - 1.0
    } else {
        t
    };
    let den = if high {
        t + 1.0
    } else if mid {
        2.0 + t
    } else {
        1.0
    };
    let (hi, lo) = if high {
        (ATAN_HI[1], ATAN_LO[1])
    } else if mid {
        (ATAN_HI[0], ATAN_LO[0])
    } else {
        (0.0, 0.0)
    };
    let x = num / den;
    let z = x * x;
    let w = z * z;
    let s1 = z * (AT[0] + w * (AT[2] + w * (AT[4] + w * (AT[6] + w * (AT[8] + w * AT[10])))));
    let s2 = w * (AT[1] + w * (AT[3] + w * (AT[5] + w * (AT[7] + w * AT[9]))));
    hi - ((x * (s1 + s2) - lo) - x)
}

/// `y.atan2(x)` without the C library's call and branches (its cost dominated a geometric
/// step): `atan(min/max)` by [`atan_unit`], then the octant. Within two ulps of `f64::atan2`;
/// zeros, infinities and NaN take the library path.
#[inline]
pub(crate) fn atan2(y: f64, x: f64) -> f64 {
    let (ax, ay) = (x.abs(), y.abs());
    if !(ax.is_finite() && ay.is_finite()) || (ax == 0.0 && ay == 0.0) {
        return y.atan2(x);
    }
    let steep = ay > ax;
    let t = if steep { ax / ay } else { ay / ax };
    let a = atan_unit(t);
    let a = if steep { (PIO2_HI - a) + PIO2_LO } else { a };
    let a = if x < 0.0 { (PI_HI - a) + PI_LO } else { a };
    a.copysign(y)
}

/// [`atan2`] of four lanes, bit for bit the same in every lane: the same operations (no fused
/// ones) in the same order, in one AVX register in the FMA clone.
#[inline(always)]
fn atan2_4<const FMA: bool>(y: F4, x: F4) -> F4 {
    #[cfg(target_arch = "x86_64")]
    if FMA {
        // SAFETY: `FMA` is only true inside `run_avx2_fma` (see `fma4`).
        return unsafe { atan2_4_avx(y, x) };
    }
    [
        atan2(y[0], x[0]),
        atan2(y[1], x[1]),
        atan2(y[2], x[2]),
        atan2(y[3], x[3]),
    ]
}

/// [`atan2`] on four lanes in AVX intrinsics ([`atan2_4n_avx`] of one register).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
fn atan2_4_avx(y: F4, x: F4) -> F4 {
    atan2_4n_avx::<1>([y], [x])[0]
}

/// [`atan2`] on `L` registers of four lanes at once in AVX intrinsics, step by step (each
/// constant loaded once for all of them, and `L` independent chains of two divisions for the
/// CPU to overlap); lanes with zeros on both sides, infinities or NaN are redone by the
/// library, as in [`atan2`].
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
#[allow(clippy::needless_range_loop)] // the registers of several arrays in lockstep
fn atan2_4n_avx<const L: usize>(y: [F4; L], x: [F4; L]) -> [F4; L] {
    use std::arch::x86_64::*;
    let k = |v: f64| _mm256_set1_pd(v);
    let zero = _mm256_setzero_pd();
    let (mut yv, mut xv) = ([zero; L], [zero; L]);
    for l in 0..L {
        // SAFETY: four values in each array.
        (yv[l], xv[l]) = unsafe {
            (
                _mm256_loadu_pd(y[l].as_ptr()),
                _mm256_loadu_pd(x[l].as_ptr()),
            )
        };
    }
    let sign = k(-0.0);
    let (mut ax, mut ay, mut steep, mut t) = ([zero; L], [zero; L], [zero; L], [zero; L]);
    for l in 0..L {
        (ax[l], ay[l]) = (_mm256_andnot_pd(sign, xv[l]), _mm256_andnot_pd(sign, yv[l]));
        steep[l] = _mm256_cmp_pd::<_CMP_GT_OQ>(ay[l], ax[l]);
        // min / max: ax / ay when steep, else ay / ax (both non-negative; NaN lanes are redone).
        t[l] = _mm256_div_pd(_mm256_min_pd(ax[l], ay[l]), _mm256_max_pd(ax[l], ay[l]));
    }
    // atan_unit(t), its three cases by masks instead of blends (a blend is three
    // micro-operations on the ports the arithmetic needs): `num = t a + b`, `den = t c + a`
    // with (a, b, c) = (1, 0, 0), (2, -1, 1), (1, -1, 1) for t below 0.4375, below 0.6875,
    // above. Each fused product is exact (t times 0, 1 or 2), so each is the scalar case's one
    // rounding: t, 2t - 1, t - 1 and 1, 2 + t, t + 1.
    let (one, minus_one, mid_from, high_from) = (k(1.0), k(-1.0), k(0.4375), k(0.6875));
    let (mut hi, mut lo, mut xr) = ([zero; L], [zero; L], [zero; L]);
    for l in 0..L {
        let mid = _mm256_cmp_pd::<_CMP_GE_OQ>(t[l], mid_from);
        let high = _mm256_cmp_pd::<_CMP_GE_OQ>(t[l], high_from);
        let only_mid = _mm256_andnot_pd(high, mid);
        let a_ = _mm256_add_pd(one, _mm256_and_pd(only_mid, one));
        let num = _mm256_fmadd_pd(t[l], a_, _mm256_and_pd(mid, minus_one));
        let den = _mm256_fmadd_pd(t[l], _mm256_and_pd(mid, one), a_);
        let pick =
            |m: f64, h: f64| _mm256_or_pd(_mm256_and_pd(only_mid, k(m)), _mm256_and_pd(high, k(h)));
        (hi[l], lo[l]) = (pick(ATAN_HI[0], ATAN_HI[1]), pick(ATAN_LO[0], ATAN_LO[1]));
        xr[l] = _mm256_div_pd(num, den);
    }
    let (mut z, mut w) = ([zero; L], [zero; L]);
    for l in 0..L {
        z[l] = _mm256_mul_pd(xr[l], xr[l]);
        w[l] = _mm256_mul_pd(z[l], z[l]);
    }
    let horner = |cs: &[f64]| {
        let mut p = [k(cs[cs.len() - 1]); L];
        for &c in cs[..cs.len() - 1].iter().rev() {
            let c = k(c);
            for l in 0..L {
                p[l] = _mm256_add_pd(c, _mm256_mul_pd(w[l], p[l]));
            }
        }
        p
    };
    let p1 = horner(&[AT[0], AT[2], AT[4], AT[6], AT[8], AT[10]]);
    let p2 = horner(&[AT[1], AT[3], AT[5], AT[7], AT[9]]);
    let (pio2_hi, pio2_lo, pi_hi, pi_lo) = (k(PIO2_HI), k(PIO2_LO), k(PI_HI), k(PI_LO));
    let (infinity, all_ones) = (k(f64::INFINITY), k(f64::from_bits(!0)));
    let mut out = [[0.0; 4]; L];
    let mut special = 0;
    for l in 0..L {
        let (s1, s2) = (_mm256_mul_pd(z[l], p1[l]), _mm256_mul_pd(w[l], p2[l]));
        let a = _mm256_sub_pd(
            hi[l],
            _mm256_sub_pd(
                _mm256_sub_pd(_mm256_mul_pd(xr[l], _mm256_add_pd(s1, s2)), lo[l]),
                xr[l],
            ),
        );
        // The octant.
        let a = _mm256_blendv_pd(
            a,
            _mm256_add_pd(_mm256_sub_pd(pio2_hi, a), pio2_lo),
            steep[l],
        );
        let negative_x = _mm256_cmp_pd::<_CMP_LT_OQ>(xv[l], zero);
        let a = _mm256_blendv_pd(a, _mm256_add_pd(_mm256_sub_pd(pi_hi, a), pi_lo), negative_x);
        let a = _mm256_or_pd(_mm256_andnot_pd(sign, a), _mm256_and_pd(sign, yv[l]));
        // SAFETY: four values.
        unsafe { _mm256_storeu_pd(out[l].as_mut_ptr(), a) };
        // Lanes the scalar version hands to the library: not both finite, or both zero.
        let finite = _mm256_and_pd(
            _mm256_cmp_pd::<_CMP_LT_OQ>(ax[l], infinity),
            _mm256_cmp_pd::<_CMP_LT_OQ>(ay[l], infinity),
        );
        let zeros = _mm256_and_pd(
            _mm256_cmp_pd::<_CMP_EQ_OQ>(ax[l], zero),
            _mm256_cmp_pd::<_CMP_EQ_OQ>(ay[l], zero),
        );
        let lanes = _mm256_movemask_pd(_mm256_or_pd(_mm256_andnot_pd(finite, all_ones), zeros));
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

/// [`atan2_4`] of two registers at once ([`atan2_4n_avx`] in the FMA clone).
#[inline(always)]
fn atan2_8<const FMA: bool>(y: [F4; 2], x: [F4; 2]) -> [F4; 2] {
    #[cfg(target_arch = "x86_64")]
    if FMA {
        // SAFETY: `FMA` is only true inside `run_avx2_fma` (see `fma4`).
        return unsafe { atan2_4n_avx::<2>(y, x) };
    }
    [atan2_4::<FMA>(y[0], x[0]), atan2_4::<FMA>(y[1], x[1])]
}

/// `out[k] = atan2(y[k], x[k])` for the shortest of the three lengths, four lanes at a time,
/// bit for bit [`atan2`] (in either clone).
#[inline(always)]
pub(crate) fn atan2_into<const FMA: bool>(y: &[f64], x: &[f64], out: &mut [f64]) {
    const LANES: usize = 4;
    let len = y.len().min(x.len()).min(out.len());
    let (y, x, out) = (&y[..len], &x[..len], &mut out[..len]);
    let whole = len - len % LANES;
    // Two registers at a time, then one.
    let pairs = len - len % (2 * LANES);
    for ((y, x), out) in y[..pairs]
        .chunks_exact(2 * LANES)
        .zip(x[..pairs].chunks_exact(2 * LANES))
        .zip(out[..pairs].chunks_exact_mut(2 * LANES))
    {
        let lanes =
            |v: &[f64], at: usize| -> F4 { v[at..at + LANES].try_into().expect("four lanes") };
        let a = atan2_8::<FMA>(
            [lanes(y, 0), lanes(y, LANES)],
            [lanes(x, 0), lanes(x, LANES)],
        );
        out.copy_from_slice(a.as_flattened());
    }
    for ((y, x), out) in y[pairs..whole]
        .chunks_exact(LANES)
        .zip(x[pairs..whole].chunks_exact(LANES))
        .zip(out[pairs..whole].chunks_exact_mut(LANES))
    {
        let a = atan2_4::<FMA>(
            y.try_into().expect("four lanes"),
            x.try_into().expect("four lanes"),
        );
        out.copy_from_slice(&a);
    }
    if whole < len {
        let m = len - whole;
        let (mut yl, mut xl) = ([0.0; LANES], [1.0; LANES]);
        yl[..m].copy_from_slice(&y[whole..]);
        xl[..m].copy_from_slice(&x[whole..]);
        let a = atan2_4::<FMA>(yl, xl);
        out[whole..].copy_from_slice(&a[..m]);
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
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

    /// SplitMix64, so that the test needs no dependency and is the same everywhere.
    pub(crate) fn uniform(state: &mut u64, lo: f64, hi: f64) -> f64 {
        *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = *state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        lo + (hi - lo) * ((z >> 11) as f64 / (1u64 << 53) as f64)
    }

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
        sin_cos_into::<false>(x, &mut s, &mut c);
        check(&s, &c);
        if use_fma() {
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
        fn run<const FMA: bool>(self) {
            sin_cos_into::<FMA>(self.0, self.1, self.2)
        }
    }

    #[test]
    fn fma_kernel_agrees_with_std_to_two_ulps() {
        if !use_fma() {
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
    fn atan2_agrees_with_std_to_two_ulps() {
        let mut state = 19;
        let check = |y: f64, x: f64| {
            let (a, a0) = (atan2(y, x), y.atan2(x));
            assert!(
                (a - a0).abs() <= 2.0 * f64::EPSILON * a0.abs().max(f64::MIN_POSITIVE),
                "atan2({y:e}, {x:e}) = {a:e} vs {a0:e}"
            );
        };
        for scale in [1e-300, 1e-20, 1e-3, 1.0, 1e3, 1e20, 1e300] {
            for _ in 0..100_000 {
                let (y, x) = (
                    uniform(&mut state, -scale, scale),
                    uniform(&mut state, -1.0, 1.0),
                );
                check(y, x);
                check(x, y);
            }
        }
        // The range boundaries of atan, the octant boundaries, and exact zeros of either side.
        for t in [0.4375f64, 0.6875, 1.0, 1e-30, 2f64.powi(-27)] {
            for v in [t, t.next_up(), t.next_down()] {
                for (sy, sx) in [(1.0, 1.0), (-1.0, 1.0), (1.0, -1.0), (-1.0, -1.0)] {
                    check(sy * v, sx * 1.0);
                    check(sy * 1.0, sx * v);
                }
            }
        }
        for (y, x) in [
            (0.0, 1.0),
            (-0.0, 1.0),
            (0.0, -1.0),
            (-0.0, -1.0),
            (1.0, 0.0),
            (1.0, -0.0),
        ] {
            assert_eq!(atan2(y, x).to_bits(), y.atan2(x).to_bits(), "{y} {x}");
        }
        for (y, x) in [
            (0.0, 0.0),
            (-0.0, -0.0),
            (f64::INFINITY, 1.0),
            (1.0, f64::NEG_INFINITY),
        ] {
            assert_eq!(atan2(y, x).to_bits(), y.atan2(x).to_bits(), "{y} {x}");
        }
        assert!(atan2(f64::NAN, 1.0).is_nan() && atan2(1.0, f64::NAN).is_nan());
    }

    struct Both<'a>(&'a [f64], &'a [f64], &'a mut [f64]);
    impl Kernel for Both<'_> {
        type Output = ();
        fn run<const FMA: bool>(self) {
            atan2_into::<FMA>(self.0, self.1, self.2)
        }
    }

    /// The four-lane atan2 is the scalar one bit for bit, in both clones, for every length
    /// (padding lanes) and for the values the scalar one hands to the library.
    #[test]
    fn atan2_into_is_atan2_bit_for_bit() {
        let mut state = 41;
        let mut ys = Vec::new();
        let mut xs = Vec::new();
        for scale in [1e-300, 1e-3, 1.0, 1e300] {
            for _ in 0..20_000 {
                ys.push(uniform(&mut state, -scale, scale));
                xs.push(uniform(&mut state, -1.0, 1.0));
            }
        }
        for t in [0.4375f64, 0.6875, 1.0] {
            for v in [t, t.next_up(), t.next_down()] {
                for (sy, sx) in [(1.0, 1.0), (-1.0, 1.0), (1.0, -1.0), (-1.0, -1.0)] {
                    ys.extend([sy * v, sy]);
                    xs.extend([sx, sx * v]);
                }
            }
        }
        let specials = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        for &y in &specials {
            for &x in &specials {
                ys.push(y);
                xs.push(x);
            }
        }
        let expected: Vec<u64> = ys
            .iter()
            .zip(&xs)
            .map(|(y, x)| atan2(*y, *x).to_bits())
            .collect();
        for len in [
            0,
            1,
            2,
            3,
            4,
            5,
            7,
            8,
            9,
            12,
            13,
            16,
            ys.len(),
            ys.len() - 4,
        ] {
            for forced in [false, true] {
                let mut out = vec![9.0; len];
                if forced {
                    atan2_into::<false>(&ys[..len], &xs[..len], &mut out);
                } else {
                    dispatch(Both(&ys[..len], &xs[..len], &mut out));
                }
                for k in 0..len {
                    let got = out[k].to_bits();
                    let nan = f64::from_bits(expected[k]).is_nan() && out[k].is_nan();
                    assert!(got == expected[k] || nan, "atan2({:e}, {:e})", ys[k], xs[k]);
                }
            }
        }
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
