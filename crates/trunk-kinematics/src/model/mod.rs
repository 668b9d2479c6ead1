//! The model of a trunk: elementary rotations, activation orders and Euler decomposition
//! (`rotation.rs`), a link, its actuator's action and its limits (`link.rs`), the
//! validated chain (`robot.rs`) and the linear stage a robot may be fed through a port by
//! (`feed.rs`). Its types ([`Robot`], [`Link`], [`Action`],
//! [`ActivationOrder`](crate::ActivationOrder), [`Axis`](crate::Axis), [`Vec3`], [`Mat3`],
//! [`Feed`](crate::Feed)) are at the crate root; the functions on them are here.

pub(crate) mod feed;
pub(crate) mod link;
pub(crate) mod robot;
pub(crate) mod rotation;

pub(crate) use link::{Action, Link, Vec3};
pub use link::{BEND_SLACK, bend_angle};
pub(crate) use robot::Robot;
pub use robot::{activation_angles, free_angles, local_rotation, two_dof_axis};
pub(crate) use rotation::Mat3;
pub use rotation::{
    MAX_UNWRAPPED_ANGLE, rot, rot_x, rot_y, rot_z, rotation_angle, rpy, rpy_decompose,
    rpy_decompose_hint, unwrap_near, wrap,
};
