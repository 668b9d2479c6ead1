//! Shared inputs of the fuzz targets: numbers that are often hostile (any bit pattern: NaN,
//! infinities, huge, subnormal, signed zero) and often moderate (so that validation passes and
//! the solvers themselves get exercised), robots built from them, and an independent forward
//! kinematics to check results against.

use arbitrary::{Arbitrary, Unstructured};
use nalgebra::{Matrix3, Vector3};
use trunk_kinematics::{Action, ActivationOrder, Axis, Link, Robot};

/// A number: raw bits, a special value, or a moderate value.
#[derive(Debug, Clone, Copy)]
pub struct Num(pub f64);

impl<'a> Arbitrary<'a> for Num {
    fn arbitrary(u: &mut Unstructured<'a>) -> arbitrary::Result<Self> {
        let v = match u.int_in_range(0u8..=9)? {
            0 => f64::from_bits(u64::arbitrary(u)?),
            1 => *u.choose(&[
                0.0,
                -0.0,
                f64::NAN,
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::MAX,
                f64::MIN,
                f64::MIN_POSITIVE,
                5e-324,
                1e-300,
                1e300,
                1e154,
                1e-154,
                std::f64::consts::FRAC_PI_2,
                -std::f64::consts::FRAC_PI_2,
                std::f64::consts::PI,
                -std::f64::consts::PI,
                1.0,
                -1.0,
            ])?,
            // Moderate: a small fraction or a small integer scaled by a power of ten.
            2 => f64::from(i16::arbitrary(u)?) / 256.0,
            3 => f64::from(i8::arbitrary(u)?) * 10f64.powi(i32::from(u.int_in_range(-12i8..=12)?)),
            _ => f64::from(i16::arbitrary(u)?) / 4096.0,
        };
        Ok(Num(v))
    }
}

/// Three numbers.
pub fn v3(v: &[Num; 3]) -> [f64; 3] {
    [v[0].0, v[1].0, v[2].0]
}

/// One link as the fuzzer describes it.
#[derive(Debug, Arbitrary)]
pub struct LinkIn {
    pub length: Num,
    /// A curved link along this chord instead of a straight one.
    pub line: Option<[Num; 3]>,
    pub inverse: bool,
    pub end_face_rpy: Option<[Num; 3]>,
    pub bend_limit: Option<Num>,
    pub angle_limits: Option<[[Num; 2]; 3]>,
}

/// A robot as the fuzzer describes it (at most 8 links are used).
#[derive(Debug, Arbitrary)]
pub struct RobotIn {
    pub links: Vec<LinkIn>,
    pub order: u8,
}

const ORDERS: [[Axis; 3]; 6] = [
    [Axis::X, Axis::Y, Axis::Z],
    [Axis::X, Axis::Z, Axis::Y],
    [Axis::Y, Axis::X, Axis::Z],
    [Axis::Y, Axis::Z, Axis::X],
    [Axis::Z, Axis::X, Axis::Y],
    [Axis::Z, Axis::Y, Axis::X],
];

impl RobotIn {
    /// The robot, or `None` when the core rejects it (which is fine, as long as it does not
    /// panic).
    pub fn build(&self) -> Option<Robot> {
        let links: Vec<Link> = self
            .links
            .iter()
            .take(8)
            .map(|l| {
                let mut link = match &l.line {
                    Some(line) => Link::curved(Vector3::from(v3(line))),
                    None => Link::straight(l.length.0),
                };
                if l.inverse {
                    link = link.with_action(Action::Inverse);
                }
                if let Some(f) = &l.end_face_rpy {
                    let [a, b, c] = v3(f);
                    link = link.with_end_face(trunk_kinematics::model::rpy(a, b, c));
                }
                if let Some(b) = l.bend_limit {
                    link = link.with_bend_limit(b.0);
                }
                if let Some(lims) = &l.angle_limits {
                    link = link.with_angle_limits(lims.map(|[a, b]| [a.0, b.0]));
                }
                link
            })
            .collect();
        let order = ActivationOrder::new(ORDERS[usize::from(self.order) % 6]).unwrap();
        Robot::with_order(links, order).ok()
    }
}

fn axis_rotation(axis: Axis, a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    match axis {
        Axis::X => Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c),
        Axis::Y => Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c),
        Axis::Z => Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0),
    }
}

/// Independent forward kinematics (elementary rotations multiplied out, not the core's closed
/// forms): the link ends `p_0 .. p_n`.
pub fn reference_positions(robot: &Robot, angles: &[[f64; 3]]) -> Vec<Vector3<f64>> {
    reference_fk(robot, angles).0
}

/// Independent forward kinematics: the link ends `p_0 .. p_n` and the global projections
/// `T_i^0` (computed directly, not as differences of the ends, which would lose the precision
/// of a short link after a long one).
pub fn reference_fk(robot: &Robot, angles: &[[f64; 3]]) -> (Vec<Vector3<f64>>, Vec<Vector3<f64>>) {
    let mut frame = Matrix3::identity();
    let mut p = Vector3::zeros();
    let mut out = vec![p];
    let mut projections = Vec::with_capacity(robot.len());
    for (link, t) in robot.links().iter().zip(angles) {
        let mut a = Matrix3::identity();
        for axis in robot.order().axes() {
            a = axis_rotation(axis, t[axis.index()]) * a;
        }
        if link.action() == Action::Inverse {
            a = a.transpose();
        }
        let turned = frame * a;
        let projection = turned * link.line();
        p += projection;
        out.push(p);
        projections.push(projection);
        frame = match link.end_face() {
            Some(e) => turned * e,
            None => turned,
        };
    }
    (out, projections)
}

/// Whether every number is finite.
pub fn all_finite(rows: &[[f64; 3]]) -> bool {
    rows.iter().flatten().all(|v| v.is_finite())
}
