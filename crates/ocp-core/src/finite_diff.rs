//! Finite-difference checks of analytic derivatives, for any [`Dynamics`], [`Cost`] or [`TerminalCost`].
//!
//! Errors are reported as `max |analytic - fd| / (1 + max |analytic|)` per derivative block, with central
//! differences of step `h` (the metric of the project's oracle files).

use nalgebra::{DMatrix, DVector};

use crate::{Cost, CostDerivatives, Dynamics, OcpError, TerminalCost, TerminalDerivatives};

/// One derivative block's error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BlockError {
    /// Name of the block (`"fx"`, `"lxx"`, ...).
    pub name: &'static str,
    /// `max |analytic - fd| / (1 + max |analytic|)`.
    pub error: f64,
}

/// The errors of every block that was checked.
#[derive(Debug, Clone, PartialEq)]
pub struct FdReport {
    /// Per block.
    pub blocks: Vec<BlockError>,
}

impl FdReport {
    /// The largest error over all blocks.
    pub fn max_error(&self) -> f64 {
        self.blocks.iter().map(|b| b.error).fold(0.0, f64::max)
    }

    /// The block with the largest error.
    pub fn worst(&self) -> Option<BlockError> {
        self.blocks
            .iter()
            .copied()
            .max_by(|a, b| a.error.total_cmp(&b.error))
    }
}

fn rel_error(analytic: &DMatrix<f64>, fd: &DMatrix<f64>) -> f64 {
    let scale = 1.0 + analytic.amax();
    (analytic - fd).amax() / scale
}

fn check_h(h: f64) -> Result<(), OcpError> {
    if h > 0.0 && h.is_finite() {
        Ok(())
    } else {
        Err(OcpError::InvalidStep(h))
    }
}

fn check_dims(what: &str, v: &DVector<f64>, n: usize) -> Result<(), OcpError> {
    if v.len() == n {
        Ok(())
    } else {
        Err(OcpError::Dimension {
            what: what.into(),
            expected: n,
            got: v.len(),
        })
    }
}

/// Central differences of a vector function of one vector argument: column `j` is `df/dz_j`.
fn jacobian_fd(
    z: &DVector<f64>,
    rows: usize,
    h: f64,
    mut f: impl FnMut(&DVector<f64>, &mut DVector<f64>),
) -> DMatrix<f64> {
    let mut jac = DMatrix::zeros(rows, z.len());
    let mut zp = z.clone();
    let mut fp = DVector::zeros(rows);
    let mut fm = DVector::zeros(rows);
    for j in 0..z.len() {
        zp[j] = z[j] + h;
        f(&zp, &mut fp);
        zp[j] = z[j] - h;
        f(&zp, &mut fm);
        zp[j] = z[j];
        jac.set_column(j, &((&fp - &fm) / (2.0 * h)));
    }
    jac
}

/// Checks `fx` and `fu` of a dynamics model at `(x, u)`.
///
/// # Errors
/// [`OcpError::Dimension`] for mis-sized `x`/`u`, [`OcpError::InvalidStep`] for a bad `h`.
pub fn check_dynamics(
    dynamics: &dyn Dynamics,
    x: &DVector<f64>,
    u: &DVector<f64>,
    h: f64,
) -> Result<FdReport, OcpError> {
    check_h(h)?;
    let (nx, nu) = (dynamics.nx(), dynamics.nu());
    check_dims("x", x, nx)?;
    check_dims("u", u, nu)?;
    let mut fx = DMatrix::zeros(nx, nx);
    let mut fu = DMatrix::zeros(nx, nu);
    dynamics.jacobians(x, u, &mut fx, &mut fu);
    let fx_fd = jacobian_fd(x, nx, h, |xp, out| dynamics.step(xp, u, out));
    let fu_fd = jacobian_fd(u, nx, h, |up, out| dynamics.step(x, up, out));
    Ok(FdReport {
        blocks: vec![
            BlockError {
                name: "fx",
                error: rel_error(&fx, &fx_fd),
            },
            BlockError {
                name: "fu",
                error: rel_error(&fu, &fu_fd),
            },
        ],
    })
}

/// Checks the contracted Hessian of a dynamics model ([`Dynamics::contracted_hessian`], the Hessian of
/// `lambda . f`) at `(x, u)` against central differences of its Jacobians contracted with `lambda`
/// (blocks `hxx`, `hxu`, `huu`), and its symmetry (`sym`). `Ok(None)` when the model provides none.
///
/// # Errors
/// As [`check_dynamics`]; [`OcpError::Dimension`] for a `lambda` of the wrong size.
pub fn check_contracted_hessian(
    dynamics: &dyn Dynamics,
    x: &DVector<f64>,
    u: &DVector<f64>,
    lambda: &DVector<f64>,
    h: f64,
) -> Result<Option<FdReport>, OcpError> {
    check_h(h)?;
    let (nx, nu) = (dynamics.nx(), dynamics.nu());
    check_dims("x", x, nx)?;
    check_dims("u", u, nu)?;
    check_dims("lambda", lambda, nx)?;
    let n = nx + nu;
    let mut hess = vec![0.0; n * n];
    if !dynamics.contracted_hessian(x, u, lambda.as_slice(), &mut hess) {
        return Ok(None);
    }
    let hess = DMatrix::from_vec(n, n, hess);
    // The gradient of lambda . f at z = (x, u): [Fx^T lambda; Fu^T lambda].
    let z = DVector::from_iterator(n, x.iter().chain(u.iter()).copied());
    let mut fx = DMatrix::zeros(nx, nx);
    let mut fu = DMatrix::zeros(nx, nu);
    let fd = jacobian_fd(&z, n, h, |zp, out| {
        let xp = zp.rows(0, nx).into_owned();
        let up = zp.rows(nx, nu).into_owned();
        dynamics.jacobians(&xp, &up, &mut fx, &mut fu);
        out.rows_mut(0, nx).copy_from(&(fx.transpose() * lambda));
        out.rows_mut(nx, nu).copy_from(&(fu.transpose() * lambda));
    });
    let block = |name, r, c, nr, nc| BlockError {
        name,
        error: rel_error(
            &hess.view((r, c), (nr, nc)).into_owned(),
            &fd.view((r, c), (nr, nc)).into_owned(),
        ),
    };
    Ok(Some(FdReport {
        blocks: vec![
            block("hxx", 0, 0, nx, nx),
            block("hxu", 0, nx, nx, nu),
            block("huu", nx, nx, nu, nu),
            BlockError {
                name: "sym",
                error: rel_error(&hess, &hess.transpose()),
            },
        ],
    }))
}

/// Checks the gradient (against differences of the value) and the Hessian (against differences of the
/// analytic gradient) of a running cost at `(x, u)`.
///
/// # Errors
/// As [`check_dynamics`].
pub fn check_cost(
    cost: &dyn Cost,
    x: &DVector<f64>,
    u: &DVector<f64>,
    h: f64,
) -> Result<FdReport, OcpError> {
    check_h(h)?;
    let (nx, nu) = (cost.nx(), cost.nu());
    check_dims("x", x, nx)?;
    check_dims("u", u, nu)?;
    let mut d = CostDerivatives::zeros(nx, nu);
    cost.derivatives(x, u, &mut d);
    let scalar = |v: f64| DVector::from_element(1, v);
    let lx_fd = jacobian_fd(x, 1, h, |xp, out| out.copy_from(&scalar(cost.value(xp, u))));
    let lu_fd = jacobian_fd(u, 1, h, |up, out| out.copy_from(&scalar(cost.value(x, up))));
    let mut tmp = CostDerivatives::zeros(nx, nu);
    let mut grad_x = |xp: &DVector<f64>, up: &DVector<f64>| {
        tmp.fill_zero();
        cost.derivatives(xp, up, &mut tmp);
        (tmp.lx.clone(), tmp.lu.clone())
    };
    let lxx_fd = jacobian_fd(x, nx, h, |xp, out| out.copy_from(&grad_x(xp, u).0));
    let lxu_fd = jacobian_fd(u, nx, h, |up, out| out.copy_from(&grad_x(x, up).0));
    let luu_fd = jacobian_fd(u, nu, h, |up, out| out.copy_from(&grad_x(x, up).1));
    let lx = DMatrix::from_column_slice(1, nx, d.lx.as_slice());
    let lu = DMatrix::from_column_slice(1, nu, d.lu.as_slice());
    Ok(FdReport {
        blocks: vec![
            BlockError {
                name: "lx",
                error: rel_error(&lx, &lx_fd),
            },
            BlockError {
                name: "lu",
                error: rel_error(&lu, &lu_fd),
            },
            BlockError {
                name: "lxx",
                error: rel_error(&d.lxx, &lxx_fd),
            },
            BlockError {
                name: "lxu",
                error: rel_error(&d.lxu, &lxu_fd),
            },
            BlockError {
                name: "luu",
                error: rel_error(&d.luu, &luu_fd),
            },
        ],
    })
}

/// Checks the gradient and Hessian of a terminal cost at `x`.
///
/// # Errors
/// As [`check_dynamics`].
pub fn check_terminal(
    cost: &dyn TerminalCost,
    x: &DVector<f64>,
    h: f64,
) -> Result<FdReport, OcpError> {
    check_h(h)?;
    let nx = cost.nx();
    check_dims("x", x, nx)?;
    let mut d = TerminalDerivatives::zeros(nx);
    cost.derivatives(x, &mut d);
    let lx_fd = jacobian_fd(x, 1, h, |xp, out| out[0] = cost.value(xp));
    let mut tmp = TerminalDerivatives::zeros(nx);
    let lxx_fd = jacobian_fd(x, nx, h, |xp, out| {
        tmp.fill_zero();
        cost.derivatives(xp, &mut tmp);
        out.copy_from(&tmp.lx);
    });
    let lx = DMatrix::from_column_slice(1, nx, d.lx.as_slice());
    Ok(FdReport {
        blocks: vec![
            BlockError {
                name: "lx_terminal",
                error: rel_error(&lx, &lx_fd),
            },
            BlockError {
                name: "lxx_terminal",
                error: rel_error(&d.lxx, &lxx_fd),
            },
        ],
    })
}
