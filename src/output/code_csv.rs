//! `code.csv`: the ASCE 7-16 procedures of a shear building, one row per quantity,
//! `quantity,value,unit,clause`: the parameters, the equivalent lateral force procedure
//! (§12.8) and, where a modal analysis was run, the modal procedure's design values and
//! scale factors (§12.9.1) beside it.
//!
//! Quantities of one storey are named `<prefix>_<quantity>_<storey>`, the storey as the
//! structure's `storey` column labels it (`elf_Fx_3`, `modal_drift_ratio_3`). Forces,
//! lengths and moments are in the structure's [`ReportUnits`] (kip, in, kip_in for US
//! inputs; N, m, N_m for SI); the structural height hn is in ft as Table 12.8-2 takes it,
//! accelerations in g, periods in s; dimensionless quantities have an empty unit. The
//! clause is ASCE 7-16's equation (`12.8-2`), section (`12.8.6`) or table; the row `Cs`
//! carries the equation that governed it.

use super::{WholeFile, csv_writer, fmt_f64};
use crate::structure::asce7::{Elf, ModalDesign};
use crate::structure::{ReportUnits, Structure};

/// The header of `code.csv`.
pub const CODE_COLUMNS: [&str; 4] = ["quantity", "value", "unit", "clause"];

/// `code.csv` of an ELF result and, if given, the modal procedure's design values.
#[derive(Debug, Clone, Copy)]
pub struct CodeCsv<'a> {
    pub structure: &'a Structure,
    pub elf: &'a Elf,
    pub modal: Option<&'a ModalDesign>,
}

/// One row: (quantity, value, unit, clause).
pub type CodeRow = (String, f64, String, String);

impl CodeCsv<'_> {
    /// Every row, in file order, values converted to the report units.
    pub fn rows(&self) -> Vec<CodeRow> {
        let u = ReportUnits::of(self.structure.mass_unit);
        let e = self.elf;
        let p = &e.params;
        let mut rows: Vec<CodeRow> = Vec::new();
        let mut row = |q: &str, v: f64, unit: &str, clause: &str| {
            rows.push((q.to_string(), v, unit.to_string(), clause.to_string()));
        };
        let (force, length, moment) = (u.force, u.length, u.moment);
        let f = |n: f64| n / u.force_n;
        let l = |m: f64| m / u.length_m;
        row("SDS", p.sds_g, "g", "11.4.5");
        row("SD1", p.sd1_g, "g", "11.4.5");
        row("S1", p.s1_g, "g", "11.4.2");
        row("TL", p.tl_s, "s", "11.4.6");
        row("R", p.r, "", "Table 12.2-1");
        row("Cd", p.cd, "", "Table 12.2-1");
        row("Ie", p.ie, "", "Table 1.5-2");
        row("Ct", p.ct, "", "Table 12.8-2");
        row("x", p.x, "", "Table 12.8-2");
        row("hn", e.hn_m / 0.3048, "ft", "12.8.2.1");
        row("Ta", e.ta_s, "s", "12.8-7");
        row("Cu", e.cu, "", "Table 12.8-1");
        row("Cu_Ta", e.cu_ta_s, "s", "12.8.2");
        if let Some(t1) = e.t_computed_s {
            row("T_computed", t1, "s", "12.8.2");
        }
        row("T", e.period_s, "s", "12.8.2");
        let c = &e.cs;
        row("Cs_12.8-2", c.cs_12_8_2, "", "12.8-2");
        row("Cs_max", c.cs_upper, "", c.upper_clause.clause());
        row("Cs_min", c.cs_12_8_5, "", "12.8-5");
        if let Some(c6) = c.cs_12_8_6 {
            row("Cs_min_S1", c6, "", "12.8-6");
        }
        row("Cs", c.cs, "", c.governing.clause());
        row("W", f(e.seismic_weight_n), force, "12.7.2");
        row("V", f(e.base_shear_n), force, "12.8-1");
        row("k", e.k, "", "12.8.3");
        let st = e
            .elastic
            .storeys
            .as_ref()
            .expect("an Elf is made for a shear building only");
        for (j, label) in self.structure.dof_labels.iter().enumerate() {
            let q = |name: &str| format!("elf_{name}_{label}");
            row(&q("wx"), f(e.floor_weight_n[j]), force, "12.8.3");
            row(&q("hx"), l(e.elevation_m[j]), length, "12.8.3");
            row(&q("Cvx"), e.cvx[j], "", "12.8-12");
            row(&q("Fx"), f(e.elastic.force_n[j]), force, "12.8-11");
            row(&q("Vx"), f(st.shear_n[j]), force, "12.8-13");
            row(
                &q("Mx"),
                u.moment_from_nm(st.overturning_moment_nm[j]),
                moment,
                "12.8.5",
            );
            row(
                &q("delta_xe"),
                l(e.elastic.displacement_m[j]),
                length,
                "12.8.6",
            );
            row(&q("delta_x"), l(e.displacement_m[j]), length, "12.8-15");
            row(&q("drift"), l(e.drift_m[j]), length, "12.8.6");
            row(&q("drift_ratio"), e.drift_ratio[j], "", "12.8.6");
        }
        if let Some(m) = self.modal {
            row("modal_Vt_elastic", f(m.vt_elastic_n), force, "12.9.1.3");
            row("modal_Vt", f(m.vt_n), force, "12.9.1.2");
            row("modal_force_scale", m.force_scale, "", "12.9.1.4.1");
            row("modal_drift_scale", m.drift_scale, "", "12.9.1.4.2");
            row("modal_V", f(m.base_shear_n), force, "12.9.1.4.1");
            for (j, label) in self.structure.dof_labels.iter().enumerate() {
                let q = |name: &str| format!("modal_{name}_{label}");
                row(&q("Fx"), f(m.floor_force_n[j]), force, "12.9.1.4.1");
                row(&q("Vx"), f(m.storey_shear_n[j]), force, "12.9.1.4.1");
                row(
                    &q("Mx"),
                    u.moment_from_nm(m.overturning_moment_nm[j]),
                    moment,
                    "12.9.1.4.1",
                );
                row(&q("delta_x"), l(m.displacement_m[j]), length, "12.9.1.2");
                row(&q("drift"), l(m.drift_m[j]), length, "12.9.1.4.2");
                row(&q("drift_ratio"), m.drift_ratio[j], "", "12.9.1.4.2");
            }
        }
        rows
    }
}

impl WholeFile for CodeCsv<'_> {
    fn render(&self, buf: &mut Vec<u8>) -> Result<(), csv::Error> {
        let mut w = csv_writer(buf);
        w.write_record(CODE_COLUMNS)?;
        for (q, v, unit, clause) in self.rows() {
            w.write_record([q, fmt_f64(v), unit, clause])?;
        }
        w.flush()?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::structure::MassUnit;
    use crate::structure::asce7::{Asce7Params, ModalElastic, PeriodSource, elf, scale_modal};
    use crate::structure::shear_building::shear_building;
    use crate::units::{KIP_N, LB_KG};

    /// Two storeys of 12 ft, floors of 100 kip, 30 kip/in, read back with the csv crate.
    #[test]
    fn rows_are_in_report_units_and_read_back() {
        let kip_mass_kg = 1000.0 * LB_KG;
        let kpi = KIP_N / 0.0254;
        let s = shear_building(
            "two".into(),
            vec!["1".into(), "2".into()],
            vec![12.0 * 0.3048; 2],
            &[100.0 * kip_mass_kg; 2],
            &[30.0 * kpi; 2],
            MassUnit::KipS2PerIn,
        );
        let p = Asce7Params {
            sds_g: 1.0,
            sd1_g: 0.6,
            s1_g: 0.6,
            tl_s: 8.0,
            r: 8.0,
            cd: 5.5,
            ie: 1.0,
            ct: 0.028,
            x: 0.8,
        };
        let e = elf(&s, &p, PeriodSource::Approximate).unwrap();
        // An elastic modal Vt of 2 V: design Vt = V/4, scaled by 4.
        let m = ModalElastic {
            base_shear_n: 2.0 * e.base_shear_n,
            floor_force_n: e.force_n().iter().map(|x| 2.0 * x).collect(),
            storey_shear_n: e.storey_shear_n().iter().map(|x| 2.0 * x).collect(),
            overturning_moment_nm: e.overturning_moment_nm().iter().map(|x| 2.0 * x).collect(),
            displacement_m: e.elastic_displacement_m().to_vec(),
            drift_m: e.elastic.storeys.as_ref().unwrap().drift_m.clone(),
        };
        let d = scale_modal(&s, &e, &m).unwrap();
        let mut buf = Vec::new();
        CodeCsv {
            structure: &s,
            elf: &e,
            modal: Some(&d),
        }
        .render(&mut buf)
        .unwrap();
        let mut r = csv::Reader::from_reader(buf.as_slice());
        assert_eq!(r.headers().unwrap(), CODE_COLUMNS.as_slice());
        let rows: Vec<(String, f64, String, String)> = r
            .records()
            .map(|rec| {
                let rec = rec.unwrap();
                (
                    rec[0].to_string(),
                    rec[1].parse().unwrap(),
                    rec[2].to_string(),
                    rec[3].to_string(),
                )
            })
            .collect();
        let get = |q: &str| {
            rows.iter()
                .find(|r| r.0 == q)
                .unwrap_or_else(|| panic!("no row {q} in {rows:?}"))
        };
        let close = |a: f64, b: f64, what: &str| {
            assert!((a - b).abs() <= 1e-12 * b.abs(), "{what}: {a} vs {b}");
        };
        // W = 200 kip exactly (a kip of weight is a kip of mass under g).
        close(get("W").1, 200.0, "W in kip");
        assert_eq!(get("W").2, "kip");
        close(get("hn").1, 24.0, "hn in ft");
        let ta = 0.028 * 24f64.powf(0.8);
        close(get("Ta").1, ta, "Ta");
        close(get("T").1, ta, "T = Ta");
        // Ta ≈ 0.32 s < TS = 0.6 s: Cs = SDS/R = 0.125 by 12.8-2, V = 25 kip.
        assert_eq!(get("Cs").3, "12.8-2");
        close(get("V").1, 25.0, "V in kip");
        assert_eq!(get("Cs_max").3, "12.8-3");
        assert!(rows.iter().any(|r| r.0 == "Cs_min_S1"), "S1 = 0.6 ≥ 0.6");
        // k = 1 (T ≤ 0.5 s): Cvx = h/Σh = 1/3, 2/3: F = 8.333, 16.667 kip.
        close(get("elf_Fx_2").1, 50.0 / 3.0, "F2");
        close(get("elf_Vx_1").1, 25.0, "V1 = V");
        // Base moment 8.333·144 + 16.667·288 kip·in.
        close(
            get("elf_Mx_1").1,
            25.0 / 3.0 * 144.0 + 50.0 / 3.0 * 288.0,
            "M1",
        );
        assert_eq!(get("elf_Mx_1").2, "kip_in");
        // δxe1 = V1/k1 = 25/30 in, δx = 5.5 δxe.
        close(get("elf_delta_xe_1").1, 25.0 / 30.0, "δxe1");
        close(get("elf_delta_x_1").1, 5.5 * 25.0 / 30.0, "δx1");
        assert_eq!(get("elf_delta_x_1").3, "12.8-15");
        close(get("modal_force_scale").1, 4.0, "V/Vt");
        close(get("modal_V").1, 25.0, "scaled modal V");
        close(get("modal_Vt").1, 6.25, "design modal Vt");
        close(
            get("modal_drift_1").1,
            5.5 / 8.0 * 25.0 / 30.0,
            "modal Δ1 = Cd/R elastic",
        );
        assert_eq!(get("modal_drift_scale").1, 1.0);
    }
}
