//! Files: robot descriptions in TOML and JSON ([`format`](mod@format), feature `serde`, on by
//! default) and export to URDF ([`urdf`]).

#[cfg(feature = "serde")]
pub mod format;
pub mod urdf;
