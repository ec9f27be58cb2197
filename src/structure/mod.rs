//! Structures: the mass and stiffness matrices of a linear structure, and its modes.
//!
//! Input is a shear building ([`shear_building`]: one CSV row per storey, units in the
//! column names), converted to SI on reading, or general matrices ([`matrices`]); [`modes`] solves the generalized symmetric
//! eigenproblem K φ = ω² M φ with nalgebra and derives what response-spectrum and
//! response-history analyses need per mode (period, participation factor, effective modal
//! mass); [`rsa`] runs a modal response-spectrum analysis on a [`spectrum`] read from any
//! of the spectrum files quakespec writes. Everything inside is SI (kg, N/m, m); the input's mass unit is kept so outputs
//! can be given back in it.

pub mod asce7;
pub mod damping;
pub mod direct;
pub mod matrices;
pub mod modes;
pub mod rha;
pub mod rsa;
pub mod shear_building;
pub mod spectrum;
pub mod storey;

use std::path::PathBuf;

use nalgebra::{DMatrix, DVector};

use crate::output::OutputError;
use crate::units::KIP_S2_PER_IN_KG;

pub use damping::{DampingError, ModalDamping};
pub use modes::{Mode, Modes};
pub use rsa::{Combination, ModeSelection, Rsa, RsaError};
pub use spectrum::{ResponseSpectrum, SpectrumChoice, SpectrumError};
pub use storey::{ReportUnits, StaticResponse, StoreyResponse};

/// The mass unit results are reported in: the input's (a `weight_kip` column reports in
/// kip·s²/in, the mass unit of the kip-inch-second system).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MassUnit {
    #[default]
    Kg,
    KipS2PerIn,
}

impl MassUnit {
    /// How many kg one of this unit is.
    pub fn kg(self) -> f64 {
        match self {
            MassUnit::Kg => 1.0,
            MassUnit::KipS2PerIn => KIP_S2_PER_IN_KG,
        }
    }

    /// The suffix of column names: `effective_mass_<suffix>`.
    pub fn suffix(self) -> &'static str {
        match self {
            MassUnit::Kg => "kg",
            MassUnit::KipS2PerIn => "kip_s2/in",
        }
    }
}

/// A linear structure: mass and stiffness matrices in SI, and the influence vector r (the
/// displacement of every degree of freedom under a unit static ground displacement;
/// Chopra, *Dynamics of Structures*, ch. 9, where it is ι).
#[derive(Debug, Clone, PartialEq)]
pub struct Structure {
    /// What the structure is called in messages and outputs (the input file's name).
    pub name: String,
    /// One label per degree of freedom, base to roof (a shear building's `storey` column).
    pub dof_labels: Vec<String>,
    /// A shear building's storey heights (floor to floor), m, base first; `None` for
    /// general matrices, whose degrees of freedom need not be floors.
    pub storey_heights_m: Option<Vec<f64>>,
    /// M, kg.
    pub mass_kg: DMatrix<f64>,
    /// K, N/m.
    pub stiffness_npm: DMatrix<f64>,
    /// r, dimensionless.
    pub influence: DVector<f64>,
    /// The unit the input gave masses in, for reporting.
    pub mass_unit: MassUnit,
}

impl Structure {
    pub fn n_dof(&self) -> usize {
        self.dof_labels.len()
    }

    /// Elevation of each floor above the base, m (the running sum of storey heights), for
    /// a shear building.
    pub fn elevations_m(&self) -> Option<Vec<f64>> {
        let heights = self.storey_heights_m.as_ref()?;
        Some(
            heights
                .iter()
                .scan(0.0, |z, h| {
                    *z += h;
                    Some(*z)
                })
                .collect(),
        )
    }

    /// The total mass excited by the ground motion, rᵀ M r, kg (Σ of the effective modal
    /// masses over all modes; Chopra §13.2).
    pub fn total_mass_kg(&self) -> f64 {
        self.influence.dot(&(&self.mass_kg * &self.influence))
    }
}

/// A structure could not be read or solved.
#[derive(Debug, thiserror::Error)]
pub enum StructureError {
    /// The input file: I/O, or a problem naming its line.
    #[error(transparent)]
    Input(#[from] OutputError),
    /// The matrices admit no modes (M not positive definite, K not positive definite).
    #[error("{name}: {message}")]
    Eigen { name: String, message: String },
    /// A general matrix file is read but unfit (not positive definite, sizes that differ).
    #[error("{path}: {message}")]
    Matrix { path: PathBuf, message: String },
}
