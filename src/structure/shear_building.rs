//! The shear-building CSV: one row per storey from the base up,
//! `storey,height_<L>,mass_<M>,stiffness_<F>/<L>` (or `weight_<F>` for the mass), units in
//! the column names:
//!
//! | column    | accepted spellings                                   |
//! |-----------|------------------------------------------------------|
//! | 1         | `storey`                                             |
//! | 2         | `height_m`, `height_ft`, `height_in`                 |
//! | 3         | `mass_kg`, `mass_kip_s2/in`, `weight_kip`            |
//! | 4         | `stiffness_N/m`, `stiffness_kN/m`, `stiffness_kip/in`|
//!
//! `height` is the storey's own height (floor to floor), `mass` the floor's mass lumped at
//! its top, `stiffness` the storey's lateral stiffness. A weight is turned into a mass with
//! g = 9.80665 m/s². Each column is converted to SI on its own, so SI and US columns may be
//! mixed; results are reported in the mass column's unit (kg, or kip·s²/in for either US
//! column).
//!
//! The matrices are those of Chopra, *Dynamics of Structures*, ch. 9 (the shear building's
//! equations of motion):
//! M = diag(m_j), and K tridiagonal with K_jj = k_j + k_{j+1}, K_{j,j+1} = K_{j+1,j} =
//! -k_{j+1} (k_{N+1} = 0: nothing above the roof); the influence vector r = 1 (every floor
//! moves with the ground).

use std::io::Read;
use std::path::Path;

use nalgebra::{DMatrix, DVector};

use super::{MassUnit, Structure, StructureError};
use crate::output::OutputError;
use crate::output::csv_read::{CsvTableReader, escape_invisible};
use crate::units::{KIP_N, KIP_S2_PER_IN_KG, LB_KG};

/// The header spellings each column accepts, with the factor to SI (m, kg, N/m).
const STOREY: &str = "storey";
const HEIGHTS: [(&str, f64); 3] = [
    ("height_m", 1.0),
    ("height_ft", 0.3048),
    ("height_in", 0.0254),
];
/// A weight of W kip is a mass of W·1000 lb (kg) by the definition of the pound-force.
const MASSES: [(&str, f64, MassUnit); 3] = [
    ("mass_kg", 1.0, MassUnit::Kg),
    ("mass_kip_s2/in", KIP_S2_PER_IN_KG, MassUnit::KipS2PerIn),
    ("weight_kip", 1000.0 * LB_KG, MassUnit::KipS2PerIn),
];
const STIFFNESSES: [(&str, f64); 3] = [
    ("stiffness_N/m", 1.0),
    ("stiffness_kN/m", 1000.0),
    ("stiffness_kip/in", KIP_N / 0.0254),
];

/// Read a shear-building CSV; errors name the file, the line and what to change.
pub fn read(path: &Path) -> Result<Structure, StructureError> {
    read_table(CsvTableReader::open(path, &expected())?)
}

/// [`read`] on bytes from `reader`: `name` stands for the file in messages and names the
/// structure.
pub fn read_from(name: &Path, reader: impl Read) -> Result<Structure, StructureError> {
    read_table(CsvTableReader::from_reader(name, reader, &expected())?)
}

fn spellings(names: impl IntoIterator<Item = &'static str>) -> String {
    names.into_iter().collect::<Vec<_>>().join(" or ")
}

fn expected() -> String {
    format!(
        "the header 'storey,height_<L>,mass_<M>,stiffness_<F>/<L>' (for example '{STOREY},{},{},{}')",
        HEIGHTS[0].0, MASSES[0].0, STIFFNESSES[0].0
    )
}

fn read_table(mut r: CsvTableReader<impl Read>) -> Result<Structure, StructureError> {
    let (height_m, mass_kg, mass_unit, stiffness_npm) = header_units(&r)?;
    let columns: Vec<String> = r.header().to_vec();
    let mut labels = Vec::new();
    let (mut heights, mut masses, mut stiffnesses) = (Vec::new(), Vec::new(), Vec::new());
    while let Some(row) = r.next_row()? {
        row.expect_columns()?;
        let label = row.field(0).trim().to_string();
        if label.is_empty() {
            return Err(row
                .error("storey is empty: give each storey a name or number".into())
                .into());
        }
        let mut values = [0.0; 3];
        for (k, v) in values.iter_mut().enumerate() {
            let x = row.number(k + 1)?;
            let col = &columns[k + 1];
            if !x.is_finite() || x <= 0.0 {
                return Err(row
                    .error(format!(
                        "storey {label}: {col} {x} must be a positive number (every storey needs a height, a mass and a stiffness > 0)"
                    ))
                    .into());
            }
            *v = x;
        }
        labels.push(label);
        heights.push(values[0] * height_m);
        masses.push(values[1] * mass_kg);
        stiffnesses.push(values[2] * stiffness_npm);
    }
    if labels.is_empty() {
        return Err(r
            .header_error("no storeys: add one row per storey, from the base up".into())
            .into());
    }
    let name = r
        .path()
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "structure".into());
    Ok(shear_building(
        name,
        labels,
        heights,
        &masses,
        &stiffnesses,
        mass_unit,
    ))
}

/// The unit factors of the header's columns (height → m, mass → kg, stiffness → N/m) and
/// the mass unit to report in.
fn header_units(r: &CsvTableReader<impl Read>) -> Result<(f64, f64, MassUnit, f64), OutputError> {
    let h = r.header();
    if h.len() != 4 {
        return Err(r.header_error(format!("{} columns, expected 4: {}", h.len(), expected())));
    }
    let bad = |k: usize, accepted: String| {
        r.header_error(format!(
            "column {} is '{}': use {accepted}",
            k + 1,
            escape_invisible(&h[k])
        ))
    };
    if h[0] != STOREY {
        return Err(bad(0, format!("'{STOREY}'")));
    }
    let height = HEIGHTS
        .iter()
        .find(|(n, _)| h[1] == *n)
        .ok_or_else(|| bad(1, spellings(HEIGHTS.iter().map(|c| c.0))))?
        .1;
    let &(_, mass, unit) = MASSES
        .iter()
        .find(|(n, _, _)| h[2] == *n)
        .ok_or_else(|| bad(2, spellings(MASSES.iter().map(|c| c.0))))?;
    let stiffness = STIFFNESSES
        .iter()
        .find(|(n, _)| h[3] == *n)
        .ok_or_else(|| bad(3, spellings(STIFFNESSES.iter().map(|c| c.0))))?
        .1;
    Ok((height, mass, unit, stiffness))
}

/// A shear building from its storeys, base first, in SI: M = diag(m), K tridiagonal
/// (Chopra ch. 9), r = 1.
pub fn shear_building(
    name: String,
    labels: Vec<String>,
    storey_heights_m: Vec<f64>,
    mass_kg: &[f64],
    stiffness_npm: &[f64],
    mass_unit: MassUnit,
) -> Structure {
    let n = labels.len();
    assert!(
        storey_heights_m.len() == n && mass_kg.len() == n && stiffness_npm.len() == n,
        "one height, mass and stiffness per storey"
    );
    let mass = DMatrix::from_diagonal(&DVector::from_column_slice(mass_kg));
    let mut k = DMatrix::zeros(n, n);
    for j in 0..n {
        // Storey j joins floor j to floor j-1 (the ground for j = 0).
        k[(j, j)] += stiffness_npm[j];
        if j > 0 {
            k[(j - 1, j - 1)] += stiffness_npm[j];
            k[(j - 1, j)] -= stiffness_npm[j];
            k[(j, j - 1)] -= stiffness_npm[j];
        }
    }
    Structure {
        name,
        dof_labels: labels,
        storey_heights_m: Some(storey_heights_m),
        mass_kg: mass,
        stiffness_npm: k,
        influence: DVector::from_element(n, 1.0),
        mass_unit,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::G_MPS2;

    fn read_str(text: &str) -> Result<Structure, StructureError> {
        read_from(Path::new("frame.csv"), text.as_bytes())
    }

    fn message(text: &str) -> String {
        read_str(text).unwrap_err().to_string()
    }

    #[test]
    fn si_matrices_are_diagonal_and_tridiagonal() {
        let s = read_str(
            "storey,height_m,mass_kg,stiffness_N/m\n1,4,2000,3000\n2,3,1500,2000\n\n3,3,1000,1000\n",
        )
        .unwrap();
        assert_eq!(s.dof_labels, ["1", "2", "3"]);
        assert_eq!(s.mass_unit, MassUnit::Kg);
        assert_eq!(s.elevations_m(), Some(vec![4.0, 7.0, 10.0]));
        let k = DMatrix::from_row_slice(
            3,
            3,
            &[
                5000.0, -2000.0, 0.0, -2000.0, 3000.0, -1000.0, 0.0, -1000.0, 1000.0,
            ],
        );
        assert_eq!(s.stiffness_npm, k);
        assert_eq!(
            s.mass_kg,
            DMatrix::from_diagonal(&DVector::from_column_slice(&[2000.0, 1500.0, 1000.0]))
        );
        assert_eq!(s.influence, DVector::from_element(3, 1.0));
        assert_eq!(s.total_mass_kg(), 4500.0);
    }

    /// The same storey in three spellings: a weight of W kip is a mass of W kip / g, which in
    /// kip·s²/in is W / (g in in/s²).
    #[test]
    fn us_units_convert_to_si() {
        let g_inps2 = G_MPS2 / 0.0254;
        let by_weight =
            read_str("storey,height_ft,weight_kip,stiffness_kip/in\n1,12,100,31.54\n").unwrap();
        let by_mass = read_str(&format!(
            "storey,height_in,mass_kip_s2/in,stiffness_kip/in\n1,144,{},31.54\n",
            100.0 / g_inps2
        ))
        .unwrap();
        assert_eq!(by_weight.mass_unit, MassUnit::KipS2PerIn);
        assert_eq!(by_mass.mass_unit, MassUnit::KipS2PerIn);
        let (mw, mm) = (by_weight.mass_kg[(0, 0)], by_mass.mass_kg[(0, 0)]);
        assert!((mw - 45_359.237).abs() < 1e-9, "100 kip/g = {mw} kg");
        assert!((mm - mw).abs() < 1e-12 * mw, "{mm} kg against {mw} kg");
        assert!((by_weight.storey_heights_m.unwrap()[0] - 3.6576).abs() < 1e-15);
        assert!((by_mass.storey_heights_m.unwrap()[0] - 3.6576).abs() < 1e-15);
        // 31.54 kip/in = 31.54 · 4448.2216152605 N / 0.0254 m.
        let k = by_weight.stiffness_npm[(0, 0)];
        assert!(
            (k - 31.54 * 4_448.221_615_260_5 / 0.0254).abs() < 1e-6,
            "{k} N/m"
        );
        let kn = read_str("storey,height_m,mass_kg,stiffness_kN/m\n1,3,1,2.5\n").unwrap();
        assert_eq!(kn.stiffness_npm[(0, 0)], 2500.0);
    }

    #[test]
    fn bad_input_names_the_file_line_and_fix() {
        let e = message("storey,height_m,mass_kg\n1,3,1\n");
        assert!(e.starts_with("frame.csv:1: 3 columns, expected 4"), "{e}");
        let e = message("storey,height_m,mass_lb,stiffness_N/m\n1,3,1,1\n");
        assert!(
            e.starts_with(
                "frame.csv:1: column 3 is 'mass_lb': use mass_kg or mass_kip_s2/in or weight_kip"
            ),
            "{e}"
        );
        let e = message("floor,height_m,mass_kg,stiffness_N/m\n");
        assert!(e.contains("column 1 is 'floor': use 'storey'"), "{e}");
        let e = message("storey,height_m,mass_kg,stiffness_N/m\n1,3,1,1\n2,3,0,1\n");
        assert!(
            e.starts_with("frame.csv:3: storey 2: mass_kg 0 must be a positive number"),
            "{e}"
        );
        let e = message("storey,height_m,mass_kg,stiffness_N/m\n1,3,1,-5\n");
        assert!(
            e.starts_with("frame.csv:2: storey 1: stiffness_N/m -5 must be a positive"),
            "{e}"
        );
        let e = message("storey,height_m,mass_kg,stiffness_N/m\n1,3,1,1\n\n2,three,1,1\n");
        assert!(
            e.starts_with("frame.csv:4: height_m 'three' is not a number"),
            "{e}"
        );
        let e = message("storey,height_m,mass_kg,stiffness_N/m\n1,3,1\n");
        assert!(e.starts_with("frame.csv:2: 3 fields, expected 4"), "{e}");
        let e = message("storey,height_m,mass_kg,stiffness_N/m\n");
        assert!(e.starts_with("frame.csv:1: no storeys"), "{e}");
        let e = message("");
        assert!(e.starts_with("frame.csv:1: file is empty"), "{e}");
        let e = message("storey,height_m,mass_kg,stiffness_N/m\n1,3,NaN,1\n");
        assert!(e.contains("mass_kg NaN must be a positive number"), "{e}");
    }
}
