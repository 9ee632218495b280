//! Creep-stage detection from the strain rate of the creep curve.

use crate::results::creep::{CreepStages, HistoryRow};

/// Creep stages from the strain rate of the creep rows: the creep time (end of
/// loading to the last equilibrium) is cut into 20 equal bins, the strain interpolated
/// linearly at their edges, and each bin's mean rate taken. The smallest bin rate is
/// the steady rate; primary (decelerating) creep ends with the first bin within 2× of
/// it, tertiary (accelerating) creep starts after the last such bin. `early` and
/// `late` are the mean rates of the first and last fifth.
pub fn detect_stages(rows: &[&HistoryRow], after_load: f64) -> CreepStages {
    let mut pts: Vec<(f64, f64)> = rows
        .iter()
        .map(|r| (r.psc_time_s, r.axial_strain - after_load))
        .collect();
    pts.dedup_by(|b, a| b.0 <= a.0);
    if pts.len() < 5 {
        return CreepStages::default();
    }
    let (t0, t1) = (pts[0].0, pts[pts.len() - 1].0);
    if t1 <= t0 {
        return CreepStages::default();
    }
    let at = |t: f64| -> f64 {
        let k = pts.partition_point(|p| p.0 <= t).clamp(1, pts.len() - 1);
        let (a, b) = (pts[k - 1], pts[k]);
        a.1 + (b.1 - a.1) * (t - a.0) / (b.0 - a.0)
    };
    const BINS: usize = 20;
    let edge = |k: usize| t0 + (t1 - t0) * k as f64 / BINS as f64;
    let rates: Vec<f64> = (0..BINS)
        .map(|k| (at(edge(k + 1)) - at(edge(k))) / (edge(k + 1) - edge(k)))
        .collect();
    let min = rates.iter().copied().fold(f64::INFINITY, f64::min);
    let first = rates.iter().position(|r| *r <= 2.0 * min.max(0.0));
    let last = rates.iter().rposition(|r| *r <= 2.0 * min.max(0.0));
    let mean = |a: usize, b: usize| (at(edge(b)) - at(edge(a))) / (edge(b) - edge(a));
    CreepStages {
        primary_end_s: first.map(edge),
        tertiary_start_s: last.map(|k| edge(k + 1)),
        min_rate_per_s: Some(min),
        early_rate_per_s: Some(mean(0, BINS / 5)),
        late_rate_per_s: Some(mean(BINS - BINS / 5, BINS)),
    }
}
