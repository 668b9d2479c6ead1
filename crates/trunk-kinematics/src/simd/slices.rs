//! The lane drivers over slices: sines and cosines, `atan2` and range checks of whole slices,
//! four lanes at a time through the token's operations ([`Isa`]), with the scalar algorithms
//! of [`crate::math`] for what the lanes leave.

use super::isa::{Baseline, Isa};
use super::lanes::F4;
use crate::math;

/// Sines and cosines of `N` angles at once (vectorised), each as [`math::sin_cos`].
#[inline]
pub(crate) fn sin_cos_n<const N: usize>(x: [f64; N]) -> ([f64; N], [f64; N]) {
    let mut s = [0.0; N];
    let mut c = [0.0; N];
    sin_cos_into(Baseline, &x, &mut s, &mut c);
    (s, c)
}

/// Sines and cosines of every element of `x` into `s` and `c` (the shortest of the three
/// lengths), four lanes at a time; with the AVX2 + FMA token within two ulps of
/// `f64::sin_cos`, else within one.
#[inline(always)]
pub(crate) fn sin_cos_into<S: Isa>(simd: S, x: &[f64], s: &mut [f64], c: &mut [f64]) {
    const LANES: usize = 4;
    let len = x.len().min(s.len()).min(c.len());
    let (x, s, c) = (&x[..len], &mut s[..len], &mut c[..len]);
    let mut done = 0;
    while done + LANES <= len {
        let lanes: F4 = x[done..done + LANES].try_into().expect("four lanes");
        let ([ls], [lc]) = simd.sin_cos4([lanes]);
        s[done..done + LANES].copy_from_slice(&ls);
        c[done..done + LANES].copy_from_slice(&lc);
        done += LANES;
    }
    if done < len && len >= LANES {
        // The last lanes overlap the previous chunk (recomputing a few values, no copy).
        let from = len - LANES;
        let ([ls], [lc]) = simd.sin_cos4([x[from..].try_into().expect("four lanes")]);
        s[from..].copy_from_slice(&ls);
        c[from..].copy_from_slice(&lc);
    } else if done < len {
        let mut lanes = [0.0; LANES];
        lanes[..len].copy_from_slice(x);
        let ([ls], [lc]) = simd.sin_cos4([lanes]);
        s.copy_from_slice(&ls[..len]);
        c.copy_from_slice(&lc[..len]);
    }
    // Rare: huge, infinite or NaN arguments take the library path.
    if !all_below_limit(simd, x) {
        math::sin_cos_beyond_limit(x, s, c);
    }
}

/// [`sin_cos_into`]'s parts for a caller that lays out its own lanes (the FK walk): whether
/// every value of `x` is in the fast path's range (`|v| < math::LIMIT`, so also finite), checked
/// four lanes at a time.
#[inline(always)]
pub(crate) fn all_below_limit<S: Isa>(simd: S, x: &[f64]) -> bool {
    simd.all_below(x, math::LIMIT)
}

/// The sines and cosines of `L` times four lanes, as [`sin_cos_into`] computes them, for
/// `|x| < math::LIMIT` only (see [`all_below_limit`]; other lanes need [`math::sin_cos_beyond_limit`]).
#[inline(always)]
pub(crate) fn sin_cos4<S: Isa, const L: usize>(simd: S, x: [F4; L]) -> ([F4; L], [F4; L]) {
    simd.sin_cos4(x)
}

/// `out[k] = atan2(y[k], x[k])` for the shortest of the three lengths, four lanes at a time,
/// bit for bit [`math::atan2`] (in either clone).
#[inline(always)]
pub(crate) fn atan2_into<S: Isa>(simd: S, y: &[f64], x: &[f64], out: &mut [f64]) {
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
        let a = simd.atan2_4(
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
        let [a] = simd.atan2_4(
            [y.try_into().expect("four lanes")],
            [x.try_into().expect("four lanes")],
        );
        out.copy_from_slice(&a);
    }
    if whole < len {
        let m = len - whole;
        let (mut yl, mut xl) = ([0.0; LANES], [1.0; LANES]);
        yl[..m].copy_from_slice(&y[whole..]);
        xl[..m].copy_from_slice(&x[whole..]);
        let [a] = simd.atan2_4([yl], [xl]);
        out[whole..].copy_from_slice(&a[..m]);
    }
}

/// Whether every value of `x` is finite, four lanes at a time in the clone's registers (where
/// the check costs a fifth of a scalar one): `v 0` is zero for a finite `v`, NaN else.
#[inline(always)]
pub(crate) fn all_finite<S: Isa>(simd: S, x: &[f64]) -> bool {
    if x.len() < 4 {
        return x.iter().all(|v| v.is_finite());
    }
    let mut zero: F4 = [0.0; 4];
    let mut chunks = x.chunks_exact(4);
    for chunk in &mut chunks {
        zero = simd.fma4(chunk.try_into().expect("four lanes"), 0.0, zero);
    }
    if !chunks.remainder().is_empty() {
        // The last four values, overlapping the last chunk (no copy of the rest).
        let last = x[x.len() - 4..].try_into().expect("four lanes");
        zero = simd.fma4(last, 0.0, zero);
    }
    zero[0] + zero[1] + zero[2] + zero[3] == 0.0
}
