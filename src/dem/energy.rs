//! The energy ledger.
//!
//! Channels (J): translational and rotational kinetic energy (`½ m v^{t−½}·v^{t+½}`, the
//! leapfrog-consistent form, see [`crate::dem::motion`]), contact strain energy
//! (`F_n²/2k_n + |F_s|²/2k_s`), gravity potential (`−Σ m g·x`), boundary work done on
//! the balls by walls (`Σ F_wall→balls·Δx_wall`), by applied loads and by the agents
//! holding fixed degrees of freedom, friction slip dissipation, local-damping
//! dissipation, parallel-bond strain energy (`F̄_n²/2k̄_nĀ + |F̄_s|²/2k̄_sĀ + M̄_t²/2k̄_sJ̄ +
//! |M̄_b|²/2k̄_nĪ`), the bond strain energy released when bonds break and that removed by
//! stress-corrosion increments. The balance error is
//!
//! ```text
//! err = W_boundary − (E_total − E_total,0) − D,
//! E_total = E_kin + E_strain,contact + E_strain,bond + E_gravity,
//! D = D_slip + D_damping + E_break + E_corrosion,
//! ```
//!
//! reported also relative to `max(|W_boundary|, |E_total|, |E_total,0|)`.

use serde::{Deserialize, Serialize};

/// Accumulated work and dissipation, closed through the current time, plus the
/// after-halves (`lead_*`) of the current forces (see [`crate::dem::motion`]).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Ledger {
    /// Work done on the balls by walls, J.
    pub work_walls: f64,
    /// Work done by applied loads, J.
    pub work_loads: f64,
    /// Work done by the forces that hold fixed degrees of freedom, J.
    pub work_fixity: f64,
    /// Work of the damping forces (negative), J.
    pub damping_work: f64,
    /// Friction slip dissipation (positive), J.
    pub slip_dissipation: f64,
    /// Strain energy released by bond breaks, J.
    pub bond_break_release: f64,
    /// Strain energy removed from bonds by corrosion increments, J.
    pub corrosion_release: f64,
    /// After-halves of the current step's work.
    pub lead_walls: f64,
    /// After-half, loads.
    pub lead_loads: f64,
    /// After-half, fixity.
    pub lead_fixity: f64,
    /// After-half, damping.
    pub lead_damping: f64,
    /// Total energy at the start of the run, J.
    pub initial_total: f64,
    /// Gravity potential at the start of the run, J.
    pub initial_gravity: f64,
    /// Sum of the absolute work increments so far (for the runaway check), J.
    pub supplied: f64,
}

/// The ledger at one instant.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct EnergyReport {
    /// Translational kinetic energy, J.
    pub kinetic_translational: f64,
    /// Rotational kinetic energy, J.
    pub kinetic_rotational: f64,
    /// Strain energy of linear contacts, J.
    pub strain_contact: f64,
    /// Strain energy of intact parallel bonds, J.
    pub strain_bond: f64,
    /// Gravity potential, J.
    pub gravity_potential: f64,
    /// Work done by walls, J.
    pub work_walls: f64,
    /// Work done by applied loads, J.
    pub work_loads: f64,
    /// Work done holding fixed degrees of freedom, J.
    pub work_fixity: f64,
    /// Sum of the three boundary-work channels, J.
    pub boundary_work: f64,
    /// Friction slip dissipation, J.
    pub slip_dissipation: f64,
    /// Local-damping dissipation, J.
    pub damping_dissipation: f64,
    /// Bond strain energy released at breaks, J.
    pub bond_break_release: f64,
    /// Bond strain energy removed by corrosion increments, J.
    pub corrosion_release: f64,
    /// Kinetic + strain + gravity, J.
    pub total: f64,
    /// `W − ΔE − D`, J.
    pub balance_error: f64,
    /// Balance error over `max(|W|, |E_total|, |E_total,0|)`.
    pub balance_error_relative: f64,
}

impl EnergyReport {
    /// Column names for CSV output, in the order of [`EnergyReport::values`].
    pub const COLUMNS: [&'static str; 16] = [
        "kinetic_translational_J",
        "kinetic_rotational_J",
        "strain_contact_J",
        "strain_bond_J",
        "gravity_potential_J",
        "work_walls_J",
        "work_loads_J",
        "work_fixity_J",
        "boundary_work_J",
        "slip_dissipation_J",
        "damping_dissipation_J",
        "bond_break_release_J",
        "corrosion_release_J",
        "total_J",
        "balance_error_J",
        "balance_error_relative",
    ];

    /// The channel values in column order.
    pub fn values(&self) -> [f64; 16] {
        [
            self.kinetic_translational,
            self.kinetic_rotational,
            self.strain_contact,
            self.strain_bond,
            self.gravity_potential,
            self.work_walls,
            self.work_loads,
            self.work_fixity,
            self.boundary_work,
            self.slip_dissipation,
            self.damping_dissipation,
            self.bond_break_release,
            self.corrosion_release,
            self.total,
            self.balance_error,
            self.balance_error_relative,
        ]
    }

    /// Fill the derived channels from the primary ones.
    pub fn finish(&mut self, initial_total: f64) {
        self.boundary_work = self.work_walls + self.work_loads + self.work_fixity;
        self.total = self.kinetic_translational
            + self.kinetic_rotational
            + self.strain_contact
            + self.strain_bond
            + self.gravity_potential;
        self.balance_error = self.boundary_work
            - (self.total - initial_total)
            - self.slip_dissipation
            - self.damping_dissipation
            - self.bond_break_release
            - self.corrosion_release;
        let scale = self
            .boundary_work
            .abs()
            .max(self.total.abs())
            .max(initial_total.abs());
        self.balance_error_relative = if scale > 0.0 {
            self.balance_error / scale
        } else {
            0.0
        };
    }
}
