//! CSV outputs of `simulate`: balls.csv, contacts.csv, energy.csv (with PSC time and
//! cumulative crack counts), cracks.csv (one row per broken bond), and summary.json.
//! Each file has a header with units; rows are written as the run goes and flushed on
//! every exit path, so a run that stops with an error keeps what it had written.

use crate::dem::contacts::ContactList;
use crate::dem::energy::EnergyReport;
use crate::dem::world::World;
use crate::error::{Error, Result};
use crate::io::output::{csv_err, num};
use std::fs::File;
use std::path::{Path, PathBuf};

type Writer = csv::Writer<File>;

fn open(dir: &Path, name: &str, header: &[&str]) -> Result<(Writer, PathBuf)> {
    let path = dir.join(name);
    let mut w = csv::Writer::from_path(&path).map_err(|e| csv_err(&path, e))?;
    w.write_record(header).map_err(|e| csv_err(&path, e))?;
    Ok((w, path))
}

/// One contacts.csv row per active contact of `c`, labelled `kind`, after the step and
/// time columns `at`; `id_a` and `id_b` map the list's internal indices to user ids.
fn write_contacts(
    w: &mut Writer,
    path: &Path,
    at: [&str; 2],
    kind: &str,
    c: &ContactList,
    id_a: impl Fn(u32) -> u64,
    id_b: impl Fn(u32) -> u64,
) -> Result<()> {
    for k in (0..c.len()).filter(|&k| c.rec[k].active) {
        let fs = c.rec[k].fs;
        w.write_record([
            at[0].to_string(),
            at[1].to_string(),
            kind.to_string(),
            id_a(c.a[k]).to_string(),
            id_b(c.b[k]).to_string(),
            num(c.rec[k].overlap),
            num(c.rec[k].fn_),
            num(fs.x),
            num(fs.y),
            num(fs.z),
            (c.rec[k].slipping as u8).to_string(),
        ])
        .map_err(|e| csv_err(path, e))?;
    }
    Ok(())
}

/// The open output files of a run.
pub struct Outputs {
    balls: Option<(Writer, PathBuf)>,
    contacts: Option<(Writer, PathBuf)>,
    energy: Option<(Writer, PathBuf)>,
    cracks: (Writer, PathBuf),
    cracks_written: usize,
}

impl Outputs {
    /// Create the output folder and open the requested files.
    pub fn create(dir: &Path, balls: bool, contacts: bool, energy: bool) -> Result<Self> {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        let mut ecols = vec![
            "step",
            "time_s",
            "psc_time_s",
            "cracks_tension",
            "cracks_shear",
        ];
        ecols.extend_from_slice(&EnergyReport::COLUMNS);
        Ok(Outputs {
            balls: if balls {
                Some(open(
                    dir,
                    "balls.csv",
                    &[
                        "step", "time_s", "id", "x_m", "y_m", "z_m", "vx_m_s", "vy_m_s", "vz_m_s",
                        "wx_rad_s", "wy_rad_s", "wz_rad_s", "fx_N", "fy_N", "fz_N", "mx_Nm",
                        "my_Nm", "mz_Nm",
                    ],
                )?)
            } else {
                None
            },
            contacts: if contacts {
                Some(open(
                    dir,
                    "contacts.csv",
                    &[
                        "step",
                        "time_s",
                        "kind",
                        "id_a",
                        "id_b",
                        "overlap_m",
                        "fn_N",
                        "fsx_N",
                        "fsy_N",
                        "fsz_N",
                        "slipping",
                    ],
                )?)
            } else {
                None
            },
            energy: if energy {
                Some(open(dir, "energy.csv", &ecols)?)
            } else {
                None
            },
            cracks: open(
                dir,
                "cracks.csv",
                &[
                    "step",
                    "time_s",
                    "psc_time_s",
                    "id_a",
                    "id_b",
                    "mode",
                    "x_m",
                    "y_m",
                    "z_m",
                    "nx",
                    "ny",
                    "nz",
                    "bond_radius_m",
                    "energy_J",
                ],
            )?,
            cracks_written: 0,
        })
    }

    /// Write one output row set for the current state.
    pub fn write(&mut self, world: &World, energy: &EnergyReport) -> Result<()> {
        let (step, t) = (world.step.to_string(), num(world.time));
        if let Some((w, p)) = &mut self.balls {
            let b = &world.balls;
            for i in 0..b.len() {
                let mut rec = vec![step.clone(), t.clone(), b.id[i].to_string()];
                for v in [b.pos[i], b.vel[i], b.spin[i], b.force[i], b.moment[i]] {
                    rec.extend([num(v.x), num(v.y), num(v.z)]);
                }
                w.write_record(&rec).map_err(|e| csv_err(p, e))?;
            }
        }
        if let Some((w, p)) = &mut self.contacts {
            let ball = |k: u32| world.balls.id[k as usize];
            let wall = |k: u32| world.walls[k as usize].id;
            let at = [step.as_str(), t.as_str()];
            write_contacts(w, p, at, "ball-ball", &world.contacts, ball, ball)?;
            write_contacts(w, p, at, "ball-wall", &world.wall_contacts, ball, wall)?;
        }
        {
            let (w, p) = &mut self.cracks;
            for cr in &world.cracks[self.cracks_written..] {
                w.write_record([
                    cr.step.to_string(),
                    num(cr.time),
                    num(cr.psc_time),
                    cr.id_a.to_string(),
                    cr.id_b.to_string(),
                    cr.mode.name().to_string(),
                    num(cr.position.x),
                    num(cr.position.y),
                    num(cr.position.z),
                    num(cr.normal.x),
                    num(cr.normal.y),
                    num(cr.normal.z),
                    num(cr.bond_radius),
                    num(cr.energy),
                ])
                .map_err(|e| csv_err(p, e))?;
            }
            self.cracks_written = world.cracks.len();
        }
        if let Some((w, p)) = &mut self.energy {
            let (ct, cs) = world.crack_counts();
            let mut rec = vec![step, t, num(world.psc_time), ct.to_string(), cs.to_string()];
            rec.extend(energy.values().iter().map(|&x| num(x)));
            w.write_record(&rec).map_err(|e| csv_err(p, e))?;
        }
        Ok(())
    }

    /// Flush every file.
    pub fn flush(&mut self) -> Result<()> {
        for (w, p) in [&mut self.balls, &mut self.contacts, &mut self.energy]
            .into_iter()
            .flatten()
        {
            w.flush().map_err(|e| Error::io(p.as_path(), e))?;
        }
        let (w, p) = &mut self.cracks;
        w.flush().map_err(|e| Error::io(p.as_path(), e))?;
        Ok(())
    }
}
