//! Unconfined compression (UCS) of a specimen: the platens close at a constant
//! velocity, the lateral surface is free (the vessel was removed at genesis), local
//! damping 0.7 (PFC practice for quasi-static tests, `shared/reference/pfc-psc.md` §5).
//!
//! Measured: the stress-strain curve (axial stress = mean platen force over `π R²`,
//! compression positive; axial strain from the platens, shortening positive; lateral
//! strain from the outer balls, [`crate::monitor::LateralGauge`]), the peak strength,
//! Young's modulus (least-squares slope of stress over axial strain between 10 % and
//! 50 % of the peak, before it), Poisson's ratio (slope of lateral over axial strain in
//! the same window) and the cracks. The test stops when the stress has fallen below
//! `stop_fraction` of the peak after it (once the peak is above twice any residual
//! starting stress), or at `max_strain`.

use crate::error::Result;
use crate::results::ucs::{UcsPoint, UcsResult, UcsSettings};
use crate::specimen::genesis::{BOTTOM, Specimen, TOP};
use glam::DVec3;

/// Run a UCS test on a copy of `specimen`.
pub fn run_ucs(specimen: &Specimen, settings: &UcsSettings) -> Result<UcsResult> {
    settings.validate("ucs")?;
    let mut s = specimen.clone();
    let v = 0.5 * settings.strain_rate_per_s * s.height_ref_m;
    s.world.settings.damping = settings.damping;
    s.world.walls[BOTTOM].velocity = DVec3::Z * v;
    s.world.walls[TOP].velocity = -DVec3::Z * v;
    s.world.servos.clear();
    s.world.prepare()?;
    let start = s.world.step;
    let mut curve = Vec::new();
    let mut peak = 0.0f64;
    let mut at_peak = 0.0;
    let record = |s: &Specimen, curve: &mut Vec<UcsPoint>| {
        let (t, sh) = s.world.crack_counts();
        let p = UcsPoint {
            step: s.world.step,
            axial_strain: s.axial_strain(),
            lateral_strain: s.lateral.strain(&s.world),
            axial_stress_pa: s.axial_stress(),
            cracks_tension: t,
            cracks_shear: sh,
        };
        curve.push(p);
        p
    };
    let initial = record(&s, &mut curve).axial_stress_pa.max(0.0);
    loop {
        s.world.run(settings.record_every)?;
        let p = record(&s, &mut curve);
        if p.axial_stress_pa > peak {
            peak = p.axial_stress_pa;
            at_peak = p.axial_strain;
        }
        // The peak counts once the stress has risen well above any residual start
        // stress (a transient dip at the start is not a post-peak drop).
        let loaded = peak > 2.0 * initial && p.axial_strain > 1e-5;
        if (loaded && p.axial_stress_pa < settings.stop_fraction * peak)
            || p.axial_strain >= settings.max_strain
        {
            break;
        }
    }
    let peak_idx = curve
        .iter()
        .position(|p| p.axial_stress_pa == peak)
        .unwrap_or(0);
    let window: Vec<&UcsPoint> = curve[..=peak_idx]
        .iter()
        .filter(|p| p.axial_stress_pa >= 0.1 * peak && p.axial_stress_pa <= 0.5 * peak)
        .collect();
    let slope = |x: &dyn Fn(&UcsPoint) -> f64, y: &dyn Fn(&UcsPoint) -> f64| -> f64 {
        let n = window.len() as f64;
        if window.len() < 2 {
            return 0.0;
        }
        let mx = window.iter().map(|p| x(p)).sum::<f64>() / n;
        let my = window.iter().map(|p| y(p)).sum::<f64>() / n;
        let sxy: f64 = window.iter().map(|p| (x(p) - mx) * (y(p) - my)).sum();
        let sxx: f64 = window.iter().map(|p| (x(p) - mx).powi(2)).sum();
        sxy / sxx
    };
    let e = slope(&|p| p.axial_strain, &|p| p.axial_stress_pa);
    let nu = slope(&|p| p.axial_strain, &|p| p.lateral_strain);
    let (t, sh) = s.world.crack_counts();
    Ok(UcsResult {
        settings: settings.clone(),
        peak_stress_pa: peak,
        strain_at_peak: at_peak,
        youngs_modulus_pa: e,
        poisson_ratio: nu,
        cracks_tension: t,
        cracks_shear: sh,
        steps: s.world.step - start,
        curve,
    })
}
