//! The instantaneous load stage: the bottom platen fixed, a servo on the top platen
//! ([`crate::dem::servo`]) driven to the first stage's force `σ π R²`; cycles until the platen
//! force is within `load_tolerance` of it and the equilibrium ratio is below the PSC
//! criterion ([`crate::dem::corrosion::PscSettings::equilibrium_test`]), or the cycle cap
//! passes (a failure during loading). The servo's speed limit is the load strain rate
//! times the specimen height (see [`platen_speed`]).

use super::Sinks;
use crate::dem::world::World;
use crate::error::Result;
use crate::io::input::creep_scenario::CreepScenario;
use crate::results::creep::{Phase, RunStatus};
use crate::specimen::genesis::TOP;
use serde::{Deserialize, Serialize};

/// What the load stage leaves for the creep stages.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub(super) struct Loaded {
    /// None, or why loading failed (the checkpoint keeps the sentence, "" for none).
    #[serde(with = "crate::results::creep::optional_status")]
    pub status: Option<RunStatus>,
    /// Axial strain at the end of loading.
    pub after_load: f64,
    /// Intact bonds at the end of loading.
    pub bonds_at_start: usize,
    /// DEM step at the start of loading.
    pub load_start: u64,
    /// Bonds broken during loading.
    pub bonds_broken: usize,
}

/// Run the load stage to `stress` (Pa) over the platen area `area` (m²).
pub(super) fn load_stage(
    sc: &CreepScenario,
    w: &mut World,
    stress: f64,
    area: f64,
    sinks: &mut Sinks,
) -> Result<Loaded> {
    sinks
        .rep
        .line(&format!("creep: loading to {:.3} MPa", stress / 1e6));
    sinks.mon.record(w, 0, Phase::Load);
    let load_start = w.step;
    let cracks_before = w.cracks.len();
    let test = sc.creep.psc.equilibrium_test();
    let mut status = None;
    loop {
        w.run(100)?;
        let f = w.wall_compression(TOP);
        let target = stress * area;
        let row = sinks.mon.record(w, 0, Phase::Load).clone();
        sinks.rep.update(&row, None);
        if (f - target).abs() <= sc.creep.load_tolerance * target
            && test.passes(&w.equilibrium_ratios())
        {
            break;
        }
        if w.step - load_start >= sc.creep.max_load_steps {
            status = Some(RunStatus::LoadingFailed {
                stress_pa: stress,
                max_cycles: sc.creep.max_load_steps,
            });
            break;
        }
    }
    sinks.outputs.write(w, &w.energy())?;
    sinks.snap(w, "load")?;
    Ok(Loaded {
        status,
        after_load: sinks.mon.history.last().expect("recorded").axial_strain,
        bonds_at_start: w.bonds.intact_count(),
        load_start,
        bonds_broken: w.cracks.len() - cracks_before,
    })
}

/// The load stage's platen speed limit, m/s: `servo_v_max_m_s` if given, else
/// `load_strain_rate_per_s × H` (H the specimen's reference height), a strain rate no
/// faster than the UCS test's (`UcsSettings` default 0.1 /s; the UCS section of
/// VALIDATION.md found 0.2 /s too fast to be quasi-static). The servo moves at this
/// limit until the platen force nears its target, so it sets the loading rate.
pub fn platen_speed(sc: &CreepScenario, height_m: f64) -> f64 {
    sc.creep
        .servo_v_max_m_s
        .unwrap_or(sc.creep.load_strain_rate_per_s * height_m)
}
