//! Four `f64` lanes, the unit of the vectorised paths: one AVX register in the AVX2 + FMA
//! clone, plain arrays (which the compiler may vectorise) elsewhere. The operations that
//! differ between the clones are the token's (`Isa::fma4`); the others are here.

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
