//! `simulate`: run a world for the scenario's length, writing balls.csv, contacts.csv,
//! energy.csv every output interval and summary.json at the end (also when the run
//! stops on an error, with `status` saying why). With a `[psc]` section the PSC outer
//! loop ([`crate::dem::corrosion::run_psc_until`]) follows the DEM run, writing a row set
//! every `output.psc_interval` corrosion steps and the outcome into summary.json.

use crate::dem::corrosion::{PscOutcome, run_psc_until};
use crate::dem::energy::EnergyReport;
use crate::dem::world::World;
use crate::error::{Error, Result};
use crate::io::input::scenario::{RunLength, RunSpec};
use crate::io::output::simulate::Outputs;
use serde::Serialize;
use std::path::Path;
use std::time::Instant;

/// A wall's state at the end of a run.
#[derive(Debug, Serialize)]
pub struct WallSummary {
    /// Wall id.
    pub id: u64,
    /// Force on the wall, N.
    pub force_n: [f64; 3],
    /// Displacement since the start, m.
    pub displacement_m: [f64; 3],
}

/// summary.json.
#[derive(Debug, Serialize)]
pub struct Summary {
    /// Crate version.
    pub version: String,
    /// `completed` or the error that stopped the run.
    pub status: String,
    /// Steps at the end.
    pub steps: u64,
    /// DEM time at the end, s.
    pub time_s: f64,
    /// Time step at the end, s.
    pub dt_s: f64,
    /// Number of balls.
    pub balls: usize,
    /// Active contacts (ball-ball, ball-wall).
    pub active_contacts: [usize; 2],
    /// Neighbour-list builds.
    pub neighbor_builds: u64,
    /// Bonds: intact, total.
    pub bonds: [usize; 2],
    /// Cracks: tension, shear.
    pub cracks: [usize; 2],
    /// Energy ledger at the end.
    pub energy: EnergyReport,
    /// Walls.
    pub walls: Vec<WallSummary>,
    /// The PSC stage, if the scenario has `[psc]` and it ran to an end.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub psc: Option<PscOutcome>,
    /// Wall-clock time of the run, s.
    pub wall_time_s: f64,
}

fn finished(world: &World, length: RunLength) -> bool {
    match length {
        RunLength::Steps(n) => world.step >= n,
        RunLength::EndTime(t) => world.time + 0.5 * world.dt >= t,
    }
}

/// Run `world` as `run` says, writing into `out`.
pub fn simulate(world: &mut World, run: &RunSpec, out: &Path) -> Result<Summary> {
    let start = Instant::now();
    let mut outputs = Outputs::create(
        out,
        run.output.balls,
        run.output.contacts,
        run.output.energy,
    )?;
    let result = run_loop(world, run, &mut outputs);
    outputs.flush()?;
    let (result, psc) = match result {
        Ok(psc) => (Ok(()), psc),
        Err(e) => (Err(e), None),
    };
    let status = match &result {
        Ok(()) => "completed".to_string(),
        Err(e) => e.to_string(),
    };
    let summary = Summary {
        version: env!("CARGO_PKG_VERSION").into(),
        status,
        steps: world.step,
        time_s: world.time,
        dt_s: world.dt,
        balls: world.balls.len(),
        active_contacts: [
            world.contacts.active_count(),
            world.wall_contacts.active_count(),
        ],
        neighbor_builds: world.neighbor.builds,
        bonds: [world.bonds.intact_count(), world.bonds.len()],
        cracks: {
            let (t, s) = world.crack_counts();
            [t, s]
        },
        energy: world.energy(),
        walls: world
            .walls
            .iter()
            .map(|w| WallSummary {
                id: w.id,
                force_n: w.force.to_array(),
                displacement_m: w.disp.to_array(),
            })
            .collect(),
        psc,
        wall_time_s: start.elapsed().as_secs_f64(),
    };
    let path = out.join("summary.json");
    let json = serde_json::to_string_pretty(&summary).expect("summary serialises");
    std::fs::write(&path, json).map_err(|e| Error::io(&path, e))?;
    result.map(|()| summary)
}

fn run_loop(world: &mut World, run: &RunSpec, outputs: &mut Outputs) -> Result<Option<PscOutcome>> {
    if !world.initialized {
        world.prepare()?;
    }
    outputs.write(world, &world.energy())?;
    let mut last_written = world.step;
    while !finished(world, run.length) {
        world.cycle()?;
        if world.step % run.output_interval == 0 {
            outputs.write(world, &world.energy())?;
            last_written = world.step;
        }
    }
    if last_written != world.step {
        outputs.write(world, &world.energy())?;
    }
    let Some(psc) = &run.psc else {
        return Ok(None);
    };
    // A row set at every `psc_interval`-th equilibrium (the first one only if it took
    // DEM steps: else the DEM run's last row is that state) and at the last one.
    let every = run.output.psc_interval.max(1);
    let mut seen = 0u64;
    let mut last_seen = None;
    let mut failed = None;
    let outcome = run_psc_until(world, psc, |w| {
        let fresh = seen > 0 || w.step != last_written;
        if seen % every == 0 && fresh {
            if let Err(e) = outputs.write(w, &w.energy()) {
                failed = Some(e);
                return true;
            }
            last_seen = Some(seen);
        }
        seen += 1;
        false
    })?;
    if let Some(e) = failed {
        return Err(e);
    }
    if seen > 0 && last_seen != Some(seen - 1) && (seen > 1 || world.step != last_written) {
        outputs.write(world, &world.energy())?;
    }
    Ok(Some(outcome))
}
