//! Example data: the paper's six-link robot and its tightened position (Table 1), and the
//! helix path used by the examples, the benchmarks and the tests.

use crate::error::{Error, Result};
use crate::model::{Action, Robot, Vec3};

/// The paper's six-link robot (Table 1) with equal straight links of length `length`.
/// Use [`table1_angles`] for its tightened position.
pub fn paper_six_link(length: f64) -> Result<Robot> {
    Robot::straight(&[length; 6], Action::Direct)
}

/// The tightened position of paper Table 1 (radians): x-angles 77, -154, 154, -154, 154,
/// -154 degrees, all other angles zero.
pub fn table1_angles() -> [[f64; 3]; 6] {
    let deg = [77.0f64, -154.0, 154.0, -154.0, 154.0, -154.0];
    deg.map(|d| [d.to_radians(), 0.0, 0.0])
}

/// The smooth test path of the trajectory tests, benchmarks and examples: two turns of a helix
/// about the base z axis, `steps` goals for a chain of total length `reach` (`n` for `n` unit
/// links, [`Robot::total_length`] in general).
///
/// Goal `k` is at the path parameter `s = k / (steps - 1)` (both ends included, the values of
/// `numpy.linspace(0, 1, steps)` up to rounding; `s = 0` for a single goal), angle
/// `a = 4 pi s`:
///
/// ```text
/// (0.35 reach cos a,  0.35 reach sin a,  reach (0.45 + 0.2 s))
/// ```
///
/// so the path rises from `0.45 reach` to `0.65 reach` on a cylinder of radius `0.35 reach`,
/// and every goal lies at 57 % to 74 % of `reach` from the base: well inside the workspace of
/// a chain of equal links, away from its boundary (the stretched chain) and its centre.
/// Consecutive goals are about `0.35 reach * 4 pi / (steps - 1)` apart.
///
/// ```
/// use trunk_kinematics::data::helix;
/// use trunk_kinematics::{Robot, SolveOptions};
/// let robot = trunk_kinematics::data::paper_six_link(1.0).unwrap();
/// let goals = helix(robot.total_length(), 500).unwrap();
/// assert_eq!(goals.len(), 500);
/// let traj = trunk_kinematics::run::Runner::new(&robot, &SolveOptions::default()).trajectory(&goals, None, &[[0.0; 3]; 6])
///     .unwrap();
/// assert!(traj.all_converged());
/// assert_eq!(traj.status[0], trunk_kinematics::Status::Converged);
/// ```
///
/// # Errors
/// [`Error::InvalidArgument`] if `reach` is not positive and at most
/// [`MAX_MAGNITUDE`](crate::MAX_MAGNITUDE) (so NaN and infinities are refused), below
/// [`MIN_LENGTH`](crate::MIN_LENGTH) (the shortest link length), or `steps`
/// exceeds [`MAX_POINTS`](crate::error::MAX_POINTS) (the largest point set one call
/// returns).
pub fn helix(reach: f64, steps: usize) -> Result<Vec<Vec3>> {
    check_helix(reach, steps)?;
    let mut goals = vec![Vec3::zeros(); steps];
    helix_into(reach, &mut goals)?;
    Ok(goals)
}

/// [`helix`] into `out`: `out.len()` goals, the errors of [`helix`] for that many steps.
pub fn helix_into(reach: f64, out: &mut [Vec3]) -> Result<()> {
    check_helix(reach, out.len())?;
    let last = out.len().saturating_sub(1).max(1) as f64;
    for (k, goal) in out.iter_mut().enumerate() {
        let s = k as f64 / last;
        let (sin, cos) = (4.0 * std::f64::consts::PI * s).sin_cos();
        *goal = Vec3::new(
            0.35 * reach * cos,
            0.35 * reach * sin,
            reach * (0.45 + 0.2 * s),
        );
    }
    Ok(())
}

/// The errors of [`helix`] for `reach` and `steps`, without computing anything (to check the
/// arguments before allocating a buffer for [`helix_into`]).
pub fn check_helix(reach: f64, steps: usize) -> Result<()> {
    if !(reach > 0.0 && reach <= crate::error::MAX_MAGNITUDE) {
        return Err(Error::InvalidArgument {
            name: "reach",
            what: format!(
                "must be positive and at most {:e}, got {reach:?}",
                crate::error::MAX_MAGNITUDE
            ),
        });
    }
    if reach < crate::error::MIN_LENGTH {
        // Smaller goals would lose their shape to underflow (and their squared distances too).
        return Err(Error::InvalidArgument {
            name: "reach",
            what: format!(
                "must be at least {:e} (the shortest link length), got {reach:?}",
                crate::error::MIN_LENGTH
            ),
        });
    }
    if steps > crate::error::MAX_POINTS {
        return Err(Error::InvalidArgument {
            name: "steps",
            what: format!("at most {} goals, got {steps}", crate::error::MAX_POINTS),
        });
    }
    Ok(())
}

const GOLDEN: u64 = 0x9e37_79b9_7f4a_7c15;

/// The SplitMix64 output function.
#[inline]
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// SplitMix64, the crate's one seeded generator: a tiny, fast, well-tested generator (it
/// passes BigCrush), identical on every platform. The workspace sampler draws its angles
/// with it, and the tests and benchmarks their random robots and configurations, so that
/// every draw is reproducible from its seed.
///
/// ```
/// use trunk_kinematics::data::SplitMix64;
/// let mut g = SplitMix64::new(1234567);
/// // The algorithm's reference outputs for this seed.
/// assert_eq!(g.next_u64(), 6457827717110365317);
/// let u = g.uniform(-1.0, 1.0);
/// assert!((-1.0..1.0).contains(&u));
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// The generator seeded with `seed`.
    pub fn new(seed: u64) -> SplitMix64 {
        SplitMix64(seed)
    }

    /// The generator of stream `k` for `seed` (independent streams, e.g. one per chunk of
    /// parallel work, so that results do not depend on the number of threads).
    pub fn stream(seed: u64, k: usize) -> SplitMix64 {
        SplitMix64(mix(seed.wrapping_add(GOLDEN.wrapping_mul(k as u64 + 1))))
    }

    /// The next 64 random bits.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(GOLDEN);
        mix(self.0)
    }

    /// Uniform in `[0, 1)`, with 53 random bits.
    #[inline]
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in `[lo, hi)`.
    #[inline]
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }

    /// `n` rows of activation angles, each uniform in `[-pi, pi)`.
    pub fn angles(&mut self, n: usize) -> Vec<[f64; 3]> {
        use std::f64::consts::PI;
        (0..n)
            .map(|_| [0; 3].map(|_| self.uniform(-PI, PI)))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn helix_is_the_documented_path() {
        let reach = 6.0;
        let path = helix(reach, 201).unwrap();
        assert_eq!(path.len(), 201);
        // Both ends included: s = 0 and s = 1 (two whole turns).
        assert_eq!(path[0], Vec3::new(0.35 * reach, 0.0, 0.45 * reach));
        let last = path[200];
        assert!((last - Vec3::new(0.35 * reach, 0.0, 0.65 * reach)).norm() < 1e-14);
        // Half-way: one turn, half the rise.
        assert!((path[100] - Vec3::new(2.1, 0.0, 3.3)).norm() < 1e-14);
        for (k, p) in path.iter().enumerate() {
            let s = k as f64 / 200.0;
            let a = 4.0 * std::f64::consts::PI * s;
            let want = Vec3::new(2.1 * a.cos(), 2.1 * a.sin(), reach * (0.45 + 0.2 * s));
            assert!((p - want).norm() < 1e-14, "goal {k}");
            let d = p.norm() / reach;
            assert!((0.569..0.739).contains(&d), "goal {k} at {d} of the reach");
        }
        // Equal spacing along the path, about the documented arc length per step.
        let gaps: Vec<f64> = path.windows(2).map(|w| (w[1] - w[0]).norm()).collect();
        let (lo, hi) = gaps
            .iter()
            .fold((f64::MAX, 0.0f64), |(l, h), g| (l.min(*g), h.max(*g)));
        let arc = 0.35 * reach * 4.0 * std::f64::consts::PI / 200.0;
        assert!(
            hi - lo < 1e-12 && (hi / arc - 1.0).abs() < 0.01,
            "{lo} {hi} {arc}"
        );
        assert_eq!(helix(2.0, 1).unwrap(), vec![Vec3::new(0.7, 0.0, 0.9)]);
        assert!(helix(2.0, 0).unwrap().is_empty());
        assert_eq!(helix(1e150, 3).unwrap().len(), 3);
    }

    #[test]
    fn helix_refuses_bad_reach_and_huge_step_counts() {
        for bad in [
            0.0,
            -1.0,
            -0.0,
            f64::NAN,
            f64::INFINITY,
            1.0000001e150,
            f64::MAX,
        ] {
            let err = helix(bad, 10).unwrap_err();
            assert!(
                matches!(err, Error::InvalidArgument { name: "reach", .. }),
                "{bad}: {err}"
            );
        }
        let err = helix(1.0, crate::error::MAX_POINTS + 1).unwrap_err();
        assert!(
            matches!(err, Error::InvalidArgument { name: "steps", .. }),
            "{err}"
        );
        assert!(
            err.to_string().contains("steps: at most 100000000 goals"),
            "{err}"
        );
        let err = helix(1.0, usize::MAX).unwrap_err();
        assert!(
            matches!(err, Error::InvalidArgument { name: "steps", .. }),
            "{err}"
        );
        let err = helix(f64::NAN, 1).unwrap_err();
        assert_eq!(
            err.to_string(),
            "reach: must be positive and at most 1e150, got NaN"
        );
        // Positive but below the shortest link length: the goals would underflow.
        for tiny in [5e-324, 1e-310, 1e-151] {
            let err = helix(tiny, 1).unwrap_err();
            assert_eq!(
                err.to_string(),
                format!("reach: must be at least 1e-150 (the shortest link length), got {tiny:?}")
            );
        }
        // The shortest accepted reach keeps the helix's shape.
        for p in helix(crate::MIN_LENGTH, 5).unwrap() {
            let d = p.norm() / crate::MIN_LENGTH;
            assert!(d > 0.569 && d < 0.739, "{d}");
        }
    }
}
