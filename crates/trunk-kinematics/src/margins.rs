//! How far configurations are from the robot's limits and from obstacles: the bend of every
//! link against its parent's line ([`bends_into`]), the distance of every activation angle to
//! its nearest bound ([`limit_distances_into`]), the nearness of every joint to a limit
//! ([`nearness_into`]), and the signed clearance of link segments to spherical obstacles
//! ([`clearances_into`], [`nearest_clearances_into`]).
//!
//! Every function takes a batch of configurations as [`run::fk_batch`](crate::run::fk_batch)
//! does: `B * n` rows of `[tx, ty, tz]` for an `n`-link robot, `B >= 0`. Bends and clearances
//! are measured on the link ends `p_0 .. p_n` of the batch forward kinematics (the same numbers
//! as `fk_batch`): link `i`'s segment is `p_{i-1} p_i`, its direction the global projection
//! `T_i^0`. Large batches run on rayon's pool (feature `rayon`); every result is the same
//! bits whatever the number of threads. A non-finite angle is [`Error::NotFinite`] naming its
//! row in the batch; an output of the wrong length is [`Error::WrongLength`] naming it.
//!
//! ```
//! use trunk_kinematics::{Link, Robot, Sphere, Vec3, margins};
//!
//! let robot = Robot::new(vec![Link::straight(1.0).with_bend_limit(1.0), Link::straight(1.0)])?;
//! let angles = [[0.5, 0.0, 0.0], [0.0, 0.0, 0.0]];
//! let mut bends = [0.0; 2];
//! margins::bends_into(&robot, &angles, &mut bends)?;
//! assert!((bends[0] - 0.5).abs() < 1e-12 && bends[1].abs() < 1e-12);
//! let mut nearness = [0.0; 2];
//! margins::nearness_into(&robot, &angles, &mut nearness)?;
//! assert!((nearness[0] - 0.5).abs() < 1e-12 && nearness[1].is_nan());
//! let ball = [Sphere::new(Vec3::new(0.0, 2.0, 0.0), 0.5)];
//! let (mut segments, mut per_obstacle) = ([0.0; 2], [0.0; 1]);
//! margins::nearest_clearances_into(&robot, &[[0.0; 3]; 2], &ball, &mut segments, &mut per_obstacle)?;
//! assert!((segments[0] - 1.5).abs() < 1e-12 && (per_obstacle[0] - 1.5).abs() < 1e-12);
//! # Ok::<(), trunk_kinematics::Error>(())
//! ```

use std::f64::consts::PI;

use crate::error::{Error, Result, check_finite_rows};
use crate::ik::problem::{Sphere, check_obstacles};
use crate::model::link::bend_angle;
use crate::model::{Robot, Vec3};

/// Rows (configurations times links) of one piece of work: small enough that a piece's link
/// ends stay in cache, large enough to amortise a task. Results do not depend on it.
const PIECE_ROWS: usize = 4096;

/// Guards the divisions by a half range or a bend limit of zero.
const TINY: f64 = 1e-12;

/// The bend of every link, `B * n` angles (radians, in `[0, pi]`) into `out`: the angle
/// between the direction of link `i - 1` (the base z axis for link 1) and that of link `i`,
/// their global projections `T^0`, the angle a bend limit bounds
/// ([`Link::bend_fits`](crate::Link::bend_fits)).
pub fn bends_into(robot: &Robot, angles: &[[f64; 3]], out: &mut [f64]) -> Result<()> {
    let n = robot.len();
    in_pieces(robot, angles, out, n, true, |_, points, out| {
        for (p, bends) in points.chunks_exact(n + 1).zip(out.chunks_exact_mut(n)) {
            let mut parent = Vec3::z();
            for (i, bend) in bends.iter_mut().enumerate() {
                let line = p[i + 1] - p[i];
                *bend = bend_angle(&parent, &line);
                parent = line;
            }
        }
    })?;
    Ok(())
}

/// The distance of every activation angle to its nearest bound, `B * n` rows into `out`
/// (radians): `min(t - lower, upper - t)` over the finite bounds of its range, negative
/// outside the range; NaN for an angle without a finite bound and for a locked angle (a range
/// of one value has no room to be near an end of).
pub fn limit_distances_into(
    robot: &Robot,
    angles: &[[f64; 3]],
    out: &mut [[f64; 3]],
) -> Result<()> {
    let n = robot.len();
    in_pieces(robot, angles, out, n, false, |rows, _, out| {
        for (config, distances) in rows.chunks_exact(n).zip(out.chunks_exact_mut(n)) {
            for ((link, t), d) in robot.links().iter().zip(config).zip(distances) {
                *d = [0, 1, 2].map(|a| {
                    let [lo, hi] = bounds(link, a);
                    (t[a] - lo).min(hi - t[a])
                });
            }
        }
    })?;
    Ok(())
}

/// The nearness of every joint to a limit, `B * n` values into `out`: the largest, over the
/// joint's angles with a finite bound, of `1 - distance / half range` (the distance of
/// [`limit_distances_into`]; the half range is `pi` for a range open on one side), and of
/// `bend / bend limit` if the link has one. 0 in the middle of every range with no bend, 1 at
/// a limit, above 1 outside; NaN for a joint without limits (or with locked angles only).
pub fn nearness_into(robot: &Robot, angles: &[[f64; 3]], out: &mut [f64]) -> Result<()> {
    let n = robot.len();
    in_pieces(robot, angles, out, n, true, |rows, points, out| {
        let configs = rows.chunks_exact(n).zip(points.chunks_exact(n + 1));
        for ((config, p), nearness) in configs.zip(out.chunks_exact_mut(n)) {
            let mut parent = Vec3::z();
            for (i, (link, t)) in robot.links().iter().zip(config).enumerate() {
                let line = p[i + 1] - p[i];
                // f64::max skips NaN: an angle or bend without a limit adds nothing.
                let mut near = f64::NAN;
                for (a, &t) in t.iter().enumerate() {
                    let [lo, hi] = bounds(link, a);
                    let half = if lo.is_nan() || hi.is_nan() {
                        PI
                    } else {
                        (hi - lo) / 2.0
                    };
                    near = near.max(1.0 - (t - lo).min(hi - t) / half.max(TINY));
                }
                if let Some(limit) = link.bend_limit() {
                    near = near.max(bend_angle(&parent, &line) / limit.max(TINY));
                }
                nearness[i] = near;
                parent = line;
            }
        }
    })?;
    Ok(())
}

/// The signed clearance of every link segment to every obstacle, `B * n * k` values into
/// `out` (configuration, link, obstacle, row-major): the distance from the sphere's centre to
/// the segment `p_{i-1} p_i` minus its radius, negative inside the sphere. The obstacles must
/// have finite centres and non-negative radii, as for a solve.
pub fn clearances_into(
    robot: &Robot,
    angles: &[[f64; 3]],
    obstacles: &[Sphere],
    out: &mut [f64],
) -> Result<()> {
    check_obstacles(obstacles)?;
    let n = robot.len();
    let k = obstacles.len();
    in_pieces(robot, angles, out, n * k, true, |_, points, out| {
        if k == 0 {
            return;
        }
        let segments = points
            .chunks_exact(n + 1)
            .flat_map(|p| p.windows(2))
            .zip(out.chunks_exact_mut(k));
        for (ends, gaps) in segments {
            for (gap, sphere) in gaps.iter_mut().zip(obstacles) {
                *gap = clearance(sphere, &ends[0], &ends[1]);
            }
        }
    })?;
    Ok(())
}

/// The nearest obstacle of every link segment and the nearest segment of every obstacle,
/// without the `B * n * k` table of [`clearances_into`]: `segments` gets `B * n` values, the
/// smallest clearance of each segment over the obstacles (`+inf` without obstacles);
/// `per_obstacle` gets `k` values, the smallest clearance of each obstacle over every segment
/// of every configuration (`+inf` for an empty batch).
pub fn nearest_clearances_into(
    robot: &Robot,
    angles: &[[f64; 3]],
    obstacles: &[Sphere],
    segments: &mut [f64],
    per_obstacle: &mut [f64],
) -> Result<()> {
    check_obstacles(obstacles)?;
    check_len("per_obstacle", obstacles.len(), per_obstacle.len())?;
    let n = robot.len();
    let pieces = in_pieces(robot, angles, segments, n, true, |_, points, out| {
        let mut nearest = vec![f64::INFINITY; obstacles.len()];
        let segments = points
            .chunks_exact(n + 1)
            .flat_map(|p| p.windows(2))
            .zip(out.iter_mut());
        for (ends, least) in segments {
            *least = f64::INFINITY;
            for (near, sphere) in nearest.iter_mut().zip(obstacles) {
                let gap = clearance(sphere, &ends[0], &ends[1]);
                *least = least.min(gap);
                *near = near.min(gap);
            }
        }
        nearest
    })?;
    per_obstacle.fill(f64::INFINITY);
    for nearest in pieces {
        for (out, near) in per_obstacle.iter_mut().zip(nearest) {
            *out = out.min(near);
        }
    }
    Ok(())
}

/// The bounds `[lower, upper]` of angle `axis` of `link` that limit it: NaN for an infinite
/// side, both NaN for a locked angle and for a link without angle limits.
fn bounds(link: &crate::Link, axis: usize) -> [f64; 2] {
    match link.angle_limits() {
        Some(limits) if link.locked_axes()[axis].is_none() => {
            limits[axis].map(|b| if b.is_finite() { b } else { f64::NAN })
        }
        _ => [f64::NAN; 2],
    }
}

/// The signed distance of the segment `a b` to the surface of `sphere`.
#[inline]
fn clearance(sphere: &Sphere, a: &Vec3, b: &Vec3) -> f64 {
    sphere.segment_distance(a, b) - sphere.radius
}

fn check_len(name: &'static str, expected: usize, got: usize) -> Result<()> {
    if expected == got {
        Ok(())
    } else {
        Err(Error::WrongLength {
            name,
            expected,
            got,
        })
    }
}

/// Check the batch and `out` (`width` values per configuration), then run `work` on every
/// piece of whole configurations: its rows, their link ends (computed when `positions`, else
/// empty) and its part of `out`. Returns what `work` returned for each piece, in batch order;
/// the first error in batch order, so that errors, like results, do not depend on the threads.
fn in_pieces<T: Send, R: Send>(
    robot: &Robot,
    angles: &[[f64; 3]],
    out: &mut [T],
    width: usize,
    positions: bool,
    work: impl Fn(&[[f64; 3]], &[Vec3], &mut [T]) -> R + Sync,
) -> Result<Vec<R>> {
    let n = robot.len();
    let b = crate::run::batch::configuration_count(robot, angles)?;
    check_len("out", b * width, out.len())?;
    let configs = (PIECE_ROWS / n).max(1);
    let piece = |k: usize, rows: &[[f64; 3]], out: &mut [T]| -> Result<R> {
        check_finite_rows("angles", rows).map_err(|e| e.at_rows_from(k * configs * n))?;
        let mut points = Vec::new();
        if positions {
            let len = rows.len() / n * (n + 1);
            points
                .try_reserve_exact(len)
                .map_err(|_| Error::OutOfMemory {
                    what: format!("the link ends of {} configurations", rows.len() / n),
                })?;
            points.resize(len, Vec3::zeros());
            robot.positions_batch_unchecked(rows, &mut points);
        }
        Ok(work(rows, &points, out))
    };
    // `chunks_mut` needs a positive size: an output of no values per configuration (no
    // obstacles) is split into empty parts.
    let results: Vec<Result<R>> = if width == 0 {
        angles
            .chunks(configs * n)
            .enumerate()
            .map(|(k, rows)| piece(k, rows, &mut []))
            .collect()
    } else {
        run_pieces(angles, out, configs * n, configs * width, &piece)
    };
    results.into_iter().collect()
}

/// `piece` on matching chunks of `angles` and `out`, in parallel where rayon's pool is usable.
fn run_pieces<T: Send, R: Send>(
    angles: &[[f64; 3]],
    out: &mut [T],
    rows: usize,
    values: usize,
    piece: &(impl Fn(usize, &[[f64; 3]], &mut [T]) -> Result<R> + Sync),
) -> Vec<Result<R>> {
    #[cfg(feature = "rayon")]
    if angles.len() > rows && crate::run::pool::pool_usable() {
        use rayon::prelude::*;
        return angles
            .par_chunks(rows)
            .zip(out.par_chunks_mut(values))
            .enumerate()
            .map(|(k, (a, o))| piece(k, a, o))
            .collect();
    }
    angles
        .chunks(rows)
        .zip(out.chunks_mut(values))
        .enumerate()
        .map(|(k, (a, o))| piece(k, a, o))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Axis, Link};

    #[test]
    fn a_straight_chain_has_no_bends_and_its_limits_in_the_middle() {
        let link = Link::straight(1.0).with_angle_limits([[-1.0, 1.0], [-0.5, 0.5], [0.0, 2.0]]);
        let robot = Robot::new(vec![link.clone(), link]).unwrap();
        let angles = [[0.0, 0.0, 1.0]; 2];
        let mut bends = [1.0; 2];
        bends_into(&robot, &angles, &mut bends).unwrap();
        assert_eq!(bends, [0.0; 2]);
        let mut distances = [[0.0; 3]; 2];
        limit_distances_into(&robot, &angles, &mut distances).unwrap();
        assert_eq!(distances, [[1.0, 0.5, 1.0]; 2]);
        let mut nearness = [1.0; 2];
        nearness_into(&robot, &angles, &mut nearness).unwrap();
        assert_eq!(nearness, [0.0; 2]);
    }

    #[test]
    fn locked_and_open_angles() {
        let link = Link::straight(1.0)
            .with_angle_limits([
                [-1.0, f64::INFINITY],
                [f64::NEG_INFINITY, f64::INFINITY],
                [0.0, 1.0],
            ])
            .with_locked_axis(Axis::Z, 0.25);
        let robot = Robot::new(vec![link]).unwrap();
        let mut distances = [[0.0; 3]];
        limit_distances_into(&robot, &[[0.5, 3.0, 0.25]], &mut distances).unwrap();
        assert_eq!(distances[0][0], 1.5);
        assert!(distances[0][1].is_nan() && distances[0][2].is_nan());
        let mut nearness = [0.0];
        nearness_into(&robot, &[[0.5, 3.0, 0.25]], &mut nearness).unwrap();
        assert_eq!(nearness[0], 1.0 - 1.5 / PI);
        // A braked joint has no range to be near the end of.
        let braked = Robot::new(vec![Link::straight(1.0).with_brake([0.1, 0.2, 0.3])]).unwrap();
        nearness_into(&braked, &[[0.1, 0.2, 0.3]], &mut nearness).unwrap();
        assert!(nearness[0].is_nan());
    }

    #[test]
    fn bad_input_is_an_error_naming_it() {
        let robot = crate::data::paper_six_link(1.0).unwrap();
        let mut angles = vec![[0.0; 3]; 6 * 700];
        angles[6 * 699 + 2][1] = f64::NAN;
        let mut out = vec![0.0; 6 * 700];
        let err = bends_into(&robot, &angles, &mut out).unwrap_err();
        assert!(
            matches!(err, Error::NotFinite { name: "angles", row, col: 1, .. } if row == 6 * 699 + 2),
            "{err}"
        );
        let err = bends_into(&robot, &angles[..5], &mut out).unwrap_err();
        assert!(matches!(err, Error::InvalidArgument { name: "angles", .. }));
        let err = bends_into(&robot, &angles[..6], &mut out).unwrap_err();
        assert!(matches!(err, Error::WrongLength { name: "out", .. }));
        let bad = [Sphere::new(Vec3::zeros(), -1.0)];
        let err = clearances_into(&robot, &angles[..6], &bad, &mut out[..6]).unwrap_err();
        assert!(matches!(
            err,
            Error::InvalidArgument {
                name: "obstacles",
                ..
            }
        ));
        let ball = [Sphere::new(Vec3::zeros(), 1.0)];
        let err = nearest_clearances_into(&robot, &angles[..6], &ball, &mut out[..6], &mut [])
            .unwrap_err();
        assert!(matches!(
            err,
            Error::WrongLength {
                name: "per_obstacle",
                ..
            }
        ));
    }

    #[test]
    fn no_obstacles_and_no_configurations() {
        let robot = crate::data::paper_six_link(1.0).unwrap();
        let angles = vec![[0.1; 3]; 12];
        clearances_into(&robot, &angles, &[], &mut []).unwrap();
        let mut segments = vec![0.0; 12];
        nearest_clearances_into(&robot, &angles, &[], &mut segments, &mut []).unwrap();
        assert!(segments.iter().all(|s| *s == f64::INFINITY));
        let ball = [Sphere::new(Vec3::zeros(), 1.0)];
        let mut per_obstacle = [0.0];
        nearest_clearances_into(&robot, &[], &ball, &mut [], &mut per_obstacle).unwrap();
        assert_eq!(per_obstacle, [f64::INFINITY]);
    }
}
