//! Prints `docs/accuracy.md`: the worst error of every kernel function, in `f64` and `f32`,
//! against the mpmath reference vectors of `crates/core/tests/data`.
//!
//! ```text
//! cargo run -p ratefuse-core --example accuracy_table --release > docs/accuracy.md
//! ```
//!
//! The measurements and tolerances are those of `tests/kernel_vectors.rs` (both come from
//! `tests/common/mod.rs`), so a row marked FAIL here is a failing test there.

#[path = "../tests/common/mod.rs"]
mod common;

const HEADER: &str = "\
# Accuracy of the numerical kernel

Made by `cargo run -p ratefuse-core --example accuracy_table --release > docs/accuracy.md`
(from the repository root; the same measurements, against the same tolerances, are the tests
of `crates/core/tests/kernel_vectors.rs`). The references are 50-digit mpmath values at the
exact double inputs, in `crates/core/tests/data/`, made by
`python3 scripts/gen_kernel_vectors.py`; each file's header says what it covers.
The arithmetic is IEEE with the pure-Rust `libm` crate, so these numbers do not depend on the
machine.

Error measures (`|got - ref| / scale`):

- **rel, floor TINY**: `scale = max(|ref|, TINY)` with TINY the smallest normal number of the
  precision (results in the subnormal range are held to an absolute `tol * TINY`). f64 eps =
  2.2e-16, f32 eps = 1.2e-7; the special-function tolerances are 4 to 16 eps.
- **rel to max(1,|ref|)**: for `ln f`, the accuracy a sum of log-likelihood terms needs.
- **normalised**: derivatives in units where they are differences of O(1) moments, relative
  to `max(1, |ref|)`. Uniform + Gaussian: `sigma d_e`, `d_s`, `sigma^2 d_ee`, `sigma d_es`,
  `d_ss` (`s = ln sigma`); mixtures: `c d_e`, `d_l`, `c^2 d_ee`, `c d_el`, `d_ll` with
  `c = lambda min sigma_j` (`l = ln lambda`).
- **/ (eps K)**: mixture rows where two components compete far from both (mixture 7 of
  `mixtures.csv`, 5000 sigma from each of its neighbours): there each exponent
  `-t_j^2 / 2` is known only to `eps t_j^2` and the derivatives only to about `eps K`,
  `K = sum_j r_j (1 - r_j) t_j^2` (the problem's condition number; see
  `tests/common/mod.rs`, `competition`). These rows are held to `16 eps K` instead of the flat
  tolerances; their `ln f` stays on the flat tolerance.

In f32 the special-function rows whose inputs lie outside the f32 range, or whose reference
exceeds `f32::MAX`, are skipped (the count in parentheses); the uniform + Gaussian and
mixture inputs are all f32 numbers.

";

/// The estimators' invariance to the units of their data (issue #18): ranges and measurements
/// of `crates/core/tests/invariance.rs`, written here so that the file is made in one piece.
const INVARIANCE: &str = r"
## Invariance to units and resolution

Every estimator gives the same answer, in standard errors, and takes the same number of solver
iterations whatever the unit of its data. `crates/core/tests/invariance.rs` holds it as
property tests (proptest, fixed seed, 48 cases per property, about 10 s:
`cargo test --release -p ratefuse-core --test integration invariance::`). Each case draws one window from the
model at the reference unit (`k = 0`), re-expresses it at every scale of the range, and fits it
cold (no warm start) and warm (from the cold answer of the window advanced by 5 % of its
length); every scale is compared with the reference.

| estimator | what is scaled | range | windows |
|---|---|---|---|
| `Encoder::estimate_ticks`, `estimate` (float times), `estimate_real` (float angles), `slide_ticks` (first window and the next) | counts, mixture (means, sigmas) and `counts_per_rad` by `2^k` | `k = 0..=30` | N = 32-1000, mixture standard deviation `10 x 2^r` counts, `r = -5..=3` (a third of a count to 80 counts, so `2^30` reaches `8.6e10` counts), rates -2 to 2 rad/s, jittered ticks, random absolute count and tick; `lambda` calibrated, estimated and known |
| the same | times (float times, or the tick period) by `10^k` (the rate taken back by `10^k`) | `k = -6..=6` | the same |
| `Gyro`, `Centripetal` (its acceleration), `Tangential`, `UniformGaussLocation::fit` | samples, half width, bias, scale factor and any given `sigma` by `10^k` | `k = -9..=9` | N = 32-1000, `h = d / sigma` from 0.1 to 10, `|mu| / sigma` below 300; `sigma` calibrated, estimated and known |

Tolerances, against the reference fit: the rate within `1e-3` of its standard error, the
standard error within `1e-3` relative, the iterations within 1, and the same path (the flags).
In `f32` wherever `f32` holds the window: count differences below `2^24` at the reference
resolution (a power-of-two scaling keeps them exact) and the rate's resolution
`|omega| 2^-24` at most 0.01 of its standard error (3 of the 48 encoder cases are skipped by
that rule); the tolerance is then `0.01` standard errors (the `f32` solver's stopping rule,
a squared decrement of `1e-4`) plus four roundings of the rate, `4 |omega| 2^-24`.

**What was mended.** The encoder's frame centred and scaled the time (`(t - tbar) / t_half`) and
measured the line's corrections in units of the pilot's noise scale, but its angle unit was the
count: the solver saw a mixture of standard deviation `10 x 2^k` counts at resolution `2^k`, and
its absolute limits met a different problem at every resolution: chiefly the step cap (10 per
coordinate, in counts: a correction of hundreds of counts to the least-squares pilot took tens
of capped steps, and from a few thousand counts the iteration limit, after which a decrement
above 1 sent the window to the fallback), and also the Levenberg floor
`1e-8 max(1, max H_ii)`, the gradient test `||g|| <= eps`, and the mean `-ln P` per sample of
the inconsistency test (shifted by `ln 2^k`).
Every window is now solved in units of the power of two at or below the mixture's standard
deviation (counts, angles, the mixture, `counts_per_rad` and the informations divided by it
exactly), so the solver sees a mixture of standard deviation in `[1, 2)` at every resolution and
counts times `2^k` give it the same problem; the log-likelihood is still reported in counts.
`estimate_real` did this before only for mixtures outside `[1/16, 16)`; it is now the rule for
every window. The uniform + Gaussian location fit already solved in a frame of the window's own
midrange and half-range, and passed unchanged. Not covered: the count law
(`Encoder::with_counting`), whose cell is one count at every resolution (scaling counts by
`2^k` there changes the model, not only its unit), and the least-squares fallback's `1/12`
floor, which is also in whole counts.

Before and after, cold fits (ticks, `lambda` calibrated: the default) of 200 windows of N = 100
and N = 1000 at 1.3 rad/s, counts and mixture times `2^k` (mixture standard deviation
`10 x 2^k` counts), against `k = 0` (`cargo test --release -p ratefuse-core --test integration
invariance::resolution_table -- --ignored --nocapture`, before on commit 5b5dded with this test file):

| N | k | sd (counts) | before: iterations mean / max | before: at limit / fallback | before: rate diff (SE) / SE diff | after: iterations mean / max | after: rate diff / SE diff |
|---|---|---|---|---|---|---|---|
| 100 | 0 | 10 | 2.83 / 5 | 0 / 0 | reference | 2.83 / 4 | reference |
| 100 | 4 | 160 | 3.28 / 6 | 0 / 0 | 2.7e-7 / 1.8e-4 | 2.83 / 4 | 0 / 0 |
| 100 | 8 | 2 560 | 27.98 / 50 | 19 / 1 | 0.93 / 0.12 | 2.83 / 4 | 0 / 0 |
| 100 | 10 | 10 240 | 47.47 / 50 | 166 / 81 | 2.35 / 0.80 | 2.83 / 4 | 0 / 0 |
| 100 | 12 | 40 960 | 49.74 / 50 | 197 / 137 | 2.71 / 2.24 | 2.83 / 4 | 0 / 0 |
| 100 | 16 | 6.6e5 | 50.00 / 50 | 200 / 156 | 2.82 / 5.81 | 2.83 / 4 | 0 / 0 |
| 100 | 20 | 1.0e7 | 50.00 / 50 | 200 / 159 | 2.82 / 6.70 | 2.83 / 4 | 0 / 0 |
| 100 | 30 | 1.1e10 | 50.00 / 50 | 200 / 159 | 2.82 / 6.77 | 2.83 / 4 | 0 / 0 |
| 1000 | 0 | 10 | 2.14 / 3 | 0 / 0 | reference | 2.14 / 3 | reference |
| 1000 | 4 | 160 | 2.17 / 3 | 0 / 0 | 1.3e-8 / 1.8e-5 | 2.14 / 3 | 0 / 0 |
| 1000 | 8 | 2 560 | 10.49 / 29 | 0 / 0 | 1.4e-8 / 2.0e-5 | 2.14 / 3 | 0 / 0 |
| 1000 | 10 | 10 240 | 34.70 / 50 | 56 / 16 | 1.86 / 0.048 | 2.14 / 3 | 0 / 0 |
| 1000 | 12 | 40 960 | 47.94 / 50 | 181 / 105 | 2.96 / 0.073 | 2.14 / 3 | 0 / 0 |
| 1000 | 16 | 6.6e5 | 50.00 / 50 | 200 / 154 | 3.31 / 0.082 | 2.14 / 3 | 0 / 0 |
| 1000 | 20 | 1.0e7 | 50.00 / 50 | 200 / 157 | 3.33 / 0.082 | 2.14 / 3 | 0 / 0 |
| 1000 | 30 | 1.1e10 | 50.00 / 50 | 200 / 157 | 3.33 / 0.082 | 2.14 / 3 | 0 / 0 |

(the rate and SE differences are the largest over the 200 windows; after the change they are
exactly 0: the solver's iterates are the reference's to the bit.) Before, both encoder
properties failed (shrunk to `n = 32`, resolution 1: 5 iterations against 3 at counts times
`2^6`); the uniform + Gaussian ones passed.
";

fn main() {
    let groups = common::all_checks();
    print!("{HEADER}{}{INVARIANCE}", common::markdown(&groups));
}
