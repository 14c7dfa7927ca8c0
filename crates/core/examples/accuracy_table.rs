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

fn main() {
    let groups = common::all_checks();
    print!("{HEADER}{}", common::markdown(&groups));
}
