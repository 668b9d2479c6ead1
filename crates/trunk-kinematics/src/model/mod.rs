//! The model of a trunk: [`rotation`] (elementary rotations, activation orders, Euler
//! decomposition), [`link`] (a link, its actuator's action and its limits), [`robot`] (the
//! validated chain) and [`feed`] (the linear stage a robot may be fed through a port by).

pub mod feed;
pub mod link;
pub mod robot;
pub mod rotation;

pub use feed::Feed;
pub use link::{Action, Link, Vec3};
pub use robot::Robot;
pub use rotation::{ActivationOrder, Axis, Mat3};
