//! Helpers for the peer cross-checks (tests/xcheck_lammps.rs, tests/xcheck_liggghts.rs):
//! read a committed peer reference (CSV under oracles/), run the native twin scenario
//! through the library, and compare quantities at the peer's output steps.
#![allow(dead_code)]

use backfill_creep::World;
use backfill_creep::io::input::scenario::{self, RunLength, Scenario};
use glam::DVec3;
use std::collections::BTreeMap;
use std::path::PathBuf;

/// A peer reference: column names and rows of numbers.
pub struct Reference {
    pub header: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl Reference {
    /// Read `oracles/<peer>/<name>.csv`.
    pub fn load(peer: &str, name: &str) -> Reference {
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("oracles")
            .join(peer)
            .join(format!("{name}.csv"));
        let text = std::fs::read_to_string(&path)
            .unwrap_or_else(|e| panic!("{}: {e} (see oracles/regenerate.sh)", path.display()));
        let mut lines = text.lines();
        let header: Vec<String> = lines
            .next()
            .expect("header")
            .split(',')
            .map(|s| s.trim().to_string())
            .collect();
        let rows: Vec<Vec<f64>> = lines
            .filter(|l| !l.trim().is_empty())
            .map(|l| {
                l.split(',')
                    .map(|v| v.trim().parse::<f64>().unwrap())
                    .collect()
            })
            .collect();
        assert!(!rows.is_empty(), "{} has no rows", path.display());
        Reference { header, rows }
    }
    /// Index of a column.
    pub fn col(&self, name: &str) -> usize {
        self.header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name} in {:?}", self.header))
    }
    /// Value of `name` in row `r`.
    pub fn get(&self, r: usize, name: &str) -> f64 {
        self.rows[r][self.col(name)]
    }
    /// The distinct output steps, ascending.
    pub fn steps(&self) -> Vec<u64> {
        let c = self.col("step");
        let mut s: Vec<u64> = self.rows.iter().map(|r| r[c] as u64).collect();
        s.dedup();
        s
    }
}

/// One ball's native state at a full step, in the peer's conventions: positions,
/// forces and moments at `t`; velocities and spins moved from the leapfrog's
/// `t − Δt/2` to `t` with half a step of the current acceleration (what a
/// velocity-Verlet code reports at `t`).
#[derive(Clone, Copy, Debug, Default)]
pub struct State {
    pub pos: DVec3,
    pub vel: DVec3,
    pub spin: DVec3,
    pub force: DVec3,
    pub moment: DVec3,
}

impl State {
    pub fn component(&self, q: &str) -> f64 {
        let (v, c) = match q {
            "x" | "y" | "z" => (self.pos, q),
            "vx" | "vy" | "vz" => (self.vel, &q[1..]),
            "omegax" | "omegay" | "omegaz" => (self.spin, &q[5..]),
            "fx" | "fy" | "fz" => (self.force, &q[1..]),
            "tqx" | "tqy" | "tqz" => (self.moment, &q[2..]),
            _ => panic!("unknown quantity {q}"),
        };
        match c {
            "x" => v.x,
            "y" => v.y,
            _ => v.z,
        }
    }
}

/// Native state of every ball (by user id).
pub fn states(w: &World) -> BTreeMap<u64, State> {
    let b = &w.balls;
    let g = w.settings.gravity;
    let half = 0.5 * w.dt;
    let mut out = BTreeMap::new();
    for i in 0..b.len() {
        let mut lf = DVec3::ZERO;
        let mut lm = DVec3::ZERO;
        for l in w.loads.iter().filter(|l| l.ball as usize == i) {
            lf += l.force * l.factor(w.time);
            lm += l.moment * l.factor(w.time);
        }
        let f = b.force[i] + lf + g * b.mass[i];
        let m = b.moment[i] + lm;
        let (mut v, mut s) = (b.vel[i], b.spin[i]);
        let fix = b.fixity[i];
        for c in 0..3 {
            if !fix.translation(c) {
                v[c] += half * f[c] / (b.mass[i] * b.mass_scale[i]);
            }
            if !fix.rotation(c) {
                s[c] += half * m[c] / (b.inertia[i] * b.mass_scale[i]);
            }
        }
        out.insert(
            b.id[i],
            State {
                pos: b.pos[i],
                vel: v,
                spin: s,
                force: b.force[i],
                moment: b.moment[i],
            },
        );
    }
    out
}

/// Load `examples/<name>`.
pub fn scenario(name: &str) -> Scenario {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name);
    scenario::load(&p).expect("cross-check scenario is valid")
}

/// Run the scenario to its length, recording the native states at `steps`.
pub fn run_recording(sc: Scenario, steps: &[u64]) -> (World, BTreeMap<u64, BTreeMap<u64, State>>) {
    let mut w = sc.world;
    let last = match sc.run.length {
        RunLength::Steps(n) => n,
        RunLength::EndTime(_) => panic!("cross-check scenarios give steps"),
    };
    assert_eq!(
        steps.last().copied(),
        Some(last),
        "the peer reference must end at the scenario's last step"
    );
    w.prepare().unwrap();
    let mut rec = BTreeMap::new();
    for &s in steps {
        while w.step < s {
            w.cycle().unwrap();
        }
        rec.insert(s, states(&w));
    }
    (w, rec)
}

/// Maximum absolute difference of quantity `q` of ball `id` between the native
/// record and a dump-style reference (columns step, id, q), and the largest
/// reference magnitude of `q`.
pub fn max_diff(
    reference: &Reference,
    rec: &BTreeMap<u64, BTreeMap<u64, State>>,
    id: u64,
    q: &str,
) -> (f64, f64) {
    let (mut err, mut scale) = (0.0f64, 0.0f64);
    for r in 0..reference.rows.len() {
        if reference.get(r, "id") as u64 != id {
            continue;
        }
        let step = reference.get(r, "step") as u64;
        let peer = reference.get(r, q);
        let native = rec[&step][&id].component(q);
        err = err.max((native - peer).abs());
        scale = scale.max(peer.abs());
    }
    (err, scale)
}

/// Compare `q` of ball `id`; the error is relative to `scale` (a physical scale of the
/// quantity stated by the caller); prints and asserts `< tol`.
pub fn check(
    case: &str,
    reference: &Reference,
    rec: &BTreeMap<u64, BTreeMap<u64, State>>,
    id: u64,
    q: &str,
    scale: f64,
    tol: f64,
) -> f64 {
    let (err, _) = max_diff(reference, rec, id, q);
    let rel = err / scale;
    println!(
        "{case}: ball {id} {q}: max |native - peer| = {err:.3e} = {rel:.3e} of {scale:.3e} (tolerance {tol:.1e})"
    );
    assert!(
        rel < tol,
        "{case}: ball {id} {q} differs by {rel:.3e} of its scale (tolerance {tol:.1e})"
    );
    rel
}
