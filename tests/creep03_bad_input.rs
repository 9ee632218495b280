//! Bad creep-scenario and specimen-description input: each invalid description is
//! rejected at parse time (before any genesis) with an error that names the file, the
//! field's full path and what is accepted; none panics.
//!
//! The oracle is the schema as documented (module docs of `io::input::creep_scenario`,
//! `io::input::validate`, `specimen::spec`): each case makes one field invalid and states the
//! field the error must name and words it must say.

use backfill_creep::io::input::creep_scenario::{self, DEFAULT_SCENARIO};
use rstest::rstest;

mod measured;

/// `DEFAULT_SCENARIO` with the first `from` replaced by `to` must be rejected by
/// `creep_scenario::parse`, naming `field` and saying `says`.
fn rejection(from: &str, to: &str, field: &str, says: &str) -> String {
    assert!(DEFAULT_SCENARIO.contains(from), "fixture lacks {from:?}");
    let text = DEFAULT_SCENARIO.replacen(from, to, 1);
    let msg = creep_scenario::parse(&text, "bad.toml")
        .expect_err("must be rejected")
        .to_string();
    assert!(msg.starts_with("bad.toml: "), "{msg}");
    assert!(
        msg.contains(&format!("field `{field}`")),
        "error does not name `{field}`: {msg}"
    );
    assert!(msg.contains(says), "error does not say {says:?}: {msg}");
    msg
}

/// An `[specimen.overrides]` table inserted after the `[specimen]` section.
fn with_overrides(table: &str) -> String {
    format!("rock_model = \"clump\"\n[specimen.overrides]\n{table}\n")
}

const SPEC: &str = "rock_model = \"clump\"";

#[test]
fn the_default_scenario_and_a_valid_override_pass() {
    creep_scenario::parse(DEFAULT_SCENARIO, "good.toml").unwrap();
    let text = DEFAULT_SCENARIO.replacen(
        SPEC,
        &with_overrides("cement_bond = { psc = { beta1_m_s = 8e-16 } }\nporosity = 0.41"),
        1,
    );
    let sc = creep_scenario::parse(&text, "good.toml").unwrap();
    let spec = sc.specimen_spec("good.toml").unwrap().unwrap();
    assert_eq!(spec.cement_bond.psc.unwrap().beta1_m_s, 8e-16);
    assert_eq!(spec.porosity, 0.41);
    // The rest of the PSC table keeps the preset's values (the merge is per key).
    assert_eq!(
        spec.cement_bond.psc.unwrap().beta2,
        backfill_creep::specimen::spec::Resolution::Default.calibrated_beta2()
    );
}

/// A user's β₂ override wins over the resolution preset's calibrated value at every
/// resolution (the calibration trials rely on it), and only on the bond it names.
#[test]
fn a_beta2_override_wins_over_the_resolution_preset() {
    for (res, preset) in [("test", 54.8), ("default", 61.4), ("fine", 61.4)] {
        let text = DEFAULT_SCENARIO
            .replacen(
                "resolution = \"default\"",
                &format!("resolution = \"{res}\""),
                1,
            )
            .replacen(
                SPEC,
                &with_overrides("cement_bond = { psc = { beta2 = 40.0 } }"),
                1,
            );
        assert!(text.contains(&format!("resolution = \"{res}\"")));
        let sc = creep_scenario::parse(&text, "good.toml").unwrap();
        let spec = sc.specimen_spec("good.toml").unwrap().unwrap();
        assert_eq!(spec.cement_bond.psc.unwrap().beta2, 40.0, "{res}");
        assert_eq!(spec.phyllite_bond.psc.unwrap().beta2, preset, "{res}");
    }
}

/// The ball storage order: the order of creation at the test and default resolutions,
/// spatial at the fine one (specimen::spec::BallOrder's documented presets), and an
/// override of it, or of another genesis control, keeps the rest of the preset's
/// (the merge is per key).
#[test]
fn the_ball_order_is_the_presets_and_an_override_changes_only_it() {
    use backfill_creep::specimen::spec::BallOrder;
    for (res, order) in [
        ("test", BallOrder::Generation),
        ("default", BallOrder::Generation),
        ("fine", BallOrder::Spatial),
    ] {
        let at = |over: &str| {
            let mut text = DEFAULT_SCENARIO.replacen(
                "resolution = \"default\"",
                &format!("resolution = \"{res}\""),
                1,
            );
            if !over.is_empty() {
                text = text.replacen(SPEC, &with_overrides(over), 1);
            }
            let sc = creep_scenario::parse(&text, "good.toml").unwrap();
            sc.specimen_spec("good.toml").unwrap().unwrap()
        };
        assert_eq!(at("").genesis.ball_order, order, "{res}");
        let other = at("genesis = { max_equilibrium_steps = 5000 }");
        assert_eq!(other.genesis.ball_order, order, "{res}");
        assert_eq!(other.genesis.max_equilibrium_steps, 5000);
        for (name, want) in [
            ("spatial", BallOrder::Spatial),
            ("generation", BallOrder::Generation),
        ] {
            let s = at(&format!("genesis = {{ ball_order = \"{name}\" }}"));
            assert_eq!(s.genesis.ball_order, want, "{res} {name}");
            assert_eq!(s.genesis.steps_per_stage, at("").genesis.steps_per_stage);
        }
    }
}

#[rstest]
// --- [specimen.overrides]: unknown keys at every nesting level ---
#[case::nested_bond_typo(
    SPEC,
    &with_overrides("cement_bond = { tensile_strength = 6e6, tensile_strenght = 3.0 }"),
    "specimen.overrides.cement_bond.tensile_strenght",
    "unknown field"
)]
#[case::top_level_override_typo(
    SPEC,
    &with_overrides("radius = 0.03"),
    "specimen.overrides.radius",
    "unknown field"
)]
#[case::psc_typo(
    SPEC,
    &with_overrides("phyllite_bond = { psc = { beta_1 = 1e-15 } }"),
    "specimen.overrides.phyllite_bond.psc.beta_1",
    "unknown field"
)]
#[case::material_typo(
    SPEC,
    &with_overrides("cement = { densty = 1900.0 }"),
    "specimen.overrides.cement.densty",
    "unknown field"
)]
#[case::stiffness_typo(
    SPEC,
    &with_overrides("phyllite = { stiffness = { emod = 1e9 } }"),
    "specimen.overrides.phyllite.stiffness",
    "unknown field"
)]
#[case::genesis_typo(
    SPEC,
    &with_overrides("genesis = { expansion_stage = 4 }"),
    "specimen.overrides.genesis.expansion_stage",
    "unknown field"
)]
#[case::ball_order_unknown(
    SPEC,
    &with_overrides("genesis = { ball_order = \"morton\" }"),
    "specimen.overrides.genesis.ball_order",
    "expected `generation` or `spatial`"
)]
#[case::override_wrong_type(
    SPEC,
    &with_overrides("radius_m = \"big\""),
    "specimen.overrides.radius_m",
    "invalid type"
)]
// --- [specimen.overrides]: ranges of every material, bond, PSC and genesis field ---
#[case::negative_beta1(
    SPEC,
    &with_overrides("cement_bond = { psc = { beta1_m_s = -4e-16, beta2 = 20.0, sigma_a_pa = 0.9e6 } }"),
    "specimen.overrides.cement_bond.psc.beta1_m_s",
    "-4e-16 is out of range; accepted: > 0"
)]
#[case::negative_sigma_a(
    SPEC,
    &with_overrides("phyllite_bond = { psc = { sigma_a_pa = -1.0 } }"),
    "specimen.overrides.phyllite_bond.psc.sigma_a_pa",
    "accepted: >= 0"
)]
#[case::infinite_bond_modulus(
    SPEC,
    &with_overrides("cement_bond = { emod = inf }"),
    "specimen.overrides.cement_bond.emod",
    "inf is out of range; accepted: > 0"
)]
#[case::bond_friction_90(
    SPEC,
    &with_overrides("cement_bond = { friction_angle_deg = 90.0 }"),
    "specimen.overrides.cement_bond.friction_angle_deg",
    "accepted: [0, 90)"
)]
#[case::negative_strength_sd(
    SPEC,
    &with_overrides("phyllite_bond = { tensile_strength_sd = -1e6 }"),
    "specimen.overrides.phyllite_bond.tensile_strength_sd",
    "accepted: >= 0"
)]
#[case::negative_particle_friction(
    SPEC,
    &with_overrides("cement = { friction = -0.4 }"),
    "specimen.overrides.cement.friction",
    "accepted: >= 0"
)]
#[case::zero_particle_density(
    SPEC,
    &with_overrides("phyllite = { density = 0.0 }"),
    "specimen.overrides.phyllite.density",
    "accepted: > 0"
)]
#[case::nan_ball_modulus(
    SPEC,
    &with_overrides("cement = { stiffness = { convention = \"ball_modulus\", emod_pa = nan, kratio = 0.8 } }"),
    "specimen.overrides.cement.stiffness.emod_pa",
    "NaN is out of range"
)]
#[case::nan_porosity(
    SPEC,
    &with_overrides("porosity = nan"),
    "specimen.overrides.porosity",
    "accepted: (0.2, 0.8)"
)]
#[case::zero_ball_radius(
    SPEC,
    &with_overrides("ball_radius_min_m = 0.0"),
    "specimen.overrides.ball_radius_min_m",
    "accepted: > 0"
)]
#[case::huge_ball_count(
    SPEC,
    &with_overrides("ball_radius_min_m = 1e-5"),
    "specimen.overrides.ball_radius_min_m",
    "at most 10000000 balls"
)]
#[case::gap_max_below_min(
    SPEC,
    &with_overrides("rock_gap_max_m = 0.001"),
    "specimen.overrides.rock_gap_max_m",
    "accepted: >= 0.006"
)]
#[case::genesis_fraction(
    SPEC,
    &with_overrides("genesis = { initial_radius_fraction = 1.5 }"),
    "specimen.overrides.genesis.initial_radius_fraction",
    "accepted: (0, 1]"
)]
#[case::genesis_zero_stages(
    SPEC,
    &with_overrides("genesis = { expansion_stages = 0 }"),
    "specimen.overrides.genesis.expansion_stages",
    "accepted: 1 to"
)]
#[case::genesis_huge_floaters(
    SPEC,
    &with_overrides("genesis = { floater_contacts = 4000000000 }"),
    "specimen.overrides.genesis.floater_contacts",
    "accepted: 0 to 20"
)]
#[case::overrides_with_file(
    SPEC,
    "rock_model = \"clump\"\nfile = \"s.json\"\n[specimen.overrides]\nporosity = 0.4\n",
    "specimen.overrides",
    "not allowed with specimen.file"
)]
#[case::unknown_type("type = \"I\"", "type = \"III\"", "specimen.type", "unknown variant")]
// --- [creep], [creep.psc], [ucs], [monitor], [output] ---
#[case::psc_ratio_nan(
    "ratio_limit = 1e-4",
    "ratio_limit = nan",
    "creep.psc.ratio_limit",
    "accepted: (0, 1)"
)]
#[case::psc_growth_below_one(
    "growth = 2.0",
    "growth = 0.5",
    "creep.psc.control.growth",
    "accepted: >= 1"
)]
#[case::psc_zero_divisor(
    "divisor = 4",
    "divisor = 0",
    "creep.psc.control.divisor",
    "accepted: 1 to 1000"
)]
#[case::psc_unknown_mode(
    "mode = \"psc_fis\"",
    "mode = \"fast\"",
    "creep.psc.control.mode",
    "unknown variant"
)]
#[case::psc_huge_interval(
    "check_interval = 50",
    "check_interval = 1000000000000000",
    "creep.psc.check_interval",
    "accepted: 1 to 1000000000000"
)]
#[case::psc_zero_eq_steps(
    "max_eq_steps = 20000",
    "max_eq_steps = 0",
    "creep.psc.max_eq_steps",
    "accepted: 1 to"
)]
#[case::psc_negative_time_limit(
    "density_scaling = true",
    "density_scaling = true\ntime_limit = -1.0",
    "creep.psc.time_limit",
    "accepted: > 0 (inf for no limit)"
)]
#[case::psc_typo(
    "ratio_limit = 1e-4",
    "ratio_limt = 1e-4",
    "creep.psc.ratio_limt",
    "unknown field"
)]
#[case::creep_damping_one(
    "damping = 0.7\n\n[creep.psc]",
    "damping = 1.0\n\n[creep.psc]",
    "creep.damping",
    "accepted: [0, 1)"
)]
#[case::load_tolerance_neg_inf(
    "load_tolerance = 0.01",
    "load_tolerance = -inf",
    "creep.load_tolerance",
    "-inf is out of range; accepted: (0, 1)"
)]
#[case::failure_factor_one(
    "failure_strain_factor = 2.0",
    "failure_strain_factor = 1.0",
    "creep.failure_strain_factor",
    "accepted: > 1"
)]
#[case::no_stages(
    "stages = [{ stress_fraction_of_ucs = 0.8 }]",
    "stages = []",
    "creep.stages",
    "one or more"
)]
#[case::stage_both_stresses(
    "stages = [{ stress_fraction_of_ucs = 0.8 }]",
    "stages = [{ stress_fraction_of_ucs = 0.8, stress_pa = 1e6 }]",
    "creep.stages[0].stress_pa",
    "exactly one"
)]
#[case::stage_negative_duration(
    "stages = [{ stress_fraction_of_ucs = 0.8 }]",
    "stages = [{ stress_fraction_of_ucs = 0.6, duration_s = -5.0 }, { stress_fraction_of_ucs = 0.8 }]",
    "creep.stages[0].duration_s",
    "accepted: > 0"
)]
#[case::zero_servo_speed(
    "# servo_v_max_m_s = 0.05",
    "servo_v_max_m_s = 0.0",
    "creep.servo_v_max_m_s",
    "accepted: > 0"
)]
#[case::load_faster_than_ucs(
    "load_strain_rate_per_s = 0.1",
    "load_strain_rate_per_s = 0.2",
    "creep.load_strain_rate_per_s",
    "at most the UCS test's rate"
)]
#[case::post_failure_strain_too_large(
    "post_failure_strain = 0.002",
    "post_failure_strain = 0.5",
    "creep.post_failure_strain",
    "accepted: [0, 0.1]"
)]
#[case::zero_max_ratio_limit(
    "max_ratio_limit = 1e-2",
    "max_ratio_limit = 0.0",
    "creep.psc.max_ratio_limit",
    "accepted: (0, 1)"
)]
#[case::ucs_zero_rate(
    "strain_rate_per_s = 0.1",
    "strain_rate_per_s = 0.0",
    "ucs.strain_rate_per_s",
    "accepted: > 0"
)]
#[case::ucs_max_strain(
    "max_strain = 0.03",
    "max_strain = 0.9",
    "ucs.max_strain",
    "accepted: (0, 0.5)"
)]
#[case::ucs_record_zero(
    "record_every = 50",
    "record_every = 0",
    "ucs.record_every",
    "accepted: 1 to"
)]
#[case::monitor_portion(
    "lower_portion = 0.5",
    "lower_portion = 0.0",
    "monitor.lower_portion",
    "accepted: (0, 1]"
)]
#[case::huge_snapshot_count(
    "vtu_snapshots = 4",
    "vtu_snapshots = 1000000000",
    "output.vtu_snapshots",
    "accepted: 0 to 10000"
)]
#[case::negative_count(
    "monitored_rocks = 3",
    "monitored_rocks = -3",
    "monitor.monitored_rocks",
    "invalid value"
)]
#[case::output_typo("plots = true", "plot = true", "output.plot", "unknown field")]
#[case::bad_version("version = 1", "version = 2", "version", "accepted: 1")]
fn invalid_descriptions_name_the_field(
    #[case] from: &str,
    #[case] to: &str,
    #[case] field: &str,
    #[case] says: &str,
) {
    rejection(from, to, field, says);
}

#[test]
fn syntax_errors_and_missing_sections_name_the_document() {
    let e = creep_scenario::parse("version = = 1", "broken.toml")
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("broken.toml: field `<document>`"), "{e}");
    let text = DEFAULT_SCENARIO.replacen("[output]", "[outputs]", 1);
    let e = creep_scenario::parse(&text, "bad.toml")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("field `outputs`") && e.contains("unknown field"),
        "{e}"
    );
    let cut = DEFAULT_SCENARIO.find("\n[creep]").unwrap();
    let end = DEFAULT_SCENARIO.find("\n[monitor]").unwrap();
    let text = format!("{}{}", &DEFAULT_SCENARIO[..cut], &DEFAULT_SCENARIO[end..]);
    let e = creep_scenario::parse(&text, "bad.toml")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("field `<document>`") && e.contains("missing field `creep`"),
        "{e}"
    );
}

/// A valid study description (issue 15) the study cases below break one field of.
const STUDY: &str = "version = 1
types = [\"I\", \"II\"]
seeds = [1, 2]
stress_fractions = [0.8]
resolutions = [\"test\"]
[joint_angles_deg]
I = [40.0, 50.0]
II = [60.0, 70.0]
[findings]
alpha = 0.05
bootstrap_resamples = 1000
[scenario.overrides]
creep = { damping = 0.7 }
";

#[test]
fn the_study_description_passes() {
    let s =
        backfill_creep::study::spec::parse(STUDY, "good.toml", std::path::Path::new(".")).unwrap();
    // 2 Type-I angles + 2 Type-II angles, 2 seeds each.
    assert_eq!(s.cases().unwrap().len(), 8);
    // The horizontal reading as well: Type-I's {40, 50} swap (the same two cases, now in
    // both readings); Type-II's 60 and 70 from the horizontal are 30 and 20 from the axis.
    let text = STUDY.replacen(
        "resolutions = [\"test\"]",
        "resolutions = [\"test\"]\nangle_from = [\"axis\", \"horizontal\"]",
        1,
    );
    let s =
        backfill_creep::study::spec::parse(&text, "good.toml", std::path::Path::new(".")).unwrap();
    let cases = s.cases().unwrap();
    assert_eq!(cases.len(), 12);
    let names: Vec<&str> = cases.iter().map(|c| c.name.as_str()).collect();
    assert!(names.contains(&"II-a20-s1-f0.8-test") && names.contains(&"II-a30-s2-f0.8-test"));
    let i40 = cases
        .iter()
        .find(|c| c.name == "I-a40-s1-f0.8-test")
        .unwrap();
    assert_eq!(i40.readings.len(), 2);
    let ii20 = cases
        .iter()
        .find(|c| c.name == "II-a20-s1-f0.8-test")
        .unwrap();
    assert_eq!(ii20.readings.len(), 1);
}

#[rstest]
#[case::unknown_key("seeds = [1, 2]", "seed = [1, 2]", "seed", "unknown field")]
#[case::duplicate_seed("seeds = [1, 2]", "seeds = [1, 1]", "seeds[1]", "listed twice")]
#[case::fraction_above_one(
    "stress_fractions = [0.8]",
    "stress_fractions = [0.8, 1.2]",
    "stress_fractions[1]",
    "1.2 is out of range; accepted: (0, 1)"
)]
#[case::angle_above_90(
    "II = [60.0, 70.0]",
    "II = [60.0, 95.0]",
    "joint_angles_deg.II[1]",
    "95 is out of range; accepted: [0, 90]"
)]
#[case::alpha("alpha = 0.05", "alpha = 0.7", "findings.alpha", "accepted: (0, 0.5)")]
#[case::resamples(
    "bootstrap_resamples = 1000",
    "bootstrap_resamples = 10",
    "findings.bootstrap_resamples",
    "accepted: 100 to 10000000"
)]
#[case::equivalence_margin(
    "bootstrap_resamples = 1000",
    "bootstrap_resamples = 1000\nequivalence_margin = 0.0",
    "findings.equivalence_margin",
    "0 is out of range; accepted: (0, 10]"
)]
#[case::override_typo(
    "creep = { damping = 0.7 }",
    "creep = { dampin = 0.7 }",
    "scenario.overrides.creep.dampin",
    "unknown field"
)]
#[case::override_range(
    "creep = { damping = 0.7 }",
    "creep = { damping = 1.0 }",
    "scenario.overrides.creep.damping",
    "1 is out of range; accepted: [0, 1)"
)]
#[case::no_types(
    "types = [\"I\", \"II\"]",
    "types = []",
    "types",
    "accepted: 1 to 2 entries"
)]
#[case::unknown_type(
    "types = [\"I\", \"II\"]",
    "types = [\"I\", \"III\"]",
    "types[1]",
    "unknown variant"
)]
#[case::unknown_reading(
    "resolutions = [\"test\"]",
    "resolutions = [\"test\"]\nangle_from = [\"vertical\"]",
    "angle_from[0]",
    "unknown variant"
)]
#[case::missing_base(
    "[scenario.overrides]",
    "[scenario]\nbase = \"no-such-scenario.toml\"\n[scenario.overrides]",
    "scenario.base",
    "does not exist"
)]
#[case::study_version("version = 1", "version = 2", "version", "accepted: 1")]
fn invalid_studies_name_the_field(
    #[case] from: &str,
    #[case] to: &str,
    #[case] field: &str,
    #[case] says: &str,
) {
    assert!(STUDY.contains(from), "fixture lacks {from:?}");
    let text = STUDY.replacen(from, to, 1);
    let msg = backfill_creep::study::spec::parse(&text, "bad.toml", std::path::Path::new("."))
        .expect_err("must be rejected")
        .to_string();
    assert!(msg.starts_with("bad.toml: "), "{msg}");
    assert!(
        msg.contains(&format!("field `{field}`")),
        "error does not name `{field}`: {msg}"
    );
    assert!(msg.contains(says), "error does not say {says:?}: {msg}");
}
