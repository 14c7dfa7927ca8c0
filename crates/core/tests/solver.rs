//! The solvers on their own: termination reasons, counts, bounded loops, non-finite regions.

use nalgebra::{SMatrix, SVector};
use ratefuse_core::solver::{Options, Problem, Termination, bfgs, newton};

type V2 = SVector<f64, 2>;
type M2 = SMatrix<f64, 2, 2>;

/// F = (1 - x)^2 + 100 (y - x^2)^2.
struct Rosenbrock;
impl Problem<f64, 2> for Rosenbrock {
    fn value_gradient_hessian(&self, p: &V2, g: &mut V2, h: &mut M2) -> f64 {
        let (x, y) = (p.x, p.y);
        *g = V2::new(-2.0 * (1.0 - x) - 400.0 * x * (y - x * x), 200.0 * (y - x * x));
        *h = M2::new(2.0 - 400.0 * (y - x * x) + 800.0 * x * x, -400.0 * x, -400.0 * x, 200.0);
        (1.0 - x).powi(2) + 100.0 * (y - x * x).powi(2)
    }
}

/// A convex quadratic 0.5 x^T A x - b^T x.
struct Quadratic;
impl Problem<f64, 2> for Quadratic {
    fn value_gradient_hessian(&self, p: &V2, g: &mut V2, h: &mut M2) -> f64 {
        let a = M2::new(4.0, 1.0, 1.0, 3.0);
        let b = V2::new(1.0, 2.0);
        *g = a * p - b;
        *h = a;
        0.5 * p.dot(&(a * p)) - b.dot(p)
    }
}

/// F = x - ln x + (y - 2)^2, +inf for x <= 0 (a domain the line search must respect).
struct Barrier;
impl Problem<f64, 2> for Barrier {
    fn value_gradient_hessian(&self, p: &V2, g: &mut V2, h: &mut M2) -> f64 {
        if p.x <= 0.0 {
            return f64::INFINITY;
        }
        *g = V2::new(1.0 - 1.0 / p.x, 2.0 * (p.y - 2.0));
        *h = M2::new(1.0 / (p.x * p.x), 0.0, 0.0, 2.0);
        p.x - p.x.ln() + (p.y - 2.0).powi(2)
    }
}

/// A gradient pointing the wrong way: no step can decrease F.
struct Liar;
impl Problem<f64, 2> for Liar {
    fn value_gradient_hessian(&self, p: &V2, g: &mut V2, h: &mut M2) -> f64 {
        *g = -p;
        *h = M2::identity();
        p.dot(p)
    }
}

/// NaN derivatives everywhere.
struct NanGradient;
impl Problem<f64, 2> for NanGradient {
    fn value_gradient_hessian(&self, p: &V2, g: &mut V2, h: &mut M2) -> f64 {
        *g = V2::new(f64::NAN, 0.0);
        *h = M2::identity();
        p.dot(p)
    }
}

#[test]
fn newton_solves_a_quadratic_in_one_step() {
    let s = newton(&Quadratic, &V2::new(10.0, -7.0), &Options::new()).unwrap();
    assert_eq!(s.report.termination, Termination::Converged);
    assert_eq!(s.report.iterations, 1);
    assert_eq!(s.report.evaluations, 2);
    let want = M2::new(4.0, 1.0, 1.0, 3.0).try_inverse().unwrap() * V2::new(1.0, 2.0);
    assert!((s.x - want).amax() < 1e-12);
    assert!(s.hessian.is_some());
}

#[test]
fn newton_and_bfgs_solve_rosenbrock() {
    let opts = Options::new().with_tol_decrement(1e-20).unwrap().with_max_iterations(200).unwrap();
    let n = newton(&Rosenbrock, &V2::new(-1.2, 1.0), &opts).unwrap();
    let b = bfgs(&Rosenbrock, &V2::new(-1.2, 1.0), &opts).unwrap();
    for s in [n, b] {
        assert_eq!(s.report.termination, Termination::Converged, "{:?}", s.report);
        assert!((s.x - V2::new(1.0, 1.0)).amax() < 1e-6, "{:?}", s.x);
    }
    assert!(b.hessian.is_none());
}

#[test]
fn iteration_limit_is_a_termination_reason() {
    let opts = Options::new().with_max_iterations(2).unwrap();
    let s = newton(&Rosenbrock, &V2::new(-1.2, 1.0), &opts).unwrap();
    assert_eq!(s.report.termination, Termination::MaxIterations);
    assert_eq!(s.report.iterations, 2);
    let s = bfgs(&Rosenbrock, &V2::new(-1.2, 1.0), &opts).unwrap();
    assert_eq!(s.report.termination, Termination::MaxIterations);
    assert_eq!(s.report.iterations, 2);
}

#[test]
fn steps_stay_inside_the_domain() {
    for s in [
        newton(&Barrier, &V2::new(50.0, 0.0), &Options::new()).unwrap(),
        bfgs(&Barrier, &V2::new(50.0, 0.0), &Options::new().with_max_iterations(200).unwrap())
            .unwrap(),
    ] {
        assert_eq!(s.report.termination, Termination::Converged, "{:?}", s.report);
        assert!((s.x - V2::new(1.0, 2.0)).amax() < 1e-4, "{:?}", s.x);
    }
}

#[test]
fn a_useless_direction_stops_the_line_search() {
    let opts = Options::new().with_max_line_search(5).unwrap();
    let s = newton(&Liar, &V2::new(1.0, 1.0), &opts).unwrap();
    assert_eq!(s.report.termination, Termination::LineSearchFailed);
    assert!(s.report.evaluations <= 1 + 5);
    let s = bfgs(&Liar, &V2::new(1.0, 1.0), &opts).unwrap();
    assert_eq!(s.report.termination, Termination::LineSearchFailed);
    assert!(s.report.evaluations <= 1 + 5);
}

#[test]
fn non_finite_derivatives_stop_and_non_finite_starts_are_errors() {
    let s = newton(&NanGradient, &V2::new(1.0, 1.0), &Options::new()).unwrap();
    assert_eq!(s.report.termination, Termination::NonFinite);
    let s = bfgs(&NanGradient, &V2::new(1.0, 1.0), &Options::new()).unwrap();
    assert_eq!(s.report.termination, Termination::NonFinite);
    assert!(newton(&Barrier, &V2::new(-1.0, 0.0), &Options::new()).is_err());
    assert!(bfgs(&Barrier, &V2::new(f64::NAN, 0.0), &Options::new()).is_err());
}

#[test]
fn out_of_range_options_are_refused_by_name() {
    use ratefuse_core::{Error, Reason};
    let o = Options::<f64>::new();
    let name = |r: Result<Options<f64>, Error>| match r {
        Err(Error::InvalidParameter { name, reason }) => (name, reason),
        other => panic!("{other:?}"),
    };
    assert_eq!(name(o.with_armijo(2.0)), ("armijo", Reason::OutOfRange));
    assert_eq!(name(o.with_armijo(0.95)), ("armijo", Reason::OutOfRange));
    assert_eq!(name(o.with_curvature(-1.0)), ("curvature", Reason::OutOfRange));
    assert_eq!(name(o.with_tol_decrement(f64::NAN)), ("tol_decrement", Reason::NotFinite));
    assert_eq!(name(o.with_tol_gradient(-1.0)), ("tol_gradient", Reason::Negative));
    assert_eq!(name(o.with_max_step(0.0)).0, "max_step");
    assert_eq!(name(o.with_max_iterations(0)), ("max_iterations", Reason::Zero));
    assert_eq!(name(o.with_max_line_search(0)), ("max_line_search", Reason::Zero));
    assert_eq!(Options::<f32>::new().with_curvature(0.5).unwrap().curvature(), 0.5);
    let f = ratefuse_core::FitOptions::<f64>::new();
    assert!(f.with_scale_floor_ratio(1.0).is_err() && f.with_scale_floor_ratio(10.0).is_ok());
    assert!(f.with_max_correlation(1.0).is_err() && f.with_max_correlation(0.9).is_ok());
    assert!(f.with_scale_prior(0.0).is_err() && f.with_scale_prior(f64::NAN).is_err());
}

#[test]
fn f32_solvers_converge() {
    struct Q32;
    impl Problem<f32, 1> for Q32 {
        fn value_gradient_hessian(
            &self,
            p: &SVector<f32, 1>,
            g: &mut SVector<f32, 1>,
            h: &mut SMatrix<f32, 1, 1>,
        ) -> f32 {
            let x = p.x;
            g.x = 4.0 * x * x * x - 4.0;
            h.x = 12.0 * x * x;
            x.powi(4) - 4.0 * x
        }
    }
    let s = newton(&Q32, &SVector::<f32, 1>::new(3.0), &Options::new()).unwrap();
    assert_eq!(s.report.termination, Termination::Converged);
    assert!((s.x.x - 1.0).abs() < 1e-5);
    let s = bfgs(&Q32, &SVector::<f32, 1>::new(3.0), &Options::new()).unwrap();
    assert!((s.x.x - 1.0).abs() < 1e-3, "{s:?}");
}
