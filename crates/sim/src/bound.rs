//! The Cramér-Rao bound of the simulated readings themselves: quantised Gaussian outputs.
//!
//! Every sensor of the simulator rounds a Gaussian reading to its output grid, so a reading
//! `k q` has probability `p_k(mu) = Phi((k q + d - mu)/sigma) - Phi((k q - d - mu)/sigma)`
//! (`d = q/2`), which is `2d` times the uniform + Gaussian density at `e = k q - mu`
//! (METHOD.md section 6). The Fisher information of one reading about its mean is
//!
//! ```text
//! I_q(mu) = sum_k p_k(mu) (d ln f(k q - mu) / de)^2
//! ```
//!
//! which depends on where `mu` sits on the grid (large near a cell edge, small mid-cell when
//! `sigma << q`); the law's own `J(d/sigma)/sigma^2` is its average over `mu`. For a rate the
//! bound is `1 / (M^2 sum_i I_q(mu_i))` (gyro: `mu = M omega + b`; centripetal: the same with
//! the chain factor `2 omega R`); for the encoder's line `(theta0, omega)` it is the
//! `omega`-element of the inverse of `sum_i I_q(mu_i) [1, t_i; t_i, t_i^2] K^2`. These are the
//! bounds with the noise known, which are lower than (or equal to) those with it estimated:
//! still valid lower bounds. They are exact for the random-only scenario's readings.

use ratefuse_core::UniformGauss;

/// `I_q(mu)` for readings on the grid `k q` with Gaussian noise `sigma` (per unit of `mu`^2).
pub fn quantised_information(mu: f64, q: f64, sigma: f64) -> f64 {
    let Ok(ug) = UniformGauss::new(0.5 * q) else { return f64::NAN };
    if !(sigma > 0.0) || !mu.is_finite() {
        return f64::NAN;
    }
    let reach = (8.0 * sigma / q).ceil() + 1.0;
    let centre = (mu / q).round();
    let mut info = 0.0;
    let mut k = centre - reach;
    while k <= centre + reach {
        let d = ug.derivs(k * q - mu, sigma);
        info += (d.ln_f + q.ln()).exp() * d.d_e * d.d_e;
        k += 1.0;
    }
    info
}

/// The bound on the rate from `n` readings of constant mean `mu`, scale factor `m` on the rate.
pub fn location_bound(mu: f64, q: f64, sigma: f64, n: usize, m: f64) -> f64 {
    1.0 / (n as f64 * quantised_information(mu, q, sigma) * m * m)
}

/// The bound on the slope of a line through quantised readings: `mu_i` in grid units of `q`,
/// times `t_i`, and `k` output units per unit of slope.
pub fn line_bound(mu: &[f64], t: &[f64], q: f64, sigma: f64, k: f64) -> f64 {
    let (mut a, mut b, mut c) = (0.0, 0.0, 0.0);
    let t0 = t.first().copied().unwrap_or(0.0);
    for (&m, &ti) in mu.iter().zip(t) {
        let i = quantised_information(m, q, sigma);
        let dt = ti - t0;
        a += i;
        b += i * dt;
        c += i * dt * dt;
    }
    let det = a * c - b * b;
    a / det / (k * k)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fine_grid_is_the_gaussian_information() {
        // q << sigma: quantisation costs (almost) nothing, I -> 1/sigma^2
        let i = quantised_information(0.3, 0.01, 1.0);
        assert!((i - 1.0).abs() < 1e-3, "{i}");
    }

    #[test]
    fn average_over_the_cell_is_the_law_information() {
        // the mean of I_q over a cell equals J(d/sigma)/sigma^2 of the uniform+Gaussian law
        let (q, s) = (1.0, 0.2);
        let n = 2000_u32;
        let nf = f64::from(n);
        let mean: f64 =
            (0..n).map(|i| quantised_information((f64::from(i) + 0.5) / nf, q, s)).sum::<f64>()
                / nf;
        let j = ratefuse_core::fisher::uniform_gauss_location(0.5 * q / s) / (s * s);
        assert!((mean / j - 1.0).abs() < 2e-3, "{mean} {j}");
    }
}
