"""ratefuse's gyro and encoder fits beside scipy.optimize.minimize(method="BFGS") (issue #8).

    python python/benchmarks/bench_scipy.py [--quick] [--markdown] [--seed N]

Both sides get IDENTICAL data and maximise the same likelihood:

- gyro: ``y = M omega + b + e``, ``e ~ uniform(-d, d) + N(0, sigma^2)``, over ``(omega, ln sigma)``,
  ``f(e) = [Phi((e + d)/sigma) - Phi((e - d)/sigma)] / (2d)``. Continuous data draw ``e``;
  quantised data round the sensor's reading before quantisation, ``M omega + b + N(0, sigma^2)``,
  to the nearest multiple of the step ``2d`` (a digital gyro: for that output the law above is
  the exact likelihood, crates/sim/src/digital.rs).
- encoder: integer counts ``c = theta0 + K omega t + lambda e``, ``e`` from a calibrated
  Gaussian mixture ``g`` (``f(e) = g(e / lambda) / lambda``), over ``(theta0, omega, ln lambda)``.

The scipy side is written as a competent user would: vectorised numpy, the analytic gradient
(``jac=True``, value and gradient from one pass), the data in natural units of the problem
(the gyro's outputs centred on their midrange and in units of ``d``; the encoder's counts
relative to the first one and its times centred and in units of half the window), the same
pilot as ratefuse (sample mean and the moment estimate of ``sigma``, or the midrange and
``sigma`` from the mean overshoot of the step; the
least-squares line and the residual scale for the encoder) and scipy's default tolerances:
``gtol=1e-5`` on the inf-norm of the gradient of the summed negative log-likelihood, Wolfe line
search with ``c1=1e-4``, ``c2=0.9``, ``maxiter=200 * len(x0)``, ``xrtol=0``. The gyro density
is evaluated in logs with ``scipy.special.log_ndtr`` on the upper tails of ``|e| -+ d``:
``ln f = ln Q(alpha) + ln(1 - exp(ln Q(beta) - ln Q(alpha))) - ln 2d``.

Timing: ``time.perf_counter`` around a loop over the windows (Python's garbage collector off
inside the loop, as ``timeit`` does), divided by the number of windows; one untimed pass
first (warm-up, and the answers compared); the median over the repeats. Each repeat times
``fit_gyro``/``fit_encoder`` (one call per window), the batched form (one call for all the
batch's windows) and scipy (one ``minimize`` per window) in turn. Windows where ratefuse
takes a closed-form fallback (the joint ML does not exist: a collapsed noise scale or a ridge)
are not a solver comparison and are dropped before timing; the table says how many. The
answers are compared as ``|rate_ratefuse - rate_scipy| / std_err_ratefuse``; they should agree
to ``AGREEMENT_SE`` (scipy's gtol corresponds to far less than that in these units).

Nothing here asserts a time (python/tests/test_benchmarks.py checks the answers only).
"""

from __future__ import annotations

import argparse
import gc
import math
import os
import platform
import statistics
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy  # type: ignore[import-untyped]
from numpy.typing import NDArray
from scipy import optimize, special

import ratefuse as rf

FloatArray = NDArray[np.float64]

#: Largest accepted ``|rate_ratefuse - rate_scipy| / std_err`` (in ratefuse's standard errors).
AGREEMENT_SE = 1e-3

LN2 = math.log(2.0)
LN_SQRT_2PI = 0.5 * math.log(2.0 * math.pi)

# gyro: output in rad/s (scale factor near 1), half-step d, bias b
GYRO_D = 6e-5
GYRO_M = 1.0015
GYRO_B = -3.1e-4

# encoder: 2^20 counts per revolution, the two-component mixture (counts) of the simulator's
# calibration (ratefuse.study_calibration().encoder, rounded), sampled at 10 kHz with jitter
ENC_K = 2.0**20 / (2.0 * math.pi)
ENC_WEIGHTS = (0.536, 0.464)
ENC_MEANS = (-0.2497, 0.2889)
ENC_SIGMAS = (0.3231, 0.3043)
ENC_RATE_HZ = 1.0e4

#: The issue's targets: (case, N, form, least ratio ratefuse / scipy per window).
TARGETS: tuple[tuple[str, int, str, float], ...] = (
    ("gyro continuous", 128, "fit", 50.0),
    ("gyro continuous", 1000, "fit", 10.0),
    ("gyro quantised", 128, "batch", 500.0),
)


@dataclass(frozen=True)
class Config:
    """How much to run: windows fitted one by one (and by scipy), windows per batch, repeats."""

    windows: int
    batch_small: int
    batch_large: int
    repeats: int

    @staticmethod
    def full() -> Config:
        return Config(windows=100, batch_small=1000, batch_large=200, repeats=9)

    @staticmethod
    def quick() -> Config:
        return Config(windows=4, batch_small=16, batch_large=8, repeats=2)

    def batch(self, n: int) -> int:
        return self.batch_small if n <= 128 else self.batch_large


@dataclass
class Row:
    """One case: timings (µs per window, medians over repeats) and the answers' agreement."""

    case: str
    n: int
    h: float | None
    windows: int
    batch_windows: int
    rf_fit_us: float
    rf_batch_us: float
    scipy_us: float
    max_diff_se: float
    batch_equals_fit: bool
    excluded: int
    generated: int
    scipy_nit: float
    scipy_nfev: float
    rf_iterations: float
    rf_not_converged: int
    scipy_failed: list[str] = field(default_factory=list)
    scipy_variant: str = ""

    @property
    def ratio_fit(self) -> float:
        return self.scipy_us / self.rf_fit_us

    @property
    def ratio_batch(self) -> float:
        return self.scipy_us / self.rf_batch_us

    @property
    def label(self) -> str:
        s = self.case
        if self.h is not None:
            s += f", h={self.h:g}"
        if self.scipy_variant:
            s += f" ({self.scipy_variant})"
        return s


@dataclass(frozen=True)
class Fit:
    """A scipy answer."""

    rate: float
    nit: int
    nfev: int
    success: bool
    message: str


# ----------------------------------------------------------------------------------------------
# data


def gyro_windows(
    rng: np.random.Generator, n: int, windows: int, h: float, quantised: bool
) -> FloatArray:
    """``windows`` rows of ``n`` gyro outputs at ``d/sigma = h``, each at its own rate."""
    sigma = GYRO_D / h
    omega = rng.uniform(0.05, 2.0, (windows, 1))
    reading = GYRO_M * omega + GYRO_B + sigma * rng.standard_normal((windows, n))
    if quantised:
        step = 2.0 * GYRO_D
        return np.round(reading / step) * step
    return reading + rng.uniform(-GYRO_D, GYRO_D, (windows, n))


def encoder_windows(
    rng: np.random.Generator, n: int, windows: int
) -> tuple[FloatArray, NDArray[np.int64]]:
    """``windows`` rows of ``n`` timestamps (s) and absolute integer counts."""
    period = 1.0 / ENC_RATE_HZ
    start = rng.uniform(0.0, 100.0, (windows, 1))
    jitter = rng.uniform(-0.1, 0.1, (windows, n)) * period
    t = start + np.arange(n) * period + jitter
    omega = rng.uniform(0.5, 3.0, (windows, 1))
    theta0 = rng.integers(0, 2**31, (windows, 1)).astype(np.float64)
    comp = rng.choice(len(ENC_WEIGHTS), (windows, n), p=ENC_WEIGHTS)
    e = rng.normal(np.take(ENC_MEANS, comp), np.take(ENC_SIGMAS, comp))
    counts = np.round(theta0 + ENC_K * omega * (t - start) + e).astype(np.int64)
    return t, counts


# ----------------------------------------------------------------------------------------------
# the scipy side


def ug_nll_grad(p: FloatArray, x: FloatArray, w: FloatArray | None) -> tuple[float, FloatArray]:
    """Minus the log-likelihood of ``x`` (units of ``d``: half-width 1) at ``(m, ln sigma)``, and
    its gradient; ``w`` counts repeated values (``None``: one sample each)."""
    m, ls = p
    inv = np.exp(-ls)
    e = x - m
    u = np.abs(e)
    alpha = (u - 1.0) * inv
    beta = (u + 1.0) * inv
    lqa = special.log_ndtr(-alpha)
    lqb = special.log_ndtr(-beta)
    delta = lqb - lqa
    l1 = np.where(delta > -LN2, np.log(-np.expm1(delta)), np.log1p(-np.exp(delta)))
    lnp = lqa + l1
    ra = np.exp(-0.5 * alpha * alpha - LN_SQRT_2PI - lnp)
    rb = np.exp(-0.5 * beta * beta - LN_SQRT_2PI - lnp)
    d_e = np.sign(e) * (rb - ra) * inv  # d ln f / de
    d_s = alpha * ra - beta * rb  # d ln f / d ln sigma
    if w is None:
        f = -float(lnp.sum()) + x.size * LN2
        g = np.array([d_e.sum(), -d_s.sum()])
    else:
        f = -float(w @ lnp) + float(w.sum()) * LN2
        g = np.array([w @ d_e, -(w @ d_s)])
    return f, g


def ug_pilot(x: FloatArray, w: FloatArray | None, half_range: float, n: int) -> FloatArray:
    """ratefuse's standard start in the scipy frame (centred on the midrange, units of d)."""
    if w is None:
        mean = float(x.mean())
        var = float(np.mean((x - mean) ** 2))
    else:
        mean = float(w @ x) / n
        var = float(w @ (x - mean) ** 2) / n
    excess = var - 1.0 / 3.0
    if excess > 1.0 / 9.0:
        m0, s0 = mean, math.sqrt(excess)
    else:
        # the uniform part dominates: the midrange, sigma from the mean overshoot of the step,
        # E[(|e| - d)+] = sigma^2 / (4 d) (location.rs, Pilot::new)
        spacing = 2.0 / (n + 1)
        over = np.maximum(np.abs(x) - 1.0, 0.0)
        mean_over = float(over.mean()) if w is None else float(w @ over) / n
        s2 = 4.0 * mean_over
        s0 = math.sqrt(s2) if s2 > 0.0 else max(half_range - 1.0 + spacing, spacing)
        m0, s0 = 0.0, max(s0, spacing)
    return np.array([m0, max(math.log(s0), math.log(2e-4))])


def scipy_fit_gyro(y: FloatArray, grouped: bool = False) -> Fit:
    """The gyro's rate by scipy BFGS; ``grouped`` sums once per distinct value (np.unique)."""
    lo, hi = float(y.min()), float(y.max())
    c = 0.5 * (lo + hi)
    x = (y - c) / GYRO_D
    w: FloatArray | None = None
    if grouped:
        x, counts = np.unique(x, return_counts=True)
        w = counts.astype(np.float64)
    x0 = ug_pilot(x, w, 0.5 * (hi - lo) / GYRO_D, y.size)
    with np.errstate(all="ignore"):
        res = optimize.minimize(ug_nll_grad, x0, args=(x, w), jac=True, method="BFGS")
    mu = c + GYRO_D * float(res.x[0])
    return Fit(
        (mu - GYRO_B) / GYRO_M,
        int(res.nit),
        int(res.nfev),
        bool(res.success),
        res.message,
    )


@dataclass(frozen=True)
class Mixture:
    """The mixture's constants for the scipy likelihood."""

    ln_norm: FloatArray
    means: FloatArray
    inv_var: FloatArray
    mean: float
    sd: float

    @staticmethod
    def of(weights: Sequence[float], means: Sequence[float], sigmas: Sequence[float]) -> Mixture:
        w, mu, s = np.asarray(weights), np.asarray(means), np.asarray(sigmas)
        mean = float(w @ mu)
        var = float(w @ (s * s + (mu - mean) ** 2))
        return Mixture(np.log(w) - np.log(s) - LN_SQRT_2PI, mu, 1.0 / (s * s), mean, math.sqrt(var))


def mix_nll_grad(
    p: FloatArray, tau: FloatArray, cr: FloatArray, mix: Mixture
) -> tuple[float, FloatArray]:
    """Minus the log-likelihood of counts ``cr = a + b tau + lambda e`` at ``(a, b, ln lambda)``
    (log-sum-exp over the components), and its gradient."""
    a, b, ll = p
    inv_l = np.exp(-ll)
    x = (cr - a - b * tau) * inv_l
    dx = x[:, None] - mix.means
    k = dx * mix.inv_var
    lt = mix.ln_norm - 0.5 * dx * k
    mx = lt.max(axis=1)
    ex = np.exp(lt - mx[:, None])
    s = ex.sum(axis=1)
    lng = mx + np.log(s)
    gp = -(ex * k).sum(axis=1) / s  # (ln g)'(x)
    n = x.size
    f = -float(lng.sum()) + n * float(ll)
    g = np.array([gp.sum() * inv_l, (tau @ gp) * inv_l, n + x @ gp])
    return f, g


def scipy_fit_encoder(t: FloatArray, c: NDArray[np.int64], mix: Mixture) -> Fit:
    """The encoder's rate by scipy BFGS, from ratefuse's pilot (least squares)."""
    tr = t - t[0]
    t_half = 0.5 * float(tr[-1])
    tau = (tr - tr.mean()) / t_half
    cr = (c - c[0]).astype(np.float64)
    a_ls = float(cr.mean())
    b_ls = float(tau @ (cr - a_ls)) / float(tau @ tau)
    resid = cr - a_ls - b_ls * tau
    lam0 = math.sqrt(float(resid @ resid) / (cr.size - 2)) / mix.sd
    x0 = np.array([a_ls - lam0 * mix.mean, b_ls, math.log(lam0)])
    with np.errstate(all="ignore"):
        res = optimize.minimize(mix_nll_grad, x0, args=(tau, cr, mix), jac=True, method="BFGS")
    rate = float(res.x[1]) / t_half / ENC_K
    return Fit(rate, int(res.nit), int(res.nfev), bool(res.success), res.message)


# ----------------------------------------------------------------------------------------------
# timing


def per_window_us(run: Callable[[], object], windows: int) -> float:
    """Microseconds per window of one call of ``run`` (the garbage collector off inside)."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        t0 = time.perf_counter()
        run()
        t1 = time.perf_counter()
    finally:
        if enabled:
            gc.enable()
    return (t1 - t0) / windows * 1e6


@dataclass
class Timings:
    fit: list[float] = field(default_factory=list)
    batch: list[float] = field(default_factory=list)
    scipy: list[float] = field(default_factory=list)


def time_case(
    repeats: int,
    windows: int,
    batch_windows: int,
    fit_all: Callable[[], object],
    batch_all: Callable[[], object],
    scipy_all: Callable[[], object],
) -> tuple[float, float, float]:
    """Median µs per window of the three forms, interleaved repeat by repeat."""
    tm = Timings()
    for _ in range(repeats):
        tm.fit.append(per_window_us(fit_all, windows))
        tm.batch.append(per_window_us(batch_all, batch_windows))
        tm.scipy.append(per_window_us(scipy_all, windows))
    return (
        statistics.median(tm.fit),
        statistics.median(tm.batch),
        statistics.median(tm.scipy),
    )


def failures(fits: Sequence[Fit]) -> list[str]:
    """scipy's messages for the solves it did not call a success, with their counts."""
    msgs: dict[str, int] = {}
    for f in fits:
        if not f.success:
            msgs[f.message] = msgs.get(f.message, 0) + 1
    return [f"{k}: {v}" for k, v in sorted(msgs.items())]


# ----------------------------------------------------------------------------------------------
# cases


def measure(
    cfg: Config,
    case: str,
    n: int,
    h: float | None,
    counts: tuple[int, int, int, int],
    forms: tuple[
        Callable[[], Sequence[rf.RateEstimate]],
        Callable[[], rf.BatchEstimate],
        Callable[[], Sequence[Fit]],
    ],
    variant: str = "",
) -> Row:
    """One case's row: an untimed pass of the three forms (warm-up, and the answers compared),
    then the timing; ``counts`` is (windows, batch windows, windows excluded, windows drawn)."""
    windows, batch_windows, excluded, generated = counts
    fit_all, batch_all, scipy_all = forms
    ests, batch, fits = fit_all(), batch_all(), scipy_all()
    t_fit, t_batch, t_scipy = time_case(
        cfg.repeats, windows, batch_windows, fit_all, batch_all, scipy_all
    )
    diff = max(abs(e.rate - f.rate) / e.std_err for e, f in zip(ests, fits))
    same = all(
        batch.rate[i] == e.rate and batch.std_err[i] == e.std_err for i, e in enumerate(ests)
    )
    return Row(
        case=case,
        n=n,
        h=h,
        windows=windows,
        batch_windows=batch_windows,
        rf_fit_us=t_fit,
        rf_batch_us=t_batch,
        scipy_us=t_scipy,
        max_diff_se=diff,
        batch_equals_fit=same,
        excluded=excluded,
        generated=generated,
        scipy_nit=statistics.median(f.nit for f in fits),
        scipy_nfev=statistics.median(f.nfev for f in fits),
        rf_iterations=statistics.median(e.iterations for e in ests),
        rf_not_converged=sum(not e.converged for e in ests),
        scipy_failed=failures(fits),
        scipy_variant=variant,
    )


def gyro_case(
    cfg: Config,
    seed: int,
    n: int,
    h: float,
    quantised: bool,
    grouped_scipy: bool = False,
) -> Row:
    """One gyro case: fit_gyro and fit_gyro_batch against scipy BFGS on the same windows."""
    rng = np.random.default_rng([seed, n, round(100 * h), int(quantised)])
    batch_windows = cfg.batch(n)
    # draw extra windows, so that those where ratefuse falls back can be dropped
    generated = batch_windows + batch_windows // 4 + 8
    pool = gyro_windows(rng, n, generated, h, quantised)
    screen = rf.fit_gyro_batch(pool, GYRO_D, GYRO_M, GYRO_B)
    solved = screen.sigma > 0  # sigma = 0: a closed-form fallback, no solve
    y = np.ascontiguousarray(pool[solved][:batch_windows])
    batch_windows = y.shape[0]
    windows = min(cfg.windows, batch_windows)
    rows = [np.ascontiguousarray(r) for r in y[:windows]]

    def fit_all() -> list[rf.RateEstimate]:
        return [rf.fit_gyro(r, GYRO_D, GYRO_M, GYRO_B) for r in rows]

    def batch_all() -> rf.BatchEstimate:
        return rf.fit_gyro_batch(y, GYRO_D, GYRO_M, GYRO_B)

    def scipy_all() -> list[Fit]:
        return [scipy_fit_gyro(r, grouped_scipy) for r in rows]

    return measure(
        cfg,
        "gyro quantised" if quantised else "gyro continuous",
        n,
        h,
        (windows, batch_windows, int(np.count_nonzero(~solved)), generated),
        (fit_all, batch_all, scipy_all),
        variant="scipy on np.unique groups" if grouped_scipy else "",
    )


def encoder_case(cfg: Config, seed: int, n: int) -> Row:
    """One encoder case: fit_encoder and fit_encoder_batch against scipy BFGS."""
    rng = np.random.default_rng([seed, n, 7])
    batch_windows = cfg.batch(n)
    generated = batch_windows + batch_windows // 4 + 8
    t_pool, c_pool = encoder_windows(rng, n, generated)
    mixture = rf.GaussMixture(ENC_WEIGHTS, ENC_MEANS, ENC_SIGMAS)
    mix = Mixture.of(ENC_WEIGHTS, ENC_MEANS, ENC_SIGMAS)
    # scale=None: lambda estimated only, so a fallback (least squares) shows as lambda = 0
    screen = rf.fit_encoder_batch(t_pool, c_pool, mixture, ENC_K, scale=None)
    solved = screen.sigma > 0
    t = np.ascontiguousarray(t_pool[solved][:batch_windows])
    c = np.ascontiguousarray(c_pool[solved][:batch_windows])
    batch_windows = t.shape[0]
    windows = min(cfg.windows, batch_windows)
    rows = [(np.ascontiguousarray(t[i]), np.ascontiguousarray(c[i])) for i in range(windows)]

    def fit_all() -> list[rf.EncoderEstimate]:
        return [rf.fit_encoder(ti, ci, mixture, ENC_K, scale=None) for ti, ci in rows]

    def batch_all() -> rf.BatchEstimate:
        return rf.fit_encoder_batch(t, c, mixture, ENC_K, scale=None)

    def scipy_all() -> list[Fit]:
        return [scipy_fit_encoder(ti, ci, mix) for ti, ci in rows]

    return measure(
        cfg,
        "encoder",
        n,
        None,
        (windows, batch_windows, int(np.count_nonzero(~solved)), generated),
        (fit_all, batch_all, scipy_all),
    )


CaseFn = Callable[[Config, int], Row]

#: Every case, in the table's order.
CASES: tuple[tuple[str, CaseFn], ...] = (
    ("gyro continuous N=128 h=1", lambda c, s: gyro_case(c, s, 128, 1.0, False)),
    ("gyro continuous N=128 h=10", lambda c, s: gyro_case(c, s, 128, 10.0, False)),
    ("gyro continuous N=1000 h=1", lambda c, s: gyro_case(c, s, 1000, 1.0, False)),
    ("gyro continuous N=1000 h=10", lambda c, s: gyro_case(c, s, 1000, 10.0, False)),
    ("gyro quantised N=128 h=1", lambda c, s: gyro_case(c, s, 128, 1.0, True)),
    (
        "gyro quantised N=128 h=1 grouped",
        lambda c, s: gyro_case(c, s, 128, 1.0, True, True),
    ),
    ("encoder N=128", lambda c, s: encoder_case(c, s, 128)),
    ("encoder N=1000", lambda c, s: encoder_case(c, s, 1000)),
)


def run_cases(cfg: Config, seed: int, progress: bool = False) -> list[Row]:
    """Every case of ``CASES``."""
    out = []
    for name, case in CASES:
        if progress:
            print(f"  {name} ...", file=sys.stderr, flush=True)
        out.append(case(cfg, seed))
    return out


# ----------------------------------------------------------------------------------------------
# report


def cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def machine() -> str:
    """The machine and the versions, in one line."""
    load = ""
    if hasattr(os, "getloadavg"):
        load = ", load average {:.2f} {:.2f} {:.2f}".format(*os.getloadavg())
    return (
        f"{platform.platform()}, {cpu_model()} ({os.cpu_count()} logical CPUs{load}); "
        f"Python {platform.python_version()}, numpy {np.__version__}, scipy {scipy.__version__}, "
        f"ratefuse {rf.__version__}"
    )


def cpu_seconds() -> float | None:
    """CPU time (s) used by every process on the machine so far (Linux /proc/stat)."""
    try:
        with open("/proc/stat") as f:
            fields = f.readline().split()
    except OSError:
        return None
    if not fields or fields[0] != "cpu":
        return None
    busy = sum(int(v) for v in fields[1:9]) - int(fields[4]) - int(fields[5])  # minus idle, iowait
    return busy / os.sysconf("SC_CLK_TCK")


def other_load(start: float | None, own_start: float, wall_start: float) -> str:
    """What the other processes used while this ran, in CPUs on average."""
    end = cpu_seconds()
    if start is None or end is None:
        return "unknown"
    t = os.times()
    own = t.user + t.system - own_start
    wall = time.perf_counter() - wall_start
    return f"{max(end - start - own, 0.0) / wall:.2f} CPUs"


HEADER = (
    "case",
    "N",
    "windows (scipy / batch)",
    "ratefuse fit µs/window",
    "ratefuse batch µs/window",
    "scipy BFGS µs/window",
    "ratio fit",
    "ratio batch",
    "max |Δrate|/SE",
    "iterations ratefuse / scipy nit, nfev",
    "notes",
)


def _us(x: float) -> str:
    return f"{x:.3g}" if x < 100 else f"{x:.0f}"


def cells(r: Row) -> list[str]:
    notes = []
    if r.excluded:
        notes.append(f"{r.excluded}/{r.generated} windows fell back in ratefuse, dropped")
    if r.scipy_failed:
        notes.append("scipy not success: " + "; ".join(r.scipy_failed))
    if r.rf_not_converged:
        notes.append(f"ratefuse not converged: {r.rf_not_converged}")
    if not r.batch_equals_fit:
        notes.append("batch differs from fit")
    return [
        r.label,
        str(r.n),
        f"{r.windows} / {r.batch_windows}",
        _us(r.rf_fit_us),
        _us(r.rf_batch_us),
        _us(r.scipy_us),
        f"{r.ratio_fit:.0f}x",
        f"{r.ratio_batch:.0f}x",
        f"{r.max_diff_se:.1e}",
        f"{r.rf_iterations:g} / {r.scipy_nit:g}, {r.scipy_nfev:g}",
        "; ".join(notes),
    ]


def table(rows: Sequence[Row], markdown: bool) -> str:
    body = [cells(r) for r in rows]
    if markdown:
        lines = ["| " + " | ".join(h.replace("|", "\\|") for h in HEADER) + " |"]
        lines.append("|" + "|".join(["---"] + ["---:"] * (len(HEADER) - 2) + ["---"]) + "|")
        lines += ["| " + " | ".join(b) + " |" for b in body]
        return "\n".join(lines)
    widths = [max(len(h), *(len(b[i]) for b in body)) for i, h in enumerate(HEADER)]
    fmt = "  ".join(f"{{:{'<' if i in (0, 10) else '>'}{w}}}" for i, w in enumerate(widths))
    return "\n".join([fmt.format(*HEADER), *(fmt.format(*b) for b in body)])


def targets(rows: Sequence[Row]) -> list[str]:
    """The issue's targets against this run's ratios."""
    out = []
    for case, n, form, least in TARGETS:
        for r in rows:
            if r.case == case and r.n == n and not r.scipy_variant:
                ratio = r.ratio_fit if form == "fit" else r.ratio_batch
                verdict = "met" if ratio >= least else "NOT met"
                name = {"fit": "fit_gyro", "batch": "fit_gyro_batch"}[form]
                out.append(
                    f"{name}, {r.label}, N={n}: {ratio:.0f}x (target >= {least:g}x): {verdict}"
                )
    return out


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0] if __doc__ else None)
    ap.add_argument("--quick", action="store_true", help="few windows and repeats (for tests)")
    ap.add_argument("--markdown", action="store_true", help="a markdown table (docs/benchmarks.md)")
    ap.add_argument(
        "--seed",
        type=int,
        default=20261212,
        help="seed of the data (default %(default)s)",
    )
    args = ap.parse_args(argv)
    cfg = Config.quick() if args.quick else Config.full()
    print(f"Machine: {machine()}")
    print(
        f"Command: python python/benchmarks/bench_scipy.py"
        f"{' --quick' if args.quick else ''}{' --markdown' if args.markdown else ''}"
        f" --seed {args.seed}; {cfg.repeats} repeats, medians",
        flush=True,
    )
    t0 = os.times()
    start, own_start, wall_start = (
        cpu_seconds(),
        t0.user + t0.system,
        time.perf_counter(),
    )
    rows = run_cases(cfg, args.seed, progress=True)
    wall = time.perf_counter() - wall_start
    print(
        f"Run: {wall:.0f} s; other processes used {other_load(start, own_start, wall_start)}"
        " on average meanwhile"
    )
    print()
    print(table(rows, args.markdown))
    print()
    for line in targets(rows):
        print(("- " if args.markdown else "") + line)
    worst = max(r.max_diff_se for r in rows)
    ok = worst <= AGREEMENT_SE and all(r.batch_equals_fit for r in rows)
    print(
        f"{'- ' if args.markdown else ''}answers agree: {'yes' if ok else 'NO'} "
        f"(largest |Δrate|/SE {worst:.1e}, tolerance {AGREEMENT_SE:g})"
    )
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
