//! Shared by `tests/kernel_vectors.rs` and `examples/accuracy_table.rs`: loads the mpmath
//! reference vectors of `tests/data` (made by `scripts/gen_kernel_vectors.py`), runs the
//! kernel on them in `f64` and `f32`, and keeps the worst error of every function and
//! precision next to its tolerance. The tolerances live here, so the tests and the accuracy
//! table (`docs/accuracy.md`) cannot drift apart.
//!
//! Error measures (`|got - ref| / scale`):
//! - special functions: relative, `scale = max(|ref|, TINY)` (TINY the smallest normal number
//!   of the precision, so results in the subnormal range are held to an absolute error below
//!   `tol * TINY`); `ln_gauss_mass` the same;
//! - `ln f` (both laws): `scale = max(1, |ref|)`, the accuracy a log-likelihood sum needs;
//! - derivatives, in normalised units, `scale = max(1, |ref|)`. Uniform + Gaussian:
//!   `sigma d_e`, `d_s`, `sigma^2 d_ee`, `sigma d_es`, `d_ss`. Each is a difference of moments
//!   of the truncated normal `w` of the module doc (`-E w`, `E w^2 - 1`, `Var w - 1`,
//!   `2 E w - Cov(w, w^2)`, `Var w^2 - 2 E w^2`) whose terms are O(1) (or O(|ref|) in the
//!   tails), so an absolute error of `tol` where the value is near zero is what rounding the
//!   O(1) terms costs; a pure relative measure would demand digits the inputs do not carry
//!   (`d_ee = 0` at the flat top of a wide uniform). Mixtures: the same with the length
//!   `c = lambda * min_j sigma_j`: `c d_e`, `d_l`, `c^2 d_ee`, `c d_el`, `d_ll`;
//! - Fisher information: relative.
#![allow(dead_code)]

use std::fmt::Write as _;
use std::fs;

use ratefuse_core::{GaussMixture, Real, UniformGauss, fisher, special};

/// A parsed CSV file: `#` lines skipped, the first other line names the columns.
pub struct Table {
    pub name: &'static str,
    pub columns: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

impl Table {
    pub fn col(&self, name: &str) -> usize {
        self.columns
            .iter()
            .position(|c| c == name)
            .unwrap_or_else(|| panic!("{}: no column {name}", self.name))
    }
}

/// Loads `tests/data/<name>`.
pub fn load(name: &'static str) -> Table {
    let path = format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let mut lines = text.lines().filter(|l| !l.starts_with('#') && !l.trim().is_empty());
    let columns = lines.next().expect("a header line").split(',').map(String::from).collect();
    let rows = lines.map(|l| l.split(',').map(String::from).collect()).collect();
    Table { name, columns, rows }
}

/// A number as the generator writes it (Python repr, `inf`, `-inf`).
pub fn num(s: &str) -> f64 {
    s.parse().unwrap_or_else(|_| panic!("not a number: {s:?}"))
}

/// The worst error of one function in one precision, against its tolerance.
pub struct Check {
    pub function: String,
    pub precision: &'static str,
    pub measure: &'static str,
    pub tol: f64,
    pub worst: f64,
    pub at: String,
    pub points: usize,
    pub skipped: usize,
}

impl Check {
    pub fn new(
        function: impl Into<String>,
        precision: &'static str,
        measure: &'static str,
    ) -> Self {
        Check {
            function: function.into(),
            precision,
            measure,
            tol: f64::NAN,
            worst: 0.0,
            at: String::new(),
            points: 0,
            skipped: 0,
        }
    }

    pub fn tol(mut self, tol: f64) -> Self {
        self.tol = tol;
        self
    }

    /// Records one error (NaN counts as the worst possible).
    pub fn record(&mut self, err: f64, at: impl FnOnce() -> String) {
        self.points += 1;
        let err = if err.is_nan() { f64::INFINITY } else { err };
        if err > self.worst || self.at.is_empty() {
            self.worst = self.worst.max(err);
            self.at = at();
        }
    }

    pub fn ok(&self) -> bool {
        self.worst <= self.tol
    }
}

/// `|got - want| / max(floor, |want|)`; infinities must match exactly.
pub fn err(got: f64, want: f64, floor: f64) -> f64 {
    if want.is_infinite() || got.is_infinite() {
        return if got == want { 0.0 } else { f64::INFINITY };
    }
    if got.is_nan() || want.is_nan() {
        return f64::INFINITY;
    }
    (got - want).abs() / want.abs().max(floor)
}

/// `true` for `f32`.
pub fn single<T: Real>() -> bool {
    T::EPS.to_f64() > 1e-10
}

fn prec<T: Real>() -> &'static str {
    if single::<T>() { "f32" } else { "f64" }
}

/// `x` converted, if it is exactly representable in `T` (infinities included).
fn exact<T: Real>(x: f64) -> Option<T> {
    let t = T::cst(x);
    (t.to_f64() == x).then_some(t)
}

/// Fails with the list of checks over their tolerance.
pub fn assert_all(checks: &[Check]) {
    let mut msg = String::new();
    for c in checks.iter().filter(|c| !c.ok()) {
        let _ = writeln!(
            msg,
            "{} ({}): worst {:.3e} > tol {:.1e} at {}",
            c.function, c.precision, c.worst, c.tol, c.at
        );
    }
    assert!(msg.is_empty(), "\n{msg}");
    for c in checks {
        assert!(c.points > 0, "{} ({}): no points", c.function, c.precision);
    }
}

// ---------------------------------------------------------------------------------------------
// special functions

/// Tolerance of each special function, in units of the precision's epsilon.
///
/// erf and erfc are libm's (a few ulp is what it documents); erfcx multiplies erfc by an exp of
/// an exactly split square (two more roundings); ln_ndtr, log1mexp and ln_npdf add a log and a
/// product; ln_gauss_mass a log1mexp of a difference of two ln Phi, whose rounding is
/// magnified by up to 1/(1 - e^-0.1) ~ 10 when the two masses nearly cancel (the narrow-branch
/// switch), hence its 16.
fn special_tol_eps(function: &str) -> f64 {
    match function {
        "erf" | "erfc" | "log1mexp" => 4.0,
        "erfcx" | "ln_npdf" | "ln_ndtr" => 8.0,
        "ln_gauss_mass" => 16.0,
        _ => unreachable!("{function}"),
    }
}

fn eval_special<T: Real>(function: &str, x: T, y: T) -> T {
    match function {
        "erf" => special::erf(x),
        "erfc" => special::erfc(x),
        "erfcx" => special::erfcx(x),
        "ln_ndtr" => special::ln_ndtr(x),
        "log1mexp" => special::log1mexp(x),
        "ln_npdf" => special::ln_npdf(x),
        "ln_gauss_mass" => special::ln_gauss_mass(x, y),
        _ => unreachable!("{function}"),
    }
}

pub const SPECIAL: [&str; 7] =
    ["erf", "erfc", "erfcx", "ln_ndtr", "log1mexp", "ln_npdf", "ln_gauss_mass"];

/// One check per special function. In `f32`, rows whose inputs are not `f32` numbers (outside
/// its range) and rows whose reference overflows `f32` are skipped.
pub fn special<T: Real>() -> Vec<Check> {
    let t = load("special.csv");
    let (cf, cx, cy, cr) = (t.col("function"), t.col("x"), t.col("y"), t.col("reference"));
    let tiny = T::TINY.to_f64();
    let mut checks: Vec<Check> = SPECIAL
        .iter()
        .map(|&f| {
            Check::new(f, prec::<T>(), "rel, floor TINY").tol(special_tol_eps(f) * T::EPS.to_f64())
        })
        .collect();
    for row in &t.rows {
        let f = row[cf].as_str();
        let k = SPECIAL.iter().position(|&s| s == f).expect("known function");
        let x = num(&row[cx]);
        let y = if row[cy].is_empty() { 0.0 } else { num(&row[cy]) };
        let want = num(&row[cr]);
        let (Some(xt), Some(yt)) = (exact::<T>(x), exact::<T>(y)) else {
            checks[k].skipped += 1;
            continue;
        };
        if want.is_finite() && want.abs() > T::HUGE.to_f64() {
            checks[k].skipped += 1;
            continue;
        }
        let got = eval_special(f, xt, yt).to_f64();
        checks[k].record(err(got, want, tiny), || {
            if row[cy].is_empty() {
                format!("x = {x:e} (got {got:e}, want {want:e})")
            } else {
                format!("a = {x:e}, b = {y:e} (got {got:e}, want {want:e})")
            }
        });
    }
    checks
}

// ---------------------------------------------------------------------------------------------
// uniform + Gaussian

/// Tolerances: ln f, first derivatives, second derivatives.
fn ug_tols(single: bool) -> [f64; 3] {
    if single { [2e-5, 1e-5, 1e-4] } else { [1e-13, 1e-10, 1e-7] }
}

pub fn uniform_gauss<T: Real>() -> Vec<Check> {
    let t = load("uniform_gauss.csv");
    let idx: Vec<usize> = ["e", "d", "sigma", "ln_f", "d_e", "d_s", "d_ee", "d_es", "d_ss"]
        .iter()
        .map(|c| t.col(c))
        .collect();
    let [tl, t1, t2] = ug_tols(single::<T>());
    let p = prec::<T>();
    let nm = "rel to max(1,|ref|), normalised";
    let mut checks = vec![
        Check::new("UniformGauss::ln_pdf", p, "rel to max(1,|ref|)").tol(tl),
        Check::new("UniformGauss::derivs ln_f", p, "rel to max(1,|ref|)").tol(tl),
        Check::new("UniformGauss::derivs sigma d_e", p, nm).tol(t1),
        Check::new("UniformGauss::derivs d_s", p, nm).tol(t1),
        Check::new("UniformGauss::derivs sigma^2 d_ee", p, nm).tol(t2),
        Check::new("UniformGauss::derivs sigma d_es", p, nm).tol(t2),
        Check::new("UniformGauss::derivs d_ss", p, nm).tol(t2),
    ];
    for row in &t.rows {
        let v: Vec<f64> = idx.iter().map(|&i| num(&row[i])).collect();
        let (e, d, s) = (v[0], v[1], v[2]);
        let (Some(et), Some(dt), Some(st)) = (exact::<T>(e), exact::<T>(d), exact::<T>(s)) else {
            for c in &mut checks {
                c.skipped += 1;
            }
            continue;
        };
        let ug = UniformGauss::new(dt).expect("valid half-width");
        let r = ug.derivs(et, st);
        let lp = ug.ln_pdf(et, st).to_f64();
        let got = [
            lp,
            r.ln_f.to_f64(),
            s * r.d_e.to_f64(),
            r.d_s.to_f64(),
            s * s * r.d_ee.to_f64(),
            s * r.d_es.to_f64(),
            r.d_ss.to_f64(),
        ];
        let want = [v[3], v[3], s * v[4], v[5], s * s * v[6], s * v[7], v[8]];
        for (k, c) in checks.iter_mut().enumerate() {
            c.record(err(got[k], want[k], 1.0), || {
                format!(
                    "h = {:.4e}, z = {:.6e} (e = {e:e}, d = {d:e}, sigma = {s:e}; got {:.6e}, want {:.6e})",
                    d / s,
                    e / s,
                    got[k],
                    want[k]
                )
            });
        }
    }
    checks
}

// ---------------------------------------------------------------------------------------------
// mixtures

/// Capacity of the test mixtures.
pub const CAP: usize = 5;

/// The mixtures of `mixtures.csv` as `(weights, means, sigmas)`.
pub fn mixture_defs() -> Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> {
    let t = load("mixtures.csv");
    let (ci, cw, cm, cs) = (t.col("mixture"), t.col("weight"), t.col("mean"), t.col("sigma"));
    let mut out: Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> = Vec::new();
    for row in &t.rows {
        let id: usize = row[ci].parse().expect("mixture id");
        if out.len() <= id {
            out.resize(id + 1, (Vec::new(), Vec::new(), Vec::new()));
        }
        out[id].0.push(num(&row[cw]));
        out[id].1.push(num(&row[cm]));
        out[id].2.push(num(&row[cs]));
    }
    out
}

pub fn build<T: Real>(def: &(Vec<f64>, Vec<f64>, Vec<f64>)) -> GaussMixture<T, CAP> {
    let conv = |v: &[f64]| v.iter().map(|&x| T::cst(x)).collect::<Vec<T>>();
    GaussMixture::new(&conv(&def.0), &conv(&def.1), &conv(&def.2)).expect("valid mixture")
}

/// Bound on the derivative error over `eps K` where components compete (see [`competition`]).
pub const ILL_TOL: f64 = 16.0;

/// `K = sum_j r_j (1 - r_j) t_j^2` at `x`, with `t_j = (x - mu_j)/sigma_j` and `r_j` the
/// responsibilities (computed here in f64 from the exact inputs).
///
/// The exponent `-t_j^2 / 2` of each component is known to the kernel only to `eps t_j^2` (the
/// offset `x - mu_j` is correct to rounding, and no working-precision evaluation does better),
/// and a responsibility moves by `r_j (1 - r_j)` times an error in its exponent. So where two
/// components compete far from both (mixture 7, 5000 sigma from each), the derivatives, which
/// weigh `k_j` by `r_j`, are known only to about `eps K` relative: the problem's condition
/// number, not the algorithm's error. `K` is 0 wherever one component holds all the weight, in
/// the far tails included.
pub fn competition(def: &(Vec<f64>, Vec<f64>, Vec<f64>), x: f64) -> f64 {
    let (w, m, s) = def;
    let tot: f64 = w.iter().sum();
    let lt: Vec<f64> = (0..w.len())
        .map(|j| {
            let t = (x - m[j]) / s[j];
            (w[j] / tot).ln() - s[j].ln() - 0.5 * t * t
        })
        .collect();
    let mx = lt.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let z: f64 = lt.iter().map(|v| (v - mx).exp()).sum();
    (0..w.len())
        .map(|j| {
            let r = (lt[j] - mx).exp() / z;
            let t = (x - m[j]) / s[j];
            r * (1.0 - r) * t * t
        })
        .sum()
}

fn mix_tols(single: bool) -> [f64; 3] {
    if single { [2e-5, 1e-5, 1e-4] } else { [1e-13, 1e-10, 1e-7] }
}

pub fn mixture<T: Real>() -> Vec<Check> {
    let defs = mixture_defs();
    let t = load("mixture.csv");
    let idx: Vec<usize> = ["mixture", "e", "lambda", "ln_f", "d_e", "d_l", "d_ee", "d_el", "d_ll"]
        .iter()
        .map(|c| t.col(c))
        .collect();
    let [tl, t1, t2] = mix_tols(single::<T>());
    let p = prec::<T>();
    let nm = "rel to max(1,|ref|), normalised";
    let mut checks = vec![
        Check::new("GaussMixture::ln_pdf", p, "rel to max(1,|ref|)").tol(tl),
        Check::new("GaussMixture::derivs ln_f", p, "rel to max(1,|ref|)").tol(tl),
        Check::new("GaussMixture::derivs c d_e", p, nm).tol(t1),
        Check::new("GaussMixture::derivs d_l", p, nm).tol(t1),
        Check::new("GaussMixture::derivs c^2 d_ee", p, nm).tol(t2),
        Check::new("GaussMixture::derivs c d_el", p, nm).tol(t2),
        Check::new("GaussMixture::derivs d_ll", p, nm).tol(t2),
        Check::new("GaussMixture::ln_g_derivs (lambda = 1)", p, "worst of the three, as above")
            .tol(t2),
        Check::new(
            "GaussMixture::derivs, rows where far components compete",
            p,
            "worst of the five (normalised) / (eps K)",
        )
        .tol(ILL_TOL),
    ];
    let mixes: Vec<GaussMixture<T, CAP>> = defs.iter().map(build).collect();
    for row in &t.rows {
        let id: usize = row[idx[0]].parse().expect("mixture id");
        let v: Vec<f64> = idx[1..].iter().map(|&i| num(&row[i])).collect();
        let (e, lam) = (v[0], v[1]);
        let (Some(et), Some(lt)) = (exact::<T>(e), exact::<T>(lam)) else {
            for c in &mut checks {
                c.skipped += 1;
            }
            continue;
        };
        let m = &mixes[id];
        let smin = defs[id].2.iter().copied().fold(f64::INFINITY, f64::min);
        let c = lam * smin;
        let r = m.derivs(et, lt);
        let got = [
            m.ln_pdf(et, lt).to_f64(),
            r.ln_f.to_f64(),
            c * r.d_e.to_f64(),
            r.d_l.to_f64(),
            c * c * r.d_ee.to_f64(),
            c * r.d_el.to_f64(),
            r.d_ll.to_f64(),
        ];
        let want = [v[2], v[2], c * v[3], v[4], c * c * v[5], c * v[6], v[7]];
        let at = |k: usize| {
            format!(
                "mixture {id}, e = {e:e}, lambda = {lam:e} (got {:.6e}, want {:.6e})",
                got[k], want[k]
            )
        };
        let kc = competition(&defs[id], e / lam);
        let eps = T::EPS.to_f64();
        if eps * kc <= t1 / 10.0 {
            for (k, ch) in checks.iter_mut().take(7).enumerate() {
                ch.record(err(got[k], want[k], 1.0), || at(k));
            }
        } else {
            // ln f stays on the flat tolerance: its error is eps |ln f| however the
            // responsibilities fall
            checks[0].record(err(got[0], want[0], 1.0), || at(0));
            checks[1].record(err(got[1], want[1], 1.0), || at(1));
            let worst = (2..7).map(|k| err(got[k], want[k], 1.0)).fold(0.0, f64::max);
            checks[8].record(worst / (eps * kc), || {
                format!("mixture {id}, e = {e:e}, lambda = {lam:e} (K = {kc:.3e})")
            });
        }
        if lam == 1.0 {
            let (lg, g1, g2) = m.ln_g_derivs(et);
            let errs = [
                err(lg.to_f64(), v[2], 1.0),
                err(smin * g1.to_f64(), smin * v[3], 1.0),
                err(smin * smin * g2.to_f64(), smin * smin * v[5], 1.0),
            ];
            let worst = errs.iter().copied().fold(0.0, f64::max);
            checks[7].record(worst, || format!("mixture {id}, x = {e:e}"));
        }
    }
    checks
}

// ---------------------------------------------------------------------------------------------
// Fisher information

/// METHOD.md section 6: J(h) to the five significant digits given there.
pub const METHOD_J: [(f64, f64); 5] =
    [(0.01, 0.99997), (0.1, 0.99668), (1.0, 0.75082), (10.0, 0.090320), (100.0, 0.0090320)];
/// METHOD.md: `h J(h) -> 0.903197` for large h.
pub const H_J_LIMIT: f64 = 0.903197;

pub fn fisher<T: Real>() -> Vec<Check> {
    let t = load("fisher.csv");
    let (ck, cp, cr) = (t.col("kind"), t.col("param"), t.col("reference"));
    let p = prec::<T>();
    let single = single::<T>();
    let tol_j = if single { 1e-5 } else { 1e-10 };
    let mut j = Check::new("fisher::uniform_gauss_location J(h)", p, "rel").tol(tol_j);
    let mut mix = Check::new("fisher::mixture_location", p, "rel").tol(tol_j);
    let defs = mixture_defs();
    for row in &t.rows {
        let want = num(&row[cr]);
        match row[ck].as_str() {
            "uniform_gauss" => {
                let h = num(&row[cp]);
                let Some(ht) = exact::<T>(h) else {
                    j.skipped += 1;
                    continue;
                };
                let got = fisher::uniform_gauss_location(ht).to_f64();
                j.record(err(got, want, 0.0), || {
                    format!("h = {h:.4e} (got {got:.12e}, want {want:.12e})")
                });
            }
            "mixture" => {
                let id: usize = row[cp].parse().expect("mixture id");
                let m = build::<T>(&defs[id]);
                let got = fisher::mixture_location(&m).to_f64();
                mix.record(err(got, want, 0.0), || {
                    format!("mixture {id} (got {got:.12e}, want {want:.12e})")
                });
            }
            other => panic!("unknown kind {other}"),
        }
    }
    // METHOD.md's values, to their 5 significant digits
    let mut md =
        Check::new("J(h) vs METHOD.md (0.01, 0.1, 1, 10, 100)", p, "digits differ").tol(0.0);
    for (h, want) in METHOD_J {
        let got = fisher::uniform_gauss_location(T::cst(h)).to_f64();
        let scale = 10f64.powi(4 - want.log10().floor() as i32);
        let e = ((got * scale).round() - (want * scale).round()).abs();
        md.record(e, || format!("h = {h} (got {got:.7e}, METHOD.md {want})"));
    }
    // h J(h) -> 0.903197: within half a unit of its 6th digit, plus J's own tolerance (the
    // true h J(1e4) is 0.90319729, so f32 with its 1e-6 has no room without the second term)
    let mut lim = Check::new("h J(h) -> 0.903197 (h = 1e3, 1e4)", p, "abs").tol(5e-7 + tol_j);
    for h in [1e3, 1e4] {
        let got = h * fisher::uniform_gauss_location(T::cst(h)).to_f64();
        lim.record((got - H_J_LIMIT).abs(), || format!("h = {h:e} (h J = {got:.9})"));
    }
    vec![j, md, lim, mix]
}

// ---------------------------------------------------------------------------------------------
// the table

pub fn all_checks() -> Vec<(&'static str, Vec<Check>)> {
    let mut out = Vec::new();
    let mut s = special::<f64>();
    s.extend(special::<f32>());
    out.push(("Special functions (`special`)", s));
    let mut u = uniform_gauss::<f64>();
    u.extend(uniform_gauss::<f32>());
    out.push(("Uniform + Gaussian law (`UniformGauss`)", u));
    let mut m = mixture::<f64>();
    m.extend(mixture::<f32>());
    out.push(("Gaussian mixture (`GaussMixture`)", m));
    let mut f = fisher::<f64>();
    f.extend(fisher::<f32>());
    out.push(("Fisher information (`fisher`)", f));
    out
}

pub fn markdown(groups: &[(&'static str, Vec<Check>)]) -> String {
    let mut s = String::new();
    for (title, checks) in groups {
        let _ = writeln!(s, "## {title}\n");
        let _ = writeln!(
            s,
            "| function | prec | error measure | tolerance | worst error | where | points (skipped) |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|---|");
        for c in checks {
            let skipped = if c.skipped > 0 {
                format!("{} ({})", c.points, c.skipped)
            } else {
                c.points.to_string()
            };
            let cell = |t: &str| t.replace('|', "\\|");
            let _ = writeln!(
                s,
                "| {} | {} | {} | {:.1e} | {:.2e}{} | {} | {} |",
                cell(&c.function),
                c.precision,
                cell(c.measure),
                c.tol,
                c.worst,
                if c.ok() { "" } else { " **FAIL**" },
                cell(&c.at),
                skipped
            );
        }
        let _ = writeln!(s);
    }
    s
}
