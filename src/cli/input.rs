//! The spectra file `suite`, `scale` and `plot` read: a spectra.csv (a spectrum per
//! record) or a rotd.csv (horizontal pairs), told apart by its header, and `--measure`,
//! what of it to use.

use std::path::Path;

use anyhow::bail;
use quakespec::output::rotd_csv::{self, RotdTable, SpectraInput};
use quakespec::spectra::SpectraTable;
use quakespec::stats::{PairMeasure, SuiteOf};

/// The spectra to work on: a spectra table (for pairs, one measure's, a "record" per
/// pair), what it is of, and the pairs themselves when it is a rotd.csv.
pub struct Spectra {
    pub table: SpectraTable,
    pub of: SuiteOf,
    pub pairs: Option<RotdTable>,
}

/// Read `path` and pick `measure` from it: `psa` (the default) for a spectra.csv; for a
/// rotd.csv one of rotd00, rotd50, rotd100, gmroti50, gm, `pair_default` unless given.
pub fn read(
    path: &Path,
    measure: Option<&str>,
    pair_default: PairMeasure,
) -> anyhow::Result<Spectra> {
    match rotd_csv::read_spectra_or_rotd(path)? {
        SpectraInput::Components(table) => {
            if let Some(m) = measure
                && !m.trim().eq_ignore_ascii_case("psa")
            {
                bail!(
                    "{}: --measure {m}: a spectra.csv offers psa (its records' own spectra); rotd00, rotd50, rotd100, gmroti50 and gm are the measures of pairs, in the rotd.csv a run with --pairs writes",
                    path.display()
                );
            }
            Ok(Spectra {
                table,
                of: SuiteOf::Records,
                pairs: None,
            })
        }
        SpectraInput::Pairs(pairs) => {
            let m = match measure {
                None => pair_default,
                Some(m) => m
                    .parse::<PairMeasure>()
                    .map_err(|e| anyhow::anyhow!("{}: --measure: {e}", path.display()))?,
            };
            Ok(Spectra {
                table: pairs.spectra_of(m),
                of: SuiteOf::Pairs(m),
                pairs: Some(pairs),
            })
        }
    }
}
