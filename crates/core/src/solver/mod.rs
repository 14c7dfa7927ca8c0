//! Allocation-free minimisers for small smooth problems: damped [`newton()`] and [`bfgs()`].
//!
//! Both minimise an objective `F: R^P -> R` (the estimators pass minus the log-likelihood)
//! given by a [`Problem`], which writes its gradient and Hessian into caller-owned fixed-size
//! buffers (`SVector<T, P>`, `SMatrix<T, P, P>`). Nothing here allocates, every loop has a
//! bound from [`Options`], and a non-finite value is never accepted as a step.
//!
//! The convergence test is the squared Newton decrement
//!
//! ```text
//! lambda^2 = g^T H^{-1} g      (Newton: the exact Hessian; BFGS: its inverse approximation B)
//! ```
//!
//! which is affine invariant: when `F` is minus a log-likelihood, `lambda` is the distance to
//! the optimum measured in standard errors, so a tolerance on it means the same thing for every
//! scaling of the parameters. A test on the largest gradient component (`||g||_inf`) is
//! applied too.
//!
//! Not converging is not an error: it is a [`Termination`] reason inside `Ok`. The solvers return
//! `Err` only when no answer can come from the start: a non-finite starting point or a
//! non-finite objective there.

use nalgebra::{SMatrix, SVector};

use crate::Real;
use crate::error::{Error, Reason};

#[cfg(feature = "bfgs")]
pub mod bfgs;
pub mod newton;

#[cfg(feature = "bfgs")]
pub use bfgs::bfgs;
pub use newton::{newton, newton_from};

/// An objective to minimise, with its derivatives written into caller-owned buffers.
///
/// Each call is one pass over the data (one "evaluation" in a [`Report`]). A point outside the
/// objective's domain returns a non-finite value (`+inf` is the convention); the solvers then
/// shorten the step. Only [`value_gradient_hessian`](Problem::value_gradient_hessian) is
/// required; override the other two when they are cheaper.
pub trait Problem<T: Real, const P: usize> {
    /// `F(x)`.
    fn value(&self, x: &SVector<T, P>) -> T {
        let mut g = SVector::<T, P>::zeros();
        self.value_gradient(x, &mut g)
    }

    /// `F(x)`, with the gradient written into `g`.
    fn value_gradient(&self, x: &SVector<T, P>, g: &mut SVector<T, P>) -> T {
        let mut h = SMatrix::<T, P, P>::zeros();
        self.value_gradient_hessian(x, g, &mut h)
    }

    /// `F(x)`, with the gradient written into `g` and the Hessian into `h`.
    fn value_gradient_hessian(
        &self,
        x: &SVector<T, P>,
        g: &mut SVector<T, P>,
        h: &mut SMatrix<T, P, P>,
    ) -> T;
}

/// Why a solver stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Termination {
    /// The Newton decrement (or the gradient) fell below its tolerance, or the decrease it
    /// predicts below what the objective's rounding resolves, at a point where the curvature
    /// is positive definite.
    Converged,
    /// The iteration limit was reached first.
    MaxIterations,
    /// No step along the search direction decreased the objective within the line-search
    /// limit (typically: the objective is flat to rounding, or the minimum lies on the edge of
    /// the domain).
    LineSearchFailed,
    /// The gradient or Hessian at an accepted point is not finite.
    NonFinite,
    /// No solver ran: the answer came in closed form (an estimator's fallback).
    NotRun,
}

/// What a solver did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Report<T> {
    /// Why it stopped.
    pub termination: Termination,
    /// Accepted steps (each taken to an evaluated point). The final Newton correction at a
    /// converged point is applied without a new evaluation and is not counted.
    pub iterations: usize,
    /// Objective evaluations, i.e. passes over the data.
    pub evaluations: usize,
    /// The objective at the last evaluated point.
    pub value: T,
    /// `||g||_inf` at the last evaluated point.
    pub gradient_norm: T,
    /// The last squared Newton decrement `g^T H^{-1} g` (NaN if none was formed).
    pub decrement: T,
}

impl<T: Real> Report<T> {
    /// The report of a closed-form answer: no iterations, no evaluations.
    pub fn not_run() -> Self {
        Self {
            termination: Termination::NotRun,
            iterations: 0,
            evaluations: 0,
            value: T::NAN,
            gradient_norm: T::NAN,
            decrement: T::NAN,
        }
    }

    /// `true` when the solver converged.
    pub fn converged(&self) -> bool {
        self.termination == Termination::Converged
    }
}

/// The result of a solve: the point, the derivatives there, and the [`Report`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Solution<T: Real, const P: usize> {
    /// The minimiser found (for Newton, including the final correction, see [`Report`]).
    pub x: SVector<T, P>,
    /// The last point evaluated: where `gradient`, `hessian` and `report.value` were taken
    /// (Newton's final correction moves `x` on from it without a pass).
    pub evaluated: SVector<T, P>,
    /// The gradient at the last evaluated point.
    pub gradient: SVector<T, P>,
    /// The Hessian at the last evaluated point (Newton); `None` from BFGS, which never forms it.
    pub hessian: Option<SMatrix<T, P, P>>,
    /// What the solver did.
    pub report: Report<T>,
}

/// The default tolerance on the squared Newton decrement.
const DEFAULT_TOL_DECREMENT: f64 = 1e-6;

/// Tolerances and limits shared by [`newton()`] and [`bfgs()`], set builder-style.
///
/// Out-of-range values given to a `with_*` method are replaced by the default, so a solver
/// never sees an unusable option (and never panics on one).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options<T> {
    max_iterations: usize,
    max_line_search: usize,
    tol_decrement: T,
    tol_gradient: T,
    armijo: T,
    curvature: T,
    max_step: T,
    final_step: bool,
}

impl<T: Real> Default for Options<T> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Real> Options<T> {
    /// The defaults: 50 iterations, 30 evaluations per line search, `lambda^2 <= 1e-6`,
    /// `||g||_inf <= eps`, Armijo constant 1e-4, curvature constant 0.9, steps of at most 10 in
    /// any coordinate, final Newton correction on.
    ///
    /// For a log-likelihood `lambda` is the distance to the optimum in standard errors, so the
    /// default stops within 1e-3 standard errors; Newton's final correction then leaves an error
    /// of order `lambda^2 / sqrt(N)`, about 1e-6 standard errors or less. Rounding in `f32`
    /// keeps `lambda^2` near `1e-14 N`, far below the tolerance.
    pub fn new() -> Self {
        Self {
            max_iterations: 50,
            max_line_search: 30,
            tol_decrement: T::cst(DEFAULT_TOL_DECREMENT),
            tol_gradient: T::EPS,
            armijo: T::cst(1e-4),
            curvature: T::cst(0.9),
            max_step: T::cst(10.0),
            final_step: true,
        }
    }

    /// [`new`](Self::new) with the decrement tolerance for `T`'s precision
    /// ([`default_tol_decrement`](Self::default_tol_decrement)): what the stream runs with.
    pub fn for_precision() -> Self {
        Self { tol_decrement: Self::default_tol_decrement(), ..Self::new() }
    }

    /// The tolerance on the squared Newton decrement for `T`'s precision: the default `1e-6`
    /// (1e-3 standard errors) in `f64`; `1e-4` (0.01 standard errors) in `f32`, whose rounding
    /// of a sum of a hundred log-likelihood terms leaves a decrement floor of a few `1e-6` on
    /// some windows (a solver held to `1e-6` there runs to its iteration limit: 219 passes for
    /// an answer already within 0.002 standard errors, measured on the firmware).
    pub fn default_tol_decrement() -> T {
        if T::EPS.to_f64() > 1e-10 { T::cst(1e-4) } else { T::cst(DEFAULT_TOL_DECREMENT) }
    }

    /// Iteration limit (at least 1).
    ///
    /// # Errors
    /// `InvalidParameter { name: "max_iterations", reason: Zero }` for 0.
    pub fn with_max_iterations(mut self, n: usize) -> Result<Self, Error> {
        self.max_iterations = at_least_one("max_iterations", n)?;
        Ok(self)
    }

    /// Evaluation limit per line search (at least 1).
    ///
    /// # Errors
    /// `InvalidParameter { name: "max_line_search", reason: Zero }` for 0.
    pub fn with_max_line_search(mut self, n: usize) -> Result<Self, Error> {
        self.max_line_search = at_least_one("max_line_search", n)?;
        Ok(self)
    }

    /// Tolerance on the squared Newton decrement `g^T H^{-1} g` (finite, non-negative).
    ///
    /// # Errors
    /// `InvalidParameter { name: "tol_decrement" }` for a negative or non-finite value.
    pub fn with_tol_decrement(mut self, tol: T) -> Result<Self, Error> {
        self.tol_decrement = crate::error::non_negative("tol_decrement", tol)?;
        Ok(self)
    }

    /// Tolerance on `||g||_inf` (finite, non-negative).
    ///
    /// # Errors
    /// `InvalidParameter { name: "tol_gradient" }` for a negative or non-finite value.
    pub fn with_tol_gradient(mut self, tol: T) -> Result<Self, Error> {
        self.tol_gradient = crate::error::non_negative("tol_gradient", tol)?;
        Ok(self)
    }

    /// The sufficient-decrease (Armijo) constant `c1`, in `(0, 1/2)` and below the curvature
    /// constant.
    ///
    /// # Errors
    /// `InvalidParameter { name: "armijo", reason: OutOfRange }` otherwise.
    pub fn with_armijo(mut self, c1: T) -> Result<Self, Error> {
        if !(c1 > T::zero() && c1 < T::cst(0.5) && c1 < self.curvature) {
            return Err(Error::invalid("armijo", Reason::OutOfRange));
        }
        self.armijo = c1;
        Ok(self)
    }

    /// The (strong Wolfe) curvature constant `c2` of BFGS, in `(c1, 1)`.
    ///
    /// # Errors
    /// `InvalidParameter { name: "curvature", reason: OutOfRange }` otherwise.
    pub fn with_curvature(mut self, c2: T) -> Result<Self, Error> {
        if !(c2 > self.armijo && c2 < T::one()) {
            return Err(Error::invalid("curvature", Reason::OutOfRange));
        }
        self.curvature = c2;
        Ok(self)
    }

    /// The largest step in any coordinate (positive, finite); longer search directions are
    /// shortened to it.
    ///
    /// # Errors
    /// `InvalidParameter { name: "max_step" }` unless finite and positive.
    pub fn with_max_step(mut self, step: T) -> Result<Self, Error> {
        self.max_step = crate::error::positive("max_step", step)?;
        Ok(self)
    }

    /// Whether Newton applies its last computed step at a converged point (without evaluating
    /// there): it costs nothing and squares the remaining error.
    #[must_use]
    pub fn with_final_step(mut self, on: bool) -> Self {
        self.final_step = on;
        self
    }

    /// The iteration limit.
    pub fn max_iterations(&self) -> usize {
        self.max_iterations
    }
    /// The evaluation limit per line search.
    pub fn max_line_search(&self) -> usize {
        self.max_line_search
    }
    /// The tolerance on the squared Newton decrement.
    pub fn tol_decrement(&self) -> T {
        self.tol_decrement
    }
    /// The tolerance on `||g||_inf`.
    pub fn tol_gradient(&self) -> T {
        self.tol_gradient
    }
    /// The Armijo constant.
    pub fn armijo(&self) -> T {
        self.armijo
    }
    /// The curvature constant.
    pub fn curvature(&self) -> T {
        self.curvature
    }
    /// The largest step in any coordinate.
    pub fn max_step(&self) -> T {
        self.max_step
    }
    /// Whether Newton applies its final step.
    pub fn final_step(&self) -> bool {
        self.final_step
    }
}

/// `||v||_inf`, NaN if any component is NaN.
pub(crate) fn inf_norm<T: Real, const P: usize>(v: &SVector<T, P>) -> T {
    let mut m = T::zero();
    for &x in v.iter() {
        if x.is_nan() {
            return T::NAN;
        }
        m = m.max(x.abs());
    }
    m
}

/// `true` when every entry is finite.
pub(crate) fn all_finite<T: Real, const R: usize, const C: usize>(m: &SMatrix<T, R, C>) -> bool {
    m.iter().all(|x| x.finite())
}

/// The factor that shortens `d` to at most `max_step` in every coordinate (1 if it already is).
pub(crate) fn step_cap<T: Real, const P: usize>(d: &SVector<T, P>, max_step: T) -> T {
    let n = inf_norm(d);
    if n > max_step { max_step / n } else { T::one() }
}

/// Checks the starting point and the objective there.
pub(crate) fn check_start<T: Real, const P: usize>(x: &SVector<T, P>) -> Result<(), Error> {
    if all_finite(x) {
        Ok(())
    } else {
        Err(Error::Degenerate { what: "the starting point is not finite" })
    }
}

/// The error for a start where the objective is not finite.
pub(crate) const NON_FINITE_START: Error =
    Error::Degenerate { what: "the objective is not finite at the starting point" };

/// `n`, unless it is 0.
fn at_least_one(name: &'static str, n: usize) -> Result<usize, Error> {
    if n == 0 { Err(Error::invalid(name, Reason::Zero)) } else { Ok(n) }
}
