//! `atan2` without the C library's call and branches (its cost dominated a geometric step):
//! musl's / FreeBSD's `atan` on `[0, 1]` with the range chosen by selects, then the octant;
//! `crate::simd::atan2_into` four lanes at a time through the token's `Isa::atan2_4`, bit for bit the
//! scalar [`atan2`] in either clone.

// musl's / FreeBSD's atan: atan(0.5), atan(1) split in high and low parts, and the polynomial.
#[allow(clippy::excessive_precision, clippy::approx_constant)]
pub(crate) const ATAN_HI: [f64; 2] = [4.63647609000806093515e-01, 7.85398163397448278999e-01];
#[allow(clippy::excessive_precision, clippy::approx_constant)]
pub(crate) const ATAN_LO: [f64; 2] = [2.26987774529616870924e-17, 3.06161699786838301793e-17];
#[allow(clippy::excessive_precision, clippy::approx_constant)]
pub(crate) const AT: [f64; 11] = [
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
pub(crate) const PIO2_HI: f64 = 1.57079632679489655800e+00;
#[allow(clippy::excessive_precision, clippy::approx_constant)]
pub(crate) const PIO2_LO: f64 = 6.12323399573676603587e-17;
#[allow(clippy::excessive_precision, clippy::approx_constant)]
pub(crate) const PI_HI: f64 = 3.14159265358979311600e+00;
#[allow(clippy::excessive_precision, clippy::approx_constant)]
pub(crate) const PI_LO: f64 = 1.2246467991473531772e-16;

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::tests::uniform;
    use crate::simd::{Baseline, Isa, Kernel, atan2_into, dispatch};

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
        fn run<S: Isa>(self, simd: S) {
            atan2_into(simd, self.0, self.1, self.2)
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
                    atan2_into(Baseline, &ys[..len], &xs[..len], &mut out);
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
}
