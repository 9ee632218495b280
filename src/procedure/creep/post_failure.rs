//! The post-failure stage (PFC practice: cycling goes on after the creep failure, and
//! the paper's Fig. 4 shows the result). When the creep stages end in failure,
//! corrosion is frozen (no more PSC steps, PSC time stays at the time to failure), the
//! servo is removed and the top platen moves down at `ε̇ H` (displacement control at the
//! UCS test's strain rate `ucs.strain_rate_per_s`, bottom platen fixed), until the
//! axial strain has grown by `post_failure_strain` beyond its value at failure or
//! `post_failure_max_cycles` have passed. A row (history, rocks, crack classes) is
//! recorded every `post_failure_record_every` cycles, marked as post-failure.
//!
//! **Density scaling stays as in creep** (on by default): the state continues from the
//! lost equilibrium with the same inertia and time step, so the boundary is not a jump
//! of the dynamics. With scaled (larger) inertial masses the platen's rate is slower
//! relative to the specimen's wave speed than in the UCS test, so the stage is a
//! quasi-static, displacement-controlled descent through the instability, not the
//! physical dynamics of collapse; the kinematics it records (slip and opening on the
//! joint, outward rock movement) are those of the failure mechanism.

use super::Sinks;
use crate::dem::world::World;
use crate::error::Result;
use crate::io::input::creep_scenario::CreepScenario;
use crate::results::creep::{Phase, PostFailure};
use crate::specimen::genesis::{Specimen, TOP};

/// Run the post-failure stage on `w` (see the module doc); rows are marked `stage`.
pub(super) fn post_failure_stage(
    sc: &CreepScenario,
    specimen: &Specimen,
    w: &mut World,
    stage: usize,
    sinks: &mut Sinks,
) -> Result<PostFailure> {
    let c = &sc.creep;
    let v = sc.ucs.strain_rate_per_s * specimen.height_ref_m;
    sinks.rep.line(&format!(
        "creep: post-failure stage, platen at {v:.3e} m/s to {:.2} % more axial strain",
        100.0 * c.post_failure_strain
    ));
    w.servos.clear();
    let n = w.walls[TOP].normal;
    w.walls[TOP].velocity = n * v;
    let start_step = w.step;
    let start_row = sinks.mon.history.len();
    let start_strain = specimen.axial_strain_of(w);
    let cracks0 = w.cracks.len();
    let t0 = w.time;
    let every = sc.output.post_failure_record_every.max(1);
    let mut end = "cycle cap reached";
    while w.step - start_step < c.post_failure_max_cycles {
        let left = c.post_failure_max_cycles - (w.step - start_step);
        w.run(every.min(left))?;
        let row = sinks.mon.record(w, stage, Phase::PostFailure).clone();
        sinks.rep.update(&row, None);
        sinks.outputs.write(w, &row.energy)?;
        if row.axial_strain - start_strain >= c.post_failure_strain {
            end = "strain target reached";
            break;
        }
    }
    for wall in &mut w.walls {
        wall.velocity = glam::DVec3::ZERO;
    }
    Ok(PostFailure {
        start_step,
        start_row,
        start_axial_strain: start_strain,
        platen_speed_m_s: v,
        extra_axial_strain: specimen.axial_strain_of(w) - start_strain,
        cycles: w.step - start_step,
        dem_time_s: w.time - t0,
        cracks: w.cracks.len() - cracks0,
        end: end.into(),
    })
}
