//! The fused 3x3 layer: every product with a rotation in the FK walk and the geometric step,
//! fused with the AVX2 + FMA token and plain with the baseline one.
//!
//! Two layouts of the same sums: the walk keeps a frame as its columns in lanes ([`Columns`],
//! one `vfmadd` per column and term), the geometric step works on `Mat3` entries (scalars).
//! Either way entry `(r, c)` of `a b` is `fma(a_r2, b_2c, fma(a_r1, b_1c, a_r0 b_0c))`, so
//! both give the same bits (tested). Everything is `#[inline(always)]`, compiled in the
//! caller's clone, so code run in one clone computes the same bits wherever it calls these
//! ([`Robot::correct`](crate::Robot::correct) and its exhaustive `correct_all`, for one; a
//! caller left out of line calls the correctly rounded library `fma`, the same bits again).

use super::{F4, Isa, mul4};
use crate::model::Vec3;
use crate::model::rotation::Mat3;

/// A rotation as its three columns in lanes (the fourth lane zero).
pub(crate) type Columns = [F4; 3];

/// `x0 y0 + x1 y1 + x2 y2`, in that order.
#[inline(always)]
pub(crate) fn dot3<S: Isa>(simd: S, x: [f64; 3], y: [f64; 3]) -> f64 {
    simd.fma(x[2], y[2], simd.fma(x[1], y[1], x[0] * y[0]))
}

/// `a b`, written out (nalgebra's generic product is not unrolled in the hot loop); each entry
/// summed in the order of the index.
#[inline(always)]
pub(crate) fn mul3<S: Isa>(simd: S, a: &Mat3, b: &Mat3) -> Mat3 {
    let e = |r: usize, c: usize| {
        dot3(
            simd,
            [a[(r, 0)], a[(r, 1)], a[(r, 2)]],
            [b[(0, c)], b[(1, c)], b[(2, c)]],
        )
    };
    Mat3::new(
        e(0, 0),
        e(0, 1),
        e(0, 2),
        e(1, 0),
        e(1, 1),
        e(1, 2),
        e(2, 0),
        e(2, 1),
        e(2, 2),
    )
}

/// `m v`, written out.
#[inline(always)]
pub(crate) fn times<S: Isa>(simd: S, m: &Mat3, v: &Vec3) -> Vec3 {
    let e = |r: usize| dot3(simd, [m[(r, 0)], m[(r, 1)], m[(r, 2)]], [v.x, v.y, v.z]);
    Vec3::new(e(0), e(1), e(2))
}

/// `m^T v`, written out.
#[inline(always)]
pub(crate) fn tr_times<S: Isa>(simd: S, m: &Mat3, v: &Vec3) -> Vec3 {
    let e = |c: usize| dot3(simd, [m[(0, c)], m[(1, c)], m[(2, c)]], [v.x, v.y, v.z]);
    Vec3::new(e(0), e(1), e(2))
}

/// Rows `(a, b)` of a matrix turned by the angle of sine `s` and cosine `c` in their plane:
/// `(c a - s b, s a + c b)`, the products with `a` fused.
#[inline(always)]
pub(crate) fn turn_rows<S: Isa>(
    simd: S,
    a: [f64; 3],
    b: [f64; 3],
    s: f64,
    c: f64,
) -> ([f64; 3], [f64; 3]) {
    let mut p = [[0.0; 3]; 2];
    for k in 0..3 {
        p[0][k] = simd.fma(c, a[k], -(s * b[k]));
        p[1][k] = simd.fma(s, a[k], c * b[k]);
    }
    (p[0], p[1])
}

/// Columns `(a, b)` of a frame times the rotation by the angle of sine `s` and cosine `c` in
/// their plane: `(c a + s b, c b - s a)`. Both products with `a` come first and `b` enters
/// through the fused multiply-adds: in the walk `b` is the column finished last, so the chain
/// of three turns per link is only as long as one `mul` and three `fma`s (the latency of a
/// product with the 3x3 matrix).
#[inline(always)]
pub(crate) fn turn_columns<S: Isa>(simd: S, a: F4, b: F4, c: f64, s: f64) -> (F4, F4) {
    (simd.fma4(b, s, mul4(a, c)), simd.fma4(b, c, mul4(a, -s)))
}

/// `f v` for a frame `f` as columns, lane by lane.
#[inline(always)]
pub(crate) fn columns_apply<S: Isa>(simd: S, f: &Columns, v: &Vec3) -> F4 {
    simd.fma4(f[2], v.z, simd.fma4(f[1], v.y, mul4(f[0], v.x)))
}

/// `f m` for a frame `f` as columns: column `j` is `f` applied to column `j` of `m`.
#[inline(always)]
pub(crate) fn columns_times<S: Isa>(simd: S, f: &Columns, m: &Mat3) -> Columns {
    let m = m.as_slice(); // column-major
    [
        simd.fma4(f[2], m[2], simd.fma4(f[1], m[1], mul4(f[0], m[0]))),
        simd.fma4(f[2], m[5], simd.fma4(f[1], m[4], mul4(f[0], m[3]))),
        simd.fma4(f[2], m[8], simd.fma4(f[1], m[7], mul4(f[0], m[6]))),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::tests::uniform;
    use crate::simd::{Baseline, Kernel, dispatch};

    /// The two layouts are one layer: `a b` and `a v` from entries and from columns, bit for
    /// bit, in both clones.
    #[test]
    fn rows_and_columns_give_the_same_bits() {
        struct Check(Vec<(Mat3, Mat3, Vec3)>);
        impl Kernel for Check {
            type Output = ();
            #[inline(always)]
            fn run<S: Isa>(self, simd: S) {
                for (a, b, v) in &self.0 {
                    let cols: Columns =
                        std::array::from_fn(|j| [a[(0, j)], a[(1, j)], a[(2, j)], 0.0]);
                    let product = columns_times(simd, &cols, b);
                    let by_entries = mul3(simd, a, b);
                    let applied = columns_apply(simd, &cols, v);
                    let by_rows = times(simd, a, v);
                    for r in 0..3 {
                        for c in 0..3 {
                            assert_eq!(product[c][r].to_bits(), by_entries[(r, c)].to_bits());
                        }
                        assert_eq!(applied[r].to_bits(), by_rows[r].to_bits());
                    }
                    let transposed = tr_times(simd, &a.transpose(), v);
                    assert_eq!(transposed, by_rows);
                }
            }
        }
        let mut state = 23;
        let cases: Vec<(Mat3, Mat3, Vec3)> = (0..2000)
            .map(|_| {
                let mut u = || uniform(&mut state, -2.0, 2.0);
                (
                    Mat3::from_fn(|_, _| u()),
                    Mat3::from_fn(|_, _| u()),
                    Vec3::new(u(), u(), u()),
                )
            })
            .collect();
        Check(cases.clone()).run(Baseline);
        dispatch(Check(cases));
    }
}
