//! The candidates of one link (every root of both sequences, see `pair.rs`) and the checks a
//! candidate must pass (length, bend cone, angle limits).

use super::pair::{Candidates, solve_pair};
use super::{LENGTH_TOLERANCE, Sequence};
use crate::error::{Error, Result};
use crate::fk::BLOCK;
use crate::model::rotation::{Mat3, unwrap_near};
use crate::model::{Action, Robot, Vec3};
use crate::simd::Isa;
use crate::simd::mat3::{times, tr_times};

/// [`LENGTH_TOLERANCE`] relative).
#[inline(always)]
/// Whether a desired projection of length `got` fits a link of `length` (eq. 11, within
pub(super) fn length_within(got: f64, length: f64) -> bool {
    (got - length).abs() <= LENGTH_TOLERANCE * length
}

/// `|v|`, written out (the same bits wherever a length is checked).
#[inline(always)]
pub(super) fn norm3(v: &[f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

impl Robot {
    /// Every candidate correction of link `i` (0-based) whose parent frame is `parent` and
    /// whose activation matrix is `old`; with
    /// `all = false` the S = 2 roots only when S = 1 has none (all that `Smallest` and `Nearest`
    /// ever look at, and half the work). Written into `out` (no copies of the candidates).
    /// `scale` is [`Robot::target_scale`] of `target`.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(super) fn link_candidates<S: Isa>(
        &self,
        simd: S,
        i: usize,
        parent: &Mat3,
        old: &Mat3,
        target: &Vec3,
        scale: f64,
        all: bool,
        out: &mut Candidates,
    ) {
        let link = &self.links()[i];
        let line = link.line();
        // T_D (eq. 29), rescaled to the exact length so that eq. 11 holds to rounding (the
        // target rescaled first: its product is not on the chain of links).
        let desired = tr_times(simd, parent, &(target * scale));
        let (a, b) = match link.action() {
            // C T_F = T_D with T_F = R T^pr = A T^pr (eq. 28); for a line along z (every
            // straight link) one column of `A` (`times` would add the products with zero).
            Action::Direct if link.along_z() => (
                Vec3::new(old[(0, 2)], old[(1, 2)], old[(2, 2)]) * line.z,
                desired,
            ),
            Action::Direct => (times(simd, old, line), desired),
            // R C^T T^pr || T_D  <=>  C (R^T T_D) = T^pr, and R^T = A.
            Action::Inverse => (times(simd, old, &desired), *line),
        };
        out.count = 0;
        solve_pair(&a, &b, Sequence::XY, out);
        out.s1 = out.count;
        if all || out.count == 0 {
            solve_pair(&a, &b, Sequence::YX, out);
        }
        debug_assert!(out.count > 0, "the paper proves one sequence always exists");
    }

    /// `r_i / |T_i|`, the factor that rescales the desired projection `target` of link `i`
    /// to the link's exact length; the error if their lengths differ by more than
    /// [`LENGTH_TOLERANCE`] (relative).
    #[inline(always)]
    pub(super) fn target_scale(&self, i: usize, target: &[f64; 3]) -> Result<f64> {
        let length = self.links()[i].length();
        let got = norm3(target);
        if length_within(got, length) {
            Ok(length / got)
        } else {
            Err(Error::ProjectionLength {
                link: i + 1,
                expected: length,
                got,
                tolerance: LENGTH_TOLERANCE,
            })
        }
    }

    /// [`Robot::target_scale`] of the links `first ..` of `targets` (at most [`BLOCK`]), lane
    /// by lane with the same operations (one dependent square root and division per link had
    /// been a twentieth of a six-link step).
    #[inline(always)]
    pub(super) fn target_scales(
        &self,
        first: usize,
        targets: &[[f64; 3]],
        out: &mut [f64; BLOCK],
    ) -> Result<()> {
        let links = &self.links()[first..first + targets.len()];
        let (mut got, mut length) = ([1.0; BLOCK], [1.0; BLOCK]);
        for (k, (t, link)) in targets.iter().zip(links).enumerate() {
            (got[k], length[k]) = (norm3(t), link.length());
        }
        let within = (0..BLOCK).fold(true, |ok, k| ok & length_within(got[k], length[k]));
        if !within {
            // The error of the first link that is off.
            for (k, t) in targets.iter().enumerate() {
                self.target_scale(first + k, t)?;
            }
        }
        *out = std::array::from_fn(|k| length[k] / got[k]);
        Ok(())
    }

    /// New activation angles of link `i` for local rotation `local`: the representative
    /// nearest to `previous`, or inside the limits when `limits` is asked for and there are
    /// limits (then `None` if no representative fits).
    pub(super) fn angles_for(
        &self,
        i: usize,
        local: &Mat3,
        previous: &[f64; 3],
        limits: bool,
    ) -> Option<[f64; 3]> {
        let order = self.order();
        let m = self.activation_matrix(i, local);
        let near = order.decompose_near(&m, previous);
        let Some(lims) = self.links()[i].angle_limits().filter(|_| limits) else {
            return Some(near);
        };
        let alternate = order.alternate(&near);
        [near, alternate]
            .into_iter()
            .filter_map(|t| fit_limits(&t, lims, previous))
            .min_by(|x, y| sq_dist(x, previous).total_cmp(&sq_dist(y, previous)))
    }

    /// [`Robot::bend_ok`] of link `i` among desired `projections` (the previous link's
    /// direction read only for a link with a bend limit).
    #[inline(always)]
    pub(super) fn bend_ok_at(&self, i: usize, projections: &[[f64; 3]]) -> bool {
        if !self.any_bend_limit() || self.links()[i].bend_limit().is_none() {
            return true;
        }
        let parent_dir = match i {
            0 => Vec3::z(),
            _ => Vec3::from(projections[i - 1]),
        };
        self.bend_ok(i, &parent_dir, &Vec3::from(projections[i]))
    }

    /// Whether link `i`'s direction `projection` lies in its bend cone about its parent's
    /// direction ([`Link::bend_fits`](crate::Link::bend_fits), the crate's one bend test).
    pub(super) fn bend_ok(&self, i: usize, parent_dir: &Vec3, projection: &Vec3) -> bool {
        self.links()[i].bend_fits(parent_dir, projection)
    }
}

pub(super) fn sq_dist(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    (0..3).map(|k| (a[k] - b[k]).powi(2)).sum()
}

/// The angles `t` (each shifted by whole turns) inside `limits`, nearest to `reference`, if any.
pub(super) fn fit_limits(
    t: &[f64; 3],
    limits: &[[f64; 2]; 3],
    reference: &[f64; 3],
) -> Option<[f64; 3]> {
    use std::f64::consts::TAU;
    let mut out = [0.0; 3];
    for k in 0..3 {
        let [lo, hi] = limits[k];
        let near = unwrap_near(t[k], reference[k]);
        // Candidates: the one nearest the reference, else the nearest turn into [lo, hi].
        // Only angles that stay exact representatives of the rotation count (no infinities
        // from infinite limits, nothing beyond MAX_UNWRAPPED_ANGLE).
        let fits = |v: f64| {
            v.abs() <= crate::model::rotation::MAX_UNWRAPPED_ANGLE
                && v >= lo - 1e-12
                && v <= hi + 1e-12
        };
        out[k] = if fits(near) {
            near
        } else {
            let up = near + TAU * ((lo - near) / TAU).ceil();
            let down = near - TAU * ((near - hi) / TAU).ceil();
            match (fits(up), fits(down)) {
                (true, true) => {
                    if (up - reference[k]).abs() <= (down - reference[k]).abs() {
                        up
                    } else {
                        down
                    }
                }
                (true, false) => up,
                (false, true) => down,
                (false, false) => return None,
            }
        };
    }
    Some(out)
}
