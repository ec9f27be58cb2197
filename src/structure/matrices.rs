//! General matrices: `--mass M.csv --stiffness K.csv [--influence r.csv]`, SI (M in kg,
//! K in N/m; a rotational degree of freedom takes kg·m² and N·m/rad, as long as M, K and r
//! are consistent).
//!
//! A matrix file is a header of degree-of-freedom names (one a column; M's name the
//! degrees of freedom in the outputs) and one row of N numbers per degree of freedom. The
//! influence file is a header `r` and N rows of one number; without it r = 1 (every degree
//! of freedom translates with the ground). Checks, each an error that says which file and
//! what: the matrices square and of the same size, symmetric to a relative
//! [`SYMMETRY_TOLERANCE`] of their largest entry, M positive definite (its Cholesky
//! factorization exists) and K positive semi-definite (no eigenvalue below
//! -[`SYMMETRY_TOLERANCE`] of the largest). A singular K (a rigid-body mode) reads, and
//! `Modes::solve` then refuses its zero frequency.

use std::path::Path;

use nalgebra::{DMatrix, DVector, SymmetricEigen};

use super::{MassUnit, Structure, StructureError};
use crate::output::OutputError;
use crate::output::csv_read::CsvTableReader;

/// How far a matrix may be from symmetric, relative to its largest |entry|: values written
/// with 10 significant digits are still symmetric to this.
pub const SYMMETRY_TOLERANCE: f64 = 1e-9;

/// Read and check M, K and (optionally) r.
pub fn read(
    mass: &Path,
    stiffness: &Path,
    influence: Option<&Path>,
) -> Result<Structure, StructureError> {
    let (labels, mass_kg) = read_matrix(mass, "M (kg)")?;
    let (_, stiffness_npm) = read_matrix(stiffness, "K (N/m)")?;
    let n = labels.len();
    if stiffness_npm.nrows() != n {
        return Err(StructureError::Matrix {
            path: stiffness.to_path_buf(),
            message: format!(
                "K is {0}×{0} but M ({1}) is {n}×{n}: both must have one row and column per degree of freedom",
                stiffness_npm.nrows(),
                mass.display()
            ),
        });
    }
    if mass_kg.clone().cholesky().is_none() {
        return Err(StructureError::Matrix {
            path: mass.to_path_buf(),
            message: "M is not positive definite: every degree of freedom needs mass (check the diagonal and the coupling terms)".into(),
        });
    }
    let eig = SymmetricEigen::new(stiffness_npm.clone());
    let (lowest, largest) = (eig.eigenvalues.min(), eig.eigenvalues.amax());
    if lowest < -SYMMETRY_TOLERANCE * largest {
        return Err(StructureError::Matrix {
            path: stiffness.to_path_buf(),
            message: format!(
                "K is not positive semi-definite: it has an eigenvalue {lowest:e} (largest |eigenvalue| {largest:e}); a stiffness matrix stores no energy below zero"
            ),
        });
    }
    let influence = match influence {
        Some(p) => read_influence(p, n)?,
        None => DVector::from_element(n, 1.0),
    };
    let name = mass
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "structure".into());
    Ok(Structure {
        name,
        dof_labels: labels,
        storey_heights_m: None,
        mass_kg,
        stiffness_npm,
        influence,
        mass_unit: MassUnit::Kg,
    })
}

/// A square symmetric matrix file: its header's labels and the matrix. `what` names the
/// matrix in messages.
fn read_matrix(path: &Path, what: &str) -> Result<(Vec<String>, DMatrix<f64>), StructureError> {
    let mut r = CsvTableReader::open(
        path,
        &format!(
            "a header of degree-of-freedom names, then one row of numbers per degree of freedom ({what})"
        ),
    )?;
    let labels: Vec<String> = r.header().to_vec();
    let n = labels.len();
    if let Some(k) = labels.iter().position(String::is_empty) {
        return Err(r
            .header_error(format!(
                "column {} has no name: name every degree of freedom in the header",
                k + 1
            ))
            .into());
    }
    let mut values = Vec::with_capacity(n * n);
    let mut lines = Vec::with_capacity(n);
    while let Some(row) = r.next_row()? {
        row.expect_columns()?;
        if lines.len() == n {
            return Err(row
                .error(format!(
                    "row {} of a {n}-column matrix: {what} must be square, one row per degree of freedom",
                    n + 1
                ))
                .into());
        }
        for (k, label) in labels.iter().enumerate() {
            let x = row.number(k)?;
            if !x.is_finite() {
                return Err(row
                    .error(format!("{label} {x} is not a finite number"))
                    .into());
            }
            values.push(x);
        }
        lines.push(row.line());
    }
    if lines.len() != n {
        return Err(r
            .header_error(format!(
                "{} rows for {n} columns: {what} must be square, one row per degree of freedom",
                lines.len()
            ))
            .into());
    }
    let m = DMatrix::from_row_slice(n, n, &values);
    let scale = m.amax();
    for i in 0..n {
        for j in i + 1..n {
            let (a, b) = (m[(i, j)], m[(j, i)]);
            if (a - b).abs() > SYMMETRY_TOLERANCE * scale {
                return Err(OutputError::Parse {
                    path: path.to_path_buf(),
                    line: lines[i],
                    message: format!(
                        "not symmetric: row {}, column {} is {a} but row {}, column {} (line {}) is {b}; {what} must be symmetric to a relative {SYMMETRY_TOLERANCE:e}",
                        i + 1,
                        j + 1,
                        j + 1,
                        i + 1,
                        lines[j]
                    ),
                }
                .into());
            }
        }
    }
    // Exactly symmetric from here on: the eigen solvers read one triangle.
    Ok((labels, (&m + m.transpose()) * 0.5))
}

/// The influence vector: header `r`, one number per degree of freedom.
fn read_influence(path: &Path, n: usize) -> Result<DVector<f64>, StructureError> {
    let mut r = CsvTableReader::open(
        path,
        "the header 'r', then one number per degree of freedom",
    )?;
    r.expect_header(&["r"], " (one row per degree of freedom, in M's order)")?;
    let mut values = Vec::with_capacity(n);
    while let Some(row) = r.next_row()? {
        row.expect_columns()?;
        let x = row.number(0)?;
        if !x.is_finite() {
            return Err(row.error(format!("r {x} is not a finite number")).into());
        }
        values.push(x);
    }
    if values.len() != n {
        return Err(r
            .header_error(format!(
                "{} values for {n} degrees of freedom: give r one row per degree of freedom",
                values.len()
            ))
            .into());
    }
    Ok(DVector::from_vec(values))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::structure::Modes;
    use crate::structure::shear_building;

    fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    /// Consistent (non-diagonal) M = [[2,1],[1,2]], K = [[2,-1],[-1,2]], r = (1,0): by hand
    /// φ ∝ (1,1) with λ = 1/3 and φ ∝ (1,-1) with λ = 3; mass-normalized (1,1)/√6 and
    /// (-1,1)/√2 (roof positive), so Γ = 3/√6 and -1/√2, Mn* = 1.5 and 0.5 of rᵀMr = 2.
    #[test]
    fn coupled_mass_matches_the_hand_solution() {
        let dir = tempfile::tempdir().unwrap();
        let m = write(dir.path(), "M.csv", "x1,x2\n2,1\n1,2\n");
        let k = write(dir.path(), "K.csv", "x1,x2\n2,-1\n-1,2\n");
        let r = write(dir.path(), "r.csv", "r\n1\n0\n");
        let s = read(&m, &k, Some(&r)).unwrap();
        assert_eq!(s.dof_labels, ["x1", "x2"]);
        let modes = Modes::solve(&s).unwrap();
        assert!((modes.total_mass_kg - 2.0).abs() < 1e-15);
        for (mode, (lambda, eff, phi)) in modes.modes.iter().zip([
            (1.0 / 3.0, 1.5, [1.0 / 6f64.sqrt(), 1.0 / 6f64.sqrt()]),
            (3.0, 0.5, [-1.0 / 2f64.sqrt(), 1.0 / 2f64.sqrt()]),
        ]) {
            let t = std::f64::consts::TAU / f64::sqrt(lambda);
            assert!(
                (mode.period_s - t).abs() < 1e-13 * t,
                "T = {} s, by hand {t} s",
                mode.period_s
            );
            assert!(
                (mode.effective_mass_kg - eff).abs() < 1e-13,
                "Mn* = {}, by hand {eff}",
                mode.effective_mass_kg
            );
            for (got, want) in mode.phi.iter().zip(phi) {
                assert!((got - want).abs() < 1e-13, "φ {got}, by hand {want}");
            }
        }
    }

    /// The same three-storey building as a shear-building CSV and as matrices: two readers,
    /// one structure, the same modes to rounding.
    #[test]
    fn matrices_agree_with_the_shear_building_reader() {
        let dir = tempfile::tempdir().unwrap();
        let sb = shear_building::read_from(
            Path::new("sb.csv"),
            "storey,height_m,mass_kg,stiffness_N/m\n1,3,2000,3000\n2,3,1500,2000\n3,3,1000,1000\n"
                .as_bytes(),
        )
        .unwrap();
        let m = write(dir.path(), "M.csv", "1,2,3\n2000,0,0\n0,1500,0\n0,0,1000\n");
        let k = write(
            dir.path(),
            "K.csv",
            "1,2,3\n5000,-2000,0\n-2000,3000,-1000\n0,-1000,1000\n",
        );
        let g = read(&m, &k, None).unwrap();
        let (a, b) = (Modes::solve(&sb).unwrap(), Modes::solve(&g).unwrap());
        for (x, y) in a.modes.iter().zip(&b.modes) {
            assert!(
                (x.period_s - y.period_s).abs() < 1e-13 * x.period_s,
                "{} s against {} s",
                x.period_s,
                y.period_s
            );
            assert!((x.effective_mass_ratio - y.effective_mass_ratio).abs() < 1e-13);
        }
    }

    #[test]
    fn unfit_matrices_say_which_and_why() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        let m = write(d, "M.csv", "a,b\n2,0\n0,2\n");
        let k = write(d, "K.csv", "a,b\n2,-1\n-1,2\n");
        let msg = |m: &Path, k: &Path, r: Option<&Path>| read(m, k, r).unwrap_err().to_string();

        let asym = write(d, "Ka.csv", "a,b\n2,-1\n\n-1.1,2\n");
        let e = msg(&m, &asym, None);
        assert!(e.contains("Ka.csv:2: not symmetric: row 1, column 2 is -1 but row 2, column 1 (line 4) is -1.1"), "{e}");
        let k3 = write(d, "K3.csv", "a,b,c\n1,0,0\n0,1,0\n0,0,1\n");
        let e = msg(&m, &k3, None);
        assert!(
            e.contains("K3.csv: K is 3×3 but M") && e.contains("is 2×2"),
            "{e}"
        );
        let not_pd = write(d, "Mn.csv", "a,b\n1,2\n2,1\n");
        let e = msg(&not_pd, &k, None);
        assert!(e.contains("Mn.csv: M is not positive definite"), "{e}");
        let not_psd = write(d, "Kn.csv", "a,b\n1,2\n2,1\n");
        let e = msg(&m, &not_psd, None);
        assert!(e.contains("Kn.csv: K is not positive semi-definite"), "{e}");
        let tall = write(d, "Kt.csv", "a,b\n2,-1\n-1,2\n0,0\n");
        let e = msg(&m, &tall, None);
        assert!(e.contains("Kt.csv:4: row 3 of a 2-column matrix"), "{e}");
        let short = write(d, "Ks.csv", "a,b\n2,-1\n");
        let e = msg(&m, &short, None);
        assert!(e.contains("Ks.csv:1: 1 rows for 2 columns"), "{e}");
        let nan = write(d, "Kx.csv", "a,b\n2,x\n-1,2\n");
        let e = msg(&m, &nan, None);
        assert!(e.contains("Kx.csv:2: b 'x' is not a number"), "{e}");
        let r = write(d, "r.csv", "r\n1\n");
        let e = msg(&m, &k, Some(&r));
        assert!(
            e.contains("r.csv:1: 1 values for 2 degrees of freedom"),
            "{e}"
        );
        let r = write(d, "r2.csv", "iota\n1\n1\n");
        let e = msg(&m, &k, Some(&r));
        assert!(
            e.contains("r2.csv:1: header is 'iota', expected 'r'"),
            "{e}"
        );
        // Semi-definite K reads; the rigid-body mode is refused when solving.
        let free = write(d, "Kf.csv", "a,b\n1,-1\n-1,1\n");
        let s = read(&m, &free, None).unwrap();
        let e = Modes::solve(&s).unwrap_err().to_string();
        assert!(
            e.contains("M.csv: mode 1 has ω²") && e.contains("singular"),
            "{e}"
        );
    }
}
