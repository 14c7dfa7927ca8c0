//! Shared by the count examples (`count_efficiency`, `small_window_coverage`): the exact
//! information of one whole count about its mean.

/// The standard normal density.
pub fn phi(x: f64) -> f64 {
    (-0.5 * x * x).exp() / (2.0 * std::f64::consts::PI).sqrt()
}

/// The standard normal distribution function.
pub fn cdf(x: f64) -> f64 {
    0.5 * libm::erfc(-x / std::f64::consts::SQRT_2)
}

/// Information of one count about its mean `m` (counts^-2) at continuous noise `sigma`:
/// `sum_c (phi(a_c) - phi(b_c))^2 / (sigma^2 (Phi(b_c) - Phi(a_c)))`, `a_c, b_c = (c -+ 1/2 - m)
/// / sigma`.
pub fn count_information(m: f64, sigma: f64) -> f64 {
    let lo = (m - 10.0 * sigma - 2.0).floor() as i64;
    let hi = (m + 10.0 * sigma + 2.0).ceil() as i64;
    (lo..=hi)
        .map(|c| {
            let (a, b) = ((c as f64 - 0.5 - m) / sigma, (c as f64 + 0.5 - m) / sigma);
            let p = cdf(b) - cdf(a);
            let d = phi(a) - phi(b);
            if p > 1e-300 { d * d / (sigma * sigma * p) } else { 0.0 }
        })
        .sum()
}
