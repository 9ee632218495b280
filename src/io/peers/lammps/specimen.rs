//! A specimen exported with its static UCS loading.

use super::{ExportOptions, ExportSummary, export, time_step};
use crate::error::{Error, Result};
use glam::DVec3;
use std::path::Path;

/// Export `specimen` with a static UCS loading: both platens closing at `ε̇ H/2`
/// (the convention of [`crate::procedure::ucs::run_ucs`]), the lateral surface free.
/// `in.lammps` opens with what the export keeps of the specimen model; `walls.csv`
/// gives the platen displacements and forces (wall 1 bottom, wall 2 top).
pub fn export_specimen(
    specimen: &crate::specimen::genesis::Specimen,
    strain_rate_per_s: f64,
    opts: &ExportOptions,
    dir: &Path,
) -> Result<ExportSummary> {
    use crate::specimen::genesis::{BOTTOM, TOP};
    if !(strain_rate_per_s > 0.0 && strain_rate_per_s.is_finite()) {
        return Err(Error::argument(
            "--strain-rate",
            format!("{strain_rate_per_s} is out of range; accepted: > 0"),
        ));
    }
    let mut world = specimen.world.clone();
    let v = 0.5 * strain_rate_per_s * specimen.height_ref_m;
    world.walls[BOTTOM].velocity = DVec3::Z * v;
    world.walls[TOP].velocity = -DVec3::Z * v;
    world.servos.clear();
    let mut opts = opts.clone();
    let keep = matches!(
        specimen.spec.linear_at_bonding,
        crate::dem::world::bond::LinearAtBonding::Keep
    );
    let mut header = vec![
        format!(
            "Specimen: Type-{} ({:?} resolution, seed {}), radius {} m, reference height {} m.",
            specimen.spec.specimen_type.label(),
            specimen.spec.resolution,
            specimen.spec.seed,
            specimen.spec.radius_m,
            specimen.height_ref_m
        ),
        format!(
            "Static UCS: both platens close at {v:e} m/s (strain rate {strain_rate_per_s:e} /s, \
             each platen at rate*H/2); axial stress = (bottom + top platen force)/2 / (pi R^2)."
        ),
        "Kept: balls, linear contacts (hooke + linear_history, no damping), intact parallel \
         bonds (bpm/rotational, smooth no, break limits by bpm's sum rule, not Formula (1)), \
         rock clumps as fix rigid bodies, the two platens (wall/gran/region)."
            .into(),
        "Not kept: PSC (stress corrosion has no LAMMPS counterpart: this is the bonded-particle \
         model at its current bond radii under static loading); local damping (LAMMPS has \
         none: the run is undamped, the native UCS uses 0.7)."
            .into(),
        if keep {
            "Linear part at bonding: the specimen was bonded with linear_at_bonding = keep, \
             which is what LAMMPS does (no reference gap): contacts of bonded pairs act on \
             the full overlap."
                .into()
        } else {
            "Linear part at bonding: the specimen was bonded with linear_at_bonding = reset; \
             LAMMPS has no reference gap, so bonded contacts act on the full overlap here \
             (native: overlap less the overlap at bonding). Only keep matches."
                .into()
        },
        "Clump mass properties: LAMMPS computes them from the pebbles as separate spheres \
         (overlaps count twice); pebble densities are scaled to the native clump mass."
            .into(),
    ];
    header.append(&mut opts.header);
    opts.header = header;
    export(&world, &opts, dir)
}

/// Steps for a specimen export to reach `max_strain` at `strain_rate_per_s` with the
/// time step `dt` (`None`: the specimen world's, or its automatic step).
pub fn specimen_steps(
    specimen: &crate::specimen::genesis::Specimen,
    strain_rate_per_s: f64,
    max_strain: f64,
    dt: Option<f64>,
) -> Result<u64> {
    if !(max_strain > 0.0 && max_strain < 0.5) {
        return Err(Error::argument(
            "--max-strain",
            format!("{max_strain} is out of range; accepted: (0, 0.5)"),
        ));
    }
    let dt = time_step(&specimen.world, dt)?;
    Ok((max_strain / strain_rate_per_s / dt).ceil() as u64)
}
