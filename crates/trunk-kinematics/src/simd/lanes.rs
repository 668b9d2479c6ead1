//! Four `f64` lanes, the unit of the vectorised paths: one AVX register in the AVX2 + FMA
//! clone, plain arrays (which the compiler may vectorise) elsewhere. The operations that
//! differ between the clones are the token's ([`Isa::fma4`]); the others are here.

use super::Isa;

/// Four `f64` lanes.
pub(crate) type F4 = [f64; 4];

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
