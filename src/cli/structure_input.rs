//! The options every structure command shares: the structure (a shear-building CSV, or
//! general matrices) and, for the analyses, its modal damping.

use std::path::PathBuf;

use quakespec::structure::{ModalDamping, Structure, matrices, shear_building};

#[derive(Debug, clap::Args)]
pub struct StructureInput {
    /// Shear-building CSV, a row per storey from the base up:
    /// storey,height_<m|ft|in>,mass_<kg|kip_s2/in> or weight_kip,stiffness_<N/m|kN/m|kip/in>.
    #[arg(required_unless_present = "mass", conflicts_with = "mass")]
    pub structure: Option<PathBuf>,
    /// General mass matrix M, kg: a header of degree-of-freedom names, one row each.
    #[arg(long, requires = "stiffness")]
    pub mass: Option<PathBuf>,
    /// General stiffness matrix K, N/m, laid out as --mass.
    #[arg(long, requires = "mass")]
    pub stiffness: Option<PathBuf>,
    /// Influence vector r of the general matrices: header `r`, one row per degree of
    /// freedom (default: all 1).
    #[arg(long, requires = "mass")]
    pub influence: Option<PathBuf>,
}

impl StructureInput {
    pub fn read(&self) -> anyhow::Result<Structure> {
        Ok(match (&self.structure, &self.mass, &self.stiffness) {
            (Some(path), _, _) => shear_building::read(path)?,
            (None, Some(m), Some(k)) => matrices::read(m, k, self.influence.as_deref())?,
            _ => unreachable!("clap requires STRUCTURE or --mass with --stiffness"),
        })
    }
}

#[derive(Debug, clap::Args)]
pub struct DampingArgs {
    /// Damping ratio of every mode, a fraction (0.05 is 5 %).
    #[arg(long, default_value_t = 0.05, conflicts_with = "rayleigh")]
    pub damping: f64,
    /// Rayleigh damping through two modes, `xi_i:mode_i,xi_j:mode_j` (e.g. 0.05:1,0.05:3):
    /// C = a0 M + a1 K, each other mode's ratio following from it.
    #[arg(long)]
    pub rayleigh: Option<String>,
}

impl DampingArgs {
    pub fn damping(&self) -> anyhow::Result<ModalDamping> {
        Ok(match &self.rayleigh {
            Some(spec) => ModalDamping::parse_rayleigh(spec)?,
            None => ModalDamping::Uniform(self.damping),
        })
    }
}
