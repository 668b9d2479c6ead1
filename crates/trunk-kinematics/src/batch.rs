//! Many configurations at once: flat row-major buffers in, flat buffers out, no allocation
//! per configuration, and (feature `rayon`) the same in parallel with bit-identical results.
//!
//! A batch of `B` configurations of an `n`-link robot is `B * n` rows of `[tx, ty, tz]`; link
//! ends come out as `B * (n + 1)` points.

use crate::error::{Error, Result};
use crate::robot::{Robot, Vec3};

/// Configurations handed to one rayon task: large enough to amortise scheduling, small enough
/// to balance two to dozens of cores. Results do not depend on it.
#[cfg(feature = "rayon")]
const CHUNK: usize = 1024;

/// The number of threads the parallel batch and trajectory functions use: rayon's current
/// pool (`RAYON_NUM_THREADS`, else one per core), 1 without the `rayon` feature.
pub fn threads() -> usize {
    #[cfg(feature = "rayon")]
    {
        rayon::current_num_threads()
    }
    #[cfg(not(feature = "rayon"))]
    {
        1
    }
}

impl Robot {
    /// The lengths of a batch (finiteness is checked chunk by chunk, next to the work).
    fn check_batch_shape(&self, angles: &[[f64; 3]], out: &[Vec3]) -> Result<usize> {
        let n = self.len();
        if !angles.len().is_multiple_of(n) {
            return Err(Error::InvalidArgument {
                name: "angles",
                what: format!(
                    "{} rows is not a whole number of {n}-link configurations",
                    angles.len()
                ),
            });
        }
        let b = angles.len() / n;
        if out.len() != b * (n + 1) {
            return Err(Error::WrongLength {
                name: "out",
                expected: b * (n + 1),
                got: out.len(),
            });
        }
        Ok(b)
    }

    /// Link ends of every configuration: `angles` is `B * n` rows, `out` receives `B * (n + 1)`
    /// points (configuration k at `out[k * (n + 1)..]`).
    ///
    /// ```
    /// use trunk_kinematics::{Action, Robot, Vec3};
    /// let robot = Robot::straight(&[1.0, 2.0], Action::Direct).unwrap();
    /// let angles = vec![[0.0; 3]; 2 * 5];
    /// let mut out = vec![Vec3::zeros(); 3 * 5];
    /// robot.fk_batch(&angles, &mut out).unwrap();
    /// assert_eq!(out[3 * 4 + 2], Vec3::new(0.0, 0.0, 3.0));
    /// ```
    pub fn fk_batch(&self, angles: &[[f64; 3]], out: &mut [Vec3]) -> Result<()> {
        self.check_batch_shape(angles, out)?;
        self.fk_batch_chunk(0, angles, out)
    }

    /// Check the rows of one chunk (starting at row `first` of the batch, for the error's row
    /// number) and compute it: the rows are checked while they are in cache anyway.
    fn fk_batch_chunk(&self, first: usize, angles: &[[f64; 3]], out: &mut [Vec3]) -> Result<()> {
        crate::error::check_finite_rows("angles", angles).map_err(|e| e.at_rows_from(first))?;
        self.positions_batch_unchecked(angles, out);
        Ok(())
    }

    /// [`fk_batch`](Robot::fk_batch) on rayon's thread pool; the result is bit-identical to the
    /// sequential one whatever the number of threads.
    #[cfg(feature = "rayon")]
    pub fn par_fk_batch(&self, angles: &[[f64; 3]], out: &mut [Vec3]) -> Result<()> {
        use rayon::prelude::*;
        self.check_batch_shape(angles, out)?;
        let n = self.len();
        // Every chunk is checked and computed; the first error in batch order is reported
        // (so the error, like the result, does not depend on the number of threads).
        let errors: Vec<Error> = angles
            .par_chunks(n * CHUNK)
            .zip(out.par_chunks_mut((n + 1) * CHUNK))
            .enumerate()
            .filter_map(|(k, (a, o))| self.fk_batch_chunk(k * n * CHUNK, a, o).err())
            .collect();
        match errors.into_iter().next() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Action;

    #[test]
    fn batch_equals_loop_and_parallel_is_identical() {
        let robot = Robot::straight(&[1.0, 0.5, 2.0], Action::Inverse).unwrap();
        let b = 3000;
        let angles: Vec<[f64; 3]> = (0..b * 3)
            .map(|k| {
                let x = k as f64;
                [(x * 0.37).sin() * 3.0, (x * 0.11).cos(), x.sqrt().sin()]
            })
            .collect();
        let mut out = vec![Vec3::zeros(); b * 4];
        robot.fk_batch(&angles, &mut out).unwrap();
        for k in [0, 1, 1234, b - 1] {
            let pose = robot.fk(&angles[k * 3..k * 3 + 3]).unwrap();
            assert_eq!(&out[k * 4..k * 4 + 4], pose.positions.as_slice());
        }
        #[cfg(feature = "rayon")]
        for threads in [1, 2, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let mut par = vec![Vec3::zeros(); b * 4];
            pool.install(|| robot.par_fk_batch(&angles, &mut par))
                .unwrap();
            assert_eq!(par, out);
        }
    }

    #[test]
    fn bad_batches_are_errors() {
        let robot = Robot::straight(&[1.0, 2.0], Action::Direct).unwrap();
        let mut out = vec![Vec3::zeros(); 3];
        assert!(robot.fk_batch(&[[0.0; 3]; 3], &mut out).is_err());
        assert!(robot.fk_batch(&[[0.0; 3]; 4], &mut out).is_err());
        let mut out = vec![Vec3::zeros(); 3];
        let err = robot
            .fk_batch(&[[0.0; 3], [f64::NAN, 0.0, 0.0]], &mut out)
            .unwrap_err();
        assert!(err.to_string().contains("not finite"));
    }
}
