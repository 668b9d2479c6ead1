//! Warm-started trajectories of end-effector goals (see the [module docs](crate::run)): the
//! checks of their inputs, the steps of one trajectory, and a trajectory in pieces with the
//! correction table of each piece filled beside the next.

use std::ops::{ControlFlow, Range};

use crate::error::{Error, Result};
use crate::geometric::Correction;
use crate::ik::method::Table as MethodTable;
use crate::ik::problem::{Method, Settings, SolveOptions, unit_direction};
use crate::ik::solve::Methods;
use crate::ik::step_two::PlaceScratch;
use crate::model::{Robot, Vec3};
use crate::run::output::{Table, TableRows, TrajectoryOut};
use crate::run::pool::alongside;

/// Work of one piece of a trajectory in
/// [`Runner::trajectory_into`](crate::run::Runner::trajectory_into), in steps times links:
/// the steps between two calls of its callback, so small enough for progress and Ctrl-C to be
/// prompt, and what is prepared beside the solve of the next piece (its output pages, this
/// piece's correction table), so large enough to be worth handing to another thread. Results
/// do not depend on it.
const PIECE_LINK_STEPS: usize = 32 * 1024;

/// The length of the piece of a trajectory that starts after `done` steps, with `left` to
/// go, in pieces of at most `piece` steps. At the start each is at most twice the steps done
/// before it, from a 32nd of `piece`: the outputs of the first piece are the only ones that
/// no other thread has written to ahead of the solve (fresh memory is mapped on its first
/// write), so they are few. Towards the end each is a third of the steps left, down to a 32nd
/// of `piece`, so that the last piece's correction table (filled after the last solve) is
/// short. Each piece's solve still outlasts the table of the piece before it.
#[inline]
fn piece_len(done: usize, left: usize, piece: usize) -> usize {
    let least = piece.div_ceil(32);
    piece
        .min(left.div_ceil(3).max(least))
        .min(done.saturating_mul(2).max(least))
        .min(left)
}

/// The angles step `k` of a trajectory starts from: `start` for step 0, else the answer of
/// step `k - 1`, in `done`, the trajectory's angles of its steps before `k` (`n` rows a step).
#[inline]
pub(super) fn start_of_step<'a>(
    k: usize,
    start: &'a [[f64; 3]],
    done: &'a [[f64; 3]],
    n: usize,
) -> &'a [[f64; 3]] {
    match k {
        0 => start,
        _ => &done[(k - 1) * n..k * n],
    }
}

/// Every input of a trajectory or batch of `robot`, checked once before any work: start
/// angles, goals (finite, in range), directions (one per goal, finite, non-zero) and the
/// options (tolerance, direction, obstacles; only if there are goals). Returns the checked
/// options, `None` without goals (nothing to solve). The steps then run without checking these
/// again.
///
/// `first` is the row of `goals[0]` in the caller's goals (for the row numbers of errors).
pub(super) fn validate_goals<'o>(
    robot: &Robot,
    first: usize,
    goals: &[Vec3],
    directions: Option<&[Vec3]>,
    start: &[[f64; 3]],
    options: &'o SolveOptions,
) -> Result<Option<Settings<'o>>> {
    robot.check_rows("start", start)?;
    let shift = |e: Error| e.at_rows_from(first);
    check_directions(goals, directions)?;
    let as_rows = |v: &[Vec3]| -> Vec<[f64; 3]> { v.iter().map(|g| [g.x, g.y, g.z]).collect() };
    // One pass without early exit over the common case (it vectorises, and copies
    // nothing); the row-by-row checks, with their messages, only when it fails.
    let in_range = goals.iter().fold(true, |ok, g| {
        ok & (g.x.abs() <= crate::error::MAX_MAGNITUDE)
            & (g.y.abs() <= crate::error::MAX_MAGNITUDE)
            & (g.z.abs() <= crate::error::MAX_MAGNITUDE)
    });
    if !in_range {
        crate::error::check_coordinate_rows("goals", &as_rows(goals)).map_err(shift)?;
    }
    if let Some(d) = directions {
        let fine = d.iter().fold(true, |ok, v| {
            ok & v.x.is_finite() & v.y.is_finite() & v.z.is_finite() & (v.amax() != 0.0)
        });
        if !fine {
            crate::error::check_finite_rows("directions", &as_rows(d)).map_err(shift)?;
            if let Some(row) = d.iter().position(|v| v.amax() == 0.0) {
                return Err(Error::InvalidArgument {
                    name: "directions",
                    what: format!("row {} must have a positive length, got 0", first + row),
                });
            }
        }
    }
    // (Each goal's own check, as `solve` makes it, passed above as a row of goals.)
    match goals.first() {
        Some(_) => robot.validate_options(options).map(Some),
        None => Ok(None),
    }
}

/// `directions`, if given, has one direction per goal.
pub(super) fn check_directions(goals: &[Vec3], directions: Option<&[Vec3]>) -> Result<()> {
    if let Some(d) = directions
        && d.len() != goals.len()
    {
        return Err(Error::WrongLength {
            name: "directions",
            expected: goals.len(),
            got: d.len(),
        });
    }
    Ok(())
}

/// The steps of a trajectory of `robot` in [`Runner::trajectory_into`](crate::run::Runner::trajectory_into)'s pieces for
/// its number of links.
pub(super) fn piece_steps(robot: &Robot) -> usize {
    PIECE_LINK_STEPS.div_ceil(robot.len().max(1))
}

/// [`Runner::trajectory_into`](crate::run::Runner::trajectory_into) in pieces of `piece` steps.
#[allow(clippy::too_many_arguments)]
pub(super) fn solve_in_pieces(
    robot: &Robot,
    goals: &[Vec3],
    directions: Option<&[Vec3]>,
    start: &[[f64; 3]],
    options: &SolveOptions,
    mut out: TrajectoryOut<'_>,
    piece: usize,
    mut between: impl FnMut(Range<usize>) -> ControlFlow<()>,
) -> Result<usize> {
    let (n, steps) = (robot.len(), goals.len());
    out.check(steps, n)?;
    let Some(settings) = validate_goals(robot, 0, goals, directions, start, options)? else {
        return Ok(0);
    };
    let piece = piece.max(1);
    let size_at = |lo: usize| piece_len(lo, steps - lo, piece);
    let mut ws = Methods::new(robot);
    let defer = settings.method == Method::Geometric;
    let mut beside = PlaceScratch::default();
    // The steps whose correction table is still to fill: the previous piece.
    let mut untabulated = 0..0;
    let mut lo = 0;
    while lo < steps {
        let hi = lo.saturating_add(size_at(lo)).min(steps);
        let ahead = hi.saturating_add(size_at(hi)).min(steps);
        let (before, rest) = out.reborrow().split_at(lo, n);
        let (older, last) = before.split_at(untabulated.start, n);
        let last = last.into_table();
        // The previous piece starts from the step before it, and this one from its end.
        let last_from = start_of_step(untabulated.start, start, older.angles, n);
        let from = if untabulated.is_empty() {
            start_of_step(lo, start, older.angles, n)
        } else {
            &last.angles[last.angles.len() - n..]
        };
        let (part, next) = rest.into_steps(0..ahead - lo).split_at(hi - lo, n);
        let (goals, dirs) = (&goals[lo..hi], directions.map(|d| &d[lo..hi]));
        let solve = || {
            run_steps(
                robot,
                goals,
                dirs,
                from,
                lo > 0,
                defer,
                &settings,
                &mut ws,
                part,
            )
        };
        // Beside the solve: the next piece's pages, and the last piece's correction table.
        alongside(solve, || {
            next.touch_pages();
            if defer {
                fill_table(robot, last_from, last, &mut beside);
            }
        })?;
        untabulated = lo..hi;
        let done = std::mem::replace(&mut lo, hi)..hi;
        if between(done).is_break() {
            break;
        }
    }
    if defer && !untabulated.is_empty() {
        // The last piece's table, in two halves side by side (each half starts from the
        // step before it: the table is a pure function of the angles).
        let (before, rest) = out.split_at(untabulated.start, n);
        let from = start_of_step(untabulated.start, start, before.angles, n);
        let half = untabulated.len() / 2;
        let (first, second) = rest.into_steps(0..untabulated.len()).split_at(half, n);
        let first = first.into_table();
        let second_from = match half {
            0 => from,
            _ => &first.angles[(half - 1) * n..half * n],
        };
        let place = &mut ws.place;
        alongside(
            || fill_table(robot, second_from, second.into_table(), place),
            || fill_table(robot, from, first, &mut beside),
        );
    }
    Ok(lo)
}

/// The steps of one trajectory of `robot`, without validation: the caller has checked the
/// inputs ([`validate_goals`], on these goals or on a batch that contains them) and the sizes
/// of `out` ([`TrajectoryOut::check`]). Each step is [`Robot::solve`] of its goal from the
/// previous step's angles (read back from `out`), bit for bit, on the buffers of `ws`: a step
/// allocates nothing, and the geometric method starts from the link ends the previous step's
/// measurement computed instead of walking the same angles again.
///
/// `continued`: these steps continue those that `ws` last solved, whose last answer is
/// `start` (a later piece of one trajectory, with the same results as in one run).
/// `defer`: the default method's correction table is left to the caller ([`fill_table`]),
/// which fills it beside the next piece.
#[allow(clippy::too_many_arguments)]
pub(super) fn run_steps(
    robot: &Robot,
    goals: &[Vec3],
    directions: Option<&[Vec3]>,
    start: &[[f64; 3]],
    continued: bool,
    defer: bool,
    settings: &Settings<'_>,
    ws: &mut Methods,
    out: TrajectoryOut<'_>,
) -> Result<()> {
    let n = robot.len();
    let (method, m) = ws.get(robot, settings.method);
    // Whether `m.measure` holds the link ends of the next step's start angles.
    let measured = method.measures_answer();
    let mut start_measured = continued && measured;
    let mut table = TableRows {
        corrections: out.corrections,
        sequences: out.sequences,
        rolls: out.rolls,
    };
    for (k, goal) in goals.iter().enumerate() {
        let (done, rest) = out.angles.split_at_mut(k * n);
        let previous = start_of_step(k, start, done, n);
        // As `solve` would (the start of a trajectory is checked with the goals; a later
        // start is the previous step's answer). A geometric step's answer is always finite
        // (`atan2`s shifted by whole turns toward finite angles), so only the baselines'
        // is checked.
        if (k > 0 || continued) && !measured {
            robot.check_rows("start", previous)?;
        }
        debug_assert!(previous.as_flattened().iter().all(|t| t.is_finite()));
        let direction = directions.map(|d| unit_direction(&d[k]));
        let problem = settings.problem(goal, previous, direction);
        let outcome = method.solve(robot, &problem, m, start_measured)?;
        rest[..n].copy_from_slice(method.angles());
        match method.table() {
            MethodTable::Computed(corrections) => {
                for (i, c) in corrections.iter().enumerate() {
                    table.set(k * n + i, c);
                }
            }
            MethodTable::None => table.clear(k * n..(k + 1) * n),
            // Filled from the angles afterwards (below, or by the caller).
            MethodTable::Tabulated => {}
        }
        start_measured = measured;
        out.error[k] = outcome.error;
        out.iterations[k] = u32::try_from(outcome.iterations).unwrap_or(u32::MAX);
        out.status[k] = outcome.status.code();
    }
    if settings.method == Method::Geometric && !defer {
        let table = Table {
            angles: out.angles,
            rows: table,
        };
        fill_table(robot, start, table, &mut ws.place);
    }
    Ok(())
}

/// The default method's correction table of the steps of `table` ([`Robot::tabulate`]), from
/// `start` for the first.
fn fill_table(robot: &Robot, start: &[[f64; 3]], table: Table<'_>, scratch: &mut PlaceScratch) {
    let n = robot.len();
    let Table { angles, mut rows } = table;
    robot.tabulate(start, angles, scratch, |k, i, c: Correction| {
        rows.set(k * n + i, &c)
    });
}

#[cfg(test)]
mod tests;
