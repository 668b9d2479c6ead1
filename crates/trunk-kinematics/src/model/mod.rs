//! The model of a trunk: [`rotation`] (elementary rotations, activation orders, Euler
//! decomposition), [`link`] (a link, its actuator's action and its limits) and [`robot`] (the
//! validated chain).

pub mod link;
pub mod robot;
pub mod rotation;

pub use link::{Action, Link, Vec3};
pub use robot::Robot;
pub use rotation::{ActivationOrder, Axis, Mat3};
