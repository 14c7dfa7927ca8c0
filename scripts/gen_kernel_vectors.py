#!/usr/bin/env python3
"""Reference vectors for the numerical kernel of ratefuse-core, computed with mpmath.

Writes, under crates/core/tests/data/ (loaded by crates/core/tests/kernel_vectors.rs):
  special.csv         erf, erfc, erfcx, ln_ndtr, log1mexp, ln_npdf, ln_gauss_mass
  uniform_gauss.csv   ln f of the uniform(+-d) + Gaussian(sigma) law and its five derivatives
  mixtures.csv        the Gaussian mixtures used below, one row per component
  mixture.csv         ln f of those mixtures at a scale lambda and its five derivatives
  fisher.csv          J(h) = sigma^2 I of the uniform + Gaussian law, and the location
                      information of the mixtures (mpmath.quad)

Run from the repository root:
  python3 scripts/gen_kernel_vectors.py
(needs only mpmath; takes about a minute).

Every input is written as the shortest decimal that round-trips to its double (Python repr),
and every reference is computed from that exact double, so a test measures the kernel and not
the rounding of its inputs. The uniform + Gaussian and mixture inputs are moreover chosen
representable in f32 (rounded to f32 before use), so the same rows test the f32 kernel; the
special-function inputs are f32-representable wherever they lie inside the f32 range.

Precision: each reference is evaluated at mp.dps = DPS (50) and again with 30 more digits; if
the two disagree beyond 1e-30 (relative, or in the normalised units of the tests) the precision
is doubled until they agree. A difference that cancels completely would agree with itself at
both precisions (Phi(b) - Phi(a) = 0 for b - a = 1e-300), so ln_gauss_mass starts
-log10(b - a) digits higher. References are rounded to the nearest double.
"""
import math
import os
import struct
import sys

import mpmath
from mpmath import mp, mpf

DPS = 50
OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "crates", "core", "tests",
                   "data")
CMD = "python3 scripts/gen_kernel_vectors.py"


def header(lines):
    return [f"# made by: {CMD}",
            f"# mpmath {mpmath.__version__}, mp.dps = {DPS} (raised adaptively where a "
            "difference cancels), Python " + sys.version.split()[0]] + [f"# {x}" for x in lines]


def f32(x):
    """x rounded to the nearest f32, as a double."""
    return struct.unpack("f", struct.pack("f", x))[0]


def num(x):
    """A double as text that round-trips (Rust's str::parse::<f64> accepts all of these)."""
    if isinstance(x, float):
        if math.isnan(x):
            return "nan"
        if math.isinf(x):
            return "inf" if x > 0 else "-inf"
        return repr(x)
    return num(to_double(x))


def to_double(v):
    """Nearest double of an mpf (overflow to +-inf, underflow through the subnormals)."""
    if v == mpmath.inf:
        return math.inf
    if v == -mpmath.inf:
        return -math.inf
    if mpmath.isnan(v):
        return math.nan
    if abs(v) > mpf(2) ** 1024 * (1 - mpf(2) ** -54):
        return math.inf if v > 0 else -math.inf
    return float(v)  # mpmath rounds to nearest


def agree(x, y, floor):
    """|x - y| <= 1e-30 max(floor, |y|), with equal infinities and exact zeros accepted."""
    if mpmath.isinf(x) or mpmath.isinf(y):
        return x == y
    return abs(x - y) <= mpf("1e-30") * max(mpf(floor), abs(y))


def stable(fn, floors):
    """fn() -> tuple of mpf, evaluated until two precisions 30 digits apart agree (starting
    from the current mp.dps, at least DPS). The caller raises mp.dps beforehand where a result
    could be equally wrong at both precisions (a difference that cancels to exactly 0)."""
    dps = max(DPS, mp.dps)
    while True:
        with mp.workdps(dps):
            a = fn()
        with mp.workdps(dps + 30):
            b = fn()
        if all(agree(x, y, f) for x, y, f in zip(a, b, floors)):
            return b
        dps *= 2
        if dps > 5000:
            raise RuntimeError("no agreement")


def erfcx_mp(x):
    """exp(x^2) erfc(x): directly below |x| = 100, by its asymptotic series above (which then
    converges to any working precision: the k-th term ratio is (2k - 1) / (2 x^2))."""
    if abs(x) < 100:
        return mpmath.exp(x * x) * mpmath.erfc(x)
    if x < 0:
        return 2 * mpmath.exp(x * x) - erfcx_mp(-x)
    y = 1 / (2 * x * x)
    term = mpf(1)
    total = mpf(1)
    k = 1
    eps = mpf(2) ** (-mp.prec - 10)
    while abs(term) > eps and k < x * x:  # the terms shrink until k ~ x^2
        term *= -(2 * k - 1) * y
        total += term
        k += 1
    return total / (x * mpmath.sqrt(mpmath.pi))


def ln_q(t):
    """ln Q(t), Q the upper tail of the standard normal, for any t (mpf or +-inf)."""
    if t == mpmath.inf:
        return -mpmath.inf
    if t == -mpmath.inf:
        return mpf(0)
    if t < 100:
        return mpmath.log(mpmath.erfc(t / mpmath.sqrt(2)) / 2)
    return -t * t / 2 + mpmath.log(erfcx_mp(t / mpmath.sqrt(2)) / 2)


def ln_ndtr_mp(x):
    """ln Phi(x)."""
    if x > 0:
        return mpmath.log1p(-mpmath.exp(ln_q(x)))
    return ln_q(-x)


def phi(x):
    return mpmath.exp(-x * x / 2) / mpmath.sqrt(2 * mpmath.pi)


def ln_mass(a, b):
    """ln(Phi(b) - Phi(a)) for a < b (mpf or +-inf), reflected into the lower half."""
    if a == -mpmath.inf and b == mpmath.inf:
        return mpf(0)
    if a + b > 0:
        a, b = -b, -a
    # the centre is now <= 0: Phi(b) - Phi(a) = Q(-b) - Q(-a), Q(-b) the larger
    big = ln_q(-b)
    small = ln_q(-a)
    return big + mpmath.log1p(-mpmath.exp(small - big))


# ---------------------------------------------------------------------------------------------
# special functions


def grid_log(lo, hi, per_decade):
    n = int(round((hi - lo) * per_decade))
    return [10.0 ** (lo + (hi - lo) * i / n) for i in range(n + 1)]


def in_f32_range(x):
    return x == 0.0 or (1.1754943508222875e-38 <= abs(x) <= 3.4028234663852886e38)


def r32(x):
    """f32-rounded where x lies in the f32 normal range, else x itself."""
    return f32(x) if in_f32_range(x) and math.isfinite(x) else x


def special_rows():
    rows = []

    def unary(name, xs, fn, floor=0):
        for x in sorted(set(xs)):
            (v,) = stable(lambda: (fn(mpf(x)),), [floor])
            rows.append((name, num(x), "", num(v)))

    lin = [i / 8 for i in range(-80, 81)]
    logs = grid_log(-300, 300, 2)
    small = grid_log(-20, 1, 8)

    # erf, erfc: the libm functions the kernel builds on
    erf_x = [r32(x) for x in lin + small + [-x for x in small] + [1e-300, 3.0, 6.0, 27.0]]
    unary("erf", erf_x, mpmath.erf)
    erfc_x = [r32(x) for x in lin + [x / 4 for x in range(0, 107)] + small + [-x for x in small]
              + [26.5, 26.6, 27.0]]
    unary("erfc", erfc_x, mpmath.erfc)

    # erfcx: exp(x^2) erfc(x); above x = -26.6 (where 2 exp(x^2) overflows) up to 1e300
    ex = [x / 4 for x in range(-106, 121)] + [x for x in logs if x <= 1e300] + small
    ex += [-x for x in small] + [-26.5, -26.6, 25.9, 25.99, 26.0, 26.01, 26.1, 8.9, 8.99, 9.0,
                                 9.01, 9.1, 1e6, 1e9, 1e10, 1e19, 1e20, 3e38, 1e39]
    ex += [math.nextafter(26.0, 0.0), math.nextafter(26.0, 30.0)]
    unary("erfcx", [r32(x) for x in ex] + [math.nextafter(26.0, 0.0)],
          erfcx_mp)

    # ln Phi: from -1e150 (whose square still fits a double) up to 38 (ln Phi(38) ~ -2.9e-316)
    nx = [-x for x in logs if x <= 1e150] + [x / 4 for x in range(-200, 153)] + small
    nx += [-x for x in small] + [-1.0, math.nextafter(-1.0, 0.0), math.nextafter(-1.0, -2.0),
                                 -1e-300, 1e-300, 5e-324, -5e-324, 1e10, 1e20, 1e300]
    nx += [-1e19, -2e19, -2.6e19, -3e19]
    unary("ln_ndtr", [r32(x) for x in nx], ln_ndtr_mp)

    # log1mexp(x) = ln(1 - e^x), x <= 0, across the switch at -ln 2 and far below
    lx = [-x for x in grid_log(-300, math.log10(800), 6)] + [-math.log(2)]
    lx += [-math.log(2) * (1 + k * 1e-15) for k in (-4, -1, 1, 4)]
    lx += [-0.69, -0.7, -745.0, -746.0, -5e-324, -88.0, -103.0, -104.0]
    unary("log1mexp", [r32(x) for x in lx] + [-math.log(2)],
          lambda x: mpmath.log(-mpmath.expm1(x)) if x > -1 else mpmath.log1p(-mpmath.exp(x)))

    # ln phi
    unary("ln_npdf", [r32(x) for x in lin + [1e5, -1e10, 1e150, 1e19]],
          lambda x: -x * x / 2 - mpmath.log(mpmath.sqrt(2 * mpmath.pi)))

    # ln(Phi(b) - Phi(a)): centres c, half-widths w, made once in f64 and once in f32
    cs = [0.0, 0.05, 0.5, 1.0, 3.0, 8.0, 20.0, 37.0, 40.0, 100.0, 1e4, 1e8, 1e100]
    cs += [-c for c in cs if c]
    ws = [1e-300, 1e-100, 1e-20, 1e-12, 1e-6, 1e-3, 0.05, 0.0999, 0.1, 0.1001, 0.5, 1.0, 3.0,
          10.0, 100.0, 1e6, 1e100]
    pairs = set()
    for c in cs:
        for w in ws:
            pairs.add((c - w, c + w))
            c32, w32 = f32(c), f32(w)
            if in_f32_range(c32) and in_f32_range(w32) and w32 != 0.0:
                pairs.add((f32(c32 - w32), f32(c32 + w32)))
    # the narrow-branch switch |centre| w = 1 on both sides, for w < 0.1
    for w in (1e-6, 1e-3, 0.05, 0.09):
        for f in (1 - 1e-3, 1 - 1e-9, 1.0, 1 + 1e-9, 1 + 1e-3):
            c = f / w
            for s in (1.0, -1.0):
                pairs.add((s * c - w, s * c + w))
                pairs.add((f32(f32(s * c) - f32(w)), f32(f32(s * c) + f32(w))))
    # one infinite end: ln Phi(b) and ln Q(a); the whole line
    for b in (-40.0, -3.0, -0.5, 0.0, 0.5, 3.0, 8.0):
        pairs.add((-math.inf, b))
        pairs.add((b, math.inf))
    pairs.add((-math.inf, math.inf))
    for a, b in sorted(pairs):
        if not a < b:
            continue
        ma = mpf(a) if math.isfinite(a) else (mpmath.inf if a > 0 else -mpmath.inf)
        mb = mpf(b) if math.isfinite(b) else (mpmath.inf if b > 0 else -mpmath.inf)
        # Phi(b) - Phi(a) loses about -log10(b - a) digits to cancellation: add them
        extra = max(0, -math.floor(math.log10(b - a))) if math.isfinite(b - a) else 0
        with mp.workdps(DPS + extra):
            (v,) = stable(lambda: (ln_mass(ma, mb),), [0])
        rows.append(("ln_gauss_mass", num(a), num(b), num(v)))
    return rows


def write_special():
    rows = special_rows()
    lines = header([
        "function,x,y,reference: function(x) (ln_gauss_mass: ln(Phi(y) - Phi(x)), y > x)",
        "inputs are f32-representable where they lie in the f32 range (the f32 test skips the",
        "rest); references are the nearest double of the exact value (-inf/inf/0 where it",
        "leaves the double range)",
    ]) + ["function,x,y,reference"]
    lines += [",".join(r) for r in rows]
    write("special.csv", lines)
    return len(rows)


# ---------------------------------------------------------------------------------------------
# uniform + Gaussian


def ug_ref(e, d, sigma):
    """(ln f, d_e, d_s, d_ee, d_es, d_ss) at the exact doubles e, d, sigma; s = ln sigma."""
    e, d, s = mpf(e), mpf(d), mpf(sigma)
    z = e / s
    h = d / s
    a = z - h
    b = z + h
    # P = Phi(b) - Phi(a), computed on the side where both are tails
    p = mpmath.exp(ln_mass(a, b))
    pa, pb = phi(a), phi(b)
    p_e = (pb - pa) / s
    p_s = -(b * pb - a * pa)
    p_ee = (-b * pb + a * pa) / (s * s)
    p_es = (-(pb - pa) + (b * b * pb - a * a * pa)) / s
    p_ss = b * (1 - b * b) * pb - a * (1 - a * a) * pa
    d_e = p_e / p
    d_s = p_s / p
    return (mpmath.log(p) - mpmath.log(2 * d), d_e, d_s, p_ee / p - d_e * d_e,
            p_es / p - d_e * d_s, p_ss / p - d_s * d_s)


def ug_floors(sigma):
    # agreement in the normalised units of the test: sigma d_e, d_s, sigma^2 d_ee, sigma d_es, d_ss
    return [1, 1 / sigma, 1, 1 / sigma ** 2, 1 / sigma, 1]


def h_grid():
    hs = [10.0 ** (k / 4) for k in range(-24, 17)]  # 1e-6 .. 1e4, four per decade
    hs += [0.1 * (1 + f) for f in (-1e-3, -1e-6, 1e-6, 1e-3)]  # the narrow-branch switch
    hs += [0.3, 3.0, 30.0]
    return sorted(set(hs))


def write_uniform_gauss():
    ds = [1.0, 0.0125, 300.0]
    rows = []
    for i, hn in enumerate(h_grid()):
        d = f32(ds[i % len(ds)])
        sigma = f32(d / hn)
        h = d / sigma
        us = [0.0, 1e-3, 0.5, 1.0, 2.0, 0.25 * h, 0.5 * h, 0.9 * h]
        us += [h + o for o in (-5, -3, -1, -0.3, -0.01, 0, 0.01, 0.3, 1, 3, 5, 8, 10, 15, 20, 30,
                               40, 50)]
        if h < 0.1:  # the narrow branch ends at u h = 1
            us += [f / h for f in (1 - 1e-3, 1 - 1e-6, 1.0, 1 + 1e-6, 1 + 1e-3)]
        es = set()
        for u in us:
            if u < 0:
                continue
            e = f32(u * sigma)
            es.add(e)
            es.add(-e)
        for e in sorted(es):
            vals = stable(lambda: ug_ref(e, d, sigma), ug_floors(sigma))
            rows.append([num(e), num(d), num(sigma)] + [num(v) for v in vals])
    lines = header([
        "e,d,sigma,ln_f,d_e,d_s,d_ee,d_es,d_ss: ln f(e; d, sigma) of the uniform(+-d) +",
        "Gaussian(sigma) law, f = [Phi((e+d)/sigma) - Phi((e-d)/sigma)] / (2d), and its",
        "derivatives in e and s = ln sigma (d fixed), in natural units",
        "grid: h = d/sigma from 1e-6 to 1e4 (four per decade, and 0.1 (1 +- 1e-3, 1e-6), the",
        "narrow-branch switch), z = e/sigma at 0, inside, at the edges |z| = h +- 0.01, 0.3, 1,",
        "3, 5, out to h + 50, both signs, and at |z| h = 1 (1 +- 1e-3, 1e-6) for h < 0.1",
        "all inputs are f32-representable",
    ]) + ["e,d,sigma,ln_f,d_e,d_s,d_ee,d_es,d_ss"]
    lines += [",".join(r) for r in rows]
    write("uniform_gauss.csv", lines)
    return len(rows)


# ---------------------------------------------------------------------------------------------
# mixtures

MIXTURES = [
    # (weights, means, sigmas); every number is rounded to f32 before use
    ([1.0], [0.25], [0.75]),
    ([0.3, 0.7], [-0.5, 0.4], [1.0, 0.8]),  # overlapping
    ([0.6, 0.4], [-20.0, 15.0], [0.5, 2.0]),  # well separated
    ([0.35, 0.3, 0.35], [-1.0, 0.0, 1.0], [0.3, 0.5, 0.3]),  # arcsine-like (encoder)
    ([0.1, 0.2, 0.3, 0.4], [-3e-3, 1e-3, 0.0, 5e-3], [1e-3, 2e-4, 4e-3, 1e-3]),  # radians
    ([0.05, 0.15, 0.4, 0.25, 0.15], [-100.0, -10.0, 0.0, 12.0, 300.0],
     [5.0, 1.0, 3.0, 0.5, 30.0]),  # five, spread wide
    ([0.9, 0.1], [0.0, 0.0], [0.01, 10.0]),  # a tight core with wide outliers
    ([1 / 3, 1 / 3, 1 / 3], [-1e4, 0.0, 1e4], [1.0, 1.0, 1.0]),  # very far apart
]
LAMBDAS = [1.0, 2.5, 0.03]


def mixtures_f32():
    out = []
    for w, m, s in MIXTURES:
        out.append(([f32(x) for x in w], [f32(x) for x in m], [f32(x) for x in s]))
    return out


def mix_ref(comp, e, lam):
    w, m, s = comp
    w = [mpf(x) for x in w]
    tot = sum(w)
    w = [x / tot for x in w]  # the kernel normalises the weights by their sum
    m = [mpf(x) for x in m]
    s = [mpf(x) for x in s]
    lam = mpf(lam)
    x = mpf(e) / lam
    g = g1 = g2 = mpf(0)
    for wj, mj, sj in zip(w, m, s):
        t = (x - mj) / sj
        pj = wj * phi(t) / sj
        g += pj
        g1 += -pj * t / sj
        g2 += pj * (t * t - 1) / (sj * sj)
    l1 = g1 / g
    l2 = g2 / g - l1 * l1
    return (mpmath.log(g) - mpmath.log(lam), l1 / lam, -1 - x * l1, l2 / (lam * lam),
            -(x * l2 + l1) / lam, x * x * l2 + x * l1)


def write_mixtures():
    mix = mixtures_f32()
    lines = header(["mixture,weight,mean,sigma: one row per component (weights normalised by",
                    "their sum before use)"]) + ["mixture,weight,mean,sigma"]
    for k, (w, m, s) in enumerate(mix):
        for wj, mj, sj in zip(w, m, s):
            lines.append(",".join([str(k), num(wj), num(mj), num(sj)]))
    write("mixtures.csv", lines)

    rows = []
    for k, comp in enumerate(mix):
        w, m, s = comp
        smin, smax = min(s), max(s)
        xs = set()
        for mj, sj in zip(m, s):
            for o in (0, 0.5, 1, 2, 4, 8):
                xs.add(mj + o * sj)
                xs.add(mj - o * sj)
        srt = sorted(m)
        for a, b in zip(srt, srt[1:]):
            for f in (0.25, 0.5, 0.75):
                xs.add(a + f * (b - a))
        for o in (10, 30, 60, 1e3, 1e6):
            xs.add(min(m) - o * smax)
            xs.add(max(m) + o * smax)
        for lam in LAMBDAS:
            lam = f32(lam)
            for x in sorted(xs):
                e = f32(x * lam)
                c = lam * smin  # the normalising length of the test
                floors = [1, 1 / c, 1, 1 / c ** 2, 1 / c, 1]
                vals = stable(lambda: mix_ref(comp, e, lam), floors)
                rows.append([str(k), num(e), num(lam)] + [num(v) for v in vals])
    lines = header([
        "mixture,e,lambda,ln_f,d_e,d_l,d_ee,d_el,d_ll: ln f(e; lambda) = ln g(e/lambda) -",
        "ln lambda for the mixture g of mixtures.csv, and its derivatives in e and",
        "l = ln lambda; e on each component's mu +- (0..8) sigma, between components, and out",
        "to 1e6 of the widest sigma; lambda in {1, 2.5, 0.03}; all inputs f32-representable",
    ]) + ["mixture,e,lambda,ln_f,d_e,d_l,d_ee,d_el,d_ll"]
    lines += [",".join(r) for r in rows]
    write("mixture.csv", lines)
    return len(rows)


# ---------------------------------------------------------------------------------------------
# Fisher information


def j_ref(h):
    """J(h) = Int (d ln f/dz)^2 f dz at sigma = 1, d = h (even integrand: twice the half line)."""
    h = mpf(h)

    def integrand(z):
        a, b = z - h, z + h
        p = mpmath.exp(ln_mass(a, b))
        return (phi(b) - phi(a)) ** 2 / p

    pts = sorted(set([mpf(0)] + [x for x in (h - 30, h - 8, h - 3, h - 1, h, h + 1, h + 3, h + 8,
                                             h + 20, h + 40) if x > 0]))
    val, err = mpmath.quad(integrand, pts, error=True)
    # beyond h + 40 the integrand is below phi(40) (~1e-348): nothing to add
    assert err < mpf("1e-25") * val, (h, err, val)
    return val / h


def mix_info_ref(comp):
    w, m, s = comp
    w = [mpf(x) for x in w]
    tot = sum(w)
    w = [x / tot for x in w]
    m = [mpf(x) for x in m]
    s = [mpf(x) for x in s]

    def integrand(x):
        g = g1 = mpf(0)
        for wj, mj, sj in zip(w, m, s):
            t = (x - mj) / sj
            pj = wj * phi(t) / sj
            g += pj
            g1 += -pj * t / sj
        return g1 * g1 / g

    pts = set()
    for mj, sj in zip(m, s):
        for o in (0, 1, 2, 4, 8, 16, 40):
            pts.add(mj + o * sj)
            pts.add(mj - o * sj)
    val, err = mpmath.quad(integrand, sorted(pts), error=True)
    assert err < mpf("1e-25") * val, (err, val)
    return val


def write_fisher():
    lines = header([
        "kind,param,reference: kind uniform_gauss: J(h) = sigma^2 I(h), the per-sample location",
        "information of the uniform + Gaussian law at h = param = d/sigma; kind mixture:",
        "Int ((ln g)')^2 g dx of mixture number param in mixtures.csv (lambda = 1);",
        "both by mpmath.quad with breakpoints at the edges / components (error estimate below",
        "1e-25 relative)",
    ]) + ["kind,param,reference"]
    n = 0
    with mp.workdps(DPS):
        for h in h_grid():
            h = f32(h)
            lines.append(f"uniform_gauss,{num(h)},{num(j_ref(h))}")
            n += 1
        for k, comp in enumerate(mixtures_f32()):
            lines.append(f"mixture,{k},{num(mix_info_ref(comp))}")
            n += 1
    write("fisher.csv", lines)
    return n


def write(name, lines):
    os.makedirs(OUT, exist_ok=True)
    with open(os.path.join(OUT, name), "w", encoding="ascii") as f:
        f.write("\n".join(lines) + "\n")


def main():
    mp.dps = DPS
    for fn in (write_special, write_uniform_gauss, write_mixtures, write_fisher):
        n = fn()
        print(f"{fn.__name__}: {n} rows", file=sys.stderr)


if __name__ == "__main__":
    main()
