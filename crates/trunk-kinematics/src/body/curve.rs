//! A space curve given by samples, and where a sphere about a point of it first leaves it.
//!
//! The curve is the polyline through its samples: consecutive samples are joined by straight
//! segments (linear interpolation in the arc length of each segment), so that a joint placed
//! "on the curve" lies on one of those segments. A smooth curve is approximated as closely as
//! it is sampled; every distance this module reports is to the polyline itself. Repeated
//! samples (segments of length zero) are allowed and skipped.

use crate::error::{Error, Result};
use crate::model::Vec3;

/// A point of a polyline: on segment `segment` (from sample `segment` to `segment + 1`) at
/// the fraction `t` in `[0, 1]` of it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurvePoint {
    /// The segment's index (its first sample).
    pub segment: usize,
    /// The fraction of the segment, in `[0, 1]`.
    pub t: f64,
    /// The point itself.
    pub point: Vec3,
}

impl CurvePoint {
    /// The first sample of a polyline, as a point of it.
    pub fn start(points: &[Vec3]) -> CurvePoint {
        CurvePoint {
            segment: 0,
            t: 0.0,
            point: points[0],
        }
    }
}

/// Check the samples of a curve: at least two, every coordinate finite and at most
/// [`MAX_MAGNITUDE`](crate::MAX_MAGNITUDE). `name` is the argument's name in the error.
pub fn check_samples(name: &'static str, points: &[[f64; 3]]) -> Result<()> {
    if points.len() < 2 {
        return Err(Error::InvalidArgument {
            name,
            what: format!(
                "a curve needs at least 2 samples (an (m, 3) array, m >= 2), got {}",
                points.len()
            ),
        });
    }
    crate::error::check_coordinate_rows(name, points)
}

/// The first point of the polyline `points` after `from` (along the curve) at the distance `r`
/// from `centre`, when `from` lies inside the sphere (`|from.point - centre| < r`; the joint
/// before a link is the usual centre, and lies on the curve at `from`). `None` when the rest
/// of the curve stays inside the sphere: the curve is too short for a chord of length `r`.
///
/// On each segment `a + t e` the squared distance minus `r^2` is the convex quadratic
/// `|e|^2 t^2 + 2 (e . (a - c)) t + |a - c|^2 - r^2`; as the curve is inside the sphere up to
/// the segment's part after `from`, the curve leaves it at the larger root, taken in the form
/// without cancellation.
#[inline]
pub fn sphere_exit(points: &[Vec3], from: CurvePoint, centre: &Vec3, r: f64) -> Option<CurvePoint> {
    let r2 = r * r;
    for segment in from.segment..points.len().saturating_sub(1) {
        // A segment ending inside the sphere lies inside it from `from` on (the distance is
        // convex along it): one test instead of the quadratic.
        if (points[segment + 1] - centre).norm_squared() < r2 {
            continue;
        }
        let a = points[segment];
        let e = points[segment + 1] - a;
        let qa = e.norm_squared();
        if qa == 0.0 {
            continue;
        }
        let w = a - centre;
        let qb = e.dot(&w);
        let qc = w.norm_squared() - r2;
        let disc = (qb * qb - qa * qc).max(0.0);
        let root = disc.sqrt();
        let t = if qb > 0.0 {
            // -qc >= 0 when a is inside; when a lies outside (only on the first segment, before
            // `from`), the larger root is still the exit.
            if qb + root > 0.0 {
                -qc / (qb + root)
            } else {
                continue;
            }
        } else {
            (root - qb) / qa
        };
        let t0 = if segment == from.segment { from.t } else { 0.0 };
        if t.is_finite() && t <= 1.0 && t >= t0 {
            // The exit on this segment; a point of the segment end is the next segment's start.
            return Some(CurvePoint {
                segment,
                t,
                point: a + e * t,
            });
        }
    }
    None
}

/// The largest distance from `centre` of the polyline `points` after `from` (at a sample or
/// at `from` itself: the distance is convex along each segment).
pub fn farthest(points: &[Vec3], from: CurvePoint, centre: &Vec3) -> f64 {
    points[from.segment + 1..]
        .iter()
        .map(|p| (p - centre).norm())
        .fold((from.point - centre).norm(), f64::max)
}

/// The distance from `p` to the polyline `points` (the nearest point of any segment).
pub fn distance_to(points: &[Vec3], p: &Vec3) -> f64 {
    if points.len() == 1 {
        return (points[0] - p).norm();
    }
    points
        .windows(2)
        .map(|s| {
            let e = s[1] - s[0];
            let qa = e.norm_squared();
            let t = if qa > 0.0 {
                ((p - s[0]).dot(&e) / qa).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (s[0] + e * t - p).norm()
        })
        .fold(f64::INFINITY, f64::min)
}

/// The length of the polyline `points`.
pub fn arc_length(points: &[Vec3]) -> f64 {
    points.windows(2).map(|s| (s[1] - s[0]).norm()).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn uniform(state: &mut u64, lo: f64, hi: f64) -> f64 {
        crate::math::tests::uniform(state, lo, hi)
    }

    /// Against a dense march along the polyline: the exit is the first sample of the march
    /// whose distance reaches `r`, to the march's step.
    #[test]
    fn the_exit_is_the_first_crossing() {
        let mut state = 5;
        for _ in 0..300 {
            let points: Vec<Vec3> = (0..12)
                .map(|_| {
                    Vec3::new(
                        uniform(&mut state, -1.0, 1.0),
                        uniform(&mut state, -1.0, 1.0),
                        uniform(&mut state, -1.0, 1.0),
                    )
                })
                .collect();
            let from = CurvePoint {
                segment: 2,
                t: 0.4,
                point: points[2] + (points[3] - points[2]) * 0.4,
            };
            let r = uniform(&mut state, 0.05, 1.5);
            let centre = from.point;
            let exit = sphere_exit(&points, from, &centre, r);
            // The march.
            let mut marched = None;
            'outer: for s in from.segment..points.len() - 1 {
                let steps = 4000;
                for k in 0..=steps {
                    let t = k as f64 / steps as f64;
                    if s == from.segment && t < from.t {
                        continue;
                    }
                    let p = points[s] + (points[s + 1] - points[s]) * t;
                    if (p - centre).norm() >= r {
                        marched = Some((s, t));
                        break 'outer;
                    }
                }
            }
            match (exit, marched) {
                (Some(e), Some((s, t))) => {
                    assert!(((e.point - centre).norm() - r).abs() < 1e-12);
                    assert_eq!(e.segment, s, "{e:?} {t}");
                    assert!(t - e.t <= 1.0 / 4000.0 + 1e-12 && t >= e.t - 1e-12);
                }
                (None, None) => assert!(farthest(&points, from, &centre) < r),
                (e, m) => panic!("exit {e:?}, march {m:?}"),
            }
        }
    }

    #[test]
    fn distances_and_lengths() {
        let points = [
            Vec3::zeros(),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 2.0, 0.0),
        ];
        assert_eq!(arc_length(&points), 3.0);
        assert!((distance_to(&points, &Vec3::new(0.5, -1.0, 0.0)) - 1.0).abs() < 1e-15);
        assert!((distance_to(&points, &Vec3::new(2.0, 1.0, 0.0)) - 1.0).abs() < 1e-15);
        assert!((distance_to(&points, &Vec3::new(-3.0, 0.0, 4.0)) - 5.0).abs() < 1e-15);
        let from = CurvePoint::start(&points);
        assert!((farthest(&points, from, &Vec3::zeros()) - 5f64.sqrt()).abs() < 1e-15);
        assert!(check_samples("curve", &[[0.0; 3]]).is_err());
        assert!(check_samples("curve", &[[0.0; 3], [f64::NAN, 0.0, 0.0]]).is_err());
    }
}
