//! The `specimen` job's outputs: specimen.json (loadable by later commands),
//! report.json, specimen.vtu, and a one-screen text summary.

use crate::error::{Error, Result};
use crate::io::output::vtu::{rock_id_per_ball, write_balls_vtu};
use crate::specimen::genesis::{self, Specimen};
use std::path::Path;

/// Write specimen.json, report.json and specimen.vtu (id, radius, material, rock id,
/// velocity, displacement) into `out`.
pub fn write_specimen(s: &Specimen, out: &Path) -> Result<()> {
    genesis::save(s, &out.join("specimen.json"))?;
    write_balls_vtu(
        &out.join("specimen.vtu"),
        &s.world,
        Some(&rock_id_per_ball(&s.world)),
    )?;
    let p = out.join("report.json");
    let text = serde_json::to_string_pretty(&s.report).expect("report serialises");
    std::fs::write(&p, text).map_err(|e| Error::io(&p, e))?;
    Ok(())
}

/// A few lines for the terminal.
pub fn summary_text(s: &Specimen) -> String {
    let r = &s.report;
    let bonds: Vec<String> = r.bonds.iter().map(|(k, n)| format!("{k} {n}")).collect();
    format!(
        "Type-{} specimen, seed {}: {} balls ({} in {} rocks, {} clumps), porosity {:.4} \
         (target {:.3}), coordination {:.2}\n  bonds: {}\n  rock volume fraction {:.3} \
         (balls), {:.3} (polyhedra); joint angle from axis {} deg (target {:.1})\n  \
         rock gaps: polyhedra {:.1}-{:.1} mm, particles {:.1}-{:.1} mm; floaters grown {}, \
         deleted {}; {} genesis cycles",
        r.specimen_type,
        r.seed,
        r.balls,
        r.rock_balls,
        r.rocks,
        r.clumps,
        r.porosity,
        r.porosity_target,
        r.coordination,
        bonds.join(", "),
        r.rock_volume_fraction_balls,
        r.rock_volume_fraction_polyhedra,
        r.joint_angle_measured_deg
            .map_or("-".to_string(), |a| format!("{a:.1}")),
        r.joint_angle_target_deg,
        r.gaps_polyhedra_m.min * 1e3,
        r.gaps_polyhedra_m.max * 1e3,
        r.gaps_particles_m.min * 1e3,
        r.gaps_particles_m.max * 1e3,
        r.genesis.floaters_grown,
        r.genesis.floaters_deleted,
        r.genesis.cycles,
    )
}
