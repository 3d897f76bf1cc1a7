//! Position inverse kinematics by damped least squares, with joint limits.
//!
//! [`position_ik`] moves a point fixed on one link of a [`KinematicTree`] to a target position. Each
//! iteration takes the damped least-squares step `dq = J^T (J J^T + lambda^2 I)^-1 e` (Wampler; Nakamura
//! and Hanafusa), with `e` the error from the point to the target and `J` its 3 x nq Jacobian, scales it
//! down to at most [`IkSettings::max_step`] (max-norm, rad or m) and clamps the result to the joint
//! limits. A joint at a bound whose step would push it further out is frozen (its Jacobian column zeroed)
//! and the step recomputed, so the other joints take up the motion instead of the clamp eating it.
//!
//! The solver is deterministic: the answer depends on the seed only. It stops when the point is within
//! [`IkSettings::tolerance`] of the target, or fails with [`DynamicsError::IkNotConverged`] when the
//! iterations run out or a step no longer reduces the error (a joint limit or a singularity holds it).

use nalgebra::{DMatrix, Matrix3, Point3, Vector3};

use crate::error::positive;
use crate::{DynamicsError, KinematicTree, KinematicsData};

/// Settings of [`position_ik`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkSettings {
    /// The damping `lambda` of the least-squares step (m); larger is slower but steadier near
    /// singularities.
    pub damping: f64,
    /// Success: the point within this distance of the target (m).
    pub tolerance: f64,
    /// The largest change of any joint per iteration (rad, or m for prismatic joints).
    pub max_step: f64,
    /// Iterations before giving up.
    pub max_iterations: usize,
    /// Consecutive iterations without progress (error down by less than 1e-12 m) before giving up.
    pub stall_iterations: usize,
}

impl Default for IkSettings {
    /// Damping 0.05 m, tolerance 0.1 mm, steps of at most 0.2 rad, 1000 iterations, 20 without progress.
    fn default() -> Self {
        Self {
            damping: 0.05,
            tolerance: 1e-4,
            max_step: 0.2,
            max_iterations: 1000,
            stall_iterations: 20,
        }
    }
}

/// A configuration found by [`position_ik`].
#[derive(Debug, Clone, PartialEq)]
pub struct IkSolution {
    /// The configuration, within the joint limits.
    pub q: Vec<f64>,
    /// The distance from the point to the target at `q` (m), at most the tolerance.
    pub residual: f64,
    /// The iterations taken.
    pub iterations: usize,
}

/// Moves the point `point_in_link` (link frame) of link `link` to the world position `target`, starting
/// from `seed` (clamped to the joint limits first). See the module documentation for the method.
///
/// # Errors
/// - [`DynamicsError::Dimension`] if `seed` does not hold [`KinematicTree::nq`] entries, `link` is not a
///   link of the tree, or `data` is another tree's.
/// - [`DynamicsError::InvalidParameter`] for non-finite seeds, points or targets, or settings out of range
///   (non-positive damping, tolerance or step).
/// - [`DynamicsError::IkNotConverged`] when the point does not come within the tolerance.
pub fn position_ik(
    tree: &KinematicTree,
    link: usize,
    point_in_link: &Point3<f64>,
    target: &Point3<f64>,
    seed: &[f64],
    settings: &IkSettings,
    data: &mut KinematicsData,
) -> Result<IkSolution, DynamicsError> {
    positive("damping", settings.damping)?;
    positive("tolerance", settings.tolerance)?;
    positive("max_step", settings.max_step)?;
    if seed.len() != tree.nq() {
        return Err(DynamicsError::Dimension {
            what: "IK seed length",
            expected: tree.nq(),
            found: seed.len(),
        });
    }
    finite("seed", seed.iter().copied())?;
    finite("point_in_link", point_in_link.iter().copied())?;
    finite("target", target.iter().copied())?;
    let (lower, upper) = (tree.lower_limits(), tree.upper_limits());
    let n = tree.nq();
    let mut q: Vec<f64> = (0..n).map(|i| seed[i].clamp(lower[i], upper[i])).collect();
    let mut jac = DMatrix::zeros(3, n);
    let mut frozen = vec![false; n];
    let mut dq = vec![0.0; n];
    let mut best = f64::INFINITY;
    let mut stalled = 0;
    let lambda2 = settings.damping * settings.damping;
    for iteration in 0..=settings.max_iterations {
        tree.point_jacobian(&q, link, point_in_link, data, &mut jac)?;
        let p = data.poses()[link] * point_in_link;
        let e: Vector3<f64> = target - p;
        let residual = e.norm();
        if residual <= settings.tolerance {
            return Ok(IkSolution {
                q,
                residual,
                iterations: iteration,
            });
        }
        if residual < best - 1e-12 {
            best = residual;
            stalled = 0;
        } else {
            stalled += 1;
        }
        if iteration == settings.max_iterations || stalled > settings.stall_iterations {
            return Err(DynamicsError::IkNotConverged {
                residual,
                iterations: iteration,
            });
        }
        // Active set: freeze joints at a bound that the step pushes outwards, and recompute.
        frozen.fill(false);
        for _ in 0..=n {
            dls_step(&jac, &frozen, &e, lambda2, &mut dq);
            let mut changed = false;
            for i in 0..n {
                let pushes_out =
                    (q[i] <= lower[i] && dq[i] < 0.0) || (q[i] >= upper[i] && dq[i] > 0.0);
                if pushes_out && !frozen[i] {
                    frozen[i] = true;
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
        let largest = dq.iter().fold(0.0_f64, |m, d| m.max(d.abs()));
        let scale = if largest > settings.max_step {
            settings.max_step / largest
        } else {
            1.0
        };
        for i in 0..n {
            q[i] = (q[i] + scale * dq[i]).clamp(lower[i], upper[i]);
        }
    }
    // The loop returns at `iteration == max_iterations` at the latest.
    Err(DynamicsError::IkNotConverged {
        residual: best,
        iterations: settings.max_iterations,
    })
}

/// `dq = J^T (J J^T + lambda2 I)^-1 e` with the frozen joints' columns of `J` taken as zero (their `dq`
/// entries are zero).
fn dls_step(jac: &DMatrix<f64>, frozen: &[bool], e: &Vector3<f64>, lambda2: f64, dq: &mut [f64]) {
    let mut jjt = Matrix3::identity() * lambda2;
    for (k, col) in jac.column_iter().enumerate() {
        if !frozen[k] {
            let c = Vector3::new(col[0], col[1], col[2]);
            jjt += c * c.transpose();
        }
    }
    // Symmetric positive definite (lambda2 > 0): Cholesky cannot fail; fall back to a zero step if it does.
    let y = jjt.cholesky().map_or_else(Vector3::zeros, |c| c.solve(e));
    for (k, col) in jac.column_iter().enumerate() {
        dq[k] = if frozen[k] {
            0.0
        } else {
            col[0] * y[0] + col[1] * y[1] + col[2] * y[2]
        };
    }
}

fn finite(name: &'static str, mut values: impl Iterator<Item = f64>) -> Result<(), DynamicsError> {
    match values.find(|v| !v.is_finite()) {
        Some(value) => Err(DynamicsError::InvalidParameter {
            name,
            value,
            why: "must be finite",
        }),
        None => Ok(()),
    }
}
