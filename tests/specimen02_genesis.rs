//! Oracle 4 of issue 4: invariants of built specimens (`src/specimen/genesis.rs`).
//!
//! Each test-resolution specimen is built once for this binary (`OnceLock`) and shared.
//! Every quantity is recomputed here from the ball positions, radii, materials and rock
//! ids (grid-sampled where overlaps matter), never read from the library's report
//! (issue 11 point 4); the joint plane is the one the description asks for. Checks and
//! tolerances:
//! * every ball inside the φ75 × 150 mm cylinder: `ρ + R ≤ R_c (1 + 1e-3)` and between the
//!   platens (removing the vessel relaxes the isotropic stress `σ_iso ≈ 0.1 MPa` elastically,
//!   a strain of `σ_iso / E ≈ 1e-5`, so 1e-3 is a wide margin that still catches a ball
//!   outside by a tenth of a millimetre);
//! * porosity within 0.01 of the target (issue), sampled on a 1 mm grid (overlaps counted
//!   once; the sampling error, `√(n(1−n)/N)` ≈ 6e-4 for N ≈ 6.6e5 points, and the
//!   overlap volume, ~σ/E, are far below 0.01);
//! * no floaters: every free ball, and every clump as a whole, has at least 3 bonds or
//!   touching contacts (platens included);
//! * the joint angle measured back from the rock balls (largest-margin plane between the
//!   two sides' ball centres) within 2° of the target (issue);
//! * particle gaps between neighbouring rocks (smallest surface-to-surface distance of
//!   their balls, for rock pairs within `2 gap_max`): none below `gap_min` (exact: genesis
//!   trims rock balls to keep it), the median inside the requested range;
//! * the joint band: no rock ball reaches within `t/2` of the joint plane over the
//!   penetration `p` of its trace (exact, the band's construction), and its measured
//!   rock-free thickness is at least t;
//! * rock count (≥ 4, one clump per rock) and rock volume fraction (rock-ball volume over
//!   all ball volume, and grid-sampled) within one rock's share of the target: the seed
//!   count is an integer, so the fraction moves in steps of about that size;
//! * the same seed gives a bitwise-identical specimen (the serialised JSON, which writes
//!   every f64 exactly), another seed, with identical settings, a different one.

mod measured;

use backfill_creep::dem::contacts::NO_BOND;
use backfill_creep::dem::world::ball::{NO_BODY, NO_ROCK};
use backfill_creep::specimen::genesis::{self, Specimen};
use backfill_creep::specimen::spec::{Resolution, SpecimenSpec, SpecimenType};
use glam::DVec3;
use std::f64::consts::PI;
use std::sync::OnceLock;

fn spec(t: SpecimenType) -> SpecimenSpec {
    SpecimenSpec::preset(t, Resolution::Test)
}

fn type_i() -> &'static Specimen {
    static S: OnceLock<Specimen> = OnceLock::new();
    S.get_or_init(|| genesis::build(&spec(SpecimenType::I)).unwrap())
}

fn type_ii() -> &'static Specimen {
    static S: OnceLock<Specimen> = OnceLock::new();
    S.get_or_init(|| genesis::build(&spec(SpecimenType::II)).unwrap())
}

fn both() -> [&'static Specimen; 2] {
    [type_i(), type_ii()]
}

#[test]
fn every_ball_is_inside_the_cylinder() {
    for s in both() {
        let (rc, h) = (s.spec.radius_m, s.spec.height_m);
        let b = &s.world.balls;
        let mut worst = f64::NEG_INFINITY;
        for i in 0..b.len() {
            let x = b.pos[i];
            let rho = (x.x * x.x + x.y * x.y).sqrt();
            worst = worst.max((rho + b.radius[i] - rc) / rc);
            worst = worst.max((b.radius[i] - x.z) / rc);
            worst = worst.max((x.z + b.radius[i] - h) / rc);
        }
        eprintln!(
            "type {}: largest excursion {worst:.2e} of R",
            s.report.specimen_type
        );
        rec(s, "excursion", worst);
        assert!(worst <= 1e-3, "a ball is outside by {worst:e} R");
    }
}

/// Cell grid of ball indices (cell size `h`) for point and pair queries.
struct Grid {
    h: f64,
    cells: std::collections::BTreeMap<(i64, i64, i64), Vec<usize>>,
}

impl Grid {
    fn new(pos: &[DVec3], h: f64) -> Grid {
        let mut cells: std::collections::BTreeMap<(i64, i64, i64), Vec<usize>> = Default::default();
        for (i, x) in pos.iter().enumerate() {
            cells.entry(Self::key(*x, h)).or_default().push(i);
        }
        Grid { h, cells }
    }
    fn key(x: DVec3, h: f64) -> (i64, i64, i64) {
        (
            (x.x / h).floor() as i64,
            (x.y / h).floor() as i64,
            (x.z / h).floor() as i64,
        )
    }
    /// Balls whose cell is within one cell of `x`'s.
    fn near(&self, x: DVec3) -> impl Iterator<Item = usize> + '_ {
        let (i, j, k) = Self::key(x, self.h);
        (-1..=1).flat_map(move |a| {
            (-1..=1).flat_map(move |b| {
                (-1..=1).flat_map(move |c| {
                    self.cells
                        .get(&(i + a, j + b, k + c))
                        .into_iter()
                        .flatten()
                        .copied()
                })
            })
        })
    }
}

/// Grid-sampled fractions of the specimen volume (1 mm grid, cell centres inside the
/// cylinder between the platens): inside any ball, inside a rock ball.
fn sampled_fractions(s: &Specimen) -> (f64, f64) {
    let b = &s.world.balls;
    let rmax = b.radius.iter().copied().fold(0.0, f64::max);
    let grid = Grid::new(&b.pos, 2.0 * rmax);
    let (rc, z0, z1) = (
        s.spec.radius_m,
        s.world.walls[0].point.z,
        s.world.walls[1].point.z,
    );
    let step = 1e-3;
    let n = (2.0 * rc / step).ceil() as i64;
    let nz = ((z1 - z0) / step).ceil() as i64;
    let (mut total, mut solid, mut rock) = (0usize, 0usize, 0usize);
    for i in 0..n {
        for j in 0..n {
            let (x, y) = (-rc + (i as f64 + 0.5) * step, -rc + (j as f64 + 0.5) * step);
            if x * x + y * y > rc * rc {
                continue;
            }
            for k in 0..nz {
                let p = DVec3::new(x, y, z0 + (k as f64 + 0.5) * step);
                if p.z > z1 {
                    continue;
                }
                total += 1;
                let hit = grid
                    .near(p)
                    .filter(|&m| (b.pos[m] - p).length_squared() <= b.radius[m] * b.radius[m])
                    .min();
                if let Some(m) = hit {
                    solid += 1;
                    if b.rock[m] != NO_ROCK {
                        rock += 1;
                    }
                }
            }
        }
    }
    (
        1.0 - solid as f64 / total as f64,
        rock as f64 / solid as f64,
    )
}

fn sampled(s: &Specimen) -> (f64, f64) {
    if s.spec.resolution != Resolution::Test {
        return sampled_fractions(s);
    }
    static I: OnceLock<(f64, f64)> = OnceLock::new();
    static II: OnceLock<(f64, f64)> = OnceLock::new();
    match s.spec.specimen_type {
        SpecimenType::I => *I.get_or_init(|| sampled_fractions(s)),
        SpecimenType::II => *II.get_or_init(|| sampled_fractions(s)),
    }
}

/// Record `v` under [`key`]: heavy (ignored) resolutions go to the committed store.
fn rec(s: &Specimen, name: &str, v: f64) {
    if s.spec.resolution == Resolution::Test {
        measured::record(&key(s, name), v);
    } else {
        measured::record_ignored(&key(s, name), v);
    }
}

fn key(s: &Specimen, name: &str) -> String {
    let res = match s.spec.resolution {
        Resolution::Test => "",
        Resolution::Default => "default_",
        Resolution::Fine => "fine_",
    };
    format!(
        "specimen02_genesis.{res}{}_{name}",
        s.spec.specimen_type.label().to_lowercase()
    )
}

#[test]
fn porosity_is_within_0_01_of_target() {
    for s in both() {
        let b = &s.world.balls;
        let h = s.world.walls[1].point.z - s.world.walls[0].point.z;
        let v_balls: f64 = b.radius.iter().map(|r| 4.0 / 3.0 * PI * r.powi(3)).sum();
        let n_sum = 1.0 - v_balls / (PI * s.spec.radius_m.powi(2) * h);
        let (n_grid, _) = sampled(s);
        eprintln!(
            "type {}: porosity {n_grid:.4} grid-sampled, {n_sum:.4} from the ball volumes \
             (target {})",
            s.spec.specimen_type.label(),
            s.spec.porosity
        );
        rec(s, "porosity", n_grid);
        // The vessel's stress before release (the vessel is gone afterwards, so this one
        // number comes from genesis' statistics): within the grain-scaling rule's
        // ±50 % band of the target.
        let iso = s.report.genesis.isotropic_stress_pa;
        rec(s, "iso_stress_mpa", iso / 1e6);
        assert!((iso - s.spec.isotropic_stress_pa).abs() <= 0.5 * s.spec.isotropic_stress_pa);
        assert!((n_grid - s.spec.porosity).abs() <= 0.01);
        assert!((n_grid - n_sum).abs() <= 0.005, "overlaps or sampling off");
    }
}

#[test]
fn no_floaters() {
    for s in both() {
        let w = &s.world;
        let n = w.balls.len();
        let mut links = vec![0usize; n];
        for k in 0..w.contacts.len() {
            let m = w.contacts.rec[k].bond;
            let bonded = m != NO_BOND && w.bonds.rec[m as usize].intact;
            if bonded || w.contacts.rec[k].active {
                links[w.contacts.a[k] as usize] += 1;
                links[w.contacts.b[k] as usize] += 1;
            }
        }
        for k in 0..w.wall_contacts.len() {
            if w.wall_contacts.rec[k].active {
                links[w.wall_contacts.a[k] as usize] += 1;
            }
        }
        let mut per_clump = vec![0usize; w.clumps.len()];
        let mut worst = usize::MAX;
        for i in 0..n {
            if w.balls.body[i] == NO_BODY {
                worst = worst.min(links[i]);
            } else {
                per_clump[w.balls.body[i] as usize] += links[i];
            }
        }
        let worst_clump = per_clump.iter().copied().min().unwrap_or(usize::MAX);
        eprintln!(
            "type {}: fewest links of a free ball {worst}, of a clump {worst_clump}",
            s.report.specimen_type
        );
        rec(s, "links_ball", worst as f64);
        rec(s, "links_clump", worst_clump as f64);
        assert!(worst >= 3 && worst_clump >= 3);
    }
}

/// The joint plane the description asks for: through the specimen centre, θ from the
/// axis, normal `(cos θ, 0, sin θ)` (azimuth 0), and the dip direction in it.
fn asked_joint(s: &Specimen) -> (DVec3, DVec3, DVec3) {
    let th = s.spec.joint_angle_from_axis();
    let c = DVec3::new(0.0, 0.0, 0.5 * s.spec.height_m);
    let n = DVec3::new(th.cos(), 0.0, th.sin());
    let e_u = (DVec3::Z - n.z * n).normalize();
    (c, n, e_u)
}

/// Rock balls per rock id, in id order.
fn rocks_of(s: &Specimen) -> Vec<(u32, Vec<usize>)> {
    let b = &s.world.balls;
    let mut m: std::collections::BTreeMap<u32, Vec<usize>> = Default::default();
    for i in 0..b.len() {
        if b.rock[i] != NO_ROCK {
            m.entry(b.rock[i]).or_default().push(i);
        }
    }
    m.into_iter().collect()
}

#[test]
fn joint_angle_is_measured_back_within_2_degrees() {
    for s in both() {
        let b = &s.world.balls;
        let (c, n0, _) = asked_joint(s);
        // Side of each rock: its balls' centroid against the asked plane.
        let (mut plus, mut minus) = (Vec::new(), Vec::new());
        for (_, balls) in rocks_of(s) {
            let g = balls.iter().map(|&i| b.pos[i]).sum::<DVec3>() / balls.len() as f64;
            if n0.dot(g - c) > 0.0 {
                plus.extend(balls);
            } else {
                minus.extend(balls);
            }
        }
        assert!(!plus.is_empty() && !minus.is_empty(), "rocks on both sides");
        // Largest-margin separating plane of the two sides' centres over normals on a
        // 0.5° grid of the upper hemisphere, refined by 0.05° around the best.
        let margin = |n: DVec3| {
            let lo = plus
                .iter()
                .map(|&i| n.dot(b.pos[i]))
                .fold(f64::INFINITY, f64::min);
            let hi = minus
                .iter()
                .map(|&i| n.dot(b.pos[i]))
                .fold(f64::NEG_INFINITY, f64::max);
            lo - hi
        };
        let dir = |p: f64, a: f64| DVec3::new(p.sin() * a.cos(), p.sin() * a.sin(), p.cos());
        let mut best = (f64::NEG_INFINITY, 0.0, 0.0);
        let d = 0.5f64.to_radians();
        for ip in 0..=180 {
            for ia in 0..720 {
                let (p, a) = (ip as f64 * d, ia as f64 * d);
                let m = margin(dir(p, a));
                if m > best.0 {
                    best = (m, p, a);
                }
            }
        }
        let (_, bp, ba) = best;
        for ip in -10..=10 {
            for ia in -10..=10 {
                let (p, a) = (bp + ip as f64 * 0.1 * d, ba + ia as f64 * 0.1 * d);
                let m = margin(dir(p, a));
                if m > best.0 {
                    best = (m, p, a);
                }
            }
        }
        let n = dir(best.1, best.2);
        let angle = 90.0 - n.z.abs().min(1.0).acos().to_degrees();
        let target = s.spec.joint_angle_from_axis().to_degrees();
        eprintln!(
            "type {}: joint angle {angle:.2} (target {target}), margin {:.2} mm",
            s.spec.specimen_type.label(),
            best.0 * 1e3
        );
        rec(s, "joint_angle", angle);
        assert!(best.0 > 0.0, "the two sides' rock balls are not separable");
        assert!((angle - target).abs() <= 2.0);
        let (lo, hi) = s.spec.specimen_type.angle_range_deg();
        assert!(
            angle >= lo - 2.0 && angle <= hi + 2.0,
            "outside the paper's range for its type"
        );
    }
}

/// Smallest surface-to-surface distance between the balls of every two rocks whose
/// balls come within `reach` (the neighbouring rocks), in rock-id order.
fn particle_gaps(s: &Specimen, reach: f64) -> Vec<f64> {
    let b = &s.world.balls;
    let rocks = rocks_of(s);
    let mut out = Vec::new();
    for (k, (_, a)) in rocks.iter().enumerate() {
        for (_, c) in &rocks[k + 1..] {
            let mut best = f64::INFINITY;
            for &i in a {
                for &j in c {
                    best = best.min((b.pos[j] - b.pos[i]).length() - b.radius[i] - b.radius[j]);
                }
            }
            if best <= reach {
                out.push(best);
            }
        }
    }
    out
}

#[test]
fn rock_particle_gaps_are_in_the_requested_range() {
    for s in both() {
        check_rock_particle_gaps_are_in_the_requested_range(s);
    }
}

fn check_rock_particle_gaps_are_in_the_requested_range(s: &Specimen) {
    let (lo, hi) = (s.spec.rock_gap_min_m, s.spec.rock_gap_max_m);
    let mut g = particle_gaps(s, 2.0 * hi);
    g.sort_by(f64::total_cmp);
    assert!(!g.is_empty(), "no neighbouring rocks");
    let q = |f: f64| g[((g.len() - 1) as f64 * f).round() as usize];
    eprintln!(
        "type {}: {} neighbouring rock pairs, particle gaps min {:.2}, quartiles {:.2} / \
         {:.2} / {:.2}, max {:.2} mm (asked {:.0}-{:.0})",
        s.spec.specimen_type.label(),
        g.len(),
        g[0] * 1e3,
        q(0.25) * 1e3,
        q(0.5) * 1e3,
        q(0.75) * 1e3,
        g[g.len() - 1] * 1e3,
        lo * 1e3,
        hi * 1e3
    );
    rec(s, "gap_min_mm", g[0] * 1e3);
    rec(s, "gap_median_mm", q(0.5) * 1e3);
    rec(s, "gap_max_mm", g[g.len() - 1] * 1e3);
    assert!(
        g[0] >= lo * (1.0 - 1e-9),
        "two rocks' balls closer than gap_min"
    );
    assert!(q(0.5) >= lo && q(0.5) <= hi, "median gap outside the range");
}

#[test]
fn joint_band_is_rock_free_over_its_penetration() {
    for s in both() {
        check_joint_band_is_rock_free_over_its_penetration(s);
    }
}

fn check_joint_band_is_rock_free_over_its_penetration(s: &Specimen) {
    let b = &s.world.balls;
    let (c, n, e_u) = asked_joint(s);
    let th = s.spec.joint_angle_from_axis();
    let (rc, h) = (s.spec.radius_m, s.spec.height_m);
    let half = (rc / th.sin()).min(h / (2.0 * th.cos()));
    let u_end = -half + s.spec.joint_penetration * 2.0 * half;
    let t = s.spec.joint_thickness_m;
    // Nearest rock-ball surface to the plane on each side, over the band's extent.
    let (mut above, mut below) = (f64::INFINITY, f64::INFINITY);
    for i in 0..b.len() {
        if b.rock[i] == NO_ROCK || e_u.dot(b.pos[i] - c) > u_end {
            continue;
        }
        let d = n.dot(b.pos[i] - c);
        if d >= 0.0 {
            above = above.min(d - b.radius[i]);
        } else {
            below = below.min(-d - b.radius[i]);
        }
    }
    // Cement balls along the band: its centre plane has cement within t/2 of it in
    // every 10 mm of the trace it covers.
    let bins = ((u_end + half) / 0.01).floor() as usize;
    let mut filled = vec![false; bins];
    for i in 0..b.len() {
        let u = e_u.dot(b.pos[i] - c) + half;
        if b.rock[i] == NO_ROCK && n.dot(b.pos[i] - c).abs() <= 0.5 * t && u >= 0.0 {
            let k = (u / 0.01) as usize;
            if k < bins {
                filled[k] = true;
            }
        }
    }
    let thickness = above.min(below) * 2.0;
    eprintln!(
        "type {}: joint band rock-free {:.2} mm above and {:.2} mm below the plane \
         (t = {:.1} mm) over {:.0} % of the {:.0} mm trace; cement in {}/{} 10 mm bins",
        s.spec.specimen_type.label(),
        above * 1e3,
        below * 1e3,
        t * 1e3,
        s.spec.joint_penetration * 100.0,
        2.0 * half * 1e3,
        filled.iter().filter(|f| **f).count(),
        bins
    );
    rec(s, "band_mm", (above + below) * 1e3);
    assert!(above >= 0.5 * t * (1.0 - 1e-9) && below >= 0.5 * t * (1.0 - 1e-9));
    assert!(thickness >= t * (1.0 - 1e-9));
    assert!(
        filled.iter().all(|f| *f),
        "a stretch of the band holds no cement ball"
    );
}

#[test]
fn rock_count_and_volume_fraction_match_the_target() {
    for s in both() {
        check_rock_count_and_volume_fraction_match_the_target(s);
    }
}

fn check_rock_count_and_volume_fraction_match_the_target(s: &Specimen) {
    let b = &s.world.balls;
    let rocks = rocks_of(s);
    let vol = |i: usize| 4.0 / 3.0 * PI * b.radius[i].powi(3);
    let all: f64 = (0..b.len()).map(vol).sum();
    let per_rock: Vec<f64> = rocks
        .iter()
        .map(|(_, v)| v.iter().map(|&i| vol(i)).sum::<f64>())
        .collect();
    let frac = per_rock.iter().sum::<f64>() / all;
    let share = per_rock.iter().copied().fold(0.0, f64::max) / all;
    let (_, frac_grid) = sampled(s);
    eprintln!(
        "type {}: {} rocks ({} clumps), rock volume fraction {frac:.4} (balls), \
         {frac_grid:.4} (grid), target {}, largest rock's share {share:.4}",
        s.spec.specimen_type.label(),
        rocks.len(),
        s.world.clumps.len(),
        s.spec.rock_volume_fraction
    );
    rec(s, "rocks", rocks.len() as f64);
    rec(s, "rock_fraction", frac);
    assert!(rocks.len() >= 4, "too few rocks: {}", rocks.len());
    assert_eq!(rocks.len(), s.world.clumps.len(), "one clump per rock");
    assert!((frac - s.spec.rock_volume_fraction).abs() <= share);
    assert!(
        (frac_grid - frac).abs() <= 0.01,
        "grid and ball volumes disagree"
    );
}

#[test]
fn same_seed_same_bits_other_seed_differs() {
    let again = genesis::build(&spec(SpecimenType::I)).unwrap();
    let a = serde_json::to_string(&type_i().world).unwrap();
    let b = serde_json::to_string(&again.world).unwrap();
    assert!(a == b, "same seed gave a different specimen");
    // Seed 2 with otherwise identical settings.
    let mut other = spec(SpecimenType::I);
    other.seed = 2;
    let c = genesis::build(&other).unwrap();
    let cj = serde_json::to_string(&c.world).unwrap();
    assert!(cj != a, "seed 2 gave the seed-1 specimen");
    assert_ne!(c.world.balls.pos[0], type_i().world.balls.pos[0]);
}

/// The geometry checks (gaps, joint band, count and fraction) at the other resolutions,
/// Type-I and Type-II: heavy (genesis of 3 600 and 20 000 balls), so ignored; commands
/// and wall times in VALIDATION.md (row S5).
fn other_resolution(res: Resolution) {
    for t in [SpecimenType::I, SpecimenType::II] {
        let s = genesis::build(&SpecimenSpec::preset(t, res)).unwrap();
        check_rock_particle_gaps_are_in_the_requested_range(&s);
        check_joint_band_is_rock_free_over_its_penetration(&s);
        check_rock_count_and_volume_fraction_match_the_target(&s);
    }
}

#[test]
#[ignore = "heavy: two default-resolution geneses; see VALIDATION.md row S5"]
fn geometry_at_default_resolution() {
    other_resolution(Resolution::Default);
}

#[test]
#[ignore = "heavy: two fine-resolution geneses; see VALIDATION.md row S5"]
fn geometry_at_fine_resolution() {
    other_resolution(Resolution::Fine);
}
