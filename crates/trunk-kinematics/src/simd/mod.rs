//! The instruction set of the hot paths (FK, the geometric step), chosen at run time and carried
//! as a proof value.
//!
//! Every function that may use AVX2 or FMA takes a token `S: Isa` by value and reaches those
//! instructions only through it. There are two tokens: [`Baseline`], which any code may make
//! (it uses nothing the target does not have), and on x86-64 [`Avx2Fma`], which only this
//! module makes, and only once the CPU is known to have the features (x86-64-v3: AVX2, FMA,
//! BMI1/2, LZCNT and the SSE levels below, which every CPU with AVX2 and FMA has). Safe code
//! without an `Avx2Fma` in hand cannot reach an AVX2 path.
//!
//! - [`dispatch`] runs a [`Kernel`] in one of two clones, compiled for the baseline target or
//!   with AVX2 + FMA enabled, and hands it the matching token. The environment variable
//!   `TRUNK_KINEMATICS_BASELINE=1` forces the baseline clone (CI runs the tests both ways).
//! - `isa`: the tokens, [`Isa`], [`Kernel`] and [`dispatch`].
//! - [`lanes`]: four `f64` lanes ([`F4`]), the unit of the vectorised paths.
//! - `slices`: the lane drivers over slices (sines and cosines, `atan2`, range checks).
//! - [`mat3`]: the one fused 3x3 layer, the products with rotations of the FK walk and of the
//!   geometric step.
//! - `avx2`: the AVX2 + FMA token's lane kernels (sine and cosine, `atan2`, the range check),
//!   in intrinsics through `pulp`'s x86-64-v3 token, whose wrappers are safe to call with it.
//!
//! The tokens are zero-sized: passing one costs nothing. The scalar algorithms are in
//! [`crate::math`].
#![deny(clippy::undocumented_unsafe_blocks)]

#[cfg(target_arch = "x86_64")]
mod avx2;
mod isa;
pub(crate) mod lanes;
pub(crate) mod mat3;
mod slices;

#[cfg(target_arch = "x86_64")]
pub(crate) use isa::Avx2Fma;
#[cfg(test)]
pub(crate) use isa::uses_avx2_fma;
pub(crate) use isa::{Baseline, Isa, Kernel, dispatch};
pub(crate) use lanes::{F4, add4, mul4};
pub(crate) use slices::{
    all_below_limit, all_finite, atan2_into, sin_cos_into, sin_cos_n, sin_cos4,
};
