//! Damped Newton with a Levenberg shift and Armijo backtracking.
//!
//! At the current point, with gradient `g` and Hessian `H` of the objective:
//!
//! ```text
//! (H + mu I) d = -g          mu = 0 when H is positive definite (Cholesky succeeds),
//!                            else 1.5 times the smallest shift that makes it so
//! lambda^2 = -g^T d          the squared Newton decrement
//! stop   if mu = 0 and (lambda^2 <= tol_decrement or ||g||_inf <= tol_gradient)
//! x+ = x + t d               t = 1, then backtracking until
//!                            F(x + t d) <= F(x) + c1 t g^T d   (Armijo)
//! ```
//!
//! where the smallest shift is bracketed in `mu0 10^k` (`mu0 = 1e-8 max(1, max_i |H_ii|)`,
//! `k <= 40`) and refined by four geometric bisections (a shift far above `-lambda_min(H)`
//! over-damps the weakly curved directions and Newton crawls across saddle regions), the step
//! first shortened so that no coordinate moves
//! by more than `max_step`, and each backtracking factor from the minimiser of the quadratic
//! through `F(x)`, `g^T d` and `F(x + t d)`, kept in `[t/10, t/2]` (a non-finite trial value
//! divides `t` by 10). The Armijo test allows for rounding in `F` (`4 eps |F|`), so near the
//! optimum a step is not refused for a decrease that is below the precision of `F`.
//!
//! The test also stops at working precision: when the last step gained no more than
//! `16 eps |F|` and `lambda^2 / 2` is below that too (see `precision_floor`). A step whose
//! predicted decrease is already below that floor is tested against it instead of `4 eps |F|`.
//!
//! At a converged point the computed step is applied once more without evaluating (it costs no
//! pass and squares the remaining error, since `lambda` is the distance to the optimum in the
//! metric of `H`); the gradient and Hessian in the [`Solution`] are those of the last evaluated
//! point.

use nalgebra::{SMatrix, SVector};

use super::{
    NON_FINITE_START, Options, Problem, Report, Solution, Termination, all_finite, check_start,
    inf_norm, step_cap,
};
use crate::Real;
use crate::error::Error;

/// The smallest decrease of `F` the solver counts as progress: `16 eps |F|`. When an accepted
/// step gained no more than that and the decrease the next Newton step predicts
/// (`lambda^2 / 2`) is below it too, the steps cannot be told from rounding, and the point is
/// converged to working precision. With `F` a log-likelihood of order `N`,
/// this is far below the default tolerance in `f64` (`16 eps N` ~ `4e-12` at `N = 1000`),
/// and in `f32` (`2e-3` at `N = 1000`) it stops the solver where rounding in the sums leaves
/// a decrement floor above the tolerance: without it a window of 8192 samples ran to the
/// iteration limit (171 passes) for an answer already within 0.01 standard errors.
pub(crate) fn precision_floor<T: Real>(f: T) -> T {
    T::cst(16.0) * T::EPS * f.abs()
}

/// Upper bound on the number of Levenberg shifts tried (mu grows by 10 each time).
const MAX_SHIFTS: usize = 40;

/// Geometric bisections of the Levenberg shift after bracketing (10^(1/16): within 16 %).
const BISECTIONS: usize = 4;

/// The shift used, as a multiple of the smallest working one found.
const SHIFT_MARGIN: f64 = 1.5;

/// The Newton direction `d` solving `(H + mu I) d = -g`, and whether a shift was needed.
/// `None` when no shift up to `mu0 1e40` makes the matrix positive definite (non-finite input).
/// Every loop is bounded (at most `MAX_SHIFTS + BISECTIONS + 1` factorisations).
pub(crate) fn newton_direction<T: Real, const P: usize>(
    h: &SMatrix<T, P, P>,
    g: &SVector<T, P>,
) -> Option<(SVector<T, P>, bool)> {
    if !all_finite(h) || !all_finite(g) {
        return None;
    }
    if let Some(d) = cholesky_solve(h, g) {
        let d = -d;
        if all_finite(&d) {
            return Some((d, false));
        }
    }
    let mut scale = T::one();
    for i in 0..P {
        if let Some(&v) = h.get((i, i)) {
            scale = scale.max(v.abs());
        }
    }
    let floor = T::cst(1e-8) * scale;
    let solve = |mu: T| {
        let shifted = h + SMatrix::<T, P, P>::identity() * mu;
        cholesky_solve(&shifted, g).map(|d| -d).filter(all_finite)
    };
    // Bracket: the first mu = floor 10^k that works, then bisect (geometrically) towards the
    // smallest working shift, so that the weakly curved directions are not over-damped.
    let mut hi = floor;
    let mut lo = T::zero();
    let mut found = None;
    for _ in 0..MAX_SHIFTS {
        if let Some(d) = solve(hi) {
            found = Some(d);
            break;
        }
        lo = hi;
        hi *= T::cst(10.0);
    }
    let mut d = found?;
    if lo > T::zero() {
        for _ in 0..BISECTIONS {
            let mid = (lo * hi).sqrt();
            match solve(mid) {
                Some(dm) => {
                    hi = mid;
                    d = dm;
                }
                None => lo = mid,
            }
        }
        // step back from the edge of positive definiteness
        if let Some(dm) = solve(T::cst(SHIFT_MARGIN) * hi) {
            d = dm;
        }
    }
    Some((d, true))
}

/// `H^{-1} g` through the Cholesky factor `H = L L^T` of a symmetric `H` (its lower triangle
/// is read), or `None` unless `H` is positive definite (a pivot not above zero, or NaN).
/// Written out for the solvers' sizes (`P <= 3`): nalgebra's general factorisation and solve
/// cost more than the rest of a grouped solve's Newton step.
pub(crate) fn cholesky_solve<T: Real, const P: usize>(
    h: &SMatrix<T, P, P>,
    g: &SVector<T, P>,
) -> Option<SVector<T, P>> {
    let mut l = SMatrix::<T, P, P>::zeros();
    let mut inv_diag = SVector::<T, P>::zeros();
    for j in 0..P {
        let mut pivot = *h.get((j, j))?;
        for k in 0..j {
            let v = *l.get((j, k))?;
            pivot -= v * v;
        }
        if !(pivot > T::zero()) {
            return None;
        }
        let ljj = pivot.sqrt();
        *l.get_mut((j, j))? = ljj;
        let inv = ljj.recip();
        *inv_diag.get_mut(j)? = inv;
        for i in j + 1..P {
            let mut v = *h.get((i, j))?;
            for k in 0..j {
                v -= *l.get((i, k))? * *l.get((j, k))?;
            }
            *l.get_mut((i, j))? = v * inv;
        }
    }
    // L y = g, then L^T x = y
    let mut x = *g;
    for i in 0..P {
        let mut v = *x.get(i)?;
        for k in 0..i {
            v -= *l.get((i, k))? * *x.get(k)?;
        }
        *x.get_mut(i)? = v * *inv_diag.get(i)?;
    }
    for i in (0..P).rev() {
        let mut v = *x.get(i)?;
        for k in i + 1..P {
            v -= *l.get((k, i))? * *x.get(k)?;
        }
        *x.get_mut(i)? = v * *inv_diag.get(i)?;
    }
    Some(x)
}

/// Minimises `problem` from `x0` by damped Newton (see the module doc).
///
/// # Errors
/// `Degenerate` when `x0` or the objective at `x0` is not finite. Everything else, including
/// not converging, is reported in the [`Solution`]'s [`Report`].
pub fn newton<T: Real, const P: usize, Q: Problem<T, P> + ?Sized>(
    problem: &Q,
    x0: &SVector<T, P>,
    options: &Options<T>,
) -> Result<Solution<T, P>, Error> {
    check_start(x0)?;
    let mut g = SVector::<T, P>::zeros();
    let mut h = SMatrix::<T, P, P>::zeros();
    let f = problem.value_gradient_hessian(x0, &mut g, &mut h);
    newton_steps(problem, *x0, f, g, h, 1, options)
}

/// [`newton`] from `x0` where the objective's value `f0`, gradient `g0` and Hessian `h0` are
/// already known (for instance updated from a previous window's by the samples that left and
/// entered it): the first direction costs no pass, and `report.evaluations` counts only the
/// passes made here.
///
/// # Errors
/// `Degenerate` when `x0`, `f0`, `g0` or `h0` is not finite.
pub fn newton_from<T: Real, const P: usize, Q: Problem<T, P> + ?Sized>(
    problem: &Q,
    x0: &SVector<T, P>,
    f0: T,
    g0: &SVector<T, P>,
    h0: &SMatrix<T, P, P>,
    options: &Options<T>,
) -> Result<Solution<T, P>, Error> {
    check_start(x0)?;
    if !all_finite(g0) || !all_finite(h0) {
        return Err(NON_FINITE_START);
    }
    newton_steps(problem, *x0, f0, *g0, *h0, 0, options)
}

/// The iterations of [`newton`] from a point whose value and derivatives are known, after
/// `evaluations` passes.
fn newton_steps<T: Real, const P: usize, Q: Problem<T, P> + ?Sized>(
    problem: &Q,
    x0: SVector<T, P>,
    f0: T,
    g0: SVector<T, P>,
    h0: SMatrix<T, P, P>,
    mut evaluations: usize,
    options: &Options<T>,
) -> Result<Solution<T, P>, Error> {
    let (mut x, mut f, mut g, mut h) = (x0, f0, g0, h0);
    if !f.finite() {
        return Err(NON_FINITE_START);
    }
    let mut evaluated = x;
    let mut report = Report {
        termination: Termination::MaxIterations,
        iterations: 0,
        evaluations,
        value: f,
        gradient_norm: inf_norm(&g),
        decrement: T::NAN,
    };
    let c1 = options.armijo();
    let mut g_new = SVector::<T, P>::zeros();
    let mut h_new = SMatrix::<T, P, P>::zeros();
    let mut iterations = 0;
    // whether the last accepted step decreased F by no more than its rounding
    let mut stalled = false;
    // One pass through the loop per Newton direction; the last one only tests convergence.
    for _ in 0..=options.max_iterations() {
        if !all_finite(&g) || !all_finite(&h) {
            report.termination = Termination::NonFinite;
            break;
        }
        let Some((d, shifted)) = newton_direction(&h, &g) else {
            report.termination = Termination::NonFinite;
            break;
        };
        let slope = g.dot(&d);
        let decrement = -slope;
        report.decrement = decrement;
        let gnorm = inf_norm(&g);
        // converged to working precision: the last step gained nothing F can resolve and the
        // decrease still predicted, lambda^2 / 2, is below it too (in f32 the rounding of a long
        // sum leaves a decrement floor above the tolerance; see `precision_floor`)
        let at_precision = stalled && T::cst(0.5) * decrement <= precision_floor(f);
        if !shifted
            && (decrement <= options.tol_decrement()
                || gnorm <= options.tol_gradient()
                || at_precision)
        {
            if options.final_step() {
                x += d;
            }
            report.termination = Termination::Converged;
            break;
        }
        if iterations == options.max_iterations() {
            report.termination = Termination::MaxIterations;
            break;
        }
        let cap = step_cap(&d, options.max_step());
        let d = d * cap;
        let slope = slope * cap;
        if !(slope < T::zero()) {
            // Rounding made the direction useless: nothing more to gain.
            report.termination = Termination::LineSearchFailed;
            break;
        }
        // Where the decrease the step predicts is itself below what F resolves (f32, long
        // windows), the test allows the full floor: otherwise rounding makes it backtrack for
        // passes before the precision stop (7 passes where 3 do at N = 8192 in f32).
        let floor = precision_floor(f);
        let slack =
            if T::cst(0.5) * decrement <= floor { floor } else { T::cst(4.0) * T::EPS * f.abs() };
        let mut t = T::one();
        let mut accepted = false;
        for _ in 0..options.max_line_search() {
            let trial = x + d * t;
            let f_new = problem.value_gradient_hessian(&trial, &mut g_new, &mut h_new);
            evaluations += 1;
            if f_new.finite() && f_new <= f + c1 * t * slope + slack {
                stalled = f - f_new <= precision_floor(f);
                x = trial;
                evaluated = trial;
                f = f_new;
                g = g_new;
                h = h_new;
                accepted = true;
                break;
            }
            t = if f_new.finite() {
                // minimiser of the quadratic through f, slope and f_new
                let denom = T::cst(2.0) * (f_new - f - t * slope);
                let t_q = -slope * t * t / denom;
                let lo = T::cst(0.1) * t;
                let hi = T::cst(0.5) * t;
                if t_q.finite() { t_q.max(lo).min(hi) } else { hi }
            } else {
                T::cst(0.1) * t
            };
        }
        report.evaluations = evaluations;
        if !accepted {
            report.termination = Termination::LineSearchFailed;
            break;
        }
        iterations += 1;
        report.iterations = iterations;
        report.value = f;
        report.gradient_norm = inf_norm(&g);
    }
    report.evaluations = evaluations;
    report.iterations = iterations;
    report.value = f;
    report.gradient_norm = inf_norm(&g);
    Ok(Solution { x, evaluated, gradient: g, hessian: Some(h), report })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rosenbrock, scaled: F = (1 - x)^2 + 100 (y - x^2)^2.
    struct Rosenbrock;
    impl Problem<f64, 2> for Rosenbrock {
        fn value_gradient_hessian(
            &self,
            p: &SVector<f64, 2>,
            g: &mut SVector<f64, 2>,
            h: &mut SMatrix<f64, 2, 2>,
        ) -> f64 {
            let (x, y) = (p.x, p.y);
            *g = SVector::<f64, 2>::new(
                -2.0 * (1.0 - x) - 400.0 * x * (y - x * x),
                200.0 * (y - x * x),
            );
            *h = SMatrix::<f64, 2, 2>::new(
                2.0 - 400.0 * (y - x * x) + 800.0 * x * x,
                -400.0 * x,
                -400.0 * x,
                200.0,
            );
            (1.0 - x).powi(2) + 100.0 * (y - x * x).powi(2)
        }
    }

    #[test]
    fn rosenbrock_from_the_classic_start() {
        let opts = Options::new().with_tol_decrement(1e-24).unwrap();
        let s = newton(&Rosenbrock, &SVector::<f64, 2>::new(-1.2, 1.0), &opts).unwrap();
        assert_eq!(s.report.termination, Termination::Converged);
        assert!((s.x.x - 1.0).abs() < 1e-10 && (s.x.y - 1.0).abs() < 1e-10, "{:?}", s.x);
        assert!(s.report.iterations < 30);
    }

    #[test]
    fn non_finite_start_is_an_error() {
        let r = newton(&Rosenbrock, &SVector::<f64, 2>::new(f64::NAN, 1.0), &Options::new());
        assert!(r.is_err());
    }

    #[test]
    fn indefinite_hessian_gets_shifted() {
        let h = SMatrix::<f64, 2, 2>::new(1.0, 0.0, 0.0, -1.0);
        let g = SVector::<f64, 2>::new(1.0, 1.0);
        let (d, shifted) = newton_direction(&h, &g).unwrap();
        assert!(shifted && g.dot(&d) < 0.0);
    }
}
