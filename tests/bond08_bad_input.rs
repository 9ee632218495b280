//! Bad bond, bond-installation and servo input: each invalid scenario is rejected with
//! an error naming the field and what is accepted.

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
[[bond_materials]]
name = "b"
emod_pa = 1e8
kratio = 1.5
tensile_strength_pa = 1e6
cohesion_pa = 1e6
friction_angle_deg = 10.0
[[balls]]
id = 1
material = "m"
position_m = [0.0, 0.0, 0.0]
radius_m = 0.01
[[balls]]
id = 2
material = "m"
position_m = [0.02, 0.0, 0.0]
radius_m = 0.01
[[bonds]]
balls = [1, 2]
material = "b"
[[walls]]
id = 7
material = "m"
point_m = [0.0, 0.0, -0.01]
normal = [0.0, 0.0, 1.0]
[[servos]]
wall = 7
target_force_n = 1.0
velocity_limit_m_s = 0.1
gain = 0.5
"#;

#[test]
fn the_base_scenario_is_valid() {
    let s = scenario::parse(GOOD, "good.toml").unwrap();
    assert_eq!(s.world.bonds.len(), 1);
    assert_eq!(s.world.servos.len(), 1);
}

#[rstest]
#[case::negative_emod(
    "emod_pa = 1e8\nkratio = 1.5\ntensile",
    "emod_pa = -1e8\nkratio = 1.5\ntensile",
    "bond_materials[0].emod_pa",
    "> 0"
)]
#[case::negative_strength(
    "tensile_strength_pa = 1e6",
    "tensile_strength_pa = -1e6",
    "bond_materials[0].tensile_strength_pa",
    "> 0"
)]
#[case::friction_90(
    "friction_angle_deg = 10.0",
    "friction_angle_deg = 90.0",
    "bond_materials[0].friction_angle_deg",
    "[0, 90)"
)]
#[case::unknown_bond_material(
    "balls = [1, 2]\nmaterial = \"b\"",
    "balls = [1, 2]\nmaterial = \"q\"",
    "bonds[0].material",
    "unknown bond material"
)]
#[case::self_bond(
    "balls = [1, 2]",
    "balls = [1, 1]",
    "bonds[0].balls",
    "two different balls"
)]
#[case::missing_ball(
    "balls = [1, 2]",
    "balls = [1, 9]",
    "bonds[0].balls",
    "no ball with id 9"
)]
#[case::servo_missing_wall("wall = 7", "wall = 8", "servos[0].wall", "no wall with id 8")]
#[case::servo_zero_gain("gain = 0.5", "gain = 0.0", "servos[0].gain", "(0, 1]")]
#[case::servo_zero_speed(
    "velocity_limit_m_s = 0.1",
    "velocity_limit_m_s = 0.0",
    "servos[0].velocity_limit_m_s",
    "> 0"
)]
#[case::install_unknown(
    "[[walls]]",
    "[[bond_install]]\nmaterial = \"zz\"\n[[walls]]",
    "bond_install[0].material",
    "unknown bond material"
)]
#[case::negative_beta1(
    "friction_angle_deg = 10.0",
    "friction_angle_deg = 10.0\npsc = { beta1_m_s = -1.0, beta2 = 10.0, sigma_a_pa = 1e5 }",
    "bond_materials[0].psc.beta1_m_s",
    "> 0"
)]
fn invalid_bond_input_names_the_field(
    #[case] from: &str,
    #[case] to: &str,
    #[case] field: &str,
    #[case] says: &str,
) {
    common::rejection(GOOD, from, to, field, says);
}
