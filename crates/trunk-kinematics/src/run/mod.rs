//! Running many solves: warm-started trajectories ([`trajectory`]), batches of configurations,
//! goals and trajectories ([`batch`], in parallel with the `rayon` feature), the threads they
//! use ([`pool`]), their output buffers ([`output`]) and the mapping of fresh output memory
//! ahead of the solve (`pages`).

pub mod batch;
pub mod output;
pub(crate) mod pages;
pub mod pool;
mod runner;
pub mod trajectory;

pub use batch::fk_batch;
pub use output::{
    BatchPart, NO_SEQUENCE, STATUS_NAMES, Trajectory, TrajectoryBuffers, TrajectoryOut,
};
pub use pool::{pool_usable, threads};
pub use runner::Runner;
