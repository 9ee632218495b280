//! Monitoring: the history rows (strains, stress, cracks by mode and material pair,
//! energy) and every rock's displacement at each equilibrium; the choice of the
//! monitored rocks (paper §2.3, Fig. 5).

use crate::dem::world::World;
use crate::dem::world::ball::NO_ROCK;
use crate::io::input::creep_scenario::CreepScenario;
use crate::laws::parallel_bond::FailureMode;
use crate::monitor::{
    CrackPlace, RockDisplacement, crack_angle_to_joint_deg, joint_crossing, joint_kinematics,
    plane_area_in_cylinder, rock_displacements,
};
use crate::results::creep::{CrackClass, HistoryRow, Phase};
use crate::specimen::genesis::Specimen;
use crate::specimen::rocks::JointGeometry;
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// The joint plane of a specimen as genesis laid it out: through `(0, 0, H/2)` of the
/// vessel, at the spec's angle from the axis, normal azimuth 0
/// ([`crate::specimen::genesis`], step 5).
pub fn specimen_joint(specimen: &Specimen) -> JointGeometry {
    let sp = &specimen.spec;
    JointGeometry::new(
        DVec3::new(0.0, 0.0, 0.5 * sp.height_m),
        sp.joint_angle_from_axis(),
        0.0,
        sp.joint_thickness_m,
        sp.joint_penetration,
    )
}

/// The rows a [`Monitor`] has recorded and its crack counters (a checkpoint's part).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub(super) struct MonitorState {
    history: Vec<HistoryRow>,
    rocks: Vec<Vec<RockDisplacement>>,
    crack_classes: Vec<CrackClass>,
    cracks_seen: usize,
    crack_pairs: (usize, usize, usize, usize),
    joint_band_tension: usize,
}

pub(super) struct Monitor<'a> {
    specimen: &'a Specimen,
    pub history: Vec<HistoryRow>,
    pub rocks: Vec<Vec<RockDisplacement>>,
    /// Every crack classified, in break order.
    pub crack_classes: Vec<CrackClass>,
    /// Ball index of every ball id, sorted by id (cracks name balls by id).
    index_of_id: Vec<(u64, u32)>,
    /// Cracks classified so far, and their counts (matrix, interface, rock, joint band).
    cracks_seen: usize,
    crack_pairs: (usize, usize, usize, usize),
    /// Joint-band cracks that broke in tension.
    joint_band_tension: usize,
    /// Each ball's side of the joint plane in the specimen's reference state (+1 above,
    /// −1 below): a rock's balls take the rock's side, a cement ball that of its centre.
    side_of_ball: Vec<i8>,
    /// The joint plane's area in the specimen, m².
    joint_area_m2: f64,
    /// The joint, its up-dip direction, and each rock's side (+1 above, −1 below).
    joint: JointGeometry,
    e_u: DVec3,
    side_of_rock: Vec<i8>,
    /// Per rock (ascending id), whether its reference centroid is in the lower half.
    lower_half: Vec<bool>,
}

impl<'a> Monitor<'a> {
    pub(super) fn new(specimen: &'a Specimen, w: &World) -> Self {
        let mut index_of_id: Vec<(u64, u32)> = w
            .balls
            .id
            .iter()
            .enumerate()
            .map(|(i, &id)| (id, i as u32))
            .collect();
        index_of_id.sort_unstable();
        let joint = specimen_joint(specimen);
        let nrock = specimen
            .layout
            .rocks
            .iter()
            .map(|r| r.id as usize + 1)
            .max()
            .unwrap_or(0);
        let mut side_of_rock = vec![0i8; nrock];
        for r in &specimen.layout.rocks {
            side_of_rock[r.id as usize] = r.side;
        }
        let reference = if specimen.world.balls.len() == w.balls.len() {
            &specimen.world
        } else {
            w
        };
        let side_of_ball = (0..w.balls.len())
            .map(|i| {
                let r = w.balls.rock[i];
                match side_of_rock.get(r as usize) {
                    Some(&s) if r != NO_ROCK && s != 0 => s,
                    _ if joint.signed_distance(reference.balls.pos[i]) >= 0.0 => 1,
                    _ => -1,
                }
            })
            .collect();
        let sp = &specimen.spec;
        let joint_area_m2 =
            plane_area_in_cylinder(sp.radius_m, sp.height_m, joint.measured_angle_from_axis());
        let lower_half = rock_displacements(w, DVec3::ZERO, DVec3::Z)
            .iter()
            .map(|r| reference_centroid_z(specimen, r.rock) < 0.5 * specimen.height_ref_m)
            .collect();
        Monitor {
            specimen,
            history: Vec::new(),
            rocks: Vec::new(),
            crack_classes: Vec::new(),
            index_of_id,
            cracks_seen: 0,
            crack_pairs: (0, 0, 0, 0),
            joint_band_tension: 0,
            side_of_ball,
            joint_area_m2,
            e_u: joint.dip_direction(),
            joint,
            side_of_rock,
            lower_half,
        }
    }

    /// What the monitor has recorded so far (for a checkpoint).
    pub(super) fn state(&self) -> MonitorState {
        MonitorState {
            history: self.history.clone(),
            rocks: self.rocks.clone(),
            crack_classes: self.crack_classes.clone(),
            cracks_seen: self.cracks_seen,
            crack_pairs: self.crack_pairs,
            joint_band_tension: self.joint_band_tension,
        }
    }

    /// Continue from a saved [`Monitor::state`] (the monitor made by [`Monitor::new`]
    /// for the same specimen).
    pub(super) fn restore(&mut self, s: MonitorState) {
        self.history = s.history;
        self.rocks = s.rocks;
        self.crack_classes = s.crack_classes;
        self.cracks_seen = s.cracks_seen;
        self.crack_pairs = s.crack_pairs;
        self.joint_band_tension = s.joint_band_tension;
    }

    /// Classify the cracks since the last call by place (the rock membership of their
    /// balls and the joint band) and by the angle of their plane to the joint.
    pub(super) fn classify_new_cracks(&mut self, w: &World, phase: Phase) {
        let rock = |id: u64| {
            self.index_of_id
                .binary_search_by_key(&id, |e| e.0)
                .is_ok_and(|k| w.balls.rock[self.index_of_id[k].1 as usize] != NO_ROCK)
        };
        let sp = &self.specimen.spec;
        let (mut m, mut i, mut r, mut j) = self.crack_pairs;
        let mut jt = self.joint_band_tension;
        for c in &w.cracks[self.cracks_seen..] {
            let place = CrackPlace::of(
                rock(c.id_a),
                rock(c.id_b),
                self.joint.in_slab(c.position, sp.radius_m, sp.height_m),
            );
            match place {
                CrackPlace::Matrix => m += 1,
                CrackPlace::Interface => i += 1,
                CrackPlace::Rock => r += 1,
                CrackPlace::JointBand => {
                    j += 1;
                    if c.mode == FailureMode::Tension {
                        jt += 1;
                    }
                }
            }
            self.crack_classes.push(CrackClass {
                step: c.step,
                psc_time_s: c.psc_time,
                phase,
                place,
                angle_to_joint_deg: crack_angle_to_joint_deg(c.normal, self.joint.normal),
                tension: c.mode == FailureMode::Tension,
            });
        }
        self.crack_pairs = (m, i, r, j);
        self.joint_band_tension = jt;
        self.cracks_seen = w.cracks.len();
    }

    pub(super) fn record(&mut self, w: &World, stage: usize, phase: Phase) -> &HistoryRow {
        self.classify_new_cracks(w, phase);
        let s = self.specimen;
        let axial = s.axial_strain_of(w);
        let lateral = s.lateral.strain(w);
        let (t, sh) = w.crack_counts();
        let (m, i, r, j) = self.crack_pairs;
        let stress = s.axial_stress_of(w);
        let rocks = rock_displacements(w, DVec3::ZERO, DVec3::Z);
        let k = joint_kinematics(
            &w.balls.disp,
            &w.balls.rock,
            &self.side_of_rock,
            self.joint.normal,
            self.e_u,
        );
        let across = joint_crossing(w, &self.side_of_ball);
        let (mut lo, mut n_lo) = (0.0, 0usize);
        for (d, &low) in rocks.iter().zip(&self.lower_half) {
            if low {
                lo += d.lateral;
                n_lo += 1;
            }
        }
        self.history.push(HistoryRow {
            psc_time_s: w.psc_time,
            step: w.step,
            stage,
            phase,
            axial_stress_pa: stress,
            axial_strain: axial,
            lateral_strain: lateral,
            volumetric_strain: axial - 2.0 * lateral,
            cracks_tension: t,
            cracks_shear: sh,
            cracks_matrix: m,
            cracks_interface: i,
            cracks_rock: r,
            cracks_joint_band: j,
            cracks_joint_band_tension: self.joint_band_tension,
            joint_slip_m: k.slip,
            joint_opening_m: k.opening,
            lower_rocks_radial_m: if n_lo > 0 { lo / n_lo as f64 } else { 0.0 },
            surface_radial_m: s.lateral.mean_radial_displacement(w),
            joint_normal_stress_pa: across.force.dot(self.joint.normal) / self.joint_area_m2,
            joint_shear_stress_pa: across.force.dot(self.e_u) / self.joint_area_m2,
            rock_contacts_across_joint: across.rock_contacts,
            energy: w.energy(),
        });
        self.rocks.push(rocks);
        self.history.last().expect("just pushed")
    }
}

/// Reference centroid height of rock `rock`'s balls in the specimen's own state.
fn reference_centroid_z(specimen: &Specimen, rock: u32) -> f64 {
    let w = &specimen.world;
    let (mut z, mut n) = (0.0, 0usize);
    for i in 0..w.balls.len() {
        if w.balls.rock[i] == rock {
            z += w.balls.pos[i].z;
            n += 1;
        }
    }
    if n > 0 { z / n as f64 } else { f64::INFINITY }
}

pub(super) fn choose_monitored(
    sc: &CreepScenario,
    specimen: &Specimen,
    at: &[RockDisplacement],
) -> Vec<RockDisplacement> {
    if !sc.monitor.rocks.is_empty() {
        return at
            .iter()
            .filter(|r| sc.monitor.rocks.contains(&r.rock))
            .copied()
            .collect();
    }
    let zmax = sc.monitor.lower_portion * specimen.height_ref_m;
    let w = &specimen.world;
    let mut lower: Vec<RockDisplacement> = at
        .iter()
        .filter(|r| {
            // Reference centroid height of the rock's balls.
            let (mut z, mut n) = (0.0, 0usize);
            for i in 0..w.balls.len() {
                if w.balls.rock[i] == r.rock {
                    z += w.balls.pos[i].z;
                    n += 1;
                }
            }
            n > 0 && z / (n as f64) < zmax
        })
        .copied()
        .collect();
    lower.sort_by(|a, b| b.lateral.total_cmp(&a.lateral).then(a.rock.cmp(&b.rock)));
    lower.truncate(sc.monitor.monitored_rocks);
    lower.sort_by_key(|r| r.rock);
    lower
}
