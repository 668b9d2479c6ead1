//! The instruction-set tokens: [`Isa`] and its two implementations, [`Baseline`] and (x86-64)
//! [`Avx2Fma`], which only this module makes; [`Kernel`] and [`dispatch`].

use super::lanes::F4;
use crate::math;

mod sealed {
    /// Only this module's tokens are [`Isa`](super::Isa)s.
    pub trait Sealed {}
}

/// A proof that the operations of an instruction set may run on this CPU, and those
/// operations. Implemented by [`Baseline`] and (x86-64) [`Avx2Fma`] only (sealed). Every
/// method is `#[inline(always)]`, so that it is compiled with the features of the clone that
/// calls it.
pub(crate) trait Isa: Copy + sealed::Sealed {
    /// `a b + c`, fused (one rounding) with the AVX2 + FMA token, two roundings else.
    fn fma(self, a: f64, b: f64, c: f64) -> f64;

    /// `a * b + c` lane by lane, `b` broadcast: one `vfmadd` with the AVX2 + FMA token.
    fn fma4(self, a: F4, b: f64, c: F4) -> F4;

    /// Whether every `|v|` of `x` is below `limit` (NaN is not), four lanes at a time.
    fn all_below(self, x: &[f64], limit: f64) -> bool;

    /// Sines and cosines of `L` registers of four lanes, each lane `|x| < math::LIMIT`
    /// (others are garbage): `math::kernel_plain` lane by lane with the baseline token, the
    /// fused kernel in intrinsics (`math::kernel_fma`'s operations) with the AVX2 + FMA one.
    fn sin_cos4<const L: usize>(self, x: [F4; L]) -> ([F4; L], [F4; L]);

    /// [`math::atan2`] of `L` registers of four lanes, bit for bit in every lane (the same
    /// operations in the same order, no fused ones).
    fn atan2_4<const L: usize>(self, y: [F4; L], x: [F4; L]) -> [F4; L];
}

/// The token of the baseline target: what every CPU the crate is compiled for has. Anyone may
/// make one.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Baseline;

impl sealed::Sealed for Baseline {}

impl Isa for Baseline {
    #[inline(always)]
    fn fma(self, a: f64, b: f64, c: f64) -> f64 {
        a * b + c
    }

    #[inline(always)]
    fn fma4(self, a: F4, b: f64, c: F4) -> F4 {
        [
            a[0] * b + c[0],
            a[1] * b + c[1],
            a[2] * b + c[2],
            a[3] * b + c[3],
        ]
    }

    #[inline(always)]
    fn all_below(self, x: &[f64], limit: f64) -> bool {
        x.iter().fold(true, |ok, v| ok & (v.abs() < limit))
    }

    #[inline(always)]
    fn sin_cos4<const L: usize>(self, x: [F4; L]) -> ([F4; L], [F4; L]) {
        // Written out lane by lane, for the compiler's vectoriser (SSE2, NEON).
        let (mut s, mut c) = ([[0.0; 4]; L], [[0.0; 4]; L]);
        for ((s, c), x) in s.iter_mut().zip(&mut c).zip(x) {
            let (s0, c0) = math::kernel_plain(x[0]);
            let (s1, c1) = math::kernel_plain(x[1]);
            let (s2, c2) = math::kernel_plain(x[2]);
            let (s3, c3) = math::kernel_plain(x[3]);
            (*s, *c) = ([s0, s1, s2, s3], [c0, c1, c2, c3]);
        }
        (s, c)
    }

    #[inline(always)]
    fn atan2_4<const L: usize>(self, y: [F4; L], x: [F4; L]) -> [F4; L] {
        let mut out = [[0.0; 4]; L];
        for ((out, y), x) in out.iter_mut().zip(y).zip(x) {
            *out = [
                math::atan2(y[0], x[0]),
                math::atan2(y[1], x[1]),
                math::atan2(y[2], x[2]),
                math::atan2(y[3], x[3]),
            ];
        }
        out
    }
}

/// The token of CPUs with AVX2 and FMA (pulp's x86-64-v3 token inside). Its field is private
/// to the `simd` module (the AVX2 kernels read it); only [`detected`] makes one, after
/// detecting the features: holding one proves that the AVX2 + FMA intrinsics may run.
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy, Debug)]
pub(crate) struct Avx2Fma(pub(super) pulp::x86::V3);

#[cfg(target_arch = "x86_64")]
impl sealed::Sealed for Avx2Fma {}

/// Work compiled twice, for the baseline target and for CPUs with AVX2 and FMA, chosen by
/// [`dispatch`] at run time. `run` must be `#[inline(always)]` so that its body (and what it
/// inlines) is compiled with the features of the clone that calls it.
pub(crate) trait Kernel {
    /// What the work returns.
    type Output;
    /// Do the work with the instruction set of `simd`.
    fn run<S: Isa>(self, simd: S) -> Self::Output;
}

/// Run `work` in the clone compiled for this CPU: with AVX2 and FMA on x86-64 CPUs that have
/// them (x86-64-v3, detected once), else for the baseline target. Results of the two clones
/// agree to rounding, not bit for bit. `TRUNK_KINEMATICS_BASELINE=1` (read once) forces the
/// baseline clone, to reproduce another CPU's results or to test that clone.
///
/// Inlined into its caller, and each clone a function of its own: the call costs one load, a
/// branch and the clone's own frame (were the baseline clone inlined here, every call would
/// pay for its frame, which is far larger).
#[inline(always)]
pub(crate) fn dispatch<K: Kernel>(work: K) -> K::Output {
    #[cfg(target_arch = "x86_64")]
    if let Some(simd) = detected() {
        return run_avx2_fma(simd, work);
    }
    run_baseline(work)
}

#[inline(never)]
fn run_baseline<K: Kernel>(work: K) -> K::Output {
    work.run(Baseline)
}

/// `work` in a function compiled with the token's features (pulp's `vectorize`), so that
/// everything `run` inlines uses them.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn run_avx2_fma<K: Kernel>(simd: Avx2Fma, work: K) -> K::Output {
    struct Run<K>(Avx2Fma, K);
    impl<K: Kernel> pulp::NullaryFnOnce for Run<K> {
        type Output = K::Output;
        #[inline(always)]
        fn call(self) -> K::Output {
            self.1.run(self.0)
        }
    }
    simd.0.vectorize(Run(simd, work))
}

/// Whether [`dispatch`] runs the AVX2 + FMA clone.
#[cfg(test)]
pub(crate) fn uses_avx2_fma() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        detected().is_some()
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// The AVX2 + FMA token if the CPU has x86-64-v3's features and the baseline is not forced.
/// Decided once; afterwards one relaxed load (every FK call and geometric step comes here).
#[cfg(target_arch = "x86_64")]
#[inline]
fn detected() -> Option<Avx2Fma> {
    use std::sync::atomic::{AtomicU8, Ordering};
    // 0: not decided yet, 1: baseline, 2: AVX2 + FMA.
    static CLONE: AtomicU8 = AtomicU8::new(0);
    match CLONE.load(Ordering::Relaxed) {
        // SAFETY: 2 is only stored below, after `V3::try_new` found the features on this CPU.
        2 => Some(Avx2Fma(unsafe { pulp::x86::V3::new_unchecked() })),
        1 => None,
        _ => {
            let token = detect();
            CLONE.store(if token.is_some() { 2 } else { 1 }, Ordering::Relaxed);
            token
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[cold]
fn detect() -> Option<Avx2Fma> {
    if forced_baseline() {
        return None;
    }
    pulp::x86::V3::try_new().map(Avx2Fma)
}

/// Whether `TRUNK_KINEMATICS_BASELINE` is set (to anything but `0` or empty); read once, by
/// [`detected`].
#[cfg(target_arch = "x86_64")]
fn forced_baseline() -> bool {
    std::env::var_os("TRUNK_KINEMATICS_BASELINE").is_some_and(|v| !v.is_empty() && v != "0")
}
