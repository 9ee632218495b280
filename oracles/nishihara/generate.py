#!/usr/bin/env python3
"""Regenerate reference.csv: strains and strain rates of the four creep models of the paper's
section 3 (eq2, eq7, eq7-printed, eq7-ode), computed with mpmath at 40 significant digits.

Independent of the Rust code:
* constant stress: the closed forms written directly from the paper -- eq (2); eq (7) with
  eq (4)'s t^alpha (eq7) or as printed (eq7-printed); the viscoplastic ODE solution
  (e^(kt) - 1)/(k eta40) (eq7-ode) -- and their derivatives by hand;
* graded loading: NOT the superposition formulas of the Rust code, but the variation-of-
  constants integrals of each element's ODE evaluated by mpmath quadrature (the non-stationary
  Kelvin element in s = t^alpha, where its ODE is an ordinary Kelvin element), and the
  rates from the ODE right-hand sides;
* a self-check: at moderate times the constant-stress closed forms must agree with the
  quadrature route to 1e-30.

Every input is taken as the exact binary64 value the Rust test passes (mpf(float(x))), so the
reference is the exact answer for the same inputs. Values beyond the range of binary64 are
written as they are (e.g. 1e434); the Rust test reads them as inf, which is what the code must
return there.

Usage: python3 generate.py  (writes reference.csv next to this script)
"""
import csv
import os

import mpmath as mp

mp.mp.dps = 40

EQ2 = ["E1", "E2", "eta2", "E3", "eta3", "eta4", "sigma_f"]
EQ7 = ["E1", "E2", "eta2", "E3", "eta30", "alpha", "eta40", "k", "sigma_f"]

P2 = dict(E1=1000.0, E2=2000.0, eta2=2000.0, E3=1500.0, eta3=30000.0, eta4=2.0e6, sigma_f=2.0)
P7 = dict(E1=1000.0, E2=2000.0, eta2=2000.0, E3=1500.0, eta30=30000.0, alpha=0.6,
          eta40=2.0e6, k=0.01, sigma_f=2.0)
# limits: alpha = 1 and k = 0
P7L = dict(P7, alpha=1.0, k=0.0)
# small k: (e^(kt) - 1)/k must not cancel
P7S = dict(P7, alpha=0.35, k=1.0e-9)


def m(x):
    """Exact value of the binary64 number x."""
    return mp.mpf(float(x))


def pos(x):
    return x if x > 0 else mp.mpf(0)


# ---------- constant stress: closed forms from the paper ----------

def closed(model, p, s, t):
    s, t = m(s), m(t)
    E1, E2, eta2, E3 = m(p["E1"]), m(p["E2"]), m(p["eta2"]), m(p["E3"])
    sf = m(p["sigma_f"])
    eps = s / E1 + s / E2 * (1 - mp.exp(-E2 * t / eta2))
    rate = s / eta2 * mp.exp(-E2 * t / eta2)
    if model == "eq2":
        eta3, eta4 = m(p["eta3"]), m(p["eta4"])
        eps += s / E3 * (1 - mp.exp(-E3 * t / eta3))
        rate += s / eta3 * mp.exp(-E3 * t / eta3)
        if s >= sf:  # eq (2), second branch
            eps += (s - sf) / eta4 * t
            rate += (s - sf) / eta4
        return eps, rate
    eta30, a, eta40, k = m(p["eta30"]), m(p["alpha"]), m(p["eta40"]), m(p["k"])
    if model == "eq7-printed":
        x = E3 * t / (eta30 * a)
        eps += s / E3 * (1 - mp.exp(-x))
        rate += s / (eta30 * a) * mp.exp(-x)
    else:  # eq (4)
        x = E3 * t**a / (eta30 * a)
        eps += s / E3 * (1 - mp.exp(-x))
        if t == 0 and a < 1:
            rate = mp.inf if s > 0 else rate
        else:
            rate += s / eta30 * t ** (a - 1) * mp.exp(-x)
    if s >= sf:
        if model == "eq7-ode":
            eps += (s - sf) * (t if k == 0 else mp.expm1(k * t) / k) / eta40
            rate += (s - sf) * mp.exp(k * t) / eta40
        else:  # eq (6)
            eps += (s - sf) / eta40 * t * mp.exp(k * t)
            rate += (s - sf) / eta40 * (1 + k * t) * mp.exp(k * t)
    return eps, rate


# ---------- graded loading: quadrature of each element's ODE ----------

def stress_at(stages, u):
    s = mp.mpf(0)
    for (si, ti) in stages:
        if ti <= u:
            s = si
    return s


def pieces(stages, t):
    """(stress, a, b) intervals covering [0, t]."""
    out = []
    for j, (s, a) in enumerate(stages):
        if a >= t:
            break
        b = stages[j + 1][1] if j + 1 < len(stages) else t
        out.append((s, a, min(b, t)))
    return out


def kelvin_quad(E, c, stages_z, z):
    """Kelvin element c de/dz + E e = S(z): e(z) = int_0^z e^(-E (z - v)/c) S(v)/c dv."""
    tot = mp.mpf(0)
    for (s, a, b) in pieces(stages_z, z):
        tot += mp.quad(lambda v: mp.exp(-E * (z - v) / c) * s / c, [a, b])
    return tot


def graded(model, p, stages, t):
    # 80 digits: the rates come from the ODE right-hand sides S - E e, which cancel as the
    # Kelvin elements saturate (e^(-E t/eta) down to ~1e-22 here); 80 digits leave > 40.
    with mp.workdps(80):
        return _graded(model, p, stages, t)


def _graded(model, p, stages, t):
    stages = [(m(s), m(T)) for (s, T) in stages]
    t = m(t)
    E1, E2, eta2, E3 = m(p["E1"]), m(p["E2"]), m(p["eta2"]), m(p["E3"])
    sf = m(p["sigma_f"])
    S = stress_at(stages, t)
    e2 = kelvin_quad(E2, eta2, stages, t)
    eps = S / E1 + e2
    rate = (S - E2 * e2) / eta2
    if model == "eq2":
        eta3, eta4 = m(p["eta3"]), m(p["eta4"])
        e3 = kelvin_quad(E3, eta3, stages, t)
        eps += e3
        rate += (S - E3 * e3) / eta3
        r = lambda u: 1 / eta4
    else:
        eta30, a, eta40, k = m(p["eta30"]), m(p["alpha"]), m(p["eta40"]), m(p["k"])
        if model == "eq7-printed":
            e3 = kelvin_quad(E3, eta30 * a, stages, t)
            rate += (S - E3 * e3) / (eta30 * a)
        else:
            # in z = t^alpha: eta30 alpha de/dz + E3 e = S
            sz = [(s, T**a) for (s, T) in stages]
            e3 = kelvin_quad(E3, eta30 * a, sz, t**a)
            # ODE (3): eta30 t^(1-alpha) de/dt = S - E3 e
            rate += (S - E3 * e3) / (eta30 * t ** (1 - a))
        eps += e3
        if model == "eq7-ode":
            r = lambda u: mp.exp(k * u) / eta40
        else:
            r = lambda u: (1 + k * u) * mp.exp(k * u) / eta40
    for (s, a_, b) in pieces(stages, t):
        if s > sf:
            eps += (s - sf) * mp.quad(r, [a_, b])
    rate += pos(S - sf) * r(t)
    return eps, rate


def fmt(x):
    if mp.isinf(x):
        return "inf" if x > 0 else "-inf"
    return mp.nstr(x, 30, min_fixed=1, max_fixed=0)


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    rows = []
    times = [0.0, 1e-12, 1e-6, 0.5, 10.0, 100.0, 1000.0, 1e5, 1e300]
    models = [("eq2", P2, EQ2, "base"), ("eq7", P7, EQ7, "base"),
              ("eq7-printed", P7, EQ7, "base"), ("eq7-ode", P7, EQ7, "base"),
              ("eq7", P7L, EQ7, "alpha1-k0"), ("eq7-ode", P7L, EQ7, "alpha1-k0"),
              ("eq7-ode", P7S, EQ7, "small-k"), ("eq7", P7S, EQ7, "small-k")]
    stresses = [("below", 1.5), ("at", 2.0), ("above", 5.0)]
    for (model, p, names, pname) in models:
        for (sname, s) in stresses:
            for t in times:
                eps, rate = closed(model, p, s, t)
                if 0 < t <= 1000:  # self-check against the ODE quadrature route
                    e2, r2 = graded(model, p, [(s, 0.0)], t)
                    assert abs(e2 - eps) <= mp.mpf(10) ** -30 * abs(eps), (model, s, t)
                    assert abs(r2 - rate) <= mp.mpf(10) ** -30 * abs(rate), (model, s, t)
                rows.append([f"{model}/{pname}/{sname}", model,
                             ";".join(f"{n}={p[n]!r}" for n in names),
                             f"{s!r}@0.0", repr(t), fmt(eps), fmt(rate)])
    stage_sets = [("load-up", [(1.5, 0.0), (5.0, 50.0)]),
                  ("partial-unload", [(5.0, 0.0), (3.0, 50.0)]),
                  ("unload-below", [(5.0, 0.0), (1.0, 50.0)])]
    gtimes = [0.0, 10.0, 50.0, 50.5, 100.0, 300.0]
    for (model, p, names, pname) in models[:4]:
        for (gname, st) in stage_sets:
            for t in gtimes:
                if t == 0.0:
                    eps, rate = closed(model, p, st[0][0], t)
                else:
                    eps, rate = graded(model, p, st, t)
                rows.append([f"{model}/{pname}/{gname}", model,
                             ";".join(f"{n}={p[n]!r}" for n in names),
                             ";".join(f"{s!r}@{T!r}" for (s, T) in st), repr(t),
                             fmt(eps), fmt(rate)])
    with open(os.path.join(here, "reference.csv"), "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["case", "model", "params", "stages", "t", "strain", "strain_rate"])
        w.writerows(rows)
    print(f"wrote {len(rows)} rows")


if __name__ == "__main__":
    main()
