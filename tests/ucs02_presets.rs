//! What the presets give (VALIDATION.md, "What the presets give"): the UCS, Young's
//! modulus and Poisson's ratio of the three test-resolution specimens (cement-tailings
//! alone, phyllite alone, Type-I), seed 1, at the default UCS settings (damping 0.7,
//! 0.1 /s), as `backfill-creep ucs --material cement|phyllite --resolution test` and
//! `ucs --type I --resolution test` run them.
//!
//! These are reported, not compared: the paper matched its parameters to laboratory
//! static compression but prints no laboratory values. The test asserts only what makes
//! the numbers meaningful (a peak, a positive modulus, a Poisson's ratio in (0, 0.5)).
//! It is ignored (three geneses and UCS runs, about 5 minutes on the shared reference
//! machine);
//! its values go to the committed store:
//!
//! ```sh
//! cargo test --test ucs02_presets -- --ignored
//! cargo run --release --example validation -- store
//! ```

mod measured;

use backfill_creep::procedure::ucs::run_ucs;
use backfill_creep::results::ucs::UcsSettings;
use backfill_creep::specimen::genesis;
use backfill_creep::specimen::spec::{HomogeneousMaterial, Resolution, SpecimenSpec, SpecimenType};

fn run(name: &str, mut spec: SpecimenSpec) {
    spec.seed = 1;
    let s = genesis::build(&spec).unwrap();
    let r = run_ucs(&s, &UcsSettings::default()).unwrap();
    eprintln!(
        "{name}: {} balls, UCS {:.3} MPa, E {:.2} GPa, Poisson {:.3}",
        s.world.balls.len(),
        r.peak_stress_pa / 1e6,
        r.youngs_modulus_pa / 1e9,
        r.poisson_ratio
    );
    assert!(r.peak_stress_pa > 0.0 && r.youngs_modulus_pa > 0.0);
    assert!(r.poisson_ratio > 0.0 && r.poisson_ratio < 0.5);
    measured::record_ignored(
        &format!("ucs02_presets.{name}_balls"),
        s.world.balls.len() as f64,
    );
    measured::record_ignored(
        &format!("ucs02_presets.{name}_ucs_mpa"),
        r.peak_stress_pa / 1e6,
    );
    measured::record_ignored(
        &format!("ucs02_presets.{name}_e_gpa"),
        r.youngs_modulus_pa / 1e9,
    );
    measured::record_ignored(&format!("ucs02_presets.{name}_poisson"), r.poisson_ratio);
}

#[test]
#[ignore = "three geneses and UCS runs (~5 min); refreshes validation/ignored.json"]
fn presets_table() {
    run(
        "cement",
        SpecimenSpec::homogeneous(HomogeneousMaterial::Cement, Resolution::Test),
    );
    run(
        "phyllite",
        SpecimenSpec::homogeneous(HomogeneousMaterial::Phyllite, Resolution::Test),
    );
    run(
        "type_i",
        SpecimenSpec::preset(SpecimenType::I, Resolution::Test),
    );
}
