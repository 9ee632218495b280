//! The `ucs` job's outputs: ucs.csv (the curve) and ucs.json (the result).

use crate::error::{Error, Result};
use crate::io::output::{csv_err, num};
use crate::results::ucs::UcsResult;

/// Write ucs.csv (the curve) and ucs.json (the result with its curve) into `out`.
pub fn write_ucs(r: &UcsResult, out: &std::path::Path) -> Result<()> {
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    let p = out.join("ucs.csv");
    let mut w = csv::Writer::from_path(&p).map_err(|e| csv_err(&p, e))?;
    let io = |e: csv::Error| csv_err(&p, e);
    w.write_record([
        "step",
        "axial_strain",
        "lateral_strain",
        "axial_stress_Pa",
        "cracks_tension",
        "cracks_shear",
    ])
    .map_err(io)?;
    for c in &r.curve {
        w.write_record([
            c.step.to_string(),
            num(c.axial_strain),
            num(c.lateral_strain),
            num(c.axial_stress_pa),
            c.cracks_tension.to_string(),
            c.cracks_shear.to_string(),
        ])
        .map_err(io)?;
    }
    w.flush().map_err(|e| Error::io(&p, e))?;
    let j = out.join("ucs.json");
    let text = serde_json::to_string_pretty(r).expect("result serialises");
    std::fs::write(&j, text).map_err(|e| Error::io(&j, e))
}
