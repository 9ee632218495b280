//! Monitoring: strains of a cylindrical specimen and the displacement of waste rocks.
//!
//! * Lateral strain (positive in expansion): the mean radial displacement of the
//!   specimen's outer balls (centres within `shell` of the surface in the reference
//!   state) over their mean reference radial distance,
//!   `ε_lat = Σ (ρ_i − ρ_i⁰) / Σ ρ_i⁰`; the radial distance is measured from the axis.
//! * Axial strain comes from the platens ([`crate::specimen::genesis::Specimen`]);
//!   volumetric strain is `ε_v = ε_a − 2 ε_lat` (positive in compaction).
//! * Rock displacement as the paper measures it (section 2.3, Fig. 5): for each rock the
//!   mean displacement of all its balls; axial = its z component, lateral = its radial
//!   component (outward positive) at the rock's reference centroid.

use crate::dem::world::World;
use crate::dem::world::ball::NO_ROCK;
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// The outer balls of a cylinder and their reference radial distances.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct LateralGauge {
    /// A point of the axis.
    pub axis_point: DVec3,
    /// Unit axis.
    pub axis: DVec3,
    /// Ball indices of the gauge.
    pub balls: Vec<u32>,
    /// Their reference radial distances, m.
    pub ref_rho: Vec<f64>,
}

impl LateralGauge {
    /// The balls whose centres are within `shell` of the surface of radius `radius`.
    pub fn outer_balls(w: &World, axis_point: DVec3, axis: DVec3, radius: f64, shell: f64) -> Self {
        let mut g = LateralGauge {
            axis_point,
            axis: axis.normalize(),
            ..Default::default()
        };
        for i in 0..w.balls.len() {
            let rho = g.rho(w.balls.pos[i]);
            if rho >= radius - shell {
                g.balls.push(i as u32);
                g.ref_rho.push(rho);
            }
        }
        g
    }

    fn rho(&self, x: DVec3) -> f64 {
        let d = x - self.axis_point;
        (d - self.axis * d.dot(self.axis)).length()
    }

    /// Lateral strain, positive in expansion.
    pub fn strain(&self, w: &World) -> f64 {
        let (mut num, mut den) = (0.0, 0.0);
        for (&i, &r0) in self.balls.iter().zip(&self.ref_rho) {
            num += self.rho(w.balls.pos[i as usize]) - r0;
            den += r0;
        }
        if den > 0.0 { num / den } else { 0.0 }
    }
}

/// Mean displacement of one rock's balls.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct RockDisplacement {
    /// Rock id.
    pub rock: u32,
    /// Mean displacement vector, m.
    pub mean: DVec3,
    /// Axial (z) component, m.
    pub axial: f64,
    /// Radial component, outward positive, m.
    pub lateral: f64,
}

/// Reference centroids of every rock's balls (from current positions minus
/// displacements), keyed by ascending rock id.
pub fn distinct_rock_ids(w: &World) -> Vec<u32> {
    let mut ids: Vec<u32> = w
        .balls
        .rock
        .iter()
        .copied()
        .filter(|&r| r != NO_ROCK)
        .collect();
    ids.sort_unstable();
    ids.dedup();
    ids
}

/// Every rock's mean ball displacement, in ascending rock id order.
pub fn rock_displacements(w: &World, axis_point: DVec3, axis: DVec3) -> Vec<RockDisplacement> {
    let ids = distinct_rock_ids(w);
    let mut sum = vec![DVec3::ZERO; ids.len()];
    let mut ref_c = vec![DVec3::ZERO; ids.len()];
    let mut n = vec![0usize; ids.len()];
    let b = &w.balls;
    for i in 0..b.len() {
        if b.rock[i] == NO_ROCK {
            continue;
        }
        let k = ids.binary_search(&b.rock[i]).expect("id listed");
        sum[k] += b.disp[i];
        ref_c[k] += b.pos[i] - b.disp[i];
        n[k] += 1;
    }
    ids.iter()
        .enumerate()
        .map(|(k, &rock)| {
            let mean = sum[k] / n[k] as f64;
            let c = ref_c[k] / n[k] as f64 - axis_point;
            let radial = c - axis * c.dot(axis);
            let out = if radial.length() > 0.0 {
                radial.normalize()
            } else {
                DVec3::ZERO
            };
            RockDisplacement {
                rock,
                mean,
                axial: mean.dot(axis),
                lateral: mean.dot(out),
            }
        })
        .collect()
}

impl LateralGauge {
    /// Mean outward radial displacement of the gauge balls (the specimen's lateral
    /// surface), m: `Σ (ρ_i − ρ_i⁰) / N`.
    pub fn mean_radial_displacement(&self, w: &World) -> f64 {
        let mut s = 0.0;
        for (&i, &r0) in self.balls.iter().zip(&self.ref_rho) {
            s += self.rho(w.balls.pos[i as usize]) - r0;
        }
        if self.balls.is_empty() {
            0.0
        } else {
            s / self.balls.len() as f64
        }
    }
}

/// Relative motion of the two rock groups on either side of the joint.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct JointKinematics {
    /// Centroid displacement of the side +1 group (above the joint) minus that of the
    /// side −1 group, m.
    pub relative: DVec3,
    /// Slip: `−relative · e_u`, the upper group's movement down the joint's dip
    /// direction (e_u points up-dip), m.
    pub slip: f64,
    /// Opening: `relative · n`, separation along the joint normal (n points to side
    /// +1), m; negative is closure.
    pub opening: f64,
}

impl JointKinematics {
    /// Dilatancy angle `ψ = atan2(opening, |slip|)`, degrees (0 for pure slip, 90 for
    /// pure opening; negative when the joint closes).
    pub fn dilatancy_angle_deg(&self) -> f64 {
        libm::atan2(self.opening, self.slip.abs()).to_degrees()
    }

    /// The failure mode by the stated rule: `slip` when `|slip| ≥ |opening|`
    /// (|ψ| ≤ 45°); otherwise `opening` when the joint opens (ψ > 45°) and `closing` when
    /// it closes (ψ < −45°: the groups compact across the joint, neither mode of the
    /// paper).
    pub fn mode(&self) -> &'static str {
        if self.slip.abs() >= self.opening.abs() {
            "slip"
        } else if self.opening > 0.0 {
            "opening"
        } else {
            "closing"
        }
    }
}

/// Joint kinematics from ball displacements: each group's centroid displacement is the
/// mean displacement of all balls of its rocks (`side_of_rock[r]` = +1 or −1, 0 for a
/// rock in neither group), and their difference is resolved on the joint's unit normal
/// `n` (pointing to side +1) and up-dip direction `e_u` (in the plane).
pub fn joint_kinematics(
    disp: &[DVec3],
    rock: &[u32],
    side_of_rock: &[i8],
    n: DVec3,
    e_u: DVec3,
) -> JointKinematics {
    let mut sum = [DVec3::ZERO; 2];
    let mut cnt = [0usize; 2];
    for (d, &r) in disp.iter().zip(rock) {
        if r == NO_ROCK {
            continue;
        }
        let k = match side_of_rock.get(r as usize) {
            Some(1) => 0,
            Some(-1) => 1,
            _ => continue,
        };
        sum[k] += *d;
        cnt[k] += 1;
    }
    if cnt[0] == 0 || cnt[1] == 0 {
        return JointKinematics::default();
    }
    let relative = sum[0] / cnt[0] as f64 - sum[1] / cnt[1] as f64;
    JointKinematics {
        relative,
        slip: -relative.dot(e_u),
        opening: relative.dot(n),
    }
}

/// Where a crack is (by its two balls and its position).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CrackPlace {
    /// A cement-cement bond inside the joint band.
    JointBand,
    /// A rock-cement bond (rock-matrix interface).
    Interface,
    /// A cement-cement bond elsewhere in the matrix.
    Matrix,
    /// A bond between two balls of rocks (inside a clustered rock).
    Rock,
}

impl CrackPlace {
    /// The label in the CSV files.
    pub fn label(self) -> &'static str {
        match self {
            CrackPlace::JointBand => "joint_band",
            CrackPlace::Interface => "interface",
            CrackPlace::Matrix => "matrix",
            CrackPlace::Rock => "rock",
        }
    }

    /// Classify a crack: rock (both balls in rocks), interface (one), joint band (a
    /// cement bond whose position `in_band`), matrix otherwise.
    pub fn of(a_in_rock: bool, b_in_rock: bool, in_band: bool) -> CrackPlace {
        match (a_in_rock, b_in_rock) {
            (true, true) => CrackPlace::Rock,
            (true, false) | (false, true) => CrackPlace::Interface,
            _ if in_band => CrackPlace::JointBand,
            _ => CrackPlace::Matrix,
        }
    }
}

/// Angle between a crack plane and the joint plane, degrees in [0, 90]: the angle
/// between their normals, `acos(|n_c · n_j|)` (the crack plane is normal to the bond's
/// axis, the broken bond's normal `n_c`; both unit vectors).
pub fn crack_angle_to_joint_deg(crack_normal: DVec3, joint_normal: DVec3) -> f64 {
    libm::acos(crack_normal.dot(joint_normal).abs().min(1.0)).to_degrees()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Oracle: two groups translated rigidly by known slip `s` down the dip and opening
    /// `o` along the normal give back `s` and `o` (to round-off), whatever the joint's
    /// orientation, and matrix balls or ungrouped rocks do not count.
    #[test]
    fn kinematics_recover_a_rigid_slip_and_opening() {
        for theta in [0.7f64, 1.1] {
            let n = DVec3::new(theta.cos(), 0.0, theta.sin());
            let e_u = (DVec3::Z - n.z * n).normalize();
            let (s, o) = (9.8e-4, 4.7e-4);
            // Lower group fixed but for a common motion c; upper group c + relative.
            let c = DVec3::new(1e-5, -2e-5, -3e-4);
            let rel = -s * e_u + o * n;
            let rock = vec![0, 0, 1, 1, 1, NO_ROCK, 2];
            let disp = vec![
                c,
                c,
                c + rel,
                c + rel,
                c + rel,
                DVec3::splat(1.0),
                DVec3::splat(5.0),
            ];
            let side = vec![-1i8, 1, 0];
            let k = joint_kinematics(&disp, &rock, &side, n, e_u);
            assert!((k.slip - s).abs() < 1e-15, "{k:?}");
            assert!((k.opening - o).abs() < 1e-15, "{k:?}");
            let psi = (o / s).atan().to_degrees();
            assert!((k.dilatancy_angle_deg() - psi).abs() < 1e-10);
            assert_eq!(k.mode(), "slip");
        }
    }

    /// The mode rule on its three outcomes and their boundary (|ψ| = 45° is slip).
    #[test]
    fn mode_rule_names_slip_opening_and_closing() {
        let k = |slip: f64, opening: f64| JointKinematics {
            relative: DVec3::ZERO,
            slip,
            opening,
        };
        assert_eq!(k(1.0, 0.5).mode(), "slip");
        assert_eq!(k(-1.0, -0.5).mode(), "slip");
        assert_eq!(k(1.0, 1.0).mode(), "slip");
        assert_eq!(k(1.0, -1.0).mode(), "slip");
        assert_eq!(k(0.5, 1.0).mode(), "opening");
        assert_eq!(k(-0.004, -0.5).mode(), "closing");
    }

    /// Oracle: bonds built at known angles to the joint normal (rotation of the normal
    /// by α about an in-plane axis gives a crack plane at α to the joint).
    #[test]
    fn crack_plane_angle_of_constructed_bonds() {
        let n = DVec3::new(0.6, 0.0, 0.8);
        let axis = DVec3::Y; // in the joint plane (n·y = 0)
        for alpha_deg in [0.0f64, 15.0, 37.0, 60.0, 89.0, 90.0] {
            let a = alpha_deg.to_radians();
            let q = glam::DQuat::from_axis_angle(axis, a);
            let c = q * n;
            assert!((crack_angle_to_joint_deg(c, n) - alpha_deg).abs() < 1e-6);
            assert!((crack_angle_to_joint_deg(-c, n) - alpha_deg).abs() < 1e-6);
        }
        assert_eq!(CrackPlace::of(true, true, true), CrackPlace::Rock);
        assert_eq!(CrackPlace::of(false, true, true), CrackPlace::Interface);
        assert_eq!(CrackPlace::of(false, false, true), CrackPlace::JointBand);
        assert_eq!(CrackPlace::of(false, false, false), CrackPlace::Matrix);
    }
}

/// The forces that cross the joint plane, from the contacts and bonds whose two balls lie
/// on opposite sides of it (issue 29, point 5: the normal stress on the joint, the
/// mechanism the paper names for its two instability types).
///
/// Each ball is given to one side once, in the specimen's reference state (`side[i]` =
/// +1 above the plane, −1 below, 0 for a ball left out), so the two sides are two fixed
/// free bodies: by Newton's third law the sum over the crossing pairs of the force that
/// side −1 exerts on side +1 is, in equilibrium, minus the sum of every other force on
/// side +1 (the platens'), whatever the heterogeneity inside. A pair's force on its ball
/// B is `f_n n + f_s` for the linear contact (Itasca 2008, the linear model; `n` from A
/// to B, compression positive) and the same for an intact parallel bond (Potyondy &
/// Cundall 2004, eq. 1-3), so a bonded pair contributes both.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JointCrossing {
    /// Total force exerted by side −1 on side +1, N.
    pub force: DVec3,
    /// Pairs with a force across the plane (active contacts and intact bonds).
    pub pairs: usize,
    /// Active contacts between balls of two rocks on opposite sides.
    pub rock_contacts: usize,
}

/// [`JointCrossing`] of world `w` with the side of every ball (`side`, one per ball).
pub fn joint_crossing(w: &World, side: &[i8]) -> JointCrossing {
    let mut out = JointCrossing::default();
    let rock = &w.balls.rock;
    // Force on the +1 ball of a crossing pair (A, B), from the force `f` on B.
    let mut add = |a: usize, b: usize, f: DVec3| -> bool {
        match (side[a], side[b]) {
            (-1, 1) => out.force += f,
            (1, -1) => out.force -= f,
            _ => return false,
        }
        out.pairs += 1;
        true
    };
    let c = &w.contacts;
    for k in 0..c.len() {
        let r = &c.rec[k];
        if !r.active {
            continue;
        }
        let (a, b) = (c.a[k] as usize, c.b[k] as usize);
        if add(a, b, r.normal * r.fn_ + r.fs) && rock[a] != NO_ROCK && rock[b] != NO_ROCK {
            out.rock_contacts += 1;
        }
    }
    let bl = &w.bonds;
    for k in 0..bl.len() {
        let r = &bl.rec[k];
        if r.intact {
            add(
                bl.a[k] as usize,
                bl.b[k] as usize,
                r.normal * r.force.fn_ + r.force.fs,
            );
        }
    }
    out
}

/// Area of a plane through the centre of a cylinder of `radius` and `height`, at
/// `angle_from_axis` θ (rad) from its axis, m²: the plane's trace on the horizontal
/// section is cut by the end faces at `|u| ≤ c = (H/2) tan θ` (u along the dip's
/// azimuth), so its projection is the disc between two chords,
/// `A_h = 2 (c √(R² − c²) + R² asin(c/R))` (`π R²` when `c ≥ R`), and the plane's area
/// is `A_h / sin θ`; `2 R H` for a plane along the axis (θ = 0, the limit).
pub fn plane_area_in_cylinder(radius: f64, height: f64, angle_from_axis: f64) -> f64 {
    let (s, co) = (libm::sin(angle_from_axis), libm::cos(angle_from_axis));
    if s <= 0.0 {
        return 2.0 * radius * height;
    }
    let c = 0.5 * height * s / co.max(0.0);
    let ah = if c >= radius || c.is_nan() {
        std::f64::consts::PI * radius * radius
    } else {
        2.0 * (c * libm::sqrt(radius * radius - c * c) + radius * radius * libm::asin(c / radius))
    };
    ah / s
}
