//! Shared helpers of the integration tests: independent reference computations and strategies.
#![allow(dead_code)]

use nalgebra::{Isometry3, Matrix4, Translation3, UnitQuaternion, Vector3};
use proptest::prelude::*;
use trunk_kinematics::{Action, ActivationOrder, Link, Mat3, Robot};

/// Elementary rotation as a 4x4 homogeneous matrix, written out from the design page.
pub fn h_rot(axis: usize, a: f64) -> Matrix4<f64> {
    let (s, c) = a.sin_cos();
    match axis {
        0 => Matrix4::new(1., 0., 0., 0., 0., c, -s, 0., 0., s, c, 0., 0., 0., 0., 1.),
        1 => Matrix4::new(c, 0., s, 0., 0., 1., 0., 0., -s, 0., c, 0., 0., 0., 0., 1.),
        _ => Matrix4::new(c, -s, 0., 0., s, c, 0., 0., 0., 0., 1., 0., 0., 0., 0., 1.),
    }
}

/// The paper's transposition matrix `T(v)`: identity plus the translation `v`.
pub fn h_trans(v: &Vector3<f64>) -> Matrix4<f64> {
    let mut m = Matrix4::identity();
    m[(0, 3)] = v.x;
    m[(1, 3)] = v.y;
    m[(2, 3)] = v.z;
    m
}

/// Independent FK: a product of 4x4 matrices `M_i^{i-1} = R_i T(T^pr) E_i`, returning `p_0..p_n`.
pub fn reference_positions(robot: &Robot, angles: &[[f64; 3]]) -> Vec<Vector3<f64>> {
    let mut m = Matrix4::identity();
    let mut out = vec![Vector3::zeros()];
    for (link, t) in robot.links().iter().zip(angles) {
        let axes = robot.order().axes();
        let mut a = Matrix4::identity();
        for axis in axes {
            a = h_rot(axis.index(), t[axis.index()]) * a;
        }
        if link.action() == Action::Inverse {
            a = a.transpose();
        }
        let mut e = Matrix4::identity();
        if let Some(face) = link.end_face() {
            e.fixed_view_mut::<3, 3>(0, 0).copy_from(face);
        }
        m = m * a * h_trans(link.line()) * e;
        out.push(Vector3::new(m[(0, 3)], m[(1, 3)], m[(2, 3)]));
    }
    out
}

pub fn max_abs(v: impl IntoIterator<Item = f64>) -> f64 {
    v.into_iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// A random unit rotation from three angles.
pub fn rotation(t: [f64; 3]) -> Mat3 {
    ActivationOrder::XYZ.matrix(&t)
}

prop_compose! {
    /// A link: straight or curved (random chord, optional tilted end face), random action.
    pub fn arb_link()(
        length in 0.1f64..20.0,
        curved in any::<bool>(),
        dir in prop::array::uniform3(-1.0f64..1.0),
        tilted in any::<bool>(),
        face in prop::array::uniform3(-3.0f64..3.0),
        inverse in any::<bool>(),
    ) -> Link {
        let v = Vector3::from(dir);
        let link = if curved && v.norm() > 1e-3 {
            let link = Link::curved(v.normalize() * length);
            if tilted { link.with_end_face(rotation(face)) } else { link }
        } else {
            Link::straight(length)
        };
        link.with_action(if inverse { Action::Inverse } else { Action::Direct })
    }
}

pub fn arb_order() -> impl Strategy<Value = ActivationOrder> {
    prop::sample::select(vec!["xyz", "xzy", "yxz", "yzx", "zxy", "zyx"])
        .prop_map(|s| s.parse().unwrap())
}

pub fn arb_angles(n: usize) -> impl Strategy<Value = Vec<[f64; 3]>> {
    prop::collection::vec(prop::array::uniform3(-3.5f64..3.5), n)
}

/// A random robot of 1..=max_links links with two sets of random angles.
pub fn arb_problem(
    max_links: usize,
) -> impl Strategy<Value = (Robot, Vec<[f64; 3]>, Vec<[f64; 3]>)> {
    (
        prop::collection::vec(arb_link(), 1..=max_links),
        arb_order(),
    )
        .prop_flat_map(|(links, order)| {
            let n = links.len();
            let robot = Robot::with_order(links, order).unwrap();
            (Just(robot), arb_angles(n), arb_angles(n))
        })
}

/// The numbers of an XML attribute (`"1 2 3"`), each parsed or the test fails naming it.
pub fn numbers(s: &str) -> Vec<f64> {
    s.split_whitespace()
        .map(|v| v.parse::<f64>().unwrap_or_else(|e| panic!("{v:?}: {e}")))
        .collect()
}

/// An XML attribute of three numbers as a vector.
pub fn vector(s: &str) -> Vector3<f64> {
    let v = numbers(s);
    assert_eq!(v.len(), 3, "{s:?}");
    Vector3::new(v[0], v[1], v[2])
}

/// `<origin xyz rpy>` as an isometry; URDF's rpy is `Rz(yaw) Ry(pitch) Rx(roll)`, which is
/// nalgebra's `from_euler_angles(roll, pitch, yaw)`.
pub fn origin(node: Option<roxmltree::Node>) -> Isometry3<f64> {
    let Some(node) = node else {
        return Isometry3::identity();
    };
    let xyz = node.attribute("xyz").map(vector).unwrap_or_default();
    let rpy = node.attribute("rpy").map(vector).unwrap_or_default();
    Isometry3::from_parts(
        Translation3::from(xyz),
        UnitQuaternion::from_euler_angles(rpy.x, rpy.y, rpy.z),
    )
}
