//! Files: robot descriptions in TOML and JSON ([`format`](mod@format), feature `serde`, on by
//! default), export to URDF ([`urdf`]) and to MuJoCo's MJCF ([`mjcf`]), and how both turn an
//! actuator into simulator joints ([`joints`]).

#[cfg(feature = "serde")]
pub mod format;
pub mod joints;
pub mod mjcf;
pub mod urdf;
