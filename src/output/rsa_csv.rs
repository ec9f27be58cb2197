//! What `quakespec rsa` writes: `rsa_modes.csv`, tidy, a row per (mode, storey) with the
//! mode's spectral values repeated on its rows, and `rsa.csv`, a row per storey with one
//! column per quantity and combination. Units follow the structure's input
//! ([`ReportUnits`]: m, N, N·m for SI masses; in, kip, kip·in for US ones); Γn is in √M
//! of the input mass unit M, as in `modes.csv`. General matrices (no storeys) get a row per
//! degree of freedom with displacements and forces only.

use super::{WholeFile, csv_writer, fmt_f64};
use crate::structure::rsa::{Combination, Rsa};
use crate::structure::{ReportUnits, StaticResponse, Structure};

/// The columns of `rsa_modes.csv`: the mode's, then the storey's (`storeys`: a shear
/// building) or the degree of freedom's.
pub fn rsa_modes_columns(u: &ReportUnits, storeys: bool) -> Vec<String> {
    let (l, f, m) = (u.length, u.force, u.moment);
    let mut cols: Vec<String> = vec![
        "mode".into(),
        "period_s".into(),
        "damping".into(),
        "psa_g".into(),
        format!("sd_{l}"),
        "participation_factor".into(),
        "effective_mass_ratio".into(),
        format!("base_shear_{f}"),
    ];
    if storeys {
        cols.extend([
            "storey".into(),
            format!("elevation_{l}"),
            format!("displacement_{l}"),
            format!("drift_{l}"),
            "drift_ratio".into(),
            format!("force_{f}"),
            format!("storey_shear_{f}"),
            format!("overturning_moment_{m}"),
        ]);
    } else {
        cols.extend([
            "dof".into(),
            format!("displacement_{l}"),
            format!("force_{f}"),
        ]);
    }
    cols
}

/// The values of degree of freedom (storey) `j` of `r` in units `u`, in the column order
/// of [`rsa_modes_columns`] after the storey's name and elevation: displacement, drift,
/// drift ratio, force, storey shear, overturning moment (or displacement and force).
fn storey_values(r: &StaticResponse, j: usize, u: &ReportUnits) -> Vec<f64> {
    let mut v = vec![r.displacement_m[j] / u.length_m];
    match &r.storeys {
        Some(st) => v.extend([
            st.drift_m[j] / u.length_m,
            st.drift_ratio[j],
            r.force_n[j] / u.force_n,
            st.shear_n[j] / u.force_n,
            u.moment_from_nm(st.overturning_moment_nm[j]),
        ]),
        None => v.push(r.force_n[j] / u.force_n),
    }
    v
}

/// `rsa_modes.csv` of an analysis.
#[derive(Debug, Clone, Copy)]
pub struct RsaModesCsv<'a> {
    pub structure: &'a Structure,
    pub rsa: &'a Rsa,
}

impl WholeFile for RsaModesCsv<'_> {
    fn render(&self, buf: &mut Vec<u8>) -> Result<(), csv::Error> {
        let s = self.structure;
        let u = ReportUnits::of(s.mass_unit);
        let sqrt_unit = s.mass_unit.kg().sqrt();
        let elevations = s.elevations_m();
        let mut w = csv_writer(buf);
        w.write_record(rsa_modes_columns(&u, elevations.is_some()))?;
        for m in &self.rsa.modes {
            let head = [
                m.mode.to_string(),
                fmt_f64(m.period_s),
                fmt_f64(m.damping),
                fmt_f64(m.psa_g),
                fmt_f64(m.sd_m / u.length_m),
                fmt_f64(m.participation_factor / sqrt_unit),
                fmt_f64(m.effective_mass_ratio),
                fmt_f64(m.response.base_shear_n / u.force_n),
            ];
            for j in 0..s.n_dof() {
                let mut row: Vec<String> = head.to_vec();
                row.push(s.dof_labels[j].clone());
                if let Some(z) = &elevations {
                    row.push(fmt_f64(z[j] / u.length_m));
                }
                row.extend(storey_values(&m.response, j, &u).into_iter().map(fmt_f64));
                w.write_record(&row)?;
            }
        }
        w.flush()?;
        Ok(())
    }
}

/// The columns of `rsa.csv` for `combinations`: the storey and its elevation (or the
/// degree of freedom), then each quantity under each combination,
/// `<quantity>_<combination>_<unit>` (`storey_shear_srss_kip`; `drift_ratio_cqc`).
pub fn rsa_columns(u: &ReportUnits, storeys: bool, combinations: &[Combination]) -> Vec<String> {
    let (l, f, m) = (u.length, u.force, u.moment);
    let quantities: Vec<(&str, Option<&str>)> = if storeys {
        vec![
            ("displacement", Some(l)),
            ("drift", Some(l)),
            ("drift_ratio", None),
            ("force", Some(f)),
            ("storey_shear", Some(f)),
            ("overturning_moment", Some(m)),
        ]
    } else {
        vec![("displacement", Some(l)), ("force", Some(f))]
    };
    let mut cols: Vec<String> = if storeys {
        vec!["storey".into(), format!("elevation_{l}")]
    } else {
        vec!["dof".into()]
    };
    for (q, unit) in quantities {
        for c in combinations {
            cols.push(match unit {
                Some(unit) => format!("{q}_{}_{unit}", c.name()),
                None => format!("{q}_{}", c.name()),
            });
        }
    }
    cols
}

/// `rsa.csv` of an analysis, with the columns of `combinations`.
#[derive(Debug, Clone, Copy)]
pub struct RsaCsv<'a> {
    pub structure: &'a Structure,
    pub rsa: &'a Rsa,
    pub combinations: &'a [Combination],
}

impl WholeFile for RsaCsv<'_> {
    fn render(&self, buf: &mut Vec<u8>) -> Result<(), csv::Error> {
        let s = self.structure;
        let u = ReportUnits::of(s.mass_unit);
        let elevations = s.elevations_m();
        let mut w = csv_writer(buf);
        w.write_record(rsa_columns(&u, elevations.is_some(), self.combinations))?;
        for j in 0..s.n_dof() {
            let mut row = vec![s.dof_labels[j].clone()];
            if let Some(z) = &elevations {
                row.push(fmt_f64(z[j] / u.length_m));
            }
            let per: Vec<Vec<f64>> = self
                .combinations
                .iter()
                .map(|&c| storey_values(self.rsa.combined(c), j, &u))
                .collect();
            // Quantity-major: each quantity's combinations side by side.
            for q in 0..per[0].len() {
                row.extend(per.iter().map(|v| fmt_f64(v[q])));
            }
            w.write_record(&row)?;
        }
        w.flush()?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::DesignSpectrum;
    use crate::structure::rsa::{ModeSelection, analyse};
    use crate::structure::shear_building::shear_building;
    use crate::structure::{MassUnit, Modes, ResponseSpectrum};

    #[test]
    fn one_storey_in_us_units() {
        // 1 kip·s²/in on 100 kip/in: ω = 10 rad/s; a flat 0.5 g spectrum gives
        // D = 0.5·386.0886/100 in and Vb = 0.5 g · 1 kip·s²/in = 193.0443 kip.
        let s = shear_building(
            "one".into(),
            vec!["1".into()],
            vec![120.0 * 0.0254],
            &[crate::units::KIP_S2_PER_IN_KG],
            &[100.0 * crate::units::KIP_N / 0.0254],
            MassUnit::KipS2PerIn,
        );
        let modes = Modes::solve(&s).unwrap();
        let d = DesignSpectrum::new("flat", vec![0.1, 10.0], vec![0.5, 0.5]).unwrap();
        let rsa = analyse(
            &s,
            &modes,
            &[0.05],
            &ResponseSpectrum::design(d),
            ModeSelection::All,
        )
        .unwrap();
        let mut buf = Vec::new();
        RsaCsv {
            structure: &s,
            rsa: &rsa,
            combinations: &[Combination::Srss, Combination::Abs],
        }
        .render(&mut buf)
        .unwrap();
        let text = String::from_utf8(buf).unwrap();
        let mut lines = text.lines();
        assert_eq!(
            lines.next().unwrap(),
            "storey,elevation_in,displacement_srss_in,displacement_abs_in,drift_srss_in,drift_abs_in,drift_ratio_srss,drift_ratio_abs,force_srss_kip,force_abs_kip,storey_shear_srss_kip,storey_shear_abs_kip,overturning_moment_srss_kip_in,overturning_moment_abs_kip_in"
        );
        let row: Vec<f64> = lines
            .next()
            .unwrap()
            .split(',')
            .map(|x| x.parse().unwrap())
            .collect();
        let g_in = crate::units::G_MPS2 / 0.0254;
        let want = [1.0, 120.0, 0.5 * g_in / 100.0, 0.5 * g_in / 100.0];
        for (k, w) in want.iter().enumerate() {
            assert!(
                (row[k] - w).abs() < 1e-12 * w,
                "column {k}: {} vs {w}",
                row[k]
            );
        }
        let vb = 0.5 * g_in;
        assert!(
            (row[10] - vb).abs() < 1e-11 * vb,
            "shear {} vs {vb}",
            row[10]
        );
        assert!(
            (row[12] - vb * 120.0).abs() < 1e-11 * vb * 120.0,
            "moment {} vs {}",
            row[12],
            vb * 120.0
        );

        let mut buf = Vec::new();
        RsaModesCsv {
            structure: &s,
            rsa: &rsa,
        }
        .render(&mut buf)
        .unwrap();
        let text = String::from_utf8(buf).unwrap();
        assert!(text.starts_with("mode,period_s,damping,psa_g,sd_in,participation_factor,effective_mass_ratio,base_shear_kip,storey,elevation_in,displacement_in,drift_in,drift_ratio,force_kip,storey_shear_kip,overturning_moment_kip_in\n1,"), "{text}");
        // Γ = √m = 1 in √(kip·s²/in).
        let fields: Vec<&str> = text.lines().nth(1).unwrap().split(',').collect();
        assert!(
            (fields[5].parse::<f64>().unwrap() - 1.0).abs() < 1e-12,
            "{}",
            fields[5]
        );
    }
}
