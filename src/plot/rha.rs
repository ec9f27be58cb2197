//! What `quakespec rha --suite` draws, `rha_suite.svg`: the profile of each peak quantity
//! against elevation, four panels side by side (floor displacement, drift ratio, storey
//! shear, overturning moment), each with every record's peaks in grey, the suite's
//! geomean, mean, p16 and p84 over them.
//!
//! Floor displacements are drawn at the floors' elevations (the fixed base at 0); storey
//! quantities are constant over their storey, so they are drawn as steps from the
//! storey's base to its top. [`ProfileOverlay`] is the hook for drawing other profiles
//! beside the suite's (the modal response-spectrum analysis of the suite's spectrum,
//! where one is at hand; `quakespec rha` passes none yet).

use super::chart::{Axis, Chart, LegendPosition, Style, palette};
use crate::stats::Summary;
use crate::structure::rha::{RhaPeaks, RhaSuite};
use crate::structure::{ReportUnits, Structure};

/// One panel's quantity.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ProfileQuantity {
    FloorDisplacement,
    DriftRatio,
    StoreyShear,
    OverturningMoment,
}

impl ProfileQuantity {
    pub const ALL: [ProfileQuantity; 4] = [
        ProfileQuantity::FloorDisplacement,
        ProfileQuantity::DriftRatio,
        ProfileQuantity::StoreyShear,
        ProfileQuantity::OverturningMoment,
    ];

    fn label(self, u: &ReportUnits) -> String {
        match self {
            ProfileQuantity::FloorDisplacement => format!("peak floor displacement ({})", u.length),
            ProfileQuantity::DriftRatio => "peak drift ratio".into(),
            ProfileQuantity::StoreyShear => format!("peak storey shear ({})", u.force),
            ProfileQuantity::OverturningMoment => {
                format!("peak overturning moment ({})", u.moment.replace('_', "·"))
            }
        }
    }

    /// SI per report unit.
    fn scale(self, u: &ReportUnits) -> f64 {
        match self {
            ProfileQuantity::FloorDisplacement => u.length_m,
            ProfileQuantity::DriftRatio => 1.0,
            ProfileQuantity::StoreyShear => u.force_n,
            ProfileQuantity::OverturningMoment => u.force_n * u.length_m,
        }
    }

    /// This quantity's values per storey (SI) in one record's peaks.
    fn of_peaks(self, p: &RhaPeaks) -> Option<&[f64]> {
        let s = p.storeys.as_ref();
        Some(match self {
            ProfileQuantity::FloorDisplacement => &p.displacement_m,
            ProfileQuantity::DriftRatio => &s?.drift_ratio,
            ProfileQuantity::StoreyShear => &s?.shear_n,
            ProfileQuantity::OverturningMoment => &s?.overturning_moment_nm,
        })
    }

    fn of_suite(self, suite: &RhaSuite) -> Option<&[Summary]> {
        Some(match self {
            ProfileQuantity::FloorDisplacement => &suite.displacement_m.per_storey,
            ProfileQuantity::DriftRatio => &suite.drift_ratio.as_ref()?.per_storey,
            ProfileQuantity::StoreyShear => &suite.shear_n.as_ref()?.per_storey,
            ProfileQuantity::OverturningMoment => &suite.overturning_moment_nm.as_ref()?.per_storey,
        })
    }
}

/// A profile drawn beside the suite's: a label, the quantity, one SI value per storey.
#[derive(Debug, Clone, PartialEq)]
pub struct ProfileOverlay {
    pub label: String,
    pub quantity: ProfileQuantity,
    pub values_si: Vec<f64>,
}

/// The (value, elevation) points of a profile: at the floors for displacements, with the
/// base at (0, 0); as steps over each storey for storey quantities.
fn profile_points(
    q: ProfileQuantity,
    z_m: &[f64],
    values: &[f64],
    scale: f64,
    u: &ReportUnits,
) -> Vec<(f64, f64)> {
    let elev = |z: f64| z / u.length_m;
    match q {
        ProfileQuantity::FloorDisplacement => std::iter::once((0.0, 0.0))
            .chain(values.iter().zip(z_m).map(|(v, z)| (v / scale, elev(*z))))
            .collect(),
        _ => values
            .iter()
            .enumerate()
            .flat_map(|(j, v)| {
                let base = if j == 0 { 0.0 } else { z_m[j - 1] };
                [(v / scale, elev(base)), (v / scale, elev(z_m[j]))]
            })
            .collect(),
    }
}

/// A polyline to push: its legend label, points and style.
type Line = (Option<String>, Vec<(f64, f64)>, Style);

/// One panel: every record in grey, the suite's statistics, the overlays.
pub fn profile_chart(
    structure: &Structure,
    q: ProfileQuantity,
    peaks: &[RhaPeaks],
    suite: &RhaSuite,
    overlays: &[ProfileOverlay],
) -> Option<Chart> {
    let z = structure.elevations_m()?;
    let u = ReportUnits::of(structure.mass_unit);
    let scale = q.scale(&u);
    let stats = q.of_suite(suite)?;
    let pick =
        |f: &dyn Fn(&Summary) -> Option<f64>| -> Option<Vec<f64>> { stats.iter().map(f).collect() };
    let mut lines: Vec<Line> = Vec::new();
    for p in peaks {
        if let Some(v) = q.of_peaks(p) {
            lines.push((
                None,
                profile_points(q, &z, v, scale, &u),
                Style::solid("#b0b0b0", 0.8),
            ));
        }
    }
    let series: [(&str, Option<Vec<f64>>, Style); 4] = [
        (
            "p16",
            pick(&|s| Some(s.p16)),
            Style::dashed(palette(0), 1.5, "5,3"),
        ),
        (
            "p84",
            pick(&|s| Some(s.p84)),
            Style::dashed(palette(0), 1.5, "5,3"),
        ),
        (
            "mean",
            pick(&|s| Some(s.mean)),
            Style::solid(palette(1), 2.0),
        ),
        (
            "geomean",
            pick(&|s| s.geomean),
            Style::solid(palette(0), 2.5),
        ),
    ];
    for (label, values, style) in series {
        if let Some(v) = values {
            lines.push((
                Some(label.to_string()),
                profile_points(q, &z, &v, scale, &u),
                style,
            ));
        }
    }
    for (k, o) in overlays.iter().filter(|o| o.quantity == q).enumerate() {
        lines.push((
            Some(o.label.clone()),
            profile_points(q, &z, &o.values_si, scale, &u),
            Style::solid(palette(2 + k), 2.0),
        ));
    }
    let x_max = lines
        .iter()
        .flat_map(|l| l.1.iter().map(|p| p.0))
        .filter(|x| x.is_finite())
        .fold(0.0_f64, f64::max);
    let top = z.last().copied().unwrap_or(1.0) / u.length_m;
    let mut chart = Chart::new(
        420.0,
        560.0,
        Axis::linear_nice(q.label(&u), 0.0, if x_max > 0.0 { x_max } else { 1.0 }),
        Axis::linear_nice(format!("elevation ({})", u.length), 0.0, top),
    );
    chart.title = match q {
        ProfileQuantity::FloorDisplacement => {
            format!("{}: {} records", structure.name, suite.records)
        }
        _ => String::new(),
    };
    chart.legend = LegendPosition::Auto;
    for (label, points, style) in lines {
        chart.push_polyline(label, points, style);
    }
    Some(chart)
}

/// `rha_suite.svg`: the four panels in one SVG document; `None` for general matrices
/// (no elevations to draw against).
pub fn rha_suite_svg(
    structure: &Structure,
    peaks: &[RhaPeaks],
    suite: &RhaSuite,
    overlays: &[ProfileOverlay],
) -> Option<String> {
    let charts: Vec<Chart> = ProfileQuantity::ALL
        .iter()
        .map(|&q| profile_chart(structure, q, peaks, suite, overlays))
        .collect::<Option<_>>()?;
    Some(side_by_side(&charts))
}

/// Charts side by side in one SVG: each rendered whole and nested as an `<svg>` at its
/// offset, its clip path renamed so the panels' ids stay unique in the document.
pub fn side_by_side(charts: &[Chart]) -> String {
    let width: f64 = charts.iter().map(|c| c.width_px).sum();
    let height = charts.iter().map(|c| c.height_px).fold(0.0, f64::max);
    let mut out = format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width}\" height=\"{height}\" viewBox=\"0 0 {width} {height}\">\n<rect x=\"0\" y=\"0\" width=\"{width}\" height=\"{height}\" fill=\"white\"/>\n"
    );
    let mut x = 0.0;
    for (k, c) in charts.iter().enumerate() {
        let svg = c.render_svg();
        let body = svg
            .split_once("?>\n")
            .map(|(_, rest)| rest)
            .unwrap_or(&svg)
            .replace("qs-plot-area", &format!("qs-plot-area-{k}"))
            .replacen("<svg ", &format!("<svg x=\"{x}\" y=\"0\" "), 1);
        out.push_str(&body);
        x += c.width_px;
    }
    out.push_str("</svg>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::structure::MassUnit;
    use crate::structure::rha::StoreyPeaks;
    use crate::structure::shear_building::shear_building;

    #[test]
    fn storey_quantities_are_steps_and_displacements_start_at_the_base() {
        let s = shear_building(
            "two".into(),
            vec!["1".into(), "2".into()],
            vec![4.0, 3.0],
            &[1.0e5; 2],
            &[1.0e8; 2],
            MassUnit::Kg,
        );
        let p = RhaPeaks {
            displacement_m: vec![0.01, 0.03],
            storeys: Some(StoreyPeaks {
                drift_m: vec![0.01, 0.02],
                drift_ratio: vec![0.0025, 0.02 / 3.0],
                shear_n: vec![2.0e6, 1.0e6],
                overturning_moment_nm: vec![1.0e7, 3.0e6],
            }),
            base_shear_n: 2.0e6,
        };
        let suite = RhaSuite::of(std::slice::from_ref(&p)).unwrap();
        let shear = profile_chart(
            &s,
            ProfileQuantity::StoreyShear,
            std::slice::from_ref(&p),
            &suite,
            &[],
        )
        .unwrap();
        assert_eq!(
            shear.polylines[0].points,
            [(2.0e6, 0.0), (2.0e6, 4.0), (1.0e6, 4.0), (1.0e6, 7.0)]
        );
        let disp = profile_chart(
            &s,
            ProfileQuantity::FloorDisplacement,
            std::slice::from_ref(&p),
            &suite,
            &[],
        )
        .unwrap();
        assert_eq!(
            disp.polylines[0].points,
            [(0.0, 0.0), (0.01, 4.0), (0.03, 7.0)]
        );
        let svg = rha_suite_svg(&s, &[p], &suite, &[]).unwrap();
        assert_eq!(
            svg.matches("<svg ").count(),
            5,
            "the document and four panels"
        );
        assert!(svg.contains("qs-plot-area-3") && !svg.contains("\"url(#qs-plot-area)\""));
    }
}
