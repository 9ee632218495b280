//! Independent checks of the closed forms: RK4 integration of each element's ODE, time-unit
//! invariance, and the edges (t = 0, huge t, sigma at sigma_f) against hand-derived limits.

mod measured;
use approx::assert_relative_eq;
use backfill_creep::creep_law::{Model, Params, StressHistory, response, strain, strain_rate};

const P7: [(&str, f64); 9] = [
    ("E1", 1000.0),
    ("E2", 2000.0),
    ("eta2", 2000.0),
    ("E3", 1500.0),
    ("eta30", 30000.0),
    ("alpha", 0.6),
    ("eta40", 2.0e6),
    ("k", 0.01),
    ("sigma_f", 2.0),
];
const P2: [(&str, f64); 7] = [
    ("E1", 1000.0),
    ("E2", 2000.0),
    ("eta2", 2000.0),
    ("E3", 1500.0),
    ("eta3", 30000.0),
    ("eta4", 2.0e6),
    ("sigma_f", 2.0),
];

fn params(model: Model) -> Params {
    match model {
        Model::Eq2 => Params::from_pairs(model, &P2).unwrap(),
        _ => Params::from_pairs(model, &P7).unwrap(),
    }
}

/// Classic RK4 for a scalar ODE dy/dx = f(x, y) from x0 to x1 in n steps.
fn rk4(f: &dyn Fn(f64, f64) -> f64, x0: f64, x1: f64, y0: f64, n: usize) -> f64 {
    let h = (x1 - x0) / n as f64;
    let mut y = y0;
    for i in 0..n {
        let x = x0 + i as f64 * h;
        let k1 = f(x, y);
        let k2 = f(x + h / 2.0, y + h / 2.0 * k1);
        let k3 = f(x + h / 2.0, y + h / 2.0 * k2);
        let k4 = f(x + h, y + h * k3);
        y += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    y
}

/// Strain and rate at `t_end` from RK4 integration of the three element ODEs written from
/// the paper (not from the closed forms):
/// * Kelvin 2: eta2 de/dt + E2 e = S;
/// * Kelvin 3: eta3(t) de/dt + E3 e = S with eta3 = eta3 (eq 2), eta30 t^(1-a) (eq 3), or
///   eta30 a (printed eq 7). For eq (3) the rate is singular at t = 0, so the first time unit is
///   integrated in s = t^a (eta30 a de/ds + E3 e = S) and the rest directly in t;
/// * viscoplastic: de/dt = <S - s_f> r(t), r = 1/eta4, (1 + k t)e^(kt)/eta40 (eq 6's rate),
///   e^(kt)/eta40 (eq 5).
fn rk4_model(model: Model, p: &Params, stages: &[(f64, f64)], t_end: f64) -> (f64, f64, f64) {
    let g = |n: &str| p.get(n).unwrap();
    let sigma = |t: f64| stages.iter().rev().find(|s| s.1 <= t).map_or(0.0, |s| s.0);
    let (e1, e2, eta2, e3, sf) = (g("E1"), g("E2"), g("eta2"), g("E3"), g("sigma_f"));
    let (alpha, k) = match model {
        Model::Eq2 => (1.0, 0.0),
        _ => (g("alpha"), g("k")),
    };
    let eta3 = |t: f64| match model {
        Model::Eq2 => g("eta3"),
        Model::Eq7Printed => g("eta30") * alpha,
        _ => g("eta30") * t.powf(1.0 - alpha),
    };
    let r = |t: f64| match model {
        Model::Eq2 => 1.0 / g("eta4"),
        Model::Eq7 | Model::Eq7Printed => (1.0 + k * t) * (k * t).exp() / g("eta40"),
        Model::Eq7Ode => (k * t).exp() / g("eta40"),
    };
    // integrate stage by stage so the stress is smooth within each RK4 run
    let mut bounds: Vec<f64> = stages.iter().map(|s| s.1).filter(|&t| t < t_end).collect();
    bounds.push(t_end);
    let steps = 20_000;
    let (mut y2, mut y3, mut y4) = (0.0, 0.0, 0.0);
    for w in bounds.windows(2) {
        let (a, b) = (w[0], w[1]);
        let s = sigma(a);
        y2 = rk4(&|_, y| (s - e2 * y) / eta2, a, b, y2, steps);
        y4 = rk4(&|t, _| (s - sf).max(0.0) * r(t), a, b, y4, steps);
        let power = matches!(model, Model::Eq7 | Model::Eq7Ode);
        if power && a < 1.0 {
            // s = t^a section up to min(b, 1)
            let c = g("eta30") * alpha;
            let b1 = b.min(1.0);
            y3 = rk4(
                &|_, y| (s - e3 * y) / c,
                a.powf(alpha),
                b1.powf(alpha),
                y3,
                steps,
            );
            if b > 1.0 {
                y3 = rk4(&|t, y| (s - e3 * y) / eta3(t), 1.0, b, y3, steps);
            }
        } else {
            y3 = rk4(&|t, y| (s - e3 * y) / eta3(t), a, b, y3, steps);
        }
    }
    let s = sigma(t_end);
    let strain = s / e1 + y2 + y3 + y4;
    let rate = (s - e2 * y2) / eta2 + (s - e3 * y3) / eta3(t_end) + (s - sf).max(0.0) * r(t_end);
    // the rate is S - E y over eta for the Kelvin elements: an error dy in y gives E dy/eta
    let scale = e2 * y2.abs() / eta2 + e3 * y3.abs() / eta3(t_end);
    (strain, rate, scale)
}

/// RK4 (20 000 steps per stage and section; error ~ (h/tau)^4 with h/tau <= 2.5e-3 for the
/// fastest element, i.e. ~4e-11 of that element's strain at most) agrees with the closed forms to
/// 1e-11 relative for strain (measured ~1e-14), for all four models, under constant stress above and
/// below sigma_f and under two-stage loading (the non-stationary superposition included).
#[test]
fn closed_forms_match_rk4_of_element_odes() {
    let cases: [(&str, Vec<(f64, f64)>); 4] = [
        ("above", vec![(5.0, 0.0)]),
        ("below", vec![(1.5, 0.0)]),
        ("load-up", vec![(1.5, 0.0), (5.0, 50.0)]),
        ("unload", vec![(5.0, 0.0), (1.0, 50.0)]),
    ];
    let (mut worst_e, mut worst_r) = (0.0f64, 0.0f64);
    for model in [Model::Eq2, Model::Eq7, Model::Eq7Printed, Model::Eq7Ode] {
        let p = params(model);
        for (name, st) in &cases {
            let hist = StressHistory::staged(st).unwrap();
            for &t in &[0.5, 3.0, 50.0, 75.0, 200.0] {
                let (e_ref, r_ref, scale) = rk4_model(model, &p, st, t);
                let got = response(&p, &hist, t).unwrap();
                let de = ((got.strain - e_ref) / e_ref).abs();
                let dr = (got.strain_rate - r_ref).abs() / (r_ref.abs() + scale);
                worst_e = worst_e.max(de);
                worst_r = worst_r.max(dr);
                assert!(
                    de < 1e-11,
                    "{model} {name} t={t}: strain {} vs RK4 {e_ref}",
                    got.strain
                );
                assert!(
                    dr < 1e-11,
                    "{model} {name} t={t}: rate {} vs RK4 {r_ref}",
                    got.strain_rate
                );
            }
        }
    }
    println!("RK4 oracle: max rel error strain {worst_e:.2e}, rate (scaled) {worst_r:.2e}");
    measured::record("creep_law_models.rk4_strain", worst_e);
    measured::record("creep_law_models.rk4_rate", worst_r);
}

/// Hours -> seconds (c = 3600) with every parameter converted as the quantity it is
/// (eta in stress*time: x c; eta30 in stress*time^alpha: x c^alpha; k: / c). Strain must be
/// unchanged and the rate divided by c, to 1e-12 relative (the conversions and `c^alpha`
/// round at ~1e-16, amplified at most by the exponents' size ~50). Printed eq (7) is not
/// invariant: its exponent gains a factor c^(1 - alpha) = 26.6, changing the strain by far
/// more than 1e-3.
#[test]
fn time_unit_change_invariance() {
    let c = 3600.0f64;
    let times = [0.0, 0.01, 1.0, 30.0, 150.0];
    let mut worst = 0.0f64;
    let mut printed_change = 0.0f64;
    for model in [Model::Eq2, Model::Eq7, Model::Eq7Printed, Model::Eq7Ode] {
        let p = params(model);
        let alpha = p.get("alpha").unwrap_or(1.0);
        let conv: Vec<(&str, f64)> = p
            .pairs()
            .into_iter()
            .map(|(n, v)| {
                let v = match n {
                    "eta2" | "eta3" | "eta4" | "eta40" => v * c,
                    "eta30" => v * c.powf(alpha),
                    "k" => v / c,
                    _ => v,
                };
                (n, v)
            })
            .collect();
        let q = Params::from_pairs(model, &conv).unwrap();
        for &t in &times {
            for s in [1.5, 5.0] {
                let (e_h, e_s) = (strain(&p, s, t), strain(&q, s, t * c));
                let (r_h, r_s) = (strain_rate(&p, s, t), strain_rate(&q, s, t * c) * c);
                let de = ((e_h - e_s) / e_h).abs();
                if model == Model::Eq7Printed {
                    printed_change = printed_change.max(de);
                    continue;
                }
                let dr = if r_h.is_infinite() {
                    assert_eq!(r_h, r_s);
                    0.0
                } else {
                    ((r_h - r_s) / r_h).abs()
                };
                worst = worst.max(de).max(dr);
                assert!(
                    de < 1e-12 && dr < 1e-12,
                    "{model} t={t} s={s}: {e_h} vs {e_s}, {r_h} vs {r_s}"
                );
            }
        }
    }
    println!(
        "time-unit change: max rel change eq2/eq7/eq7-ode {worst:.2e}; eq7-printed {printed_change:.3e}"
    );
    measured::record("creep_law_models.unit_invariance", worst);
    measured::record("creep_law_models.unit_printed_change", printed_change);
    assert!(
        printed_change > 1e-3,
        "printed eq (7) unexpectedly invariant"
    );
}

/// Edges, against limits derived by hand:
/// * t = 0: strain S/E1; rate inf for eq (4) with alpha < 1 (t^(alpha-1)), and
///   S/eta2 + S/eta30 + <S - s_f>/eta40 for alpha = 1;
/// * huge t: strain -> S/E1 + S/E2 + S/E3 below sigma_f, rate -> 0; never NaN over a grid of
///   extreme inputs (t up to f64::MAX, k = 0 or tiny, stress zero/below/at/above sigma_f);
/// * at sigma_f the viscoplastic term vanishes: strain equals the sigma < sigma_f branch
///   formula evaluated at S = sigma_f (continuity), exact to rounding (1e-15).
#[test]
fn edges_are_exact_and_never_nan() {
    let p = params(Model::Eq7);
    assert_eq!(strain(&p, 5.0, 0.0), 5.0 / 1000.0);
    assert_eq!(strain_rate(&p, 5.0, 0.0), f64::INFINITY);
    let mut v: Vec<(&str, f64)> = P7.to_vec();
    v[5].1 = 1.0;
    let p1 = Params::from_pairs(Model::Eq7, &v).unwrap();
    let expect = 5.0 / 2000.0 + 5.0 / 30000.0 + 3.0 / 2.0e6;
    assert_relative_eq!(strain_rate(&p1, 5.0, 0.0), expect, max_relative = 1e-15);
    for model in [Model::Eq2, Model::Eq7, Model::Eq7Printed, Model::Eq7Ode] {
        let p = params(model);
        let lim = 1.5 / 1000.0 + 1.5 / 2000.0 + 1.5 / 1500.0;
        assert!(
            approx::relative_eq!(strain(&p, 1.5, 1e300), lim, max_relative = 1e-15),
            "{model}"
        );
        assert_eq!(strain_rate(&p, 1.5, 1e300), 0.0, "{model}");
        // continuity at sigma_f: no viscoplastic contribution at S = sigma_f
        let at = strain(&p, 2.0, 100.0);
        let below = strain(&p, 2.0 * (1.0 - 1e-15), 100.0);
        assert!(
            approx::relative_eq!(at, below, max_relative = 2e-15),
            "{model}: {at} vs {below}"
        );
        for k in [0.0, 1e-300, 1e-9, 1.0] {
            for alpha in [1e-3, 0.5, 1.0] {
                let mut v = p.values().to_vec();
                if model != Model::Eq2 {
                    v[5] = alpha;
                    v[7] = k;
                }
                let q = Params::new(model, &v).unwrap();
                for s in [0.0, 1.5, 2.0, 5.0, 1e300] {
                    for t in [0.0, 5e-324, 1e-300, 1e-12, 1.0, 1e10, 1e300, f64::MAX] {
                        let (e, r) = (strain(&q, s, t), strain_rate(&q, s, t));
                        assert!(
                            !e.is_nan() && !r.is_nan(),
                            "{model} k={k} a={alpha} s={s} t={t}"
                        );
                    }
                }
            }
        }
    }
}

/// Eq (6) is not a solution of the viscoplastic ODE with eq (5): RK4 of
/// `de/dt = <S - s_f> e^(kt)/eta40` reproduces eq7-ode (1e-11) and differs from eq7 by the
/// closed-form amount `<S - s_f>/eta40 (t e^(kt) - expm1(kt)/k)` (checked to 1e-11 of the
/// difference), which is 37 % of eq (6)'s term at k t = 1.
#[test]
fn eq6_is_a_substitution_not_the_ode_solution() {
    let (s, sf, eta40, k, t) = (5.0, 2.0, 2.0e6, 0.01, 100.0);
    let ode = rk4(
        &|u, _| (s - sf) * (k * u).exp() / eta40,
        0.0,
        t,
        0.0,
        20_000,
    );
    let p7 = params(Model::Eq7);
    let pode = params(Model::Eq7Ode);
    let d_code = strain(&p7, s, t) - strain(&pode, s, t);
    let d_hand = (s - sf) / eta40 * (t * (k * t).exp() - (k * t).exp_m1() / k);
    let eq6 = (s - sf) / eta40 * t * (k * t).exp();
    let ode_code = strain(&pode, s, t) - strain(&p7, s, t) + eq6;
    println!(
        "eq (6) vs ODE: RK4 {ode:.15e}, eq7-ode term {ode_code:.15e}, eq (6) {eq6:.15e}; \
         difference {:.3} of eq (6)",
        d_hand / eq6
    );
    measured::record(
        "creep_law_models.eq6_ode_term",
        ((ode_code - ode) / ode).abs(),
    );
    measured::record("creep_law_models.eq6_excess_percent", 100.0 * d_hand / eq6);
    assert_relative_eq!(ode_code, ode, max_relative = 1e-11);
    assert_relative_eq!(d_code, d_hand, max_relative = 1e-11);
    assert!(d_hand / eq6 > 0.1);
}
