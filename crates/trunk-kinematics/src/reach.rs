//! Workspace analysis: where the end effector (and every link end) can go, by sampling, and
//! whether given goals are reachable.
//!
//! # Sampling
//! [`workspace`] draws `samples` random configurations and runs forward kinematics on
//! them. Each activation angle is uniform in its link's `angle_limits` when the link has them
//! (an unbounded side is cut `2 pi` from the other, which covers every rotation), else uniform
//! in `[-pi, pi)`. Bend limits are honoured by **per-link resampling**: walking from the base,
//! a link whose bend (the angle between its kinematic line and the previous link's, the base z
//! axis for link 1, measured as in [`Solution::within_limits`](crate::Solution)) exceeds its
//! limit gets fresh angles, until one fits. For straight links without end faces the bend
//! depends only on the link's own angles, so this is exactly uniform sampling restricted to
//! the configurations within every bend limit (rejection of whole configurations, without
//! its cost); for curved links and end faces the bend also depends on the parent, and each
//! link is uniform among the angles that fit given its parents. A link that finds no fitting
//! angles in [`MAX_DRAWS`] draws is an error (a limit too tight to sample by rejection: give
//! the link angle limits that fit it).
//!
//! # Determinism
//! Samples are generated in chunks of 1,024 consecutive samples; chunk `k` has its own
//! SplitMix64 generator (Steele, Lea and Flood 2014) seeded with the `k`-th output of a
//! SplitMix64 seeded with `seed`. The split is fixed by the sample index, not by scheduling, so
//! a seed gives bit-identical samples sequentially and with any number of rayon threads
//! (feature `rayon`), and the first `m` samples of a larger run equal a run of `m` samples.

use std::ops::{ControlFlow, Range};

use crate::data::SplitMix64;
use crate::error::{Error, Result};
use crate::ik::solve::{SolveOptions, Status};
use crate::model::{Robot, Vec3};

/// Samples per generator chunk (and per parallel task). Part of the sampling definition:
/// changing it changes the samples of a seed.
pub(crate) const CHUNK: usize = 1024;

/// Draws per link and sample before a bend limit counts as too tight to sample.
pub const MAX_DRAWS: usize = 10_000;

pub use crate::error::MAX_POINTS;

/// Sampled workspace of [`workspace`] / [`workspace_links`].
#[derive(Debug, Clone, PartialEq)]
pub struct Workspace {
    /// End effector `p_n` of each sample, `samples` points.
    pub ends: Vec<Vec3>,
    /// Link ends `p_0 .. p_n` of each sample, `samples * (n + 1)` points (sample `k` at
    /// `links[k * (n + 1)..]`); `None` from [`workspace`].
    pub links: Option<Vec<Vec3>>,
}

/// Work (samples times links) of one piece of [`workspace_with`](crate::reach::workspace_with):
/// the calls of its callback come between pieces, so a piece is small enough for progress and
/// Ctrl-C to be prompt and large enough to keep every thread busy. Results do not depend on
/// it.
pub(crate) const PIECE_LINK_SAMPLES: usize = 1 << 19;

/// One task of a piece: consecutive samples of one chunk, drawn from the chunk's generator
/// where the chunk's previous samples left it, into their share of the output buffers.
struct Piece<'a> {
    rng: &'a mut SplitMix64,
    count: usize,
    angles: Option<&'a mut [[f64; 3]]>,
    links: Option<&'a mut [Vec3]>,
    ends: Option<&'a mut [Vec3]>,
}

/// The disjoint parts of `buf` (`per` items a sample) of the increasing, disjoint sample
/// `ranges`, or as many `None`s.
fn slices<'b, T>(
    buf: Option<&'b mut [T]>,
    per: usize,
    ranges: &[Range<usize>],
) -> Vec<Option<&'b mut [T]>> {
    let Some(mut rest) = buf else {
        return ranges.iter().map(|_| None).collect();
    };
    let mut at = 0;
    let mut parts = Vec::with_capacity(ranges.len());
    for r in ranges {
        let (_, tail) = std::mem::take(&mut rest).split_at_mut((r.start - at) * per);
        let (mine, tail) = tail.split_at_mut(r.len() * per);
        parts.push(Some(mine));
        rest = tail;
        at = r.end;
    }
    parts
}

/// Sampling range `[lo, hi)` of each activation angle of each link.
fn ranges(robot: &Robot) -> Vec<[[f64; 2]; 3]> {
    use std::f64::consts::{PI, TAU};
    robot
        .links()
        .iter()
        .map(|link| match link.angle_limits() {
            None => [[-PI, PI]; 3],
            Some(lims) => lims.map(|[lo, hi]| match (lo.is_finite(), hi.is_finite()) {
                (true, true) => [lo, hi],
                (true, false) => [lo, lo + TAU],
                (false, true) => [hi - TAU, hi],
                (false, false) => [-PI, PI],
            }),
        })
        .collect()
}

impl Robot {
    fn check_samples(&self, samples: usize, per_sample: usize) -> Result<()> {
        if samples == 0 {
            return Err(Error::InvalidArgument {
                name: "samples",
                what: "must be positive, got 0".into(),
            });
        }
        if samples.saturating_mul(per_sample) > MAX_POINTS {
            return Err(Error::InvalidArgument {
                name: "samples",
                what: format!(
                    "{samples} samples of {per_sample} points each exceed the limit of \
                     {MAX_POINTS} points"
                ),
            });
        }
        Ok(())
    }

    /// The samples of one task into its buffers.
    fn sample_chunk(&self, ranges: &[[[f64; 2]; 3]], piece: Piece<'_>) -> Result<()> {
        let n = self.len();
        let Piece {
            rng,
            count,
            mut angles,
            mut links,
            mut ends,
        } = piece;
        for s in 0..count {
            let mut frame = crate::model::rotation::Mat3::identity();
            let mut prev_dir = Vec3::z();
            let mut p = Vec3::zeros();
            if let Some(pts) = links.as_deref_mut() {
                pts[s * (n + 1)] = p;
            }
            for (i, link) in self.links().iter().enumerate() {
                let mut draws = 0;
                let (t, turned, projection) = loop {
                    let t = ranges[i].map(|[lo, hi]| lo + (hi - lo) * rng.next_f64());
                    let turned = frame * self.local_rotation(i, &t);
                    let projection = turned * link.line();
                    draws += 1;
                    if link.bend_fits(&prev_dir, &projection) {
                        break (t, turned, projection);
                    }
                    if draws == MAX_DRAWS {
                        return Err(Error::InvalidLimit {
                            link: i + 1,
                            what: format!(
                                "bend limit {} is too tight to sample: none of {MAX_DRAWS} \
                                 random activations fits it (give the link angle limits \
                                 within it)",
                                link.bend_limit().unwrap_or(0.0)
                            ),
                        });
                    }
                };
                p += projection;
                prev_dir = projection;
                frame = link.child_frame(&turned);
                if let Some(a) = angles.as_deref_mut() {
                    a[s * n + i] = t;
                }
                if let Some(pts) = links.as_deref_mut() {
                    pts[s * (n + 1) + i + 1] = p;
                }
            }
            if let Some(e) = ends.as_deref_mut() {
                e[s] = p;
            }
        }
        Ok(())
    }

    /// Sample into whichever buffers are given (each sized for `samples`), a piece at a time,
    /// calling `between` after each piece with the number of samples it drew; a piece's
    /// tasks run in parallel with the `rayon` feature. Returns the number of samples drawn
    /// (all, or those up to the piece after which `between` stopped).
    ///
    /// A piece is a window of chunks and a range of the samples of each of them: whole chunks
    /// (at least as many as there are threads) for short robots; for long ones, as many chunks
    /// as threads and a part of their samples, each chunk's generator kept where the part
    /// left it. Each chunk draws its samples in order from its own generator whatever the
    /// pieces, so the samples are those of one run over whole chunks, bit for bit.
    fn sample_into(
        &self,
        samples: usize,
        seed: u64,
        mut angles: Option<&mut [[f64; 3]]>,
        mut links: Option<&mut [Vec3]>,
        mut ends: Option<&mut [Vec3]>,
        mut between: impl FnMut(usize) -> ControlFlow<()>,
    ) -> Result<usize> {
        let n = self.len();
        let ranges = ranges(self);
        let chunks = samples.div_ceil(CHUNK);
        let target = PIECE_LINK_SAMPLES.div_ceil(n.max(1));
        let window = (target / CHUNK)
            .max(crate::run::threads())
            .min(chunks)
            .max(1);
        let span = (target / window).clamp(1, CHUNK);
        let mut drawn = 0;
        for first in (0..chunks).step_by(window) {
            let last = (first + window).min(chunks);
            let mut rngs: Vec<SplitMix64> =
                (first..last).map(|k| SplitMix64::stream(seed, k)).collect();
            for s0 in (0..CHUNK).step_by(span) {
                // Samples s0.. of each chunk of the window (the last chunk may be shorter).
                let parts: Vec<Range<usize>> = (first..last)
                    .map(|k| {
                        let end = ((k + 1) * CHUNK).min(samples);
                        (k * CHUNK + s0).min(end)..(k * CHUNK + s0 + span).min(end)
                    })
                    .collect();
                let count: usize = parts.iter().map(Range::len).sum();
                if count == 0 {
                    break;
                }
                let mut a = slices(angles.as_deref_mut(), n, &parts).into_iter();
                let mut l = slices(links.as_deref_mut(), n + 1, &parts).into_iter();
                let mut e = slices(ends.as_deref_mut(), 1, &parts).into_iter();
                let tasks: Vec<Piece<'_>> = rngs
                    .iter_mut()
                    .zip(&parts)
                    .map(|(rng, r)| Piece {
                        rng,
                        count: r.len(),
                        angles: a.next().flatten(),
                        links: l.next().flatten(),
                        ends: e.next().flatten(),
                    })
                    .filter(|p| p.count > 0)
                    .collect();
                crate::run::pool::try_for_each(tasks, |piece: Piece<'_>| {
                    self.sample_chunk(&ranges, piece)
                })?;
                drawn += count;
                if between(count).is_break() {
                    return Ok(drawn);
                }
            }
        }
        Ok(drawn)
    }

    /// The body of [`reach::workspace_angles`](crate::reach::workspace_angles).
    pub(crate) fn workspace_angles(&self, samples: usize, seed: u64) -> Result<Vec<[f64; 3]>> {
        self.check_samples(samples, self.len())?;
        let mut angles = vec![[0.0; 3]; samples * self.len()];
        self.sample_into(samples, seed, Some(&mut angles), None, None, |_| {
            ControlFlow::Continue(())
        })?;
        Ok(angles)
    }

    /// The body of [`reach::workspace`](crate::reach::workspace).
    pub(crate) fn workspace(&self, samples: usize, seed: u64) -> Result<Workspace> {
        self.check_samples(samples, 1)?;
        let mut ends = vec![Vec3::zeros(); samples];
        self.sample_into(samples, seed, None, None, Some(&mut ends), |_| {
            ControlFlow::Continue(())
        })?;
        Ok(Workspace { ends, links: None })
    }

    /// The body of [`reach::workspace_links`](crate::reach::workspace_links).
    pub(crate) fn workspace_links(&self, samples: usize, seed: u64) -> Result<Workspace> {
        let n = self.len();
        self.check_samples(samples, n + 1)?;
        let mut ends = vec![Vec3::zeros(); samples];
        let mut links = vec![Vec3::zeros(); samples * (n + 1)];
        self.sample_into(
            samples,
            seed,
            None,
            Some(&mut links),
            Some(&mut ends),
            |_| ControlFlow::Continue(()),
        )?;
        Ok(Workspace {
            ends,
            links: Some(links),
        })
    }

    /// The body of [`reach::workspace_with`](crate::reach::workspace_with).
    pub(crate) fn workspace_with(
        &self,
        samples: usize,
        seed: u64,
        ends: Option<&mut [Vec3]>,
        links: Option<&mut [Vec3]>,
        between: impl FnMut(usize) -> ControlFlow<()>,
    ) -> Result<usize> {
        let n = self.len();
        let per_sample = if links.is_some() { n + 1 } else { 1 };
        self.check_samples(samples, per_sample)?;
        for (name, buf, per) in [
            ("ends", ends.as_deref(), 1),
            ("links", links.as_deref(), n + 1),
        ] {
            if let Some(buf) = buf
                && buf.len() != samples * per
            {
                return Err(Error::InvalidArgument {
                    name,
                    what: format!("expected {} points, got {}", samples * per, buf.len()),
                });
            }
        }
        self.sample_into(samples, seed, None, links, ends, between)
    }

    /// The body of [`reach::neutral_angles`](crate::reach::neutral_angles).
    pub(crate) fn neutral_angles(&self) -> Vec<[f64; 3]> {
        self.links()
            .iter()
            .map(|link| match link.angle_limits() {
                None => [0.0; 3],
                Some(lims) => lims.map(|[lo, hi]| 0.0f64.clamp(lo, hi)),
            })
            .collect()
    }

    /// The body of [`reach::reachable`](crate::reach::reachable).
    pub(crate) fn reachable(&self, goals: &[Vec3], options: &SolveOptions) -> Result<Vec<bool>> {
        let mut out = vec![false; goals.len()];
        self.reachable_with(goals, options, &mut out, |_| ControlFlow::Continue(()))?;
        Ok(out)
    }

    /// The body of [`reach::reachable_with`](crate::reach::reachable_with).
    pub(crate) fn reachable_with(
        &self,
        goals: &[Vec3],
        options: &SolveOptions,
        out: &mut [bool],
        mut between: impl FnMut(Range<usize>) -> ControlFlow<()>,
    ) -> Result<usize> {
        if out.len() != goals.len() {
            return Err(Error::InvalidArgument {
                name: "out",
                what: format!("expected {} entries, got {}", goals.len(), out.len()),
            });
        }
        let start = self.neutral_angles();
        crate::run::Runner::new(self, options).validate(goals, None, &start)?;
        let n = self.len();
        let piece = (REACH_PIECE_LINK_GOALS / n.max(1))
            .max(crate::run::threads())
            .clamp(1, goals.len().max(1));
        let mut solutions = crate::run::TrajectoryBuffers::zeros(piece.min(goals.len()), n);
        let converged = Status::Converged.code();
        let mut lo = 0;
        while lo < goals.len() {
            let hi = (lo + piece).min(goals.len());
            let within = solutions.steps_mut(0..hi - lo);
            crate::run::batch::solve_whole(self, options, &goals[lo..hi], 1, None, &start, within)?;
            for (reached, &status) in out[lo..hi].iter_mut().zip(&solutions.status) {
                *reached = status == converged;
            }
            let done = std::mem::replace(&mut lo, hi)..hi;
            if between(done).is_break() {
                break;
            }
        }
        Ok(lo)
    }
}

/// Goals times links of one piece of [`reachable_with`](crate::reach::reachable_with): the
/// goals between two calls of its callback, enough of them to keep every thread busy. Results
/// do not depend on it.
pub(crate) const REACH_PIECE_LINK_GOALS: usize = 4096 * 6;

/// The activation angles of [`workspace`]'s samples for `seed`:
/// `samples * n` rows (sample `k` at `k * n..`). See the [module docs](crate::reach)
/// for the distribution and the determinism. `samples` must be positive and the
/// `samples * n` rows at most [`MAX_POINTS`].
///
/// ```
/// use trunk_kinematics::Robot;
/// let robot = trunk_kinematics::data::paper_six_link(1.0).unwrap();
/// let angles = trunk_kinematics::reach::workspace_angles(&robot, 100, 7).unwrap();
/// assert_eq!(angles.len(), 100 * 6);
/// assert_eq!(angles, trunk_kinematics::reach::workspace_angles(&robot, 100, 7).unwrap());
/// ```
pub fn workspace_angles(robot: &Robot, samples: usize, seed: u64) -> Result<Vec<[f64; 3]>> {
    robot.workspace_angles(samples, seed)
}

/// Sample the workspace: the end effector of `samples` random configurations within the
/// joint limits (see the [module docs](crate::reach)), deterministic for a `seed`
/// whatever the number of threads. `samples` must be in `1..=MAX_POINTS`.
///
/// ```
/// use trunk_kinematics::Robot;
/// let robot = trunk_kinematics::data::paper_six_link(1.0).unwrap();
/// let ws = trunk_kinematics::reach::workspace(&robot, 1000, 0).unwrap();
/// assert_eq!(ws.ends.len(), 1000);
/// assert!(ws.ends.iter().all(|p| p.norm() <= robot.total_length() + 1e-12));
/// assert_eq!(ws, trunk_kinematics::reach::workspace(&robot, 1000, 0).unwrap());
/// ```
pub fn workspace(robot: &Robot, samples: usize, seed: u64) -> Result<Workspace> {
    robot.workspace(samples, seed)
}

/// [`workspace`] with every link end `p_0 .. p_n` of every sample as
/// well (`samples * (n + 1)` points, at most [`MAX_POINTS`]); the same samples for the
/// same seed.
pub fn workspace_links(robot: &Robot, samples: usize, seed: u64) -> Result<Workspace> {
    robot.workspace_links(samples, seed)
}

/// [`workspace`] and [`workspace_links`] into
/// caller-provided buffers, a piece at a time (about 2^19 links'
/// worth of samples), calling `between` on the calling thread after
/// each piece with the number of samples it drew: to report progress, or to stop (return
/// [`ControlFlow::Break`]). `ends` (`samples` points) receives the end effectors and
/// `links` (`samples * (n + 1)` points) every link end, either or both. Returns the
/// number of samples drawn: all of them, or those up to the piece after which `between`
/// stopped (which samples those are is not specified; the others are left as they
/// were). The samples are those of [`workspace_links`] bit for
/// bit.
///
/// ```
/// use std::ops::ControlFlow;
/// use trunk_kinematics::Vec3;
/// let robot = trunk_kinematics::data::paper_six_link(1.0).unwrap();
/// let mut ends = vec![Vec3::zeros(); 300_000];
/// let mut pieces = 0;
/// let drawn = trunk_kinematics::reach::workspace_with(&robot, 300_000, 5, Some(&mut ends), None, |_| {
///         pieces += 1;
///         ControlFlow::Continue(())
///     })
///     .unwrap();
/// assert_eq!((drawn, pieces > 1), (300_000, true));
/// assert_eq!(ends, trunk_kinematics::reach::workspace(&robot, 300_000, 5).unwrap().ends);
/// ```
pub fn workspace_with(
    robot: &Robot,
    samples: usize,
    seed: u64,
    ends: Option<&mut [Vec3]>,
    links: Option<&mut [Vec3]>,
    between: impl FnMut(usize) -> ControlFlow<()>,
) -> Result<usize> {
    robot.workspace_with(samples, seed, ends, links, between)
}

/// The neutral start of [`reachable`]: every activation angle zero, or
/// the nearest bound of its angle limits when zero lies outside them.
pub fn neutral_angles(robot: &Robot) -> Vec<[f64; 3]> {
    robot.neutral_angles()
}

/// Reachability of a goal set: each goal solved independently (in parallel with the
/// `rayon` feature, through [`Runner::batch`](crate::run::Runner::batch)) from the
/// [neutral start](crate::reach::neutral_angles) with `options`; `true` iff the status is
/// [`Status::Converged`].
///
/// `true` is a certificate: forward kinematics of the returned angles is within the
/// tolerance of the goal and no obstacle is entered (bend limits are honoured by the
/// geometric method; `within_limits` of the solution is not part of the verdict). `false`
/// means the solver did not reach the goal: provably out of reach, blocked by an
/// obstacle, or not found within the iteration cap (rare for reachable goals without
/// bend limits or obstacles). Input errors are those of [`Robot::solve`].
///
/// ```
/// use trunk_kinematics::{Robot, SolveOptions, Vec3};
/// let robot = trunk_kinematics::data::paper_six_link(1.0).unwrap();
/// let goals = [Vec3::new(1.5, -2.0, 3.0), Vec3::new(0.0, 0.0, 7.0)];
/// let ok = trunk_kinematics::reach::reachable(&robot, &goals, &SolveOptions::default()).unwrap();
/// assert_eq!(ok, vec![true, false]);
/// ```
pub fn reachable(robot: &Robot, goals: &[Vec3], options: &SolveOptions) -> Result<Vec<bool>> {
    robot.reachable(goals, options)
}

/// [`reachable`] into `out` (one per goal), a piece of goals at a time
/// (about 24,576 goals times links), calling
/// `between` on the calling thread with the range of goals of each piece once it is
/// solved: to report progress, or to stop (return [`ControlFlow::Break`]). Returns the
/// number of goals solved: all of them, or those up to the piece after which `between`
/// stopped (the later entries of `out` are left as they were). Every goal is validated
/// before any is solved; the answers are those of [`reachable`], and
/// only a piece's solutions are held at a time.
pub fn reachable_with(
    robot: &Robot,
    goals: &[Vec3],
    options: &SolveOptions,
    out: &mut [bool],
    between: impl FnMut(Range<usize>) -> ControlFlow<()>,
) -> Result<usize> {
    robot.reachable_with(goals, options, out, between)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Action, Link};

    fn limited() -> Robot {
        Robot::new(vec![
            Link::straight(1.0).with_angle_limits([[-0.5, 0.5], [0.0, 0.3], [-1.0, 1.0]]),
            Link::straight(0.7).with_bend_limit(0.6),
            Link::straight(1.2)
                .with_action(Action::Inverse)
                .with_bend_limit(1.0)
                .with_angle_limits([[f64::NEG_INFINITY, 0.2], [-2.0, 2.0], [-0.1, 0.1]]),
            Link::curved(Vec3::new(0.3, 0.0, 0.8)).with_bend_limit(1.2),
        ])
        .unwrap()
    }

    #[test]
    fn generator_is_splitmix64() {
        // First outputs of SplitMix64 seeded with 1234567 (reference values of the algorithm).
        let mut g = SplitMix64::new(1234567);
        let want = [
            6457827717110365317u64,
            3203168211198807973,
            9817491932198370423,
        ];
        for w in want {
            assert_eq!(g.next_u64(), w);
        }
        let mut g = SplitMix64::stream(3, 0);
        for _ in 0..1000 {
            let u = g.next_f64();
            assert!((0.0..1.0).contains(&u));
        }
    }

    /// The samples chunk after whole chunk, in order, each from its own fresh generator (the
    /// definition of the sampling, without pieces).
    fn whole_chunks(robot: &Robot, samples: usize, seed: u64) -> Vec<Vec3> {
        let n = robot.len();
        let mut links = vec![Vec3::zeros(); samples * (n + 1)];
        let ranges = ranges(robot);
        for (k, part) in links.chunks_mut(CHUNK * (n + 1)).enumerate() {
            let mut rng = SplitMix64::stream(seed, k);
            let piece = Piece {
                rng: &mut rng,
                count: part.len() / (n + 1),
                angles: None,
                links: Some(part),
                ends: None,
            };
            robot.sample_chunk(&ranges, piece).unwrap();
        }
        links
    }

    #[test]
    fn pieces_give_the_samples_of_whole_chunks_and_stop_between_them() {
        // Short robots: pieces of whole chunks; a long one: pieces of part of each chunk.
        let long = Robot::new(
            (0..3000)
                .map(|i| Link::straight(1.0 + (i % 7) as f64 * 0.1).with_bend_limit(1.2))
                .collect(),
        )
        .unwrap();
        for (robot, samples) in [(limited(), 300 * CHUNK + 5), (long, 2 * CHUNK + 3)] {
            let n = robot.len();
            let reference = whole_chunks(&robot, samples, 9);
            let mut links = vec![Vec3::zeros(); samples * (n + 1)];
            let mut ends = vec![Vec3::zeros(); samples];
            let mut pieces = 0;
            let drawn = robot
                .workspace_with(samples, 9, Some(&mut ends), Some(&mut links), |count| {
                    assert!(count > 0);
                    pieces += 1;
                    ControlFlow::Continue(())
                })
                .unwrap();
            assert_eq!(drawn, samples);
            assert!(pieces > 1, "{n} links: {pieces} pieces");
            assert!(links == reference, "{n} links: samples differ");
            let tips: Vec<Vec3> = reference.chunks(n + 1).map(|p| p[n]).collect();
            assert_eq!(ends, tips);
            // Stopped after the first piece: that piece's samples, the rest untouched.
            let mut ends = vec![Vec3::zeros(); samples];
            let drawn = robot
                .workspace_with(
                    samples,
                    9,
                    Some(&mut ends),
                    None,
                    |_| ControlFlow::Break(()),
                )
                .unwrap();
            assert!(drawn > 0 && drawn < samples);
            let written = ends.iter().filter(|p| **p != Vec3::zeros()).count();
            assert_eq!(written, drawn);
        }
        let mut short = vec![Vec3::zeros(); 3];
        let err = limited()
            .workspace_with(4, 0, Some(&mut short), None, |_| ControlFlow::Continue(()))
            .unwrap_err();
        assert!(
            err.to_string().contains("ends: expected 4 points, got 3"),
            "{err}"
        );
    }

    #[test]
    fn deterministic_whatever_the_thread_count() {
        let robot = limited();
        let samples = 3 * CHUNK + 17;
        let reference = robot.workspace_links(samples, 42).unwrap();
        assert_ne!(reference, robot.workspace_links(samples, 43).unwrap());
        #[cfg(feature = "rayon")]
        let angles = robot.workspace_angles(samples, 42).unwrap();
        #[cfg(feature = "rayon")]
        crate::run::pool::in_pools_of_1_2_3_threads(|threads| {
            let links = robot.workspace_links(samples, 42).unwrap();
            assert_eq!(links, reference, "{threads} threads");
            let again = robot.workspace_angles(samples, 42).unwrap();
            assert_eq!(again, angles, "{threads} threads");
        });
        // A shorter run is a prefix of a longer one.
        let short = robot.workspace(100, 42).unwrap();
        assert_eq!(short.ends, reference.ends[..100]);
        assert_eq!(short.links, None);
    }

    #[test]
    fn points_are_fk_of_the_sampled_angles() {
        let robot = limited();
        let samples = CHUNK + 5;
        let angles = robot.workspace_angles(samples, 9).unwrap();
        let ws = robot.workspace_links(samples, 9).unwrap();
        let links = ws.links.unwrap();
        let n = robot.len();
        let mut fk = vec![Vec3::zeros(); samples * (n + 1)];
        crate::run::fk_batch(&robot, &angles, &mut fk, |_| {
            std::ops::ControlFlow::Continue(())
        })
        .unwrap();
        // The same chain product (FK may use fused multiply-adds: equal to rounding).
        for (a, b) in links.iter().zip(&fk) {
            assert!((a - b).norm() < 1e-13, "{a} vs {b}");
        }
        for (k, end) in ws.ends.iter().enumerate() {
            assert_eq!(*end, links[k * (n + 1) + n]);
        }
    }

    #[test]
    fn samples_respect_limits_and_reach() {
        let robot = limited();
        let n = robot.len();
        let samples = 5000;
        let angles = robot.workspace_angles(samples, 1).unwrap();
        let ws = robot.workspace(samples, 1).unwrap();
        let reach = robot.total_length();
        for (config, end) in angles.chunks_exact(n).zip(&ws.ends) {
            assert!(end.norm() <= reach * (1.0 + 1e-12));
            // finish() re-checks angle and bend limits independently.
            let problem = crate::ik::problem::Problem {
                goal: *end,
                start: config,
                tol: 1e-9,
                max_iter: 1,
                direction: None,
                obstacles: &[],
            };
            let sol = robot.finish(&problem, config.to_vec(), vec![], 0);
            assert!(sol.within_limits, "{config:?}");
            assert_eq!(sol.status, Status::Converged);
        }
        // The limits are not just respected but used: angles spread over their ranges.
        let tx1: Vec<f64> = angles.chunks_exact(n).map(|c| c[0][0]).collect();
        let (lo, hi) = tx1
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), &t| (a.min(t), b.max(t)));
        assert!(lo < -0.49 && hi > 0.49 && lo >= -0.5 && hi < 0.5);
        // An unbounded lower side is cut 2 pi below the upper one.
        assert!(
            angles
                .chunks_exact(n)
                .all(|c| (0.2 - 2.0 * std::f64::consts::PI..0.2).contains(&c[2][0]))
        );
    }

    #[test]
    fn unlimited_angles_are_uniform_in_minus_pi_pi() {
        let robot = crate::data::paper_six_link(1.0).unwrap();
        let angles = robot.workspace_angles(4000, 5).unwrap();
        let all: Vec<f64> = angles.iter().flatten().copied().collect();
        let pi = std::f64::consts::PI;
        assert!(all.iter().all(|t| (-pi..pi).contains(t)));
        let mean = all.iter().sum::<f64>() / all.len() as f64;
        let var = all.iter().map(|t| t * t).sum::<f64>() / all.len() as f64;
        assert!(mean.abs() < 0.05, "{mean}");
        assert!((var - pi * pi / 3.0).abs() < 0.1, "{var}");
    }

    #[test]
    fn bad_input_is_an_error() {
        let robot = crate::data::paper_six_link(1.0).unwrap();
        let err = robot.workspace(0, 0).unwrap_err();
        assert!(
            err.to_string().contains("samples: must be positive"),
            "{err}"
        );
        let err = robot.workspace_links(MAX_POINTS / 7 + 1, 0).unwrap_err();
        assert!(err.to_string().contains("exceed the limit"), "{err}");
        assert!(robot.workspace_angles(usize::MAX, 0).is_err());
        let tight = Robot::new(vec![
            Link::straight(1.0),
            Link::straight(1.0).with_bend_limit(0.0),
        ])
        .unwrap();
        let err = tight.workspace(10, 0).unwrap_err();
        assert!(
            err.to_string()
                .contains("link 2: bend limit 0 is too tight"),
            "{err}"
        );
        // The same limit with angle limits that fit it samples fine.
        let fitted = Robot::new(vec![
            Link::straight(1.0),
            Link::straight(1.0).with_bend_limit(0.0).with_angle_limits([
                [0.0, 0.0],
                [0.0, 0.0],
                [-1.0, 1.0],
            ]),
        ])
        .unwrap();
        assert_eq!(fitted.workspace(10, 0).unwrap().ends.len(), 10);
    }

    #[test]
    fn reachable_agrees_with_solve() {
        let robot = crate::data::paper_six_link(1.0).unwrap();
        let goals: Vec<Vec3> = (0..40)
            .map(|k| {
                let s = k as f64 * 0.37;
                Vec3::new(s.cos() * 0.2 * k as f64, s.sin(), 0.15 * k as f64)
            })
            .collect();
        let options = SolveOptions::default();
        let ok = robot.reachable(&goals, &options).unwrap();
        let start = robot.neutral_angles();
        for (goal, ok) in goals.iter().zip(&ok) {
            let sol = robot.solve(goal, &start, &options).unwrap();
            assert_eq!(*ok, sol.status == Status::Converged, "{goal}");
            if goal.norm() > 6.0 + 1e-6 {
                assert!(!ok);
            }
        }
        assert!(ok.iter().any(|&b| b) && ok.iter().any(|&b| !b));
        assert_eq!(robot.reachable(&[], &options).unwrap(), Vec::<bool>::new());
        assert!(
            robot
                .reachable(&[Vec3::new(f64::NAN, 0.0, 0.0)], &options)
                .is_err()
        );
        let bad = SolveOptions {
            tol: Some(-1.0),
            ..SolveOptions::default()
        };
        assert!(robot.reachable(&goals, &bad).is_err());
        // Sampled ends are reachable (they are FK of configurations).
        let ws = robot.workspace(50, 3).unwrap();
        assert!(
            robot
                .reachable(&ws.ends, &options)
                .unwrap()
                .iter()
                .all(|&b| b)
        );
    }

    #[test]
    fn reachable_in_pieces_equals_one_batch_and_stops_between_pieces() {
        let robot = crate::data::paper_six_link(1.0).unwrap();
        // Out of reach, near the base and on the helix: both answers, several pieces.
        let goals: Vec<Vec3> = crate::data::helix(9.0, 3 * REACH_PIECE_LINK_GOALS / 6 + 11)
            .unwrap()
            .into_iter()
            .enumerate()
            .map(|(k, g)| if k % 3 == 0 { g * 0.5 } else { g })
            .collect();
        let opts = SolveOptions::default();
        let batch = crate::run::Runner::new(&robot, &opts)
            .batch(&goals, None, &robot.neutral_angles())
            .unwrap();
        let want: Vec<bool> = batch
            .status
            .iter()
            .map(|&s| s == Status::Converged)
            .collect();
        assert!(want.contains(&true) && want.contains(&false));
        let mut pieces = Vec::new();
        let mut got = vec![false; goals.len()];
        let solved = robot
            .reachable_with(&goals, &opts, &mut got, |r| {
                pieces.push(r);
                ControlFlow::Continue(())
            })
            .unwrap();
        assert_eq!((solved, got.clone()), (goals.len(), want.clone()));
        assert!(pieces.len() > 2 && pieces.windows(2).all(|w| w[0].end == w[1].start));
        let mut first = vec![false; goals.len()];
        let solved = robot
            .reachable_with(&goals, &opts, &mut first, |_| ControlFlow::Break(()))
            .unwrap();
        assert_eq!(solved, pieces[0].end);
        assert_eq!(first[..solved], want[..solved]);
        assert!(first[solved..].iter().all(|&r| !r));
        // Every goal is checked before any is solved.
        let mut far = goals.clone();
        far[goals.len() - 1].x = 1e200;
        let mut calls = 0;
        let err = robot
            .reachable_with(&far, &opts, &mut got, |_| {
                calls += 1;
                ControlFlow::Continue(())
            })
            .unwrap_err();
        assert!(
            err.to_string()
                .contains(&format!("row {}", goals.len() - 1)),
            "{err}"
        );
        assert_eq!(calls, 0);
    }

    #[test]
    fn neutral_start_lies_within_the_angle_limits() {
        let robot = limited();
        let neutral = robot.neutral_angles();
        assert_eq!(neutral[0], [0.0, 0.0, 0.0]);
        assert_eq!(neutral[2], [0.0, 0.0, 0.0]);
        let shifted = Robot::new(vec![Link::straight(1.0).with_angle_limits([
            [0.2, 0.5],
            [-0.5, -0.1],
            [0.0, 0.0],
        ])])
        .unwrap();
        assert_eq!(shifted.neutral_angles(), vec![[0.2, -0.1, 0.0]]);
    }
}
