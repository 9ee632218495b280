//! Oracle 8: bad input. Each invalid scenario is rejected with an error that names the
//! file, the field and what is accepted; none panics.

use backfill_creep::io::input::scenario;
use rstest::rstest;

mod common;

const GOOD: &str = r#"
version = 1
[solver]
steps = 10
[[materials]]
name = "m"
density_kg_m3 = 1000.0
friction = 0.5
stiffness = { convention = "effective_modulus", emod_pa = 1e8, kratio = 1.5 }
[[balls]]
id = 1
material = "m"
position_m = [0.0, 0.0, 0.0]
radius_m = 0.01
[[balls]]
id = 2
material = "m"
position_m = [0.03, 0.0, 0.0]
radius_m = 0.01
[[walls]]
id = 1
material = "m"
point_m = [0.0, 0.0, -0.01]
normal = [0.0, 0.0, 1.0]
"#;

#[test]
fn the_base_scenario_is_valid() {
    scenario::parse(GOOD, "good.toml").unwrap();
}

#[rstest]
#[case::unknown_key(
    "radius_m = 0.01\n[[balls]]",
    "radius_m = 0.01\ncolour = 3\n[[balls]]",
    "balls[0].colour",
    "unknown field"
)]
#[case::negative_radius(
    "radius_m = 0.01\n[[balls]]",
    "radius_m = -0.01\n[[balls]]",
    "balls[0].radius_m",
    "> 0"
)]
#[case::duplicate_id("id = 2\nmaterial", "id = 1\nmaterial", "balls[1].id", "duplicate")]
#[case::zero_density(
    "density_kg_m3 = 1000.0",
    "density_kg_m3 = 0.0",
    "balls[0].material",
    "density"
)]
#[case::negative_kratio(
    "kratio = 1.5",
    "kratio = -1.0",
    "materials[0].stiffness.kratio",
    ">= 0"
)]
#[case::negative_friction("friction = 0.5", "friction = -0.1", "materials[0].friction", ">= 0")]
#[case::zero_normal(
    "normal = [0.0, 0.0, 1.0]",
    "normal = [0.0, 0.0, 0.0]",
    "walls[0].normal",
    "non-zero"
)]
#[case::bad_version("version = 1", "version = 2", "version", "accepted: 1")]
#[case::unknown_material(
    "material = \"m\"\nposition_m = [0.03",
    "material = \"x\"\nposition_m = [0.03",
    "balls[1].material",
    "unknown material"
)]
#[case::zero_dt("steps = 10", "steps = 10\ndt_s = 0.0", "solver.dt_s", "> 0")]
#[case::damping_one("steps = 10", "steps = 10\ndamping = 1.0", "solver.damping", "[0, 1)")]
#[case::safety(
    "steps = 10",
    "steps = 10\ntimestep_safety = 1.5",
    "solver.timestep_safety",
    "(0, 1]"
)]
#[case::no_length("steps = 10", "", "solver.steps", "missing")]
#[case::both_lengths(
    "steps = 10",
    "steps = 10\nend_time_s = 1.0",
    "solver.steps",
    "not both"
)]
#[case::zero_interval(
    "steps = 10",
    "steps = 10\noutput_interval = 0",
    "solver.output_interval",
    "accepted: 1 to"
)]
#[case::bad_fix(
    "radius_m = 0.01\n[[balls]]",
    "radius_m = 0.01\nfix = [\"vq\"]\n[[balls]]",
    "balls[0].fix",
    "vx, vy, vz"
)]
#[case::wrong_type(
    "radius_m = 0.01\n[[balls]]",
    "radius_m = \"big\"\n[[balls]]",
    "balls[0].radius_m",
    "invalid type: string \"big\", expected f64"
)]
#[case::unknown_convention(
    "convention = \"effective_modulus\"",
    "convention = \"hertz\"",
    "materials[0].stiffness.convention",
    "unknown variant"
)]
#[case::zero_emod(
    "emod_pa = 1e8",
    "emod_pa = 0.0",
    "materials[0].stiffness.emod_pa",
    "> 0"
)]
#[case::nan_position(
    "position_m = [0.0, 0.0, 0.0]",
    "position_m = [nan, 0.0, 0.0]",
    "balls[0].position_m",
    "finite"
)]
#[case::load_on_missing_ball(
    "[[walls]]",
    "[[loads]]\nball = 9\nforce_n = [1.0, 0.0, 0.0]\n[[walls]]",
    "loads[0].ball",
    "no ball"
)]
#[case::negative_skin("steps = 10", "steps = 10\nskin_m = -1.0", "solver.skin_m", "> 0")]
#[case::clump_of_missing_ball(
    "[[walls]]",
    "[[clumps]]\nid = 1\nballs = [1, 9]\n[[walls]]",
    "clumps[0].balls",
    "no ball with id 9"
)]
#[case::ball_in_two_clumps(
    "[[walls]]",
    "[[clumps]]\nid = 1\nballs = [1]\n[[clumps]]\nid = 2\nballs = [1, 2]\n[[walls]]",
    "clumps[1].balls",
    "already a pebble"
)]
#[case::empty_clump(
    "[[walls]]",
    "[[clumps]]\nid = 1\nballs = []\n[[walls]]",
    "clumps[0].balls",
    "at least one ball"
)]
#[case::clump_density(
    "[[walls]]",
    "[[clumps]]\nid = 1\nballs = [1, 2]\ndensity_kg_m3 = -5.0\n[[walls]]",
    "clumps[0].density_kg_m3",
    "> 0"
)]
fn invalid_scenarios_name_the_field(
    #[case] from: &str,
    #[case] to: &str,
    #[case] field: &str,
    #[case] says: &str,
) {
    let msg = common::rejection(GOOD, from, to, field, says);
    assert!(msg.starts_with("bad.toml: "), "{msg}");
}

#[test]
fn syntax_errors_are_reported_not_panicked() {
    let err = scenario::parse("version = = 1", "broken.toml").unwrap_err();
    assert!(err.to_string().starts_with("broken.toml: "), "{err}");
}
