//! Plots of the design studies. PLOT CALL SITES: these draw with the shared chart layer
//! (`crate::plot`), once it is merged; until then they write a placeholder SVG.

use crate::design::DesignSpectrum;
use crate::output::spectra_csv::SpectraTable;
use crate::stats::{SuiteError, SuiteStats};

/// `suite.svg`: PSA of each record (thin lines), the geometric mean and its ±1 σ_ln band,
/// and the target when given, at the damping closest to 5 %.
pub fn suite_svg(
    _table: &SpectraTable,
    _stats: &SuiteStats,
    title: &str,
    _target: Option<&DesignSpectrum>,
) -> Result<String, SuiteError> {
    Ok(placeholder(title))
}

fn placeholder(title: &str) -> String {
    format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"400\" height=\"40\"><text x=\"10\" y=\"25\">{title}: plot pending</text></svg>\n"
    )
}

/// The scaled suite against the target (and, for ASCE 7 scaling, 90 % of it), with the
/// period range marked.
pub fn scaled_suite_svg(
    _scaled: &SpectraTable,
    _stats: &SuiteStats,
    _target: &DesignSpectrum,
    _scaling: &crate::scale::Scaling,
) -> Result<String, SuiteError> {
    Ok(placeholder("Scaled suite"))
}

/// The design spectrum's tripartite SVG, or `None` while no tripartite plot exists.
pub fn design_svg(_spectrum: &DesignSpectrum) -> Result<Option<String>, SuiteError> {
    Ok(None)
}
