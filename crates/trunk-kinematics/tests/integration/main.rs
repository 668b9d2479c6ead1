//! The crate's integration tests, one binary (one build and one link of the crate's test code,
//! not one per file): one module per concept, with the independent reference computations of
//! `common`. Allocation counting has a binary of its own (`tests/allocations.rs`: its global
//! allocator counts every allocation of its process).

mod body;
mod common;
mod constrained;
mod fk;
mod format;
mod geometric;
mod hostile;
mod locks;
mod mjcf;
mod solve;
mod trajectory;
mod urdf;
