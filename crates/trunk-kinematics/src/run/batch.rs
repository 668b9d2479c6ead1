//! Many configurations at once: flat row-major buffers in, flat buffers out, no allocation
//! per configuration, and (feature `rayon`) the same in parallel with bit-identical results.
//!
//! A batch of `B` configurations of an `n`-link robot is `B * n` rows of `[tx, ty, tz]`; link
//! ends come out as `B * (n + 1)` points.

use std::ops::{ControlFlow, Range};

use crate::error::{Error, Result};
use crate::ik::problem::{Settings, SolveOptions};
use crate::ik::solve::Methods;
use crate::model::{Robot, Vec3};
use crate::run::output::{BatchPart, TrajectoryBuffers, TrajectoryOut};
use crate::run::trajectory::{check_directions, run_steps, start_of_step, validate_goals};

/// Configurations handed to one rayon task: large enough to amortise scheduling, small enough
/// to balance two to dozens of cores. Results do not depend on it.
#[cfg(feature = "rayon")]
const CHUNK: usize = 1024;

/// Work handed to one parallel task, in steps times links: enough to outweigh handing it
/// over, little enough for the tasks to balance across the threads (trajectories are never
/// split between tasks). Results do not depend on it.
const GROUP_LINK_STEPS: usize = 256 * 6;

/// The number of configurations of `robot` in the rows `angles`, or the error naming `angles`
/// when they are not a whole number of them.
pub(crate) fn configuration_count(robot: &Robot, angles: &[[f64; 3]]) -> Result<usize> {
    let n = robot.len();
    if !angles.len().is_multiple_of(n) {
        return Err(Error::InvalidArgument {
            name: "angles",
            what: format!(
                "{} rows is not a whole number of {n}-link configurations",
                angles.len()
            ),
        });
    }
    Ok(angles.len() / n)
}

/// The lengths of a batch of `robot` (finiteness is checked chunk by chunk, next to the work).
fn check_batch_shape(robot: &Robot, angles: &[[f64; 3]], out: &[Vec3]) -> Result<usize> {
    let n = robot.len();
    let b = configuration_count(robot, angles)?;
    if out.len() != b * (n + 1) {
        return Err(Error::WrongLength {
            name: "out",
            expected: b * (n + 1),
            got: out.len(),
        });
    }
    Ok(b)
}

/// Check the rows of one chunk (starting at row `first` of the batch, for the error's row
/// number) and compute it: the rows are checked while they are in cache anyway.
fn fk_batch_chunk(
    robot: &Robot,
    first: usize,
    angles: &[[f64; 3]],
    out: &mut [Vec3],
) -> Result<()> {
    crate::error::check_finite_rows("angles", angles).map_err(|e| e.at_rows_from(first))?;
    robot.positions_batch_unchecked(angles, out);
    Ok(())
}

/// Link ends of every configuration: `angles` is `B * n` rows, `out` receives `B * (n + 1)`
/// points (configuration k at `out[k * (n + 1)..]`), a piece of configurations at a time
/// (about 2^20 rows, in parallel on rayon's pool with the `rayon` feature), calling `between`
/// on the calling thread with the range of configurations of each piece: to report progress,
/// or to stop (return [`ControlFlow::Break`]). Returns the number of configurations
/// computed (the later points of `out` are left as they were). The points are those of
/// [`crate::fk::positions_into`] bit for bit whatever the number of threads; on a non-finite
/// angle, the first in batch order is the error.
///
/// ```
/// use std::ops::ControlFlow;
/// use trunk_kinematics::Vec3;
/// let robot = trunk_kinematics::data::paper_six_link(1.0).unwrap();
/// let angles = vec![[0.1, -0.2, 0.3]; 3 * 6];
/// let mut out = vec![Vec3::zeros(); 3 * 7];
/// let done = trunk_kinematics::run::fk_batch(&robot, &angles, &mut out, |_| ControlFlow::Continue(()));
/// assert_eq!(done.unwrap(), 3);
/// assert_eq!(out[6], robot.end_effector(&angles[..6]).unwrap());
/// ```
pub fn fk_batch(
    robot: &Robot,
    angles: &[[f64; 3]],
    out: &mut [Vec3],
    mut between: impl FnMut(Range<usize>) -> ControlFlow<()>,
) -> Result<usize> {
    let b = check_batch_shape(robot, angles, out)?;
    let n = robot.len();
    let piece = FK_PIECE_ROWS.div_ceil(n).max(1);
    let mut lo = 0;
    while lo < b {
        let hi = lo.saturating_add(piece).min(b);
        let rows = &angles[lo * n..hi * n];
        let points = &mut out[lo * (n + 1)..hi * (n + 1)];
        fk_batch_piece(robot, lo * n, rows, points)?;
        let done = std::mem::replace(&mut lo, hi)..hi;
        if between(done).is_break() {
            break;
        }
    }
    Ok(lo)
}

/// One piece of [`fk_batch`] (its first row `first` in the batch), on rayon's pool where it
/// is usable.
fn fk_batch_piece(
    robot: &Robot,
    first: usize,
    angles: &[[f64; 3]],
    out: &mut [Vec3],
) -> Result<()> {
    #[cfg(feature = "rayon")]
    if crate::run::pool::pool_usable() {
        use rayon::prelude::*;
        let n = robot.len();
        // Every chunk is checked and computed; the first error in batch order is reported
        // (so the error, like the result, does not depend on the number of threads).
        let errors: Vec<Error> = angles
            .par_chunks(n * CHUNK)
            .zip(out.par_chunks_mut((n + 1) * CHUNK))
            .enumerate()
            .filter_map(|(k, (a, o))| fk_batch_chunk(robot, first + k * n * CHUNK, a, o).err())
            .collect();
        return match errors.into_iter().next() {
            Some(e) => Err(e),
            None => Ok(()),
        };
    }
    fk_batch_chunk(robot, first, angles, out)
}

/// Rows (configurations times links) of one piece of [`fk_batch`]: about a million, so that
/// `between` is called often enough for progress and Ctrl-C while each piece is large enough
/// to keep every thread busy. Results do not depend on it.
pub(crate) const FK_PIECE_ROWS: usize = 1 << 20;

/// Link-steps (steps times links) of one part of
/// [`Runner::trajectories_into`](crate::run::Runner::trajectories_into), whatever the robot:
/// a part is the work between two calls of `between` (for progress and Ctrl-C). Results do
/// not depend on it.
pub(crate) const PART_LINK_STEPS: usize = 8192 * 6;

/// `goals` is a whole number (at least one) of `steps`-step trajectories.
pub(super) fn check_whole_trajectories(goals: &[Vec3], steps: usize) -> Result<()> {
    if steps == 0 || !goals.len().is_multiple_of(steps) {
        return Err(Error::InvalidArgument {
            name: "goals",
            what: format!(
                "{} goals is not a whole number of {steps}-step trajectories",
                goals.len()
            ),
        });
    }
    Ok(())
}

/// A part of [`Runner::trajectories_into`](crate::run::Runner::trajectories_into) for `robot`
/// with `options`: the steps `part.steps` of the trajectories `part.trajectories` of the batch
/// `goals` (`B` trajectories of `steps` goals, one after the other), into their rows of `out`
/// (the whole batch's buffers). Each trajectory continues from the angles `out` holds for the
/// step before `part.steps.start`, or from `start` when that is 0.
///
/// Solving a batch part by part, each trajectory's steps in order, gives the results of one
/// [`Runner::trajectories_into`](crate::run::Runner::trajectories_into) bit for bit. The
/// trajectories of a part run in parallel with the `rayon` feature, so a part of long
/// trajectories should hold at least [`threads`](crate::run::pool::threads) of them (or all there
/// are).
///
/// The inputs of the part are validated before anything is computed (the goals and
/// directions of its steps, the start of each of its trajectories, the options).
///
/// # Errors
/// As [`Runner::trajectories_into`](crate::run::Runner::trajectories_into), and
/// [`Error::InvalidArgument`] for a part beyond the batch.
#[allow(clippy::too_many_arguments)]
pub(crate) fn solve_part(
    robot: &Robot,
    options: &SolveOptions,
    goals: &[Vec3],
    steps: usize,
    part: BatchPart,
    directions: Option<&[Vec3]>,
    start: &[[f64; 3]],
    out: TrajectoryOut<'_>,
) -> Result<()> {
    let n = robot.len();
    check_whole_trajectories(goals, steps)?;
    let count = goals.len() / steps;
    let BatchPart {
        trajectories,
        steps: range,
    } = part;
    if trajectories.start > trajectories.end
        || trajectories.end > count
        || range.start > range.end
        || range.end > steps
    {
        return Err(Error::InvalidArgument {
            name: "part",
            what: format!(
                "trajectories {trajectories:?} and steps {range:?} do not lie within a batch \
                 of {count} trajectories of {steps} steps"
            ),
        });
    }
    out.check(goals.len(), n)?;
    check_directions(goals, directions)?;
    // The rows of the part's steps of trajectory `t`, and their directions.
    let rows = |t: usize| t * steps + range.start..t * steps + range.end;
    let dirs = |t: usize| directions.map(|d| &d[rows(t)]);
    // Validate everything (cheaply) before the parallel part, so that errors are reported
    // once and nothing is half-computed; the trajectories then run unchecked. Whole
    // trajectories are contiguous goals: one pass over all of them.
    let settings = if range == (0..steps) {
        let all = trajectories.start * steps..trajectories.end * steps;
        let dirs = directions.map(|d| &d[all.clone()]);
        validate_goals(robot, all.start, &goals[all], dirs, start, options)?
    } else {
        let mut settings = None;
        for t in trajectories.clone() {
            let done = &out.angles[t * steps * n..(t * steps + range.start) * n];
            let from = start_of_step(range.start, start, done, n);
            let first = rows(t).start;
            settings = validate_goals(robot, first, &goals[rows(t)], dirs(t), from, options)?;
        }
        settings
    };
    let Some(settings) = settings else {
        return robot.check_rows("start", start);
    };
    let part = BatchPart {
        trajectories,
        steps: range,
    };
    solve_validated_part(robot, goals, steps, part, directions, start, &settings, out)
}

/// The whole batch `goals` of `robot` (`B` trajectories of `steps` goals, one after the
/// other, each from `start`) as one part of [`solve_part`], into `out`.
pub(crate) fn solve_whole(
    robot: &Robot,
    options: &SolveOptions,
    goals: &[Vec3],
    steps: usize,
    directions: Option<&[Vec3]>,
    start: &[[f64; 3]],
    out: TrajectoryOut<'_>,
) -> Result<()> {
    let whole = BatchPart {
        trajectories: 0..goals.len().checked_div(steps).unwrap_or(0),
        steps: 0..steps,
    };
    solve_part(robot, options, goals, steps, whole, directions, start, out)
}

/// [`solve_whole`] into new raw buffers.
pub(crate) fn trajectories_buffers(
    robot: &Robot,
    goals: &[Vec3],
    steps: usize,
    directions: Option<&[Vec3]>,
    start: &[[f64; 3]],
    options: &SolveOptions,
) -> Result<TrajectoryBuffers> {
    let mut out = TrajectoryBuffers::zeros(goals.len(), robot.len());
    solve_whole(
        robot,
        options,
        goals,
        steps,
        directions,
        start,
        out.as_out(),
    )?;
    Ok(out)
}

/// The part `part` of a batch of `robot` whose inputs (and `out`'s sizes) are checked, and
/// whose checked options are `settings`.
#[allow(clippy::too_many_arguments)]
pub(super) fn solve_validated_part(
    robot: &Robot,
    goals: &[Vec3],
    steps: usize,
    part: BatchPart,
    directions: Option<&[Vec3]>,
    start: &[[f64; 3]],
    settings: &Settings<'_>,
    out: TrajectoryOut<'_>,
) -> Result<()> {
    let n = robot.len();
    let BatchPart {
        trajectories,
        steps: range,
    } = part;
    let rows = |t: usize| t * steps + range.start..t * steps + range.end;
    let dirs = |t: usize| directions.map(|d| &d[rows(t)]);
    // Groups of trajectories per task, about GROUP_LINK_STEPS of work each. The groups are
    // fixed by the part (not by the scheduling), and a group keeps one workspace for all
    // its steps.
    let group = GROUP_LINK_STEPS.div_ceil(range.len().max(1) * n);
    let (_, rest) = out.split_at(trajectories.start * steps, n);
    let (mine, _) = rest.split_at(trajectories.len() * steps, n);
    let tasks: Vec<(usize, TrajectoryOut<'_>)> = mine
        .split(group * steps, n)
        .into_iter()
        .enumerate()
        .map(|(g, out)| (trajectories.start + g * group, out))
        .collect();
    let run = |(first, out): (usize, TrajectoryOut<'_>)| -> Result<()> {
        let mut ws = Methods::new(robot);
        for (j, whole) in out.split(steps, n).into_iter().enumerate() {
            let t = first + j;
            let (before, rest) = whole.split_at(range.start, n);
            let (within, _) = rest.split_at(range.len(), n);
            let from = start_of_step(range.start, start, before.angles, n);
            let goals = &goals[rows(t)];
            run_steps(
                robot,
                goals,
                dirs(t),
                from,
                false,
                false,
                settings,
                &mut ws,
                within,
            )?;
        }
        Ok(())
    };
    crate::run::pool::try_for_each(tasks, run)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Action;
    use crate::run::Runner;
    use crate::run::output::TrajectoryBuffers;

    #[test]
    fn a_batch_of_trajectories_stops_between_parts() {
        let robot = crate::data::paper_six_link(1.0).unwrap();
        let goals = crate::data::helix(6.0, 3 * 9000).unwrap();
        let (start, opts) = ([[0.0; 3]; 6], SolveOptions::default());
        let all = Runner::new(&robot, &opts)
            .trajectories(&goals, 9000, None, &start)
            .unwrap();
        let mut out = TrajectoryBuffers::zeros(goals.len(), 6);
        let mut parts = Vec::new();
        let solved = Runner::new(&robot, &opts)
            .trajectories_into(&goals, 9000, None, &start, out.as_out(), |p| {
                parts.push(p.clone());
                ControlFlow::Break(())
            })
            .unwrap();
        let part = &parts[0];
        assert_eq!(parts.len(), 1);
        assert_eq!(solved, part.trajectories.len() * part.steps.len());
        assert_eq!(part.steps.start, 0);
        assert!(solved > 0 && solved < goals.len(), "{part:?}");
        for t in 0..3 {
            for k in 0..9000 {
                let row = (t * 9000 + k) * 6..(t * 9000 + k + 1) * 6;
                let inside = part.trajectories.contains(&t) && part.steps.contains(&k);
                let want: &[[f64; 3]] = if inside {
                    &all.angles[row.clone()]
                } else {
                    &[[0.0; 3]; 6]
                };
                assert_eq!(&out.angles[row], want, "trajectory {t}, step {k}");
            }
        }
        // Empty trajectories: nothing solved, the start still checked.
        let mut none = TrajectoryBuffers::zeros(0, 6);
        let never = |_: &BatchPart| -> ControlFlow<()> { panic!("nothing to solve") };
        let solved = Runner::new(&robot, &opts).trajectories_into(
            &[],
            0,
            None,
            &start,
            none.as_out(),
            never,
        );
        assert_eq!(solved.unwrap(), 0);
        let bad = Runner::new(&robot, &opts).trajectories_into(
            &[],
            0,
            None,
            &[[f64::NAN; 3]; 6],
            none.as_out(),
            never,
        );
        assert!(bad.is_err());
        // Bad shapes before anything is solved.
        let mut calls = 0;
        let mut short = TrajectoryBuffers::zeros(goals.len() - 1, 6);
        let err = Runner::new(&robot, &opts)
            .trajectories_into(&goals[1..], 9000, None, &start, short.as_out(), |_| {
                calls += 1;
                ControlFlow::Continue(())
            })
            .unwrap_err();
        assert!(matches!(err, Error::InvalidArgument { .. }), "{err}");
        assert_eq!(calls, 0);
    }

    #[test]
    fn batch_equals_loop_and_parallel_is_identical() {
        let robot = Robot::straight(&[1.0, 0.5, 2.0], Action::Inverse).unwrap();
        let b = 3000;
        let angles: Vec<[f64; 3]> = (0..b * 3)
            .map(|k| {
                let x = k as f64;
                [(x * 0.37).sin() * 3.0, (x * 0.11).cos(), x.sqrt().sin()]
            })
            .collect();
        let mut out = vec![Vec3::zeros(); b * 4];
        crate::run::fk_batch(&robot, &angles, &mut out, |_| {
            std::ops::ControlFlow::Continue(())
        })
        .unwrap();
        for k in [0, 1, 1234, b - 1] {
            let pose = robot.fk(&angles[k * 3..k * 3 + 3]).unwrap();
            assert_eq!(&out[k * 4..k * 4 + 4], pose.positions.as_slice());
        }
        #[cfg(feature = "rayon")]
        crate::run::pool::in_pools_of_1_2_3_threads(|threads| {
            let mut par = vec![Vec3::zeros(); b * 4];
            crate::run::fk_batch(&robot, &angles, &mut par, |_| {
                std::ops::ControlFlow::Continue(())
            })
            .unwrap();
            assert_eq!(par, out, "{threads} threads");
        });
    }

    #[test]
    fn fk_in_pieces_is_the_batch_and_stops_between_pieces() {
        let robot = Robot::straight(&[1.0, 0.5, 2.0, 0.7], Action::Inverse).unwrap();
        let n = robot.len();
        let b = 2 * FK_PIECE_ROWS / n + 123;
        let angles: Vec<[f64; 3]> = (0..b * n)
            .map(|k| {
                let x = k as f64;
                [(x * 0.37).sin() * 3.0, (x * 0.11).cos(), (x * 0.03).sin()]
            })
            .collect();
        let mut whole = vec![Vec3::zeros(); b * (n + 1)];
        crate::run::fk_batch(&robot, &angles, &mut whole, |_| {
            std::ops::ControlFlow::Continue(())
        })
        .unwrap();
        let mut out = vec![Vec3::zeros(); b * (n + 1)];
        let mut pieces = Vec::new();
        let done = fk_batch(&robot, &angles, &mut out, |r| {
            pieces.push(r);
            ControlFlow::Continue(())
        })
        .unwrap();
        assert_eq!((done, pieces.len()), (b, 3));
        assert!(out == whole);
        // The first error in batch order, in the second piece; the third is not computed.
        let mut bad = angles.clone();
        let row = FK_PIECE_ROWS + 5;
        bad[row][1] = f64::NAN;
        bad[b * n - 1][0] = f64::INFINITY;
        let mut out = vec![Vec3::zeros(); b * (n + 1)];
        let err = fk_batch(&robot, &bad, &mut out, |_| ControlFlow::Continue(())).unwrap_err();
        assert!(
            matches!(err, Error::NotFinite { row: r, col: 1, .. } if r == row),
            "{err}"
        );
        assert_eq!(out[b * (n + 1) - 1], Vec3::zeros());
    }

    #[test]
    fn bad_batches_are_errors() {
        let robot = Robot::straight(&[1.0, 2.0], Action::Direct).unwrap();
        let mut out = vec![Vec3::zeros(); 3];
        let go = |_| ControlFlow::Continue(());
        assert!(crate::run::fk_batch(&robot, &[[0.0; 3]; 3], &mut out, go).is_err());
        assert!(crate::run::fk_batch(&robot, &[[0.0; 3]; 4], &mut out, go).is_err());
        let mut out = vec![Vec3::zeros(); 3];
        let err = crate::run::fk_batch(&robot, &[[0.0; 3], [f64::NAN, 0.0, 0.0]], &mut out, go)
            .unwrap_err();
        assert!(err.to_string().contains("not finite"));
    }
}
