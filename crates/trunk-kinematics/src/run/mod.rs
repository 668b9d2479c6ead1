//! Running many solves for one robot: warm-started trajectories and independent trajectories
//! or problems ([`Runner`]), forward kinematics of many configurations ([`fk_batch`]), in
//! parallel with the `rayon` feature on the threads of [`pool`]. Their results are the
//! crate's per-step table ([`Trajectory`], or the caller's [`TrajectoryOut`] buffers; the
//! columns in [`COLUMNS`](crate::COLUMNS)).
//!
//! A trajectory is solved step by step, each step starting from the previous step's answer
//! (the paper's framing: corrections from the previous configuration to the next). A step that
//! does not converge is reported in its status and the next step starts from the configuration
//! it returned, the nearest one found; the trajectory never aborts. Each step is
//! [`Robot::solve`](crate::Robot::solve) of its goal from the previous step's angles, bit for
//! bit, whatever the number of threads. Results are written into flat buffers so that a
//! million goals cost the output arrays and nothing more;
//! [`helix`](crate::data::helix) is the smooth goal path of the tests, benchmarks and
//! examples.
//!
//! # Continuity
//! The default method moves each actuator as little as its roll rule allows (see
//! [`roll`](crate::ik::step_two)): on smooth paths its angles change in proportion to the goal and
//! do not wind up (`benches/feasibility.py` measures it). The paper's method
//! ([`Method::Paper`](crate::Method::Paper)) carries each link's roll along in its correction
//! `C R`: the roll accumulates around closed paths, and near bends of 90 degrees (where both
//! axis sequences of the correction lose rank) the angles can change by much more than the
//! goal, while the link directions stay continuous.

pub(crate) mod batch;
pub(crate) mod output;
pub(crate) mod pages;
pub mod pool;
mod runner;
pub(crate) mod trajectory;

pub use batch::fk_batch;
pub(crate) use output::{Trajectory, TrajectoryBuffers, TrajectoryOut};
pub(crate) use pool::threads;
pub use runner::Runner;
