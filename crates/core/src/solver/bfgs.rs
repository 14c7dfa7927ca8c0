//! BFGS with an inverse-Hessian update and a strong Wolfe line search.
//!
//! With `B` the approximation of the inverse Hessian, `s = x+ - x`, `y = g+ - g`,
//! `rho = 1 / (y^T s)`:
//!
//! ```text
//! d  = -B g
//! B+ = (I - rho s y^T) B (I - rho y s^T) + rho s s^T          (skipped unless y^T s > 0)
//! B0 = I, rescaled to (y^T s / y^T y) I before the first update (Nocedal & Wright, eq. 6.20)
//! ```
//!
//! The step `t` along `d` satisfies the strong Wolfe conditions
//!
//! ```text
//! F(x + t d) <= F(x) + c1 t g^T d        |g(x + t d)^T d| <= c2 |g^T d|
//! ```
//!
//! found by bracketing and zooming (Nocedal & Wright, algorithms 3.5 and 3.6) with safeguarded
//! quadratic interpolation; the first trial step is shortened so that no coordinate moves by
//! more than `max_step` (a huge first step is what makes an unscaled BFGS blow up), and a
//! non-finite trial value counts as "too far". Every loop is bounded: at most
//! `max_line_search` evaluations per line search and `max_iterations` iterations. It stops when
//! `g^T B g <= tol_decrement` (after at least one update, so that `B` carries curvature) or
//! `||g||_inf <= tol_gradient`.

use nalgebra::{SMatrix, SVector};

use super::{
    NON_FINITE_START, Options, Problem, Report, Solution, Termination, all_finite, check_start,
    inf_norm, step_cap,
};
use crate::Real;
use crate::error::Error;

/// One evaluated point on the search line.
#[derive(Clone, Copy)]
struct LinePoint<T: Real, const P: usize> {
    t: T,
    f: T,
    slope: T,
    g: SVector<T, P>,
}

/// The outcome of a line search.
enum LineResult<T: Real, const P: usize> {
    /// Strong Wolfe satisfied.
    Wolfe(LinePoint<T, P>),
    /// Only sufficient decrease (the budget ran out first).
    Decrease(LinePoint<T, P>),
    /// Nothing better than the start.
    Failed,
}

struct Line<'a, T: Real, const P: usize, Q: ?Sized> {
    problem: &'a Q,
    x: SVector<T, P>,
    d: SVector<T, P>,
    f0: T,
    slope0: T,
    c1: T,
    c2: T,
    evaluations: usize,
    budget: usize,
}

impl<T: Real, const P: usize, Q: Problem<T, P> + ?Sized> Line<'_, T, P, Q> {
    fn eval(&mut self, t: T) -> LinePoint<T, P> {
        let mut g = SVector::<T, P>::zeros();
        let f = self.problem.value_gradient(&(self.x + self.d * t), &mut g);
        self.evaluations += 1;
        self.budget = self.budget.saturating_sub(1);
        let ok = f.finite() && all_finite(&g);
        let slope = if ok { g.dot(&self.d) } else { T::NAN };
        LinePoint { t, f: if ok { f } else { T::INF }, slope, g }
    }

    fn armijo(&self, p: &LinePoint<T, P>) -> bool {
        let slack = T::cst(4.0) * T::EPS * self.f0.abs();
        p.f <= self.f0 + self.c1 * p.t * self.slope0 + slack
    }

    fn curvature(&self, p: &LinePoint<T, P>) -> bool {
        p.slope.abs() <= -self.c2 * self.slope0
    }

    /// Minimiser of the quadratic through (lo.t, lo.f, lo.slope) and (hi.t, hi.f), safeguarded
    /// to the middle 80 % of the bracket.
    fn interpolate(lo: &LinePoint<T, P>, hi: &LinePoint<T, P>) -> T {
        let (a, b) = (lo.t, hi.t);
        let mid = T::cst(0.5) * (a + b);
        let width = b - a;
        if !hi.f.finite() || !lo.slope.finite() {
            return mid;
        }
        let denom = T::cst(2.0) * (hi.f - lo.f - lo.slope * width);
        let t = a - lo.slope * width * width / denom;
        let (l, u) = if a < b { (a, b) } else { (b, a) };
        let margin = T::cst(0.1) * (u - l);
        if t.finite() && t > l + margin && t < u - margin { t } else { mid }
    }

    fn zoom(&mut self, mut lo: LinePoint<T, P>, mut hi: LinePoint<T, P>) -> LineResult<T, P> {
        while self.budget > 0 {
            let t = Self::interpolate(&lo, &hi);
            if !(t != lo.t && t != hi.t) {
                break;
            }
            let p = self.eval(t);
            if !self.armijo(&p) || p.f >= lo.f {
                hi = p;
            } else {
                if self.curvature(&p) {
                    return LineResult::Wolfe(p);
                }
                if p.slope * (hi.t - lo.t) >= T::zero() {
                    hi = lo;
                }
                lo = p;
            }
        }
        if lo.t > T::zero() { LineResult::Decrease(lo) } else { LineResult::Failed }
    }

    fn search(&mut self, t0: T, g0: SVector<T, P>) -> LineResult<T, P> {
        let start = LinePoint { t: T::zero(), f: self.f0, slope: self.slope0, g: g0 };
        let mut prev = start;
        let mut t = t0;
        let mut first = true;
        while self.budget > 0 {
            let p = self.eval(t);
            if !self.armijo(&p) || (!first && p.f >= prev.f) {
                return self.zoom(prev, p);
            }
            if self.curvature(&p) {
                return LineResult::Wolfe(p);
            }
            if p.slope >= T::zero() {
                return self.zoom(p, prev);
            }
            prev = p;
            first = false;
            t *= T::cst(2.0);
        }
        if prev.t > T::zero() { LineResult::Decrease(prev) } else { LineResult::Failed }
    }
}

/// Minimises `problem` from `x0` by BFGS (see the module doc).
///
/// The returned [`Solution`] has no Hessian (`hessian: None`); evaluate it at `x` when a
/// covariance is needed.
///
/// # Errors
/// `Degenerate` when `x0` or the objective at `x0` is not finite.
pub fn bfgs<T: Real, const P: usize, Q: Problem<T, P> + ?Sized>(
    problem: &Q,
    x0: &SVector<T, P>,
    options: &Options<T>,
) -> Result<Solution<T, P>, Error> {
    check_start(x0)?;
    let mut x = *x0;
    let mut g = SVector::<T, P>::zeros();
    let mut f = problem.value_gradient(&x, &mut g);
    // whether the last accepted step decreased F by no more than its rounding
    let mut stalled = false;
    let mut evaluations = 1;
    if !f.finite() {
        return Err(NON_FINITE_START);
    }
    let identity = SMatrix::<T, P, P>::identity();
    let mut b = identity;
    let mut updated = false;
    let mut report = Report {
        termination: Termination::MaxIterations,
        iterations: 0,
        evaluations,
        value: f,
        gradient_norm: inf_norm(&g),
        decrement: T::NAN,
    };
    let mut iterations = 0;
    for _ in 0..=options.max_iterations() {
        if !all_finite(&g) {
            report.termination = Termination::NonFinite;
            break;
        }
        let mut d = -(b * g);
        let mut slope = g.dot(&d);
        if !(slope < T::zero()) || !all_finite(&d) {
            // B lost positive definiteness to rounding: restart from steepest descent.
            b = identity;
            updated = false;
            d = -g;
            slope = g.dot(&d);
        }
        let decrement = -slope;
        report.decrement = decrement;
        let gnorm = inf_norm(&g);
        let at_precision = stalled && T::cst(0.5) * decrement <= super::newton::precision_floor(f);
        if gnorm <= options.tol_gradient()
            || (updated && (decrement <= options.tol_decrement() || at_precision))
        {
            report.termination = Termination::Converged;
            break;
        }
        if iterations == options.max_iterations() {
            report.termination = Termination::MaxIterations;
            break;
        }
        if !(slope < T::zero()) {
            report.termination = Termination::LineSearchFailed;
            break;
        }
        let t0 = step_cap(&d, options.max_step());
        let mut line = Line {
            problem,
            x,
            d,
            f0: f,
            slope0: slope,
            c1: options.armijo(),
            c2: options.curvature(),
            evaluations: 0,
            budget: options.max_line_search(),
        };
        let result = line.search(t0, g);
        evaluations += line.evaluations;
        let p = match result {
            LineResult::Wolfe(p) | LineResult::Decrease(p) => p,
            LineResult::Failed => {
                report.termination = Termination::LineSearchFailed;
                break;
            }
        };
        let s = d * p.t;
        let y = p.g - g;
        x += s;
        stalled = f - p.f <= super::newton::precision_floor(f);
        f = p.f;
        g = p.g;
        iterations += 1;
        let ys = y.dot(&s);
        let yy = y.dot(&y);
        if ys > T::EPS * (s.norm() * y.norm()) && yy > T::zero() {
            if !updated {
                b = identity * (ys / yy);
            }
            let rho = ys.recip();
            let left = identity - s * y.transpose() * rho;
            let right = identity - y * s.transpose() * rho;
            let b_new = left * b * right + s * s.transpose() * rho;
            if all_finite(&b_new) {
                b = b_new;
                updated = true;
            }
        }
    }
    report.iterations = iterations;
    report.evaluations = evaluations;
    report.value = f;
    report.gradient_norm = inf_norm(&g);
    Ok(Solution { x, evaluated: x, gradient: g, hessian: None, report })
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Rosenbrock;
    impl Problem<f64, 2> for Rosenbrock {
        fn value_gradient(&self, p: &SVector<f64, 2>, g: &mut SVector<f64, 2>) -> f64 {
            let (x, y) = (p.x, p.y);
            *g = SVector::<f64, 2>::new(
                -2.0 * (1.0 - x) - 400.0 * x * (y - x * x),
                200.0 * (y - x * x),
            );
            (1.0 - x).powi(2) + 100.0 * (y - x * x).powi(2)
        }
        fn value_gradient_hessian(
            &self,
            p: &SVector<f64, 2>,
            g: &mut SVector<f64, 2>,
            h: &mut SMatrix<f64, 2, 2>,
        ) -> f64 {
            *h = SMatrix::<f64, 2, 2>::zeros();
            self.value_gradient(p, g)
        }
    }

    #[test]
    fn rosenbrock_from_the_classic_start() {
        let opts =
            Options::new().with_max_iterations(200).unwrap().with_tol_decrement(1e-20).unwrap();
        let s = bfgs(&Rosenbrock, &SVector::<f64, 2>::new(-1.2, 1.0), &opts).unwrap();
        assert_eq!(s.report.termination, Termination::Converged, "{:?}", s.report);
        assert!((s.x.x - 1.0).abs() < 1e-6 && (s.x.y - 1.0).abs() < 1e-6, "{:?}", s.x);
    }

    /// A quadratic with a huge gradient at the start: the capped first step keeps it sane.
    struct Steep;
    impl Problem<f64, 1> for Steep {
        fn value_gradient_hessian(
            &self,
            p: &SVector<f64, 1>,
            g: &mut SVector<f64, 1>,
            h: &mut SMatrix<f64, 1, 1>,
        ) -> f64 {
            let x = p.x;
            g.x = 2e12 * (x - 3.0);
            h.x = 2e12;
            1e12 * (x - 3.0) * (x - 3.0)
        }
    }

    #[test]
    fn steep_quadratic_converges() {
        let s = bfgs(&Steep, &SVector::<f64, 1>::new(0.0), &Options::new()).unwrap();
        assert_eq!(s.report.termination, Termination::Converged, "{:?}", s.report);
        assert!((s.x.x - 3.0).abs() < 1e-8);
    }
}
