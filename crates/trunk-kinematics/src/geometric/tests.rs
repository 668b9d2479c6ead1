use super::block::AllOldRotations;
use super::pair::{Candidate, Candidates};
use super::pair::{Turn, solve_pair, turn, turn4};
use super::*;
use crate::math::tests::uniform;
use crate::model::rotation::{Mat3, rot_x, rot_y, rpy};
use crate::model::{Action, Link, Vec3};
use crate::simd::Isa;

fn random_robot(state: &mut u64, n: usize) -> Robot {
    let mut u = |lo: f64, hi: f64| uniform(state, lo, hi);
    let links = (0..n)
        .map(|_| {
            let link = if u(0.0, 1.0) < 0.5 {
                Link::straight(u(0.5, 2.0))
            } else {
                Link::curved(Vec3::new(u(-0.5, 0.5), u(-0.5, 0.5), u(0.5, 2.0)))
            };
            let action = if u(0.0, 1.0) < 0.5 {
                Action::Inverse
            } else {
                Action::Direct
            };
            link.with_action(action)
        })
        .collect();
    Robot::new(links).unwrap()
}

/// `turn4` is four `turn`s bit for bit: random vectors, and lanes that send it to the
/// scalar path (zero, tiny and huge vectors) beside ordinary ones.
#[test]
fn turn4_is_four_turns() {
    let mut state = 5;
    let scales = [1.0, 0.0, 1e-160, 1e160, 1e-300, 1.0, 1.0, 1.0];
    for trial in 0..4000 {
        let mut pair = |k: usize| {
            let scale = scales[(trial + k) % scales.len()];
            let x = uniform(&mut state, -2.0, 2.0) * scale;
            (x, uniform(&mut state, -2.0, 2.0) * scale)
        };
        let u: [(f64, f64); 4] = std::array::from_fn(&mut pair);
        let v: [(f64, f64); 4] = std::array::from_fn(|k| pair(k + 1));
        let sq = |p: &(f64, f64)| p.0 * p.0 + p.1 * p.1;
        let (uu, vv) = (u.map(|p| sq(&p)), v.map(|p| sq(&p)));
        for (got, (u, v)) in turn4(u, v, uu, vv).iter().zip(u.iter().zip(&v)) {
            let want = turn(*u, *v);
            let bits = |t: &Turn| [t.s, t.c, t.sin, t.cos].map(f64::to_bits);
            assert_eq!(bits(got), bits(&want), "{u:?} {v:?}");
        }
    }
}

/// The turns of `solve_pair`, normalised by lengths computed with `h2` in place of `h^2`
/// (not from `s` and `c`), have unit sine and cosine, and the candidates map `a` onto `b`:
/// random pairs of equal length at scales from 1e-100 to 1e100, near-tangent ones (`b_y`
/// within rounding of the largest it can be) among them.
#[test]
fn solve_pair_turns_are_unit_and_map_a_onto_b() {
    let mut state = 11;
    for trial in 0..20000 {
        let scale = 10f64.powi((trial % 21) * 10 - 100);
        let mut v = || {
            Vec3::new(
                uniform(&mut state, -1.0, 1.0),
                uniform(&mut state, -1.0, 1.0),
                uniform(&mut state, -1.0, 1.0),
            )
        };
        let a = v() * scale;
        let mut b = v().normalize() * a.norm();
        if trial % 3 == 0 {
            // (Near) tangent: |b_y| at its bound sqrt(a_y^2 + a_z^2), up to rounding.
            let bound = a.y.hypot(a.z) * (1.0 - f64::EPSILON * (trial % 5) as f64);
            let rest = (a.norm_squared() - bound * bound).max(0.0).sqrt();
            let t = uniform(&mut state, 0.0, std::f64::consts::TAU);
            b = Vec3::new(rest * t.cos(), bound.copysign(b.y), rest * t.sin());
        }
        let mut out = Candidates::EMPTY;
        solve_pair(&a, &b, Sequence::XY, &mut out);
        solve_pair(&a, &b, Sequence::YX, &mut out);
        assert!(out.count > 0, "{a:?} {b:?}");
        for c in out.iter() {
            for t in [c.fx, c.fy] {
                let unit = t.sin * t.sin + t.cos * t.cos;
                assert!((unit - 1.0).abs() < 1e-15, "{unit} {a:?} {b:?}");
            }
            let err = (c.matrix() * a - b).norm() / a.norm();
            assert!(err < 1e-12, "{err} {a:?} {b:?} {:?}", c.sequence);
        }
    }
}

/// A turn of short vectors (components down to subnormal numbers, where `s` and `c`
/// used to lose digits and `1 / h` to overflow into an infinite sine) is their angle, to
/// rounding, whatever the length of either.
#[test]
fn turns_of_short_vectors_are_their_angles() {
    let mut state = 3;
    let scales = [1.0, 1e-120, 1e-158, 1e-200, 1e-300, 1e-320];
    for trial in 0..6000 {
        let (a, b) = (
            uniform(&mut state, -3.0, 3.0),
            uniform(&mut state, -3.0, 3.0),
        );
        let (su, sv) = (scales[trial % 6], scales[(trial / 6) % 6]);
        let u = (a.cos() * su, a.sin() * su);
        let v = (b.cos() * sv, b.sin() * sv);
        let t = turn(u, v);
        // The exact angle of the rounded vectors: both directions read at full scale.
        let up = (u.0 / su, u.1 / su);
        let vp = (v.0 / sv, v.1 / sv);
        let want = (vp.1.atan2(vp.0) - up.1.atan2(up.0) + std::f64::consts::PI)
            .rem_euclid(std::f64::consts::TAU)
            - std::f64::consts::PI;
        let diff = (t.angle() - want + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
            - std::f64::consts::PI;
        // Subnormal inputs carry fewer digits themselves (1e-320 has about ten bits).
        let tol = if su.min(sv) < 1e-300 { 1e-2 } else { 1e-13 };
        assert!(diff.abs() <= tol, "{u:?} {v:?}: {} vs {want}", t.angle());
        assert!(
            (t.sin.hypot(t.cos) - 1.0).abs() < 1e-15,
            "{u:?} {v:?} {t:?}"
        );
    }
}

/// A curved link whose line has a component near 1e-158 (from a hypothesis test: its
/// correction's sine came out infinite, and the angles NaN): the step reaches its targets,
/// and the solve of the robot where it was found converges.
#[test]
fn a_line_with_a_tiny_component_is_solved() {
    let mut state = 9;
    let mut links = vec![Link::straight(1.0); 5];
    links[3] = Link::curved(Vec3::new(1.0, 2.29978547e-158, 0.0));
    let robot = Robot::new(links).unwrap();
    for _ in 0..200 {
        let angles: Vec<[f64; 3]> = (0..5)
            .map(|_| std::array::from_fn(|_| uniform(&mut state, -3.0, 3.0)))
            .collect();
        let goal: Vec<[f64; 3]> = (0..5)
            .map(|_| std::array::from_fn(|_| uniform(&mut state, -3.0, 3.0)))
            .collect();
        let target = robot.fk(&goal).unwrap().projection_rows();
        for policy in [Policy::Smallest, Policy::Nearest, Policy::Limits] {
            let step = robot.correct(&angles, &target, policy).unwrap();
            let reached = robot.fk(&step.angles).unwrap().projection_rows();
            for (got, want) in reached.iter().zip(&target) {
                let d = (Vec3::from(*got) - Vec3::from(*want)).norm();
                assert!(d < 1e-12, "{policy:?}: {got:?} vs {want:?}");
            }
        }
    }
    let options = crate::SolveOptions::default();
    let s = robot
        .solve(&Vec3::zeros(), &[[0.0; 3]; 5], &options)
        .unwrap();
    assert_eq!(s.status, crate::Status::Converged, "{s:?}");
    assert!(s.angles.iter().flatten().all(|x| x.is_finite()), "{s:?}");
}

/// `Nearest` by `chain_nearest`'s passes is the exhaustive `Nearest` (each link's
/// candidates decomposed and compared, base first), bit for bit: small steps (where the
/// bound decides), large ones (where `nearest` decides, and takes another candidate than
/// the smallest rotation), angles beyond a turn, and new rotations at gimbal lock. That the
/// draws reach each of these cases is checked on the answers themselves: links whose nearest
/// candidate is not the smallest rotation (the answer differs from `Policy::Smallest`'s), links
/// answered at gimbal lock, and answers of several links equal to `Smallest`'s (where the
/// bound, or a lone preferred candidate, decided every link).
#[test]
fn chain_nearest_changes_nothing() {
    let mut state = 77;
    let (mut kept, mut locked, mut other) = (0, 0, 0);
    for trial in 0..600 {
        let n = 1 + trial % 20;
        let robot = random_robot(&mut state, n);
        let spread = [1e-6, 1e-3, 0.05, 0.5, 3.0][trial % 5];
        let turns = if trial % 7 == 0 {
            2.0 * std::f64::consts::TAU
        } else {
            0.0
        };
        let start: Vec<[f64; 3]> = (0..n)
            .map(|_| std::array::from_fn(|_| uniform(&mut state, -3.0, 3.0) + turns))
            .collect();
        let mut goal: Vec<[f64; 3]> = start
            .iter()
            .map(|t| std::array::from_fn(|k| t[k] + uniform(&mut state, -spread, spread)))
            .collect();
        if trial % 3 != 2 {
            // Some links to gimbal lock (`ty = +-pi/2`, the rotation's `m21, m22` tiny).
            for (k, t) in goal.iter_mut().enumerate() {
                if k % 2 == trial % 2 {
                    t[1] = std::f64::consts::FRAC_PI_2.copysign(t[1]);
                }
            }
        }
        let target = robot.fk(&goal).unwrap().projection_rows();
        let run = |policy: Policy, bound: bool| {
            let mut step = Step::with_links(n);
            simd::dispatch(Chain {
                robot: &robot,
                angles: &start,
                projections: &target,
                policy,
                bound,
                step: &mut step,
                scratch: &mut ChainScratch::new(),
                sines: None,
            })
            .unwrap();
            step
        };
        let (fast, exact) = (run(Policy::Nearest, true), run(Policy::Nearest, false));
        assert_eq!(fast, exact, "trial {trial}");
        let smallest = run(Policy::Smallest, false);
        // The first link where the two policies part is one where the nearest candidate is
        // not the smallest rotation (the links before it had the same parents).
        match (0..n).find(|&i| exact.corrections[i] != smallest.corrections[i]) {
            Some(_) => other += 1,
            None if n > 1 => kept += 1,
            None => {}
        }
        locked += exact
            .angles
            .iter()
            .filter(|t| t[1].cos().abs() < 1e-9)
            .count();
    }
    assert!(
        kept > 100 && locked > 20 && other > 100,
        "kept the smallest {kept}, at gimbal lock {locked}, another candidate {other}"
    );
}

/// The activation matrices `correct_all` starts from give the robot's local rotations (every order,
/// both actions, block boundaries).
#[test]
fn old_activations_give_the_local_rotations() {
    let mut state = 5;
    for order in ["xyz", "zyx", "yxz"] {
        for n in [1, 7, 8, 9, 17] {
            let links = (0..n)
                .map(|i| {
                    Link::straight(1.0).with_action(if i % 3 == 0 {
                        Action::Inverse
                    } else {
                        Action::Direct
                    })
                })
                .collect();
            let robot = Robot::with_order(links, order.parse().unwrap()).unwrap();
            let angles: Vec<[f64; 3]> = (0..n)
                .map(|_| std::array::from_fn(|_| uniform(&mut state, -4.0, 4.0)))
                .collect();
            let mut out = vec![Mat3::zeros(); n];
            simd::dispatch(AllOldRotations {
                robot: &robot,
                angles: &angles,
                out: &mut out,
            });
            for (i, t) in angles.iter().enumerate() {
                let local = robot.links()[i].action().orient(&out[i]);
                assert!(
                    (local - robot.local_rotation(i, t)).norm() < 1e-15,
                    "{order} {n}"
                );
            }
        }
    }
}

#[test]
fn candidate_matrix_and_trace_are_the_products() {
    /// [`Candidate::activation`] in the clone `dispatch` picks.
    struct Activation<'a>(&'a Candidate, &'a Mat3);
    impl simd::Kernel for Activation<'_> {
        type Output = Mat3;
        fn run<S: Isa>(self, simd: S) -> Mat3 {
            self.0.activation(simd, self.1)
        }
    }
    for (a, b) in [
        (0.3, -1.2),
        (2.9, 0.4),
        (-3.1, 3.0),
        (0.0, 0.0),
        (1.5, -1.5),
    ] {
        let t = |x: f64| turn((1.0, 0.0), (x.cos(), x.sin()));
        for (sequence, product) in [
            (Sequence::XY, rot_y(b) * rot_x(a)),
            (Sequence::YX, rot_x(a) * rot_y(b)),
        ] {
            let c = Candidate {
                fx: t(a),
                fy: t(b),
                sequence,
            };
            assert!(
                (c.matrix() - product).norm() < 1e-15,
                "{a} {b} {sequence:?}"
            );
            assert!((c.trace() - product.trace()).abs() < 1e-15);
            // `C A` by turns of the rows of `A`, in both clones' arithmetic.
            let old = rpy(0.7 * a - 0.2, 1.1 * b + 0.3, a - b);
            let clone = simd::dispatch(Activation(&c, &old));
            for got in [c.activation(simd::Baseline, &old), clone] {
                assert!((got - product * old).norm() < 1e-15, "{a} {b} {sequence:?}");
            }
        }
    }
}
