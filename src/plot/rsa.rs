//! What `quakespec rsa` draws: the storey profiles of the combined response, one line per
//! combination, in three panels of one figure: floor displacement, storey drift and storey
//! shear against elevation (base at 0). Drift and shear belong to a storey, so they are
//! drawn as steps, constant over the storey's height. General matrices (no storeys) get
//! the displacement of each degree of freedom only. Units are the report's
//! ([`ReportUnits`]).

use super::chart::{Axis, Chart, LegendPosition, Style, palette};
use crate::structure::rsa::{Combination, Rsa};
use crate::structure::{ReportUnits, Structure};

const PANEL_WIDTH_PX: f64 = 400.0;
const PANEL_HEIGHT_PX: f64 = 560.0;

/// A floor quantity against elevation: the fixed base, then each floor.
fn floor_profile(values: &[f64], z: &[f64]) -> Vec<(f64, f64)> {
    std::iter::once((0.0, 0.0))
        .chain(values.iter().zip(z).map(|(&v, &z)| (v, z)))
        .collect()
}

/// A storey quantity against elevation: each storey's value from its floor below to its
/// floor above.
fn storey_profile(values: &[f64], z: &[f64]) -> Vec<(f64, f64)> {
    let mut pts = Vec::with_capacity(2 * values.len());
    let mut below = 0.0;
    for (&v, &top) in values.iter().zip(z) {
        pts.push((v, below));
        pts.push((v, top));
        below = top;
    }
    pts
}

/// One panel: `lines` (label, points) against `y_label`.
fn panel(
    title: &str,
    x_label: String,
    y_label: &str,
    y_max: f64,
    lines: Vec<(String, Vec<(f64, f64)>)>,
) -> Chart {
    let x_max = lines
        .iter()
        .flat_map(|(_, p)| p.iter().map(|q| q.0))
        .filter(|x| x.is_finite())
        .fold(0.0_f64, f64::max);
    let x_max = if x_max > 0.0 { x_max } else { 1.0 };
    let mut chart = Chart::new(
        PANEL_WIDTH_PX,
        PANEL_HEIGHT_PX,
        Axis::linear_nice(x_label, 0.0, x_max),
        Axis::linear_nice(y_label, 0.0, y_max),
    );
    chart.title = title.to_string();
    chart.legend = LegendPosition::Auto;
    for (k, (label, points)) in lines.into_iter().enumerate() {
        chart.push_polyline(Some(label), points, Style::solid(palette(k), 2.0));
    }
    chart
}

/// The panels of the profile figure for `combinations`.
pub fn rsa_profile_charts(
    structure: &Structure,
    rsa: &Rsa,
    combinations: &[Combination],
) -> Vec<Chart> {
    let u = ReportUnits::of(structure.mass_unit);
    let l = u.length;
    let to_l = |v: &[f64]| v.iter().map(|x| x / u.length_m).collect::<Vec<f64>>();
    let mut charts = match structure.elevations_m() {
        Some(z_m) => {
            let z = to_l(&z_m);
            let y_max = z.last().copied().unwrap_or(1.0);
            let y_label = format!("elevation ({l})");
            let lines = |get: &dyn Fn(Combination) -> Vec<(f64, f64)>| {
                combinations
                    .iter()
                    .map(|&c| (c.label().to_string(), get(c)))
                    .collect::<Vec<_>>()
            };
            let st = |c: Combination| {
                rsa.combined(c)
                    .storeys
                    .clone()
                    .expect("a shear building has storeys")
            };
            vec![
                panel(
                    "Floor displacement",
                    format!("displacement ({l})"),
                    &y_label,
                    y_max,
                    lines(&|c| floor_profile(&to_l(&rsa.combined(c).displacement_m), &z)),
                ),
                panel(
                    "Storey drift",
                    format!("drift ({l})"),
                    &y_label,
                    y_max,
                    lines(&|c| storey_profile(&to_l(&st(c).drift_m), &z)),
                ),
                panel(
                    "Storey shear",
                    format!("storey shear ({})", u.force),
                    &y_label,
                    y_max,
                    lines(&|c| {
                        let v: Vec<f64> = st(c).shear_n.iter().map(|x| x / u.force_n).collect();
                        storey_profile(&v, &z)
                    }),
                ),
            ]
        }
        None => {
            let n = structure.n_dof();
            let dof: Vec<f64> = (1..=n).map(|k| k as f64).collect();
            let lines = combinations
                .iter()
                .map(|&c| {
                    let d = to_l(&rsa.combined(c).displacement_m);
                    (
                        c.label().to_string(),
                        d.into_iter().zip(dof.iter().copied()).collect(),
                    )
                })
                .collect();
            let mut chart = panel(
                "Displacement",
                format!("displacement ({l})"),
                "degree of freedom",
                n as f64,
                lines,
            );
            chart.y = Axis::linear_nice("degree of freedom", 1.0, (n as f64).max(2.0));
            vec![chart]
        }
    };
    let what = format!("{}, {} modes", structure.name, rsa.modes.len());
    if charts.len() == 1 {
        charts[0].subtitle = Some(format!("{what}; {}", rsa.spectrum));
    } else {
        charts[0].subtitle = Some(what);
        let last = charts.len() - 1;
        charts[last].subtitle = Some(rsa.spectrum.clone());
    }
    charts
}

/// [`rsa_profile_charts`] as one SVG, the panels side by side.
pub fn rsa_profile_svg(structure: &Structure, rsa: &Rsa, combinations: &[Combination]) -> String {
    Chart::render_svg_row(&rsa_profile_charts(structure, rsa, combinations))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::DesignSpectrum;
    use crate::structure::rsa::{ModeSelection, analyse};
    use crate::structure::shear_building::shear_building;
    use crate::structure::{MassUnit, Modes, ResponseSpectrum};

    #[test]
    fn profiles_start_at_the_base_and_step_per_storey() {
        let s = shear_building(
            "three".into(),
            vec!["1".into(), "2".into(), "3".into()],
            vec![4.0, 3.0, 3.0],
            &[2.0e5; 3],
            &[3.0e8, 2.0e8, 1.0e8],
            MassUnit::Kg,
        );
        let modes = Modes::solve(&s).unwrap();
        let d = DesignSpectrum::new("flat", vec![0.01, 10.0], vec![0.4, 0.4]).unwrap();
        let rsa = analyse(
            &s,
            &modes,
            &[0.05; 3],
            &ResponseSpectrum::design(d),
            ModeSelection::All,
        )
        .unwrap();
        let charts = rsa_profile_charts(&s, &rsa, &Combination::ALL);
        assert_eq!(charts.len(), 3);
        for c in &charts {
            assert_eq!(c.polylines.len(), 3, "{}: a line per combination", c.title);
        }
        let disp = &charts[0].polylines[1].points;
        assert_eq!(disp[0], (0.0, 0.0));
        assert_eq!(disp[3], (rsa.cqc.displacement_m[2], 10.0));
        let shear = &charts[2].polylines[0].points;
        let v = &rsa.srss.storeys.as_ref().unwrap().shear_n;
        assert_eq!(
            shear,
            &vec![
                (v[0], 0.0),
                (v[0], 4.0),
                (v[1], 4.0),
                (v[1], 7.0),
                (v[2], 7.0),
                (v[2], 10.0)
            ]
        );
        let svg = rsa_profile_svg(&s, &rsa, &Combination::ALL);
        assert!(
            svg.contains("Storey drift") && svg.contains("CQC") && svg.contains("elevation (m)")
        );
        crate::plot::png::parse_svg(&svg).unwrap();
    }
}
