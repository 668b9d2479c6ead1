//! The default method on constrained actuators (2-DOF actuators, locked angles, braked joints,
//! ranges not symmetric about 0: the tracking solver), obstacles that change an answer only
//! where the unobstructed answer enters them, and `max_iter` as a cap for every method.
//!
//! Every goal is FK of a configuration inside the limits (reachable inside the limits by
//! construction); answers are checked with the independent FK of `crate::common::reference_positions`.
// Angles are indexed by link and axis in several parallel tables at once.
#![allow(clippy::needless_range_loop)]

use crate::common::*;
use proptest::prelude::*;
use trunk_kinematics::{
    Action, ActivationOrder, Link, Method, Robot, SolveOptions, Sphere, Status, Trajectory, Vec3,
};

const METHODS: [Method; 4] = [
    Method::Geometric,
    Method::Paper,
    Method::ResolvedMotion,
    Method::DampedLeastSquares,
];

/// One link of a random robot before it is built.
#[derive(Debug, Clone)]
struct LinkSpec {
    length: f64,
    /// A chord tilted by `(a, b)` (a curved link), else straight.
    curve: Option<[f64; 2]>,
    inverse: bool,
    /// Per axis: `lo in [-1, -0.15]`, `hi in [0.15, 1]` (a trunk's actuator bends at least 0.15 rad each way), or (shifted) `[0.3 |lo|, +0.2..1]`.
    ranges: [(f64, f64, bool); 3],
    two_dof: bool,
    /// A lock of one axis at a fraction of its range.
    lock: Option<(usize, f64)>,
}

/// A robot and what the tests expect of it, computed without the robot's getters.
#[derive(Debug, Clone)]
struct Case {
    robot: Robot,
    lo: Vec<[f64; 3]>,
    hi: Vec<[f64; 3]>,
    locked: Vec<[bool; 3]>,
    values: Vec<[f64; 3]>,
}

impl Case {
    fn n(&self) -> usize {
        self.robot.len()
    }

    /// The robot as a robot file (for failure messages: `io::format::from_toml_str` gives it back).
    fn describe(&self) -> String {
        trunk_kinematics::io::format::to_toml_string(&self.robot)
            .unwrap_or_else(|_| format!("{:?}", self.robot))
    }

    fn reach(&self) -> f64 {
        self.robot.total_length()
    }

    /// The ranges of the configuration paths: the robot's within [-1, 1] (a lock at its value).
    fn path_box(&self) -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
        let mut lo = self.lo.clone();
        let mut hi = self.hi.clone();
        for i in 0..self.n() {
            for k in 0..3 {
                let (l, h) = (self.lo[i][k].max(-1.0), self.hi[i][k].min(1.0));
                if l < h {
                    (lo[i][k], hi[i][k]) = (l, h);
                }
            }
        }
        (lo, hi)
    }

    /// The first angle outside its range by more than 1e-9, or a locked angle off its value by
    /// more than 1e-12.
    fn violation(&self, angles: &[[f64; 3]]) -> Option<String> {
        for (j, t) in angles.iter().enumerate() {
            let i = j % self.n();
            for k in 0..3 {
                let v = t[k];
                if v.is_nan() || v < self.lo[i][k] - 1e-9 || v > self.hi[i][k] + 1e-9 {
                    return Some(format!(
                        "row {j} (link {i}) angle {k} = {v} outside [{}, {}]",
                        self.lo[i][k], self.hi[i][k]
                    ));
                }
                if self.locked[i][k] && (v - self.values[i][k]).abs() > 1e-12 {
                    return Some(format!(
                        "row {j} (link {i}) locked angle {k} = {v}, locked at {}",
                        self.values[i][k]
                    ));
                }
            }
        }
        None
    }
}

fn arb_link_spec() -> impl Strategy<Value = LinkSpec> {
    (
        0.3f64..2.0,
        prop::option::weighted(0.3, prop::array::uniform2(-0.5f64..0.5)),
        any::<bool>(),
        prop::array::uniform3((0.3f64..1.0, 0.3f64..1.0, prop::bool::weighted(0.15))),
        prop::bool::weighted(0.4),
        prop::option::weighted(0.2, (0usize..3, 0.0f64..1.0)),
    )
        .prop_map(|(length, curve, inverse, ranges, two_dof, lock)| LinkSpec {
            length,
            curve,
            inverse,
            ranges,
            two_dof,
            lock,
        })
}

/// One link of a trunk like those the paper describes: lengths of one scale, ranges of at
/// least 0.45 rad each way (or shifted to one side), 2-DOF actuators, no extra locks.
fn arb_trunk_link() -> impl Strategy<Value = LinkSpec> {
    (
        0.5f64..1.5,
        prop::option::weighted(0.2, prop::array::uniform2(-0.3f64..0.3)),
        any::<bool>(),
        prop::array::uniform3((0.45f64..0.9, 0.45f64..0.9, prop::bool::weighted(0.2))),
        prop::bool::weighted(0.4),
    )
        .prop_map(|(length, curve, inverse, ranges, two_dof)| LinkSpec {
            length,
            curve,
            inverse,
            ranges,
            two_dof,
            lock: None,
        })
}

/// Builds the robot: links with their ranges, then `with_two_dof`, `with_locks` and
/// `with_brakes` (a brake at fractions of the link's ranges), as a user would.
fn build(
    specs: &[LinkSpec],
    order: ActivationOrder,
    constrained: bool,
    brake: Option<(usize, [f64; 3])>,
) -> Case {
    let n = specs.len();
    let last = order.axes()[2].index();
    let inf = f64::INFINITY;
    let mut lo = vec![[-inf; 3]; n];
    let mut hi = vec![[inf; 3]; n];
    let mut locked = vec![[false; 3]; n];
    let mut values = vec![[0.0; 3]; n];
    let mut links = Vec::with_capacity(n);
    for (i, s) in specs.iter().enumerate() {
        let mut link = match s.curve {
            Some([a, b]) => Link::curved(Vec3::new(a, b, 1.0).normalize() * s.length),
            None => Link::straight(s.length),
        };
        if s.inverse {
            link = link.with_action(Action::Inverse);
        }
        if constrained {
            for (k, &(l, h, shifted)) in s.ranges.iter().enumerate() {
                (lo[i][k], hi[i][k]) = if shifted && !(s.two_dof && k == last) {
                    (0.3 * l, 0.3 * l + 0.2 + 0.8 * h)
                } else {
                    (-l, h)
                };
            }
            let limits = [0, 1, 2].map(|k| [lo[i][k], hi[i][k]]);
            link = link.with_angle_limits(limits);
        }
        links.push(link);
    }
    let mut robot = Robot::with_order(links, order).unwrap();
    if !constrained {
        return Case {
            robot,
            lo,
            hi,
            locked,
            values,
        };
    }
    let two: Vec<usize> = (0..n).filter(|&i| specs[i].two_dof).collect();
    robot = robot.with_two_dof(&two, 0.0).unwrap();
    for &i in &two {
        locked[i][last] = true;
    }
    let mut locks = Vec::new();
    for (i, s) in specs.iter().enumerate() {
        if let Some((k, f)) = s.lock
            && !locked[i][k]
        {
            let v = lo[i][k] + f * (hi[i][k] - lo[i][k]);
            let mut lock = [None; 3];
            lock[k] = Some(v);
            locks.push((i, lock));
            (locked[i][k], values[i][k]) = (true, v);
        }
    }
    robot = robot.with_locks(&locks).unwrap();
    if let Some((i, f)) = brake.filter(|_| n >= 5) {
        let i = i % n;
        let b: [f64; 3] = std::array::from_fn(|k| {
            if locked[i][k] {
                values[i][k]
            } else {
                lo[i][k] + f[k] * (hi[i][k] - lo[i][k])
            }
        });
        robot = robot.with_brakes(&[(i, b)]).unwrap();
        locked[i] = [true; 3];
        values[i] = b;
    }
    for i in 0..n {
        for k in 0..3 {
            if locked[i][k] {
                (lo[i][k], hi[i][k]) = (values[i][k], values[i][k]);
            }
        }
    }
    Case {
        robot,
        lo,
        hi,
        locked,
        values,
    }
}

prop_compose! {
    /// A random robot of 3..=10 links; if `constrained`, with asymmetric ranges, 2-DOF
    /// actuators, locks and sometimes a braked joint (on four links or more: at least three
    /// actuated joints). With only two limited joints, goals near the edge of the limited
    /// workspace are reached from some answers of the earlier goals and not from others (the
    /// branch being followed ends at a bound), for every local method alike.
    fn arb_case(constrained: bool)(
        specs in prop::collection::vec(arb_link_spec(), 4..=10),
        order in arb_order(),
        brake in prop::option::weighted(0.4, (0usize..10, prop::array::uniform3(0.0f64..1.0))),
    ) -> Case {
        build(&specs, order, constrained, brake)
    }
}

prop_compose! {
    /// A trunk of 5..=10 links of [`arb_trunk_link`], sometimes with a braked joint.
    fn arb_trunk()(
        specs in prop::collection::vec(arb_trunk_link(), 5..=10),
        order in arb_order(),
        brake in prop::option::weighted(0.4, (0usize..10, prop::array::uniform3(0.0f64..1.0))),
    ) -> Case {
        build(&specs, order, true, brake)
    }
}

/// A smooth closed path of `steps` configurations inside `[lo, hi]` (a locked angle exactly at
/// its value): the same curve for any number of steps.
fn config_path(
    lo: &[[f64; 3]],
    hi: &[[f64; 3]],
    phases: &[[f64; 6]],
    steps: usize,
) -> Vec<Vec<[f64; 3]>> {
    let turns = 3.0;
    (0..steps)
        .map(|j| {
            let s = 2.0 * std::f64::consts::PI * turns * j as f64 / (steps - 1) as f64;
            (0..lo.len())
                .map(|i| {
                    std::array::from_fn(|k| {
                        let (mid, half) =
                            ((lo[i][k] + hi[i][k]) / 2.0, (hi[i][k] - lo[i][k]) / 2.0);
                        let p = &phases[i];
                        let wave = 0.55 * (s + p[k]).sin() + 0.3 * (2.0 * s + p[k + 3]).sin();
                        mid + 0.9 * half * wave
                    })
                })
                .collect()
        })
        .collect()
}

fn end_of(case: &Case, angles: &[[f64; 3]]) -> Vec3 {
    *reference_positions(&case.robot, angles).last().unwrap()
}

/// The largest change of an angle between consecutive steps of a trajectory.
/// The largest change of an angle between consecutive steps that both converged (`ok`).
fn largest_change(traj: &Trajectory, n: usize, ok: &[bool]) -> f64 {
    let rows = &traj.angles;
    (n..rows.len())
        .filter(|j| ok[j / n] && ok[j / n - 1])
        .map(|j| max_abs((0..3).map(|k| rows[j][k] - rows[j - n][k])))
        .fold(0.0, f64::max)
}

fn bits(rows: &[[f64; 3]]) -> Vec<u64> {
    rows.as_flattened().iter().map(|x| x.to_bits()).collect()
}

fn clamp_zeros(case: &Case) -> Vec<[f64; 3]> {
    (0..case.n())
        .map(|i| std::array::from_fn(|k| 0.0f64.clamp(case.lo[i][k], case.hi[i][k])))
        .collect()
}

/// A configuration of the path box at fractions `f` of each range.
fn in_box(lo: &[[f64; 3]], hi: &[[f64; 3]], f: &[[f64; 3]]) -> Vec<[f64; 3]> {
    (0..lo.len())
        .map(|i| std::array::from_fn(|k| lo[i][k] + f[i % f.len()][k] * (hi[i][k] - lo[i][k])))
        .collect()
}

/// A smooth in-limit configuration path of `steps` configurations, its goals by FK, solved as
/// a trajectory from its first configuration, then the same path twice as finely: at least
/// the fraction `converged` of the steps converged (checked by the independent FK), every
/// step inside the limits with the locks exact, and on both paths every change of an angle
/// between converged steps at most 25x the largest goal step (relative to the reach). A jump
/// to another branch is a change of its own size however fine the path: the finer path's
/// bound, half as large, catches what the coarser one lets through.
fn track(
    case: &Case,
    phases: &[[f64; 6]],
    steps: usize,
    converged: f64,
) -> Result<(), TestCaseError> {
    let n = case.n();
    for (i, link) in case.robot.links().iter().enumerate() {
        let lims = link.angle_limits().unwrap();
        for k in 0..3 {
            prop_assert_eq!(lims[k], [case.lo[i][k], case.hi[i][k]]);
            prop_assert_eq!(link.locked_axes()[k].is_some(), case.locked[i][k]);
        }
    }
    let (plo, phi) = case.path_box();
    let reach = case.reach();
    let opts = SolveOptions::default();
    for t in [steps, 2 * steps - 1] {
        let path = config_path(&plo, &phi, phases, t);
        let goals: Vec<Vec3> = path
            .iter()
            .map(|q| case.robot.end_effector(q).unwrap())
            .collect();
        for (q, g) in path.iter().zip(&goals).step_by(37) {
            prop_assert!((end_of(case, q) - g).norm() <= 1e-12 * reach);
            prop_assert!(case.violation(q).is_none());
        }
        let traj = trunk_kinematics::run::Runner::new(&case.robot, &opts)
            .trajectory(&goals, None, &path[0])
            .unwrap();
        let ok: Vec<bool> = traj
            .status
            .iter()
            .map(|s| *s == Status::Converged)
            .collect();
        let bad: Vec<usize> = (0..t).filter(|&k| !ok[k]).collect();
        prop_assert!(
            (t - bad.len()) as f64 >= converged * t as f64,
            "{} of {} steps not converged, first step {} ({:?}, error {}); robot:\n{}",
            bad.len(),
            t,
            bad[0],
            traj.status[bad[0]],
            traj.error[bad[0]],
            case.describe()
        );
        if let Some(v) = case.violation(&traj.angles) {
            prop_assert!(false, "{} steps: {}; robot:\n{}", t, v, case.describe());
        }
        for (k, g) in goals.iter().enumerate().filter(|(k, _)| ok[*k]) {
            let miss = (end_of(case, &traj.angles[k * n..(k + 1) * n]) - g).norm();
            prop_assert!(miss <= 2e-9 * reach, "step {}: FK misses by {}", k, miss);
        }
        // The largest change per step against the largest goal step (relative to the
        // reach): a jump to another branch is a change of its own size however fine the
        // path, a continuous answer's change shrinks with the step.
        let step = goals
            .windows(2)
            .map(|w| (w[1] - w[0]).norm())
            .fold(0.0, f64::max)
            / reach;
        let change = largest_change(&traj, n, &ok);
        prop_assert!(
            change <= 25.0 * step,
            "{} steps: largest angle change {} is {:.0}x the goal step; robot:\n{}",
            t,
            change,
            change / step,
            case.describe()
        );
    }
    Ok(())
}

/// 32 cases from a fixed seed, unless `PROPTEST_RNG_SEED` gives another (with
/// `PROPTEST_CASES` for more): dead ends occur on about one random robot in a hundred (see
/// below), and a run of the suite is the same run every time.
fn tracking_config() -> ProptestConfig {
    let mut config = ProptestConfig::with_cases(32);
    if std::env::var_os("PROPTEST_RNG_SEED").is_none() {
        config.rng_seed = proptest::test_runner::RngSeed::Fixed(0x0074_7275_6e6b);
    }
    config
}

proptest! {
    #![proptest_config(tracking_config())]

    /// On trunks: inside the limits, continuous, and at least 95% of the steps converged (see
    /// [`track`]; the rest are dead ends, as below, rarer on robots with wide ranges).
    #[test]
    fn trunk_trajectories_converge_inside_the_limits_and_continuously(
        case in arb_trunk(),
        phases in prop::collection::vec(prop::array::uniform6(0.0f64..std::f64::consts::TAU), 10),
        steps in 1000usize..2000,
    ) {
        track(&case, &phases, steps, 0.95)?;
    }

    /// On trunks with bend cones too, each as wide as the path's largest bend of its link and
    /// 5% more (so that the cones bind where the answer strays from the path): every step
    /// converged, so inside the cones as well as the ranges (a status measures both), but for
    /// dead ends.
    #[test]
    fn trunk_trajectories_keep_bend_cones(
        case in arb_trunk(),
        phases in prop::collection::vec(prop::array::uniform6(0.0f64..std::f64::consts::TAU), 10),
        steps in 1000usize..1500,
    ) {
        let n = case.n();
        let (plo, phi) = case.path_box();
        let path = config_path(&plo, &phi, &phases, steps);
        let mut widest = vec![0.0f64; n];
        for q in &path {
            let p = reference_positions(&case.robot, q);
            let mut prev = Vec3::z();
            for i in 0..n {
                let d = (p[i + 1] - p[i]).normalize();
                widest[i] = widest[i].max(prev.dot(&d).clamp(-1.0, 1.0).acos());
                prev = d;
            }
        }
        let links = case.robot.links().iter().zip(&widest).map(|(l, w)| l.clone().with_bend_limit(1.05 * w + 1e-6)).collect();
        let robot = Robot::with_order(links, case.robot.order()).unwrap();
        let goals: Vec<Vec3> = path.iter().map(|q| robot.end_effector(q).unwrap()).collect();
        let traj = trunk_kinematics::run::Runner::new(&robot, &SolveOptions::default()).trajectory(&goals, None, &path[0]).unwrap();
        let outside = traj.status.iter().filter(|s| **s == Status::OutsideLimits).count();
        let ok = traj.status.iter().filter(|s| **s == Status::Converged).count();
        prop_assert!(outside == 0, "{} of {} steps outside the limits; robot:\n{}", outside, steps, case.describe());
        prop_assert!(ok as f64 >= 0.95 * steps as f64, "{} of {} steps converged; robot:\n{}", ok, steps, case.describe());
    }

    /// On any robot of three links or more, with ranges as narrow as 0.3 rad each way: every
    /// step inside the limits with the locks exact and continuous, and at least 80% of the
    /// steps converged. The rest are dead ends, goals near the edge of the limited workspace
    /// that the answers followed so far cannot reach inside the ranges (damped least squares
    /// misses goals of the same paths); the default method reports them as `max_iter`, with
    /// an answer that moves on continuously.
    #[test]
    fn trajectories_stay_inside_the_limits_and_continuous(
        case in arb_case(true),
        phases in prop::collection::vec(prop::array::uniform6(0.0f64..std::f64::consts::TAU), 10),
        steps in 1000usize..2000,
    ) {
        track(&case, &phases, steps, 0.8)?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    /// An obstacle far from every link (3x the reach away) changes nothing, bit for bit: the
    /// solve of a reachable or a random goal, and a trajectory.
    #[test]
    fn a_far_obstacle_changes_nothing(
        case in prop_oneof![arb_case(true), arb_case(false)],
        fracs in prop::collection::vec(prop::array::uniform3(0.0f64..1.0), 10),
        random_goal in prop::array::uniform3(-1.2f64..1.2),
        dir in prop::array::uniform3(-1.0f64..1.0),
        phases in prop::collection::vec(prop::array::uniform6(0.0f64..std::f64::consts::TAU), 10),
    ) {
        let reach = case.reach();
        let d = Vec3::from(dir);
        prop_assume!(d.norm() > 1e-3);
        let far = SolveOptions {
            obstacles: vec![Sphere::new(d.normalize() * 3.0 * reach, 0.05 * reach)],
            ..SolveOptions::default()
        };
        let open = SolveOptions::default();
        let (plo, phi) = case.path_box();
        let start = clamp_zeros(&case);
        let goals = [
            case.robot.end_effector(&in_box(&plo, &phi, &fracs)).unwrap(),
            Vec3::from(random_goal) * reach,
        ];
        for goal in goals {
            let a = case.robot.solve(&goal, &start, &open).unwrap();
            let b = case.robot.solve(&goal, &start, &far).unwrap();
            prop_assert_eq!(bits(&a.angles), bits(&b.angles), "goal {}", goal);
            prop_assert_eq!(a.status, b.status);
            prop_assert_eq!(a.iterations, b.iterations);
            prop_assert_eq!(a.error.to_bits(), b.error.to_bits());
            prop_assert_eq!(a.within_limits, b.within_limits);
        }
        let path = config_path(&plo, &phi, &phases, 120);
        let goals: Vec<Vec3> = path.iter().map(|q| case.robot.end_effector(q).unwrap()).collect();
        let a = trunk_kinematics::run::Runner::new(&case.robot, &open).trajectory(&goals, None, &path[0]).unwrap();
        let b = trunk_kinematics::run::Runner::new(&case.robot, &far).trajectory(&goals, None, &path[0]).unwrap();
        prop_assert_eq!(bits(&a.angles), bits(&b.angles));
        prop_assert_eq!(&a.status, &b.status);
        prop_assert_eq!(&a.iterations, &b.iterations);
        let eb = |t: &Trajectory| t.error.iter().map(|e| e.to_bits()).collect::<Vec<_>>();
        prop_assert_eq!(eb(&a), eb(&b));
    }

    /// `max_iter` caps the iterations of every method, on free and constrained robots, in
    /// solves and trajectories; a solve the cap stopped off a reachable goal says `MaxIter`.
    #[test]
    fn max_iter_is_a_cap_for_every_method(
        case in prop_oneof![arb_case(true), arb_case(false)],
        fracs in prop::collection::vec(prop::array::uniform3(0.0f64..1.0), 10),
    ) {
        let n = case.n();
        let (plo, phi) = case.path_box();
        let start = clamp_zeros(&case);
        let tol = 1e-9 * case.reach();
        let goals: Vec<Vec3> = (0..3)
            .map(|j| {
                let f: Vec<[f64; 3]> = fracs.iter().map(|f| f.map(|x| (x + 0.37 * j as f64) % 1.0)).collect();
                case.robot.end_effector(&in_box(&plo, &phi, &f)).unwrap()
            })
            .collect();
        let at_start = end_of(&case, &start);
        for method in METHODS {
            for cap in [0usize, 1, 2, 5] {
                let opts = SolveOptions { method, max_iter: Some(cap), ..SolveOptions::default() };
                for goal in &goals {
                    let sol = case.robot.solve(goal, &start, &opts).unwrap();
                    prop_assert!(sol.iterations <= cap, "{:?} cap {}: {}", method, cap, sol.iterations);
                    let miss = (end_of(&case, &sol.angles) - goal).norm();
                    if cap == 0 && (at_start - goal).norm() > tol {
                        prop_assert_eq!(sol.status, Status::MaxIter, "{:?} without iterating", method);
                    }
                    if sol.iterations == cap && miss > tol {
                        prop_assert_eq!(sol.status, Status::MaxIter, "{:?} cap {}", method, cap);
                    }
                }
                let traj = trunk_kinematics::run::Runner::new(&case.robot, &opts).trajectory(&goals, None, &start).unwrap();
                for k in 0..goals.len() {
                    prop_assert!(traj.iterations[k] as usize <= cap, "{:?} trajectory cap {}", method, cap);
                    let miss = (end_of(&case, &traj.angles[k * n..(k + 1) * n]) - goals[k]).norm();
                    if traj.iterations[k] as usize == cap && miss > tol {
                        prop_assert_eq!(traj.status[k], Status::MaxIter, "{:?} trajectory cap {}", method, cap);
                    }
                }
            }
        }
    }
}

/// An obstacle on a link of the unobstructed answer: the answer with it ends clear (and then
/// differs) or says `Blocked`, and a status is never a false claim.
#[test]
fn an_obstacle_in_the_way_ends_clear_or_reports_blocked() {
    let mut runner = proptest::test_runner::TestRunner::new(ProptestConfig::with_cases(48));
    let strategy = (
        prop_oneof![arb_case(true), arb_case(false)],
        prop::collection::vec(prop::array::uniform3(0.0f64..1.0), 10),
    );
    runner
        .run(&strategy, |(case, fracs)| {
            let n = case.n();
            let (plo, phi) = case.path_box();
            let goal = case
                .robot
                .end_effector(&in_box(&plo, &phi, &fracs))
                .unwrap();
            let start = clamp_zeros(&case);
            let open = case
                .robot
                .solve(&goal, &start, &SolveOptions::default())
                .unwrap();
            let p = reference_positions(&case.robot, &open.angles);
            let i = n / 2;
            let r = 0.15 * case.robot.links()[i].length();
            let centre = (p[i] + p[i + 1]) / 2.0;
            prop_assume!((goal - centre).norm() > 2.0 * r && centre.norm() > 2.0 * r);
            let opts = SolveOptions {
                obstacles: vec![Sphere::new(centre, r)],
                ..SolveOptions::default()
            };
            prop_assert!(clearance(&case, &open.angles, &opts.obstacles) < 0.0);
            let sol = case.robot.solve(&goal, &start, &opts).unwrap();
            let gap = clearance(&case, &sol.angles, &opts.obstacles);
            let miss = (end_of(&case, &sol.angles) - goal).norm();
            let tol = 1e-9 * case.reach();
            match sol.status {
                Status::Converged => {
                    prop_assert!(gap >= -1e-9 && miss <= 2.0 * tol && sol.within_limits);
                    prop_assert!(case.violation(&sol.angles).is_none());
                }
                Status::Blocked => prop_assert!(gap < 1e-9, "blocked but clear by {}", gap),
                Status::MaxIter | Status::Unreachable => {
                    prop_assert!(gap >= -1e-9, "enters by {} but says {:?}", -gap, sol.status)
                }
                Status::OutsideLimits => prop_assert!(!sol.within_limits && gap >= -1e-9),
                other => prop_assert!(false, "unknown status {:?}", other),
            }
            Ok(())
        })
        .unwrap();
}

/// Smallest (distance - radius) over all link segments and spheres, by the independent FK.
fn clearance(case: &Case, angles: &[[f64; 3]], spheres: &[Sphere]) -> f64 {
    let p = reference_positions(&case.robot, angles);
    let mut worst = f64::INFINITY;
    for w in p.windows(2) {
        let ab = w[1] - w[0];
        for s in spheres {
            let t = ((s.centre - w[0]).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
            worst = worst.min((w[0] + ab * t - s.centre).norm() - s.radius);
        }
    }
    worst
}

/// Each method, capped below the iterations it needs for a far goal, says `MaxIter`; with
/// `max_iter = 0` every method returns at once.
#[test]
fn a_capped_far_solve_says_max_iter() {
    let links: Vec<Link> = (0..6)
        .map(|i| {
            let l = Link::straight(1.0).with_angle_limits([[-0.7, 0.9], [-0.5, 0.8], [-0.6, 0.6]]);
            if i % 2 == 1 {
                l.with_action(Action::Inverse)
            } else {
                l
            }
        })
        .collect();
    let free = Robot::straight(&[1.0; 6], Action::Direct).unwrap();
    let constrained = Robot::new(links)
        .unwrap()
        .with_two_dof(&[0, 1, 2], 0.0)
        .unwrap()
        .with_brakes(&[(4, [0.2, -0.1, 0.3])])
        .unwrap();
    for robot in [free, constrained] {
        let q: Vec<[f64; 3]> = robot
            .links()
            .iter()
            .map(|l| match l.angle_limits() {
                Some(lims) => std::array::from_fn(|k| 0.6f64.clamp(lims[k][0], lims[k][1])),
                None => [0.6; 3],
            })
            .collect();
        let goal = robot.end_effector(&q).unwrap();
        let start = vec![[0.0; 3]; 6];
        let tol = 1e-9 * robot.total_length();
        for method in METHODS {
            let opts = |cap| SolveOptions {
                method,
                max_iter: cap,
                ..SolveOptions::default()
            };
            let full = robot.solve(&goal, &start, &opts(None)).unwrap();
            assert!(full.error <= tol, "{method:?}: {full:?}");
            for cap in 0..full.iterations.min(6) {
                let sol = robot.solve(&goal, &start, &opts(Some(cap))).unwrap();
                assert!(sol.iterations <= cap, "{method:?} cap {cap}: {sol:?}");
                let miss = (reference_positions(&robot, &sol.angles)[6] - goal).norm();
                if miss > tol {
                    assert_eq!(sol.status, Status::MaxIter, "{method:?} cap {cap}: {sol:?}");
                }
            }
            let sol = robot.solve(&goal, &start, &opts(Some(0))).unwrap();
            assert_eq!(
                (sol.status, sol.iterations),
                (Status::MaxIter, 0),
                "{method:?}"
            );
        }
    }
}

/// Uneven ranges beside an obstacle that the open answers enter: every step inside the ranges
/// and clear of the sphere (no iterate enters it), never `outside_limits` or `blocked`; where
/// the goal lies beyond the obstacle the step says `max_iter`.
#[test]
fn uneven_ranges_beside_an_obstacle_stay_clear_and_inside() {
    let lims = [[-0.6, 0.3], [-0.2, 0.8], [-0.4, 0.4]];
    let robot = Robot::new(vec![Link::straight(1.0).with_angle_limits(lims); 6]).unwrap();
    let sphere = Sphere::new(Vec3::new(1.2, 0.0, 2.0), 0.5);
    let goals: Vec<Vec3> = (0..2000)
        .map(|j| {
            let a = 4.0 * std::f64::consts::PI * j as f64 / 1999.0;
            Vec3::new(2.5 * a.cos(), 2.5 * a.sin(), 3.5 + 0.2 * (2.0 * a).sin())
        })
        .collect();
    let start = [[0.0, 0.3, 0.0]; 6];
    let q0 = robot
        .solve(&goals[0], &start, &SolveOptions::default())
        .unwrap()
        .angles;
    let opts = SolveOptions {
        obstacles: vec![sphere],
        ..SolveOptions::default()
    };
    let traj = trunk_kinematics::run::Runner::new(&robot, &opts)
        .trajectory(&goals, None, &q0)
        .unwrap();
    let mut converged = 0;
    for (k, status) in traj.status.iter().enumerate() {
        assert!(
            matches!(status, Status::Converged | Status::MaxIter),
            "step {k}: {status:?}"
        );
        converged += usize::from(*status == Status::Converged);
        let q = &traj.angles[k * 6..(k + 1) * 6];
        for (t, [lo, hi]) in q.iter().flatten().zip(lims.iter().cycle()) {
            assert!(
                *t >= lo - 1e-9 && *t <= hi + 1e-9,
                "step {k}: angle {t} outside"
            );
        }
        let p = reference_positions(&robot, q);
        for w in p.windows(2) {
            assert!(
                !sphere.intersects_segment(&w[0], &w[1]),
                "step {k} enters the sphere"
            );
        }
    }
    assert!(converged >= 1400, "{converged} of 2000 steps converged");
}

/// Constrained robots (uneven ranges, 2-DOF actuators, a braked joint) follow an in-limit
/// configuration path whose body passes through a sphere: the answer slides along the sphere
/// (the nearest link keeps its clearance, the others go round by the robot's redundancy), so
/// every step converges clear of it, inside the ranges, and the angles change continuously
/// with the goal.
#[test]
fn constrained_robots_go_round_an_obstacle_in_the_way() {
    let uneven = [[-0.6, 0.3], [-0.2, 0.8], [-0.4, 0.4]];
    let two_dof = [[-0.8, 0.8], [-0.8, 0.8], [0.0, 0.0]];
    let free = [[-0.9, 0.9]; 3];
    let robots: [(&str, Vec<[[f64; 2]; 3]>); 3] = [
        ("uneven ranges", vec![uneven; 6]),
        ("2-DOF actuators", vec![two_dof; 6]),
        ("a braked joint", {
            let mut l = vec![free; 6];
            l[2] = [[0.2, 0.2], [0.1, 0.1], [-0.1, -0.1]];
            l
        }),
    ];
    for (name, lims) in robots {
        let links = lims
            .iter()
            .map(|l| Link::straight(1.0).with_angle_limits(*l))
            .collect();
        let robot = Robot::new(links).unwrap();
        let lo: Vec<[f64; 3]> = lims.iter().map(|l| [l[0][0], l[1][0], l[2][0]]).collect();
        let hi: Vec<[f64; 3]> = lims.iter().map(|l| [l[0][1], l[1][1], l[2][1]]).collect();
        let phases: Vec<[f64; 6]> = (0..6)
            .map(|i| std::array::from_fn(|k| 0.7 * (i * 6 + k) as f64))
            .collect();
        let steps = 1500;
        let path = config_path(&lo, &hi, &phases, steps);
        // A sphere beside link 4's end at the middle of the path, which the path's body enters.
        let mid = reference_positions(&robot, &path[steps / 2]);
        let sphere = Sphere::new(mid[4] + Vec3::new(0.3, 0.0, 0.0), 0.3);
        let body_enters = path.iter().any(|q| {
            let p = reference_positions(&robot, q);
            p.windows(2)
                .any(|w| sphere.intersects_segment(&w[0], &w[1]))
        });
        assert!(
            body_enters,
            "{name}: the path's body should enter the sphere"
        );
        let mut changes = Vec::new();
        for every in [2, 1] {
            let qs: Vec<&Vec<[f64; 3]>> = path.iter().step_by(every).collect();
            let goals: Vec<Vec3> = qs
                .iter()
                .map(|q| *reference_positions(&robot, q).last().unwrap())
                .collect();
            let opts = SolveOptions {
                obstacles: vec![sphere],
                ..SolveOptions::default()
            };
            let traj = trunk_kinematics::run::Runner::new(&robot, &opts)
                .trajectory(&goals, None, qs[0])
                .unwrap();
            for (k, status) in traj.status.iter().enumerate() {
                assert_eq!(
                    *status,
                    Status::Converged,
                    "{name}, every {every}: step {k}"
                );
                let q = &traj.angles[k * 6..(k + 1) * 6];
                for (i, t) in q.iter().enumerate() {
                    for j in 0..3 {
                        assert!(
                            t[j] >= lo[i][j] - 1e-9 && t[j] <= hi[i][j] + 1e-9,
                            "{name}: step {k} outside"
                        );
                    }
                }
                let p = reference_positions(&robot, q);
                assert!(
                    p.windows(2)
                        .all(|w| !sphere.intersects_segment(&w[0], &w[1])),
                    "{name}, every {every}: step {k} enters the sphere"
                );
            }
            let step = goals
                .windows(2)
                .map(|w| (w[1] - w[0]).norm())
                .fold(0.0, f64::max)
                / robot.total_length();
            let ok = vec![true; goals.len()];
            let change = largest_change(&traj, 6, &ok);
            assert!(
                change <= 25.0 * step,
                "{name}, every {every}: a change of {change} rad, {:.0}x the goal step",
                change / step
            );
            changes.push(change);
        }
        assert!(
            changes[1] <= 0.75 * changes[0] + 1e-12,
            "{name}: {changes:?} on the finer path"
        );
    }
}
