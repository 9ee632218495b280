//! Fuzzing of both input schemas with proptest: generated valid descriptions, and
//! single-field mutations of them (NaN, ±inf, negatives, zeros, huge counts, wrong
//! types, unknown keys, missing keys and sections, malformed TOML).
//!
//! * `simulate` scenarios go through the command line (the built binary, in a fresh
//!   folder each): a valid one runs its few steps (and its `[psc]` stage, capped at a few
//!   corrosion steps) and must succeed; a mutated one must either run or be rejected
//!   with exactly the error that `io::input::scenario::parse` gives in process.
//! * Creep scenarios, with specimen descriptions as `[specimen.overrides]`, go through
//!   parsing and validation only (`io::input::creep_scenario::parse`; a valid one would run a
//!   whole genesis).
//!
//! The oracle is the schema as documented, restated below as a table of field rules
//! (`Rule`), independent of the code's validator: a mutated value that breaks its
//! field's rule must be rejected and the error must name that field (or, for a vector
//! component, its vector). For every case: no panic, and every rejection names a field
//! (`field \`...\``). The case counts are capped so that the file runs in seconds; the
//! seed is fixed so that a run is repeatable.

use backfill_creep::io::input::{creep_scenario, scenario};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestRunner};
use std::cell::Cell;
use std::path::PathBuf;
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};
use toml::{Table, Value};

mod measured;

/// One path segment.
#[derive(Clone, Debug)]
enum Seg {
    Key(String),
    Index(usize),
}

fn show(path: &[Seg]) -> String {
    let mut s = String::new();
    for seg in path {
        match seg {
            Seg::Key(k) => {
                if !s.is_empty() {
                    s.push('.');
                }
                s.push_str(k);
            }
            Seg::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

/// The path with every index written `[*]`, for the rule table.
fn pattern(path: &[Seg]) -> String {
    let mut out = String::new();
    for seg in path {
        match seg {
            Seg::Index(_) => out.push_str("[*]"),
            Seg::Key(k) => {
                if !out.is_empty() {
                    out.push('.');
                }
                out.push_str(k);
            }
        }
    }
    out
}

/// A table from key-value pairs.
fn tbl(pairs: &[(&str, Value)]) -> Value {
    Value::Table(
        pairs
            .iter()
            .map(|(k, v)| (k.to_string(), v.clone()))
            .collect(),
    )
}

/// What the documentation accepts for a field.
#[derive(Clone, Copy, Debug)]
enum Rule {
    /// A real with these bounds (inclusive flags) and whether +inf is allowed.
    Real {
        lo: f64,
        lo_in: bool,
        hi: f64,
        hi_in: bool,
        inf: bool,
    },
    /// A whole number in `[lo, hi]`.
    Count { lo: u64, hi: u64 },
}

const fn real(lo: f64, lo_in: bool, hi: f64, hi_in: bool) -> Rule {
    Rule::Real {
        lo,
        lo_in,
        hi,
        hi_in,
        inf: false,
    }
}
const FINITE: Rule = real(f64::MIN, true, f64::MAX, true);
const POS: Rule = real(0.0, false, f64::MAX, true);
const NONNEG: Rule = real(0.0, true, f64::MAX, true);
const FRACTION: Rule = real(0.0, true, 1.0, false);
const UNIT: Rule = real(0.0, false, 1.0, true);
const OPEN_UNIT: Rule = real(0.0, false, 1.0, false);
const STEPS: Rule = Rule::Count {
    lo: 1,
    hi: 1_000_000_000_000,
};

impl Rule {
    fn accepts(&self, v: &Value) -> bool {
        match (*self, v) {
            (
                Rule::Real {
                    lo,
                    lo_in,
                    hi,
                    hi_in,
                    inf,
                },
                _,
            ) => {
                let x = match v {
                    Value::Float(x) => *x,
                    Value::Integer(i) => *i as f64,
                    _ => return false,
                };
                if x.is_nan() || x == f64::NEG_INFINITY {
                    return false;
                }
                if x == f64::INFINITY {
                    return inf;
                }
                (if lo_in { x >= lo } else { x > lo }) && (if hi_in { x <= hi } else { x < hi })
            }
            (Rule::Count { lo, hi }, Value::Integer(i)) => {
                *i >= 0 && (lo..=hi).contains(&(*i as u64))
            }
            (Rule::Count { .. }, _) => false,
        }
    }
}

fn psc_rules(prefix: &str) -> Vec<(String, Rule)> {
    [
        ("ratio_limit", OPEN_UNIT),
        ("check_interval", STEPS),
        ("max_eq_steps", STEPS),
        ("max_psc_steps", STEPS),
        ("control.bound", OPEN_UNIT),
        ("control.divisor", Rule::Count { lo: 1, hi: 1000 }),
        ("control.growth", real(1.0, true, f64::MAX, true)),
        (
            "time_limit",
            Rule::Real {
                lo: 0.0,
                lo_in: false,
                hi: f64::MAX,
                hi_in: true,
                inf: true,
            },
        ),
    ]
    .into_iter()
    .map(|(k, r)| (format!("{prefix}{k}"), r))
    .collect()
}

fn bond_psc_rules(prefix: &str) -> Vec<(String, Rule)> {
    [
        ("psc.beta1_m_s", POS),
        ("psc.beta2", NONNEG),
        ("psc.sigma_a_pa", NONNEG),
    ]
    .into_iter()
    .map(|(k, r)| (format!("{prefix}{k}"), r))
    .collect()
}

/// The `simulate` schema's rules (module doc of `io::input::scenario`, examples/).
fn scenario_rules() -> Vec<(String, Rule)> {
    let mut r: Vec<(String, Rule)> = [
        (
            "solver.steps",
            Rule::Count {
                lo: 0,
                hi: 1_000_000_000_000,
            },
        ),
        ("solver.dt_s", POS),
        ("solver.timestep_safety", UNIT),
        ("solver.damping", FRACTION),
        ("solver.gravity_m_s2[*]", FINITE),
        ("solver.skin_m", POS),
        ("solver.output_interval", STEPS),
        ("solver.runaway_factor", real(1.0, false, f64::MAX, true)),
        ("materials[*].density_kg_m3", NONNEG),
        ("materials[*].friction", NONNEG),
        ("materials[*].stiffness.emod_pa", POS),
        ("materials[*].stiffness.kratio", NONNEG),
        ("balls[*].radius_m", POS),
        ("balls[*].position_m[*]", FINITE),
        ("balls[*].velocity_m_s[*]", FINITE),
        ("balls[*].spin_rad_s[*]", FINITE),
        ("lattice[*].radius_m", POS),
        ("lattice[*].spacing_m", POS),
        ("lattice[*].origin_m[*]", FINITE),
        ("lattice[*].count[*]", Rule::Count { lo: 1, hi: 200 }),
        ("lattice[*].velocity_jitter_m_s", NONNEG),
        ("walls[*].point_m[*]", FINITE),
        ("walls[*].normal[*]", FINITE),
        ("walls[*].velocity_m_s[*]", FINITE),
        ("loads[*].force_n[*]", FINITE),
        ("loads[*].start_s", NONNEG),
        ("loads[*].ramp_s", NONNEG),
        ("bond_materials[*].emod_pa", POS),
        ("bond_materials[*].kratio", NONNEG),
        ("bond_materials[*].radius_multiplier", POS),
        ("bond_materials[*].tensile_strength_pa", POS),
        ("bond_materials[*].tensile_strength_sd_pa", NONNEG),
        ("bond_materials[*].cohesion_pa", POS),
        ("bond_materials[*].cohesion_sd_pa", NONNEG),
        (
            "bond_materials[*].friction_angle_deg",
            real(0.0, true, 90.0, false),
        ),
        ("bond_install[*].gap_m", FINITE),
        ("servos[*].target_force_n", NONNEG),
        ("servos[*].velocity_limit_m_s", POS),
        ("servos[*].gain", UNIT),
        ("output.psc_interval", STEPS),
    ]
    .into_iter()
    .map(|(k, r)| (k.to_string(), r))
    .collect();
    r.extend(psc_rules("psc."));
    r.extend(bond_psc_rules("bond_materials[*]."));
    r
}

/// The creep schema's rules (module docs of `io::input::creep_scenario`, `specimen::spec`),
/// the specimen description's as `specimen.overrides.*`.
fn creep_rules() -> Vec<(String, Rule)> {
    let mut r: Vec<(String, Rule)> = [
        ("ucs.strain_rate_per_s", POS),
        ("ucs.damping", FRACTION),
        ("ucs.stop_fraction", OPEN_UNIT),
        ("ucs.max_strain", real(0.0, false, 0.5, false)),
        ("ucs.record_every", STEPS),
        ("creep.stages[*].stress_fraction_of_ucs", OPEN_UNIT),
        ("creep.stages[*].stress_pa", POS),
        ("creep.stages[*].duration_s", POS),
        ("creep.servo_v_max_m_s", POS),
        ("creep.load_tolerance", OPEN_UNIT),
        ("creep.max_load_steps", STEPS),
        (
            "creep.failure_strain_factor",
            real(1.0, false, f64::MAX, true),
        ),
        ("creep.damping", FRACTION),
        ("monitor.lower_portion", UNIT),
        (
            "monitor.monitored_rocks",
            Rule::Count {
                lo: 0,
                hi: 1_000_000,
            },
        ),
        ("output.vtu_snapshots", Rule::Count { lo: 0, hi: 10_000 }),
    ]
    .into_iter()
    .map(|(k, r)| (k.to_string(), r))
    .collect();
    r.extend(psc_rules("creep.psc."));
    let o = "specimen.overrides.";
    for (k, rule) in [
        ("radius_m", POS),
        ("height_m", POS),
        ("ball_radius_min_m", POS),
        ("ball_radius_ratio", real(1.0, true, 10.0, true)),
        ("porosity", real(0.2, false, 0.8, false)),
        ("isotropic_stress_pa", POS),
        ("joint_angle_deg", real(0.0, true, 90.0, true)),
        ("joint_thickness_m", POS),
        ("joint_penetration", UNIT),
        ("rock_size_m", POS),
        ("rock_gap_min_m", POS),
        ("rock_volume_fraction", real(0.0, true, 0.9, false)),
        ("install_gap_ratio", real(0.0, true, 1.0, true)),
        ("platen_friction", NONNEG),
        ("genesis.initial_radius_fraction", UNIT),
        (
            "genesis.expansion_stages",
            Rule::Count {
                lo: 1,
                hi: 1_000_000,
            },
        ),
        ("genesis.steps_per_stage", STEPS),
        ("genesis.equilibrium_ratio", OPEN_UNIT),
        ("genesis.max_equilibrium_steps", STEPS),
        ("genesis.floater_contacts", Rule::Count { lo: 0, hi: 20 }),
        ("genesis.timestep_safety", UNIT),
    ] {
        r.push((format!("{o}{k}"), rule));
    }
    for m in ["phyllite", "cement"] {
        r.push((format!("{o}{m}.density"), POS));
        r.push((format!("{o}{m}.friction"), NONNEG));
        r.push((format!("{o}{m}.stiffness.emod_pa"), POS));
        r.push((format!("{o}{m}.stiffness.kratio"), NONNEG));
    }
    for b in ["phyllite_bond", "cement_bond"] {
        for (k, rule) in [
            ("emod", POS),
            ("kratio", NONNEG),
            ("radius_multiplier", POS),
            ("tensile_strength", POS),
            ("tensile_strength_sd", NONNEG),
            ("cohesion", POS),
            ("cohesion_sd", NONNEG),
            ("friction_angle_deg", real(0.0, true, 90.0, false)),
        ] {
            r.push((format!("{o}{b}.{k}"), rule));
        }
        r.extend(bond_psc_rules(&format!("{o}{b}.")));
    }
    r
}

fn rule_of(rules: &[(String, Rule)], path: &[Seg]) -> Option<Rule> {
    let p = pattern(path);
    rules.iter().find(|(k, _)| *k == p).map(|(_, r)| *r)
}

/// Every leaf (and every table, for key insertion) of a TOML tree.
fn walk(v: &Value, path: &mut Vec<Seg>, leaves: &mut Vec<Vec<Seg>>, tables: &mut Vec<Vec<Seg>>) {
    match v {
        Value::Table(t) => {
            tables.push(path.clone());
            for (k, x) in t {
                path.push(Seg::Key(k.clone()));
                walk(x, path, leaves, tables);
                path.pop();
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                path.push(Seg::Index(i));
                walk(x, path, leaves, tables);
                path.pop();
            }
        }
        _ => leaves.push(path.clone()),
    }
}

fn node_mut<'a>(root: &'a mut Value, path: &[Seg]) -> &'a mut Value {
    let mut v = root;
    for s in path {
        v = match s {
            Seg::Key(k) => v.as_table_mut().unwrap().get_mut(k).unwrap(),
            Seg::Index(i) => &mut v.as_array_mut().unwrap()[*i],
        };
    }
    v
}

/// A single-field mutation.
#[derive(Clone, Debug)]
enum Mutation {
    /// Set leaf number `k` (mod the leaf count) to `value`.
    Set(usize, Value),
    /// Insert an unknown key into table number `k`.
    UnknownKey(usize),
    /// Remove leaf number `k`, or (with `true`) the whole top-level entry it is in.
    Remove(usize, bool),
    /// Insert `= =` before byte fraction `f` of the text, or cut the text there.
    Malformed(f64, bool),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let value = prop_oneof![
        Just(Value::Float(f64::NAN)),
        Just(Value::Float(f64::INFINITY)),
        Just(Value::Float(f64::NEG_INFINITY)),
        Just(Value::Float(-1.0)),
        Just(Value::Float(-1e-3)),
        Just(Value::Float(0.0)),
        Just(Value::Integer(0)),
        Just(Value::Integer(-1)),
        Just(Value::Integer(1 << 40)),
        Just(Value::Integer(i64::MAX)),
        Just(Value::Float(1e300)),
        Just(Value::String("x".into())),
        Just(Value::Boolean(true)),
    ];
    prop_oneof![
        8 => (any::<usize>(), value).prop_map(|(k, v)| Mutation::Set(k, v)),
        1 => any::<usize>().prop_map(Mutation::UnknownKey),
        1 => (any::<usize>(), any::<bool>()).prop_map(|(k, t)| Mutation::Remove(k, t)),
        1 => (0.0..1.0f64, any::<bool>()).prop_map(|(f, c)| Mutation::Malformed(f, c)),
    ]
}

/// What a mutation promises: the field whose error is required, if any.
#[derive(Debug)]
struct Expect {
    /// The rejection must name this field (or its parent vector).
    field: Option<String>,
    /// Alternative accepted name (the parent, for vector components and tagged tables).
    parent: Option<String>,
    /// What was done, for messages.
    what: String,
}

/// Apply `m` to `table`; returns the text and what the oracle requires.
fn apply(table: &Table, m: &Mutation, rules: &[(String, Rule)]) -> (String, Expect) {
    let mut root = Value::Table(table.clone());
    let (mut leaves, mut tables) = (Vec::new(), Vec::new());
    walk(&root, &mut Vec::new(), &mut leaves, &mut tables);
    let none = |what: String| Expect {
        field: None,
        parent: None,
        what,
    };
    match m {
        Mutation::Set(k, value) => {
            let path = &leaves[k % leaves.len()];
            *node_mut(&mut root, path) = value.clone();
            let text = toml::to_string(&root).unwrap();
            let what = format!("{} = {value}", show(path));
            let parent = show(&path[..path.len() - 1]);
            match rule_of(rules, path) {
                Some(rule) if !rule.accepts(value) => (
                    text,
                    Expect {
                        field: Some(show(path)),
                        parent: Some(parent),
                        what,
                    },
                ),
                _ => (text, none(what)),
            }
        }
        Mutation::UnknownKey(k) => {
            let path = &tables[k % tables.len()];
            node_mut(&mut root, path)
                .as_table_mut()
                .unwrap()
                .insert("zz_unknown".into(), Value::Integer(1));
            let mut key = path.clone();
            key.push(Seg::Key("zz_unknown".into()));
            let text = toml::to_string(&root).unwrap();
            (
                text,
                Expect {
                    field: Some(show(&key)),
                    parent: Some(show(path)),
                    what: format!("unknown key {}", show(&key)),
                },
            )
        }
        Mutation::Remove(k, top) => {
            let path = &leaves[k % leaves.len()];
            let cut = if *top { &path[..1] } else { &path[..] };
            // Remove the last segment from its parent.
            let (parent, last) = cut.split_at(cut.len() - 1);
            let p = node_mut(&mut root, parent);
            match (&last[0], p) {
                (Seg::Key(key), Value::Table(t)) => {
                    t.remove(key);
                }
                (Seg::Index(i), Value::Array(a)) => {
                    a.remove(*i);
                }
                _ => unreachable!(),
            }
            (
                toml::to_string(&root).unwrap(),
                none(format!("removed {}", show(cut))),
            )
        }
        Mutation::Malformed(f, cut) => {
            let text = toml::to_string(&root).unwrap();
            let mut at = (f * text.len() as f64) as usize;
            while !text.is_char_boundary(at) {
                at -= 1;
            }
            let bad = if *cut {
                text[..at].to_string()
            } else {
                format!("{}\n= =\n{}", &text[..at], &text[at..])
            };
            (bad, none(format!("malformed at byte {at} (cut: {cut})")))
        }
    }
}

/// The field an error message names.
fn named_field(msg: &str) -> Option<&str> {
    let start = msg.find("field `")? + "field `".len();
    let len = msg[start..].find('`')?;
    Some(&msg[start..start + len])
}

/// Check a rejection against the expectation.
fn check_rejection(msg: &str, e: &Expect) -> std::result::Result<(), TestCaseError> {
    let Some(named) = named_field(msg) else {
        return Err(TestCaseError::fail(format!(
            "{}: the rejection names no field: {msg}",
            e.what
        )));
    };
    if let Some(f) = &e.field {
        let ok = named == f || e.parent.as_deref() == Some(named);
        prop_assert!(ok, "{}: must name `{f}`: {msg}", e.what);
    }
    Ok(())
}

// ---------------------------------------------------------------------------------
// simulate scenarios
// ---------------------------------------------------------------------------------

/// Parameters of a generated valid scenario.
#[derive(Clone, Debug)]
struct Gen {
    balls: usize,
    r: f64,
    emod: f64,
    density: f64,
    friction: f64,
    damping: f64,
    gravity: f64,
    velocity: [f64; 3],
    steps: u64,
    interval: u64,
    wall: bool,
    servo: bool,
    load: bool,
    lattice: Option<[u32; 3]>,
    bonds: bool,
    psc: Option<(bool, u64, u64, f64)>,
    fixed_dt: bool,
}

fn scenario_gen() -> impl Strategy<Value = Gen> {
    (
        (
            1usize..=4,
            1e-3..1e-2f64,
            1e6..1e9f64,
            500.0..5000.0f64,
            0.0..1.0f64,
        ),
        (
            0.0..0.9f64,
            -10.0..0.0f64,
            prop::array::uniform3(-0.1..0.1f64),
        ),
        (
            0u64..20,
            1u64..10,
            any::<bool>(),
            any::<bool>(),
            any::<bool>(),
        ),
        (
            prop::option::of(prop::array::uniform3(1u32..3)),
            any::<bool>(),
            prop::option::of((any::<bool>(), 1u64..5, 50u64..300, 1e-3..0.5f64)),
            any::<bool>(),
        ),
    )
        .prop_map(|(a, b, c, d)| Gen {
            balls: a.0,
            r: a.1,
            emod: a.2,
            density: a.3,
            friction: a.4,
            damping: b.0,
            gravity: b.1,
            velocity: b.2,
            steps: c.0,
            interval: c.1,
            wall: c.2,
            servo: c.2 && c.3,
            load: c.4,
            lattice: d.0,
            bonds: d.1,
            psc: d.2,
            fixed_dt: d.3,
        })
}

fn scenario_text(g: &Gen) -> String {
    let r = g.r;
    let mut s = format!(
        "version = 1\n[solver]\nsteps = {}\ndamping = {}\ngravity_m_s2 = [0.0, 0.0, {}]\n\
         output_interval = {}\ntimestep_safety = 0.8\n",
        g.steps, g.damping, g.gravity, g.interval
    );
    if g.fixed_dt {
        s += "dt_s = 1e-9\n";
    }
    s += &format!(
        "[[materials]]\nname = \"m\"\ndensity_kg_m3 = {}\nfriction = {}\n\
         stiffness = {{ convention = \"effective_modulus\", emod_pa = {}, kratio = 1.5 }}\n",
        g.density, g.friction, g.emod
    );
    for i in 0..g.balls {
        let v = g.velocity;
        s += &format!(
            "[[balls]]\nid = {}\nmaterial = \"m\"\nposition_m = [{}, 0.0, 0.0]\nradius_m = {r}\n\
             velocity_m_s = [{}, {}, {}]\nspin_rad_s = [0.0, 0.0, 0.0]\n",
            i + 1,
            2.2 * r * i as f64,
            v[0],
            v[1],
            v[2]
        );
    }
    if let Some(c) = g.lattice {
        s += &format!(
            "[[lattice]]\nid_start = 100\nmaterial = \"m\"\nradius_m = {r}\norigin_m = [0.0, 1.0, 0.0]\n\
             count = [{}, {}, {}]\nspacing_m = {}\nvelocity_jitter_m_s = 0.01\nseed = 3\n",
            c[0],
            c[1],
            c[2],
            2.5 * r
        );
    }
    if g.wall {
        s += &format!(
            "[[walls]]\nid = 1\nmaterial = \"m\"\npoint_m = [0.0, 0.0, {}]\nnormal = [0.0, 0.0, 1.0]\n\
             velocity_m_s = [0.0, 0.0, 0.0]\n",
            -1.1 * r
        );
    }
    if g.servo {
        s += "[[servos]]\nwall = 1\ntarget_force_n = 1.0\nvelocity_limit_m_s = 0.01\ngain = 0.5\n\
              refresh_steps = 10\n";
    }
    if g.load {
        s += "[[loads]]\nball = 1\nforce_n = [0.1, 0.0, 0.0]\nmoment_n_m = [0.0, 0.0, 0.0]\n\
              start_s = 0.0\nramp_s = 1e-4\n";
    }
    if g.bonds || g.psc.is_some() {
        s += "[[bond_materials]]\nname = \"b\"\nemod_pa = 1e8\nkratio = 1.5\nradius_multiplier = 1.0\n\
              tensile_strength_pa = 1e6\ntensile_strength_sd_pa = 0.0\ncohesion_pa = 1e6\n\
              cohesion_sd_pa = 0.0\nfriction_angle_deg = 10.0\n\
              psc = { beta1_m_s = 1e-10, beta2 = 8.0, sigma_a_pa = 1e5 }\n";
        s += &format!(
            "[[bond_install]]\nmaterial = \"b\"\ngap_m = {}\nseed = 2\n",
            0.3 * r
        );
    }
    if let Some((fis, psc_steps, eq_steps, ratio)) = g.psc {
        let control = if fis {
            "{ mode = \"psc_fis\", divisor = 4, growth = 2.0 }"
        } else {
            "{ mode = \"accuracy\", bound = 0.01 }"
        };
        s += &format!(
            "[psc]\nratio_limit = {ratio}\ncheck_interval = 10\nmax_eq_steps = {eq_steps}\n\
             max_psc_steps = {psc_steps}\ntime_limit = 1e9\ncontrol = {control}\n\
             density_scaling = true\n[output]\npsc_interval = 1\nballs = true\n"
        );
    }
    s
}

static CASE: AtomicUsize = AtomicUsize::new(0);

/// Run `simulate` on `text`; returns (exit code, stderr).
fn cli(text: &str) -> (i32, String) {
    let n = CASE.fetch_add(1, Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("bc-fuzz-{}-{n}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let file: PathBuf = dir.join("s.toml");
    std::fs::write(&file, text).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_backfill-creep"))
        .arg("simulate")
        .arg(&file)
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    (out.status.code().unwrap_or(-1), err)
}

fn runner(cases: u32, seed: u64) -> TestRunner {
    TestRunner::new(Config {
        cases,
        failure_persistence: None,
        rng_seed: RngSeed::Fixed(seed),
        ..Config::default()
    })
}

/// Check one `simulate` input: in process and on the command line.
fn check_simulate(
    text: &str,
    e: &Expect,
    must_run: bool,
) -> std::result::Result<(), TestCaseError> {
    let parsed = std::panic::catch_unwind(|| scenario::parse(text, "s.toml").map(|_| ()));
    let parsed = parsed.map_err(|_| TestCaseError::fail(format!("{}: parse panicked", e.what)))?;
    let (code, stderr) = cli(text);
    prop_assert!(
        !stderr.contains("panicked"),
        "{}: the CLI panicked: {stderr}",
        e.what
    );
    match parsed {
        Ok(()) => {
            prop_assert!(e.field.is_none(), "{}: accepted, must be rejected", e.what);
            if must_run {
                prop_assert_eq!(code, 0, "{}: a valid scenario failed: {}", e.what, stderr);
            } else {
                prop_assert!(
                    code == 0 || (code == 1 && stderr.contains("unstable")),
                    "{}: exit {code}: {stderr}",
                    e.what
                );
            }
        }
        Err(err) => {
            let msg = err.to_string();
            check_rejection(&msg, e)?;
            prop_assert_eq!(code, 1, "{}: {}", e.what, stderr);
            // The CLI reports the same error (its file name is its own path).
            let tail = &msg["s.toml".len()..];
            prop_assert!(
                stderr.contains(tail),
                "{}: CLI said {stderr}, parse said {msg}",
                e.what
            );
        }
    }
    Ok(())
}

#[test]
fn simulate_scenarios_valid_and_mutated() {
    let rules = scenario_rules();
    let mut valid = runner(48, 11);
    valid
        .run(&scenario_gen(), |g| {
            let text = scenario_text(&g);
            let e = Expect {
                field: None,
                parent: None,
                what: format!("valid {g:?}"),
            };
            check_simulate(&text, &e, true)
        })
        .unwrap();
    let mut mutated = runner(400, 12);
    let (total, rejected) = (Cell::new(0usize), Cell::new(0usize));
    mutated
        .run(&(scenario_gen(), mutation()), |(g, m)| {
            let table: Table = scenario_text(&g).parse().unwrap();
            let (text, e) = apply(&table, &m, &rules);
            total.set(total.get() + 1);
            if scenario::parse(&text, "s.toml").is_err() {
                rejected.set(rejected.get() + 1);
            }
            check_simulate(&text, &e, false)
        })
        .unwrap();
    let (total, rejected) = (total.get(), rejected.get());
    eprintln!("simulate fuzz: {total} mutated scenarios, {rejected} rejected, 0 panics");
    measured::record("fuzz01_inputs.simulate_cases", (48 + total) as f64);
}

// ---------------------------------------------------------------------------------
// creep scenarios and specimen descriptions
// ---------------------------------------------------------------------------------

fn creep_gen() -> impl Strategy<Value = Table> {
    (
        (any::<bool>(), 0usize..3, 1u64..100, any::<bool>()),
        (
            prop::option::of(0.3..0.5f64),
            prop::option::of(1e-17..1e-14f64),
            prop::option::of(1u32..12),
            prop::option::of(0.0..0.5f64),
            prop::option::of(0.0..90.0f64),
            prop::option::of(1e6..1e8f64),
        ),
        (prop::collection::vec(0.3..0.95f64, 1..4), any::<bool>()),
    )
        .prop_map(|((t2, res, seed, cluster), o, (stages, fis))| {
            let mut t: Table = creep_scenario::DEFAULT_SCENARIO.parse().unwrap();
            let sp = t.get_mut("specimen").unwrap().as_table_mut().unwrap();
            sp.insert(
                "type".into(),
                Value::String(if t2 { "II" } else { "I" }.into()),
            );
            sp.insert(
                "resolution".into(),
                Value::String(["test", "default", "fine"][res].into()),
            );
            sp.insert("seed".into(), Value::Integer(seed as i64));
            sp.insert(
                "rock_model".into(),
                Value::String(if cluster { "cluster" } else { "clump" }.into()),
            );
            let mut over = Table::new();
            if let Some(p) = o.0 {
                over.insert("porosity".into(), Value::Float(p));
            }
            if let Some(b) = o.1 {
                over.insert(
                    "cement_bond".into(),
                    tbl(&[("psc", tbl(&[("beta1_m_s", Value::Float(b))]))]),
                );
            }
            if let Some(n) = o.2 {
                over.insert(
                    "genesis".into(),
                    tbl(&[("expansion_stages", Value::Integer(n.into()))]),
                );
            }
            if let Some(f) = o.3 {
                over.insert("rock_volume_fraction".into(), Value::Float(f));
            }
            if let Some(a) = o.4 {
                over.insert("joint_angle_deg".into(), Value::Float(a));
            }
            if let Some(s) = o.5 {
                over.insert(
                    "phyllite_bond".into(),
                    tbl(&[
                        ("tensile_strength", Value::Float(s)),
                        ("cohesion", Value::Float(s)),
                    ]),
                );
            }
            // Give the whole cement material so mutations reach every material key.
            over.insert(
                "cement".into(),
                tbl(&[
                    ("name", Value::String("cement-tailings".into())),
                    ("density", Value::Float(2000.0)),
                    ("friction", Value::Float(0.4)),
                    (
                        "stiffness",
                        tbl(&[
                            ("convention", Value::String("ball_modulus".into())),
                            ("emod_pa", Value::Float(7.0e9)),
                            ("kratio", Value::Float(0.8)),
                        ]),
                    ),
                ]),
            );
            sp.insert("overrides".into(), Value::Table(over));
            let n = stages.len();
            let list: Vec<Value> = stages
                .iter()
                .enumerate()
                .map(|(k, &f)| {
                    let mut s = Table::new();
                    s.insert("stress_fraction_of_ucs".into(), Value::Float(f));
                    if k + 1 < n {
                        s.insert("duration_s".into(), Value::Float(1e3 * (k + 1) as f64));
                    }
                    Value::Table(s)
                })
                .collect();
            let cr = t.get_mut("creep").unwrap().as_table_mut().unwrap();
            cr.insert("stages".into(), Value::Array(list));
            if !fis {
                cr.get_mut("psc").unwrap().as_table_mut().unwrap().insert(
                    "control".into(),
                    tbl(&[
                        ("mode", Value::String("accuracy".into())),
                        ("bound", Value::Float(0.01)),
                    ]),
                );
            }
            t
        })
}

fn check_creep(text: &str, e: &Expect) -> std::result::Result<(), TestCaseError> {
    let r = std::panic::catch_unwind(|| creep_scenario::parse(text, "c.toml").map(|_| ()));
    let r = r.map_err(|_| TestCaseError::fail(format!("{}: parse panicked", e.what)))?;
    match r {
        Ok(()) => prop_assert!(e.field.is_none(), "{}: accepted, must be rejected", e.what),
        Err(err) => check_rejection(&err.to_string(), e)?,
    }
    Ok(())
}

#[test]
fn creep_scenarios_and_specimen_descriptions_valid_and_mutated() {
    let rules = creep_rules();
    let mut valid = runner(64, 21);
    valid
        .run(&creep_gen(), |t| {
            let text = toml::to_string(&t).unwrap();
            let r = creep_scenario::parse(&text, "c.toml");
            prop_assert!(
                r.is_ok(),
                "a valid scenario was rejected: {:?}\n{text}",
                r.err()
            );
            Ok(())
        })
        .unwrap();
    let mut mutated = runner(1500, 22);
    let (total, rejected) = (Cell::new(0usize), Cell::new(0usize));
    mutated
        .run(&(creep_gen(), mutation()), |(t, m)| {
            let (text, e) = apply(&t, &m, &rules);
            total.set(total.get() + 1);
            if creep_scenario::parse(&text, "c.toml").is_err() {
                rejected.set(rejected.get() + 1);
            }
            check_creep(&text, &e)
        })
        .unwrap();
    let (total, rejected) = (total.get(), rejected.get());
    eprintln!("creep fuzz: {total} mutated scenarios, {rejected} rejected, 0 panics");
    measured::record("fuzz01_inputs.creep_cases", (64 + total) as f64);
}
