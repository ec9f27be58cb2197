//! What `quakespec modal` draws: the mode shapes, each scaled to 1 at the roof, against
//! the floor's elevation (a shear building, with the fixed base at 0) or the degree of
//! freedom's number (general matrices).

use super::chart::{Axis, Chart, LegendPosition, Style, palette};
use crate::structure::{Modes, Structure};

/// The modes drawn: more than this many shapes would hide one another.
pub const MAX_MODES_DRAWN: usize = 6;

/// The chart of the first [`MAX_MODES_DRAWN`] mode shapes (roof-normalized).
pub fn mode_shapes_chart(structure: &Structure, modes: &Modes) -> Chart {
    let n = structure.n_dof();
    // Heights: floor elevations with the base at 0, or 1..N for general degrees of freedom.
    let (heights, y_label): (Vec<f64>, &str) = match structure.elevations_m() {
        Some(z) => (std::iter::once(0.0).chain(z).collect(), "elevation (m)"),
        None => ((1..=n).map(|k| k as f64).collect(), "degree of freedom"),
    };
    let base = usize::from(structure.storey_heights_m.is_some());
    let drawn: Vec<_> = modes.modes.iter().take(MAX_MODES_DRAWN).collect();
    let shapes: Vec<Vec<(f64, f64)>> = drawn
        .iter()
        .map(|m| {
            let phi = m.phi_roof();
            // The fixed base does not move.
            let at_base = (base == 1).then_some((0.0, 0.0));
            at_base
                .into_iter()
                .chain(phi.iter().zip(&heights[base..]).map(|(&x, &y)| (x, y)))
                .collect()
        })
        .collect();
    let x_extent = shapes
        .iter()
        .flatten()
        .map(|p| p.0.abs())
        .filter(|x| x.is_finite())
        .fold(1.0_f64, f64::max);
    let y_max = heights.last().copied().unwrap_or(1.0);
    let y_min = if base == 1 { 0.0 } else { 1.0 };
    let mut chart = Chart::new(
        640.0,
        640.0,
        Axis::linear_nice("φ / φ roof", -x_extent, x_extent),
        Axis::linear_nice(y_label, y_min, y_max),
    );
    chart.title = format!("Mode shapes: {}", structure.name);
    if modes.modes.len() > drawn.len() {
        chart.subtitle = Some(format!(
            "the first {} of {} modes",
            drawn.len(),
            modes.modes.len()
        ));
    }
    chart.legend = LegendPosition::Auto;
    for (k, (m, points)) in drawn.iter().zip(shapes).enumerate() {
        chart.push_polyline(
            Some(format!("mode {}, T = {:.4} s", k + 1, m.period_s)),
            points,
            Style::solid(palette(k), 2.0),
        );
    }
    chart
}

/// [`mode_shapes_chart`] as SVG text.
pub fn mode_shapes_svg(structure: &Structure, modes: &Modes) -> String {
    mode_shapes_chart(structure, modes).render_svg()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::structure::MassUnit;
    use crate::structure::shear_building::shear_building;

    #[test]
    fn shapes_start_at_the_fixed_base_and_end_at_one_on_the_roof() {
        let s = shear_building(
            "eight".into(),
            (1..=8).map(|j| j.to_string()).collect(),
            vec![3.0; 8],
            &[1.0e5; 8],
            &[1.0e8; 8],
            MassUnit::Kg,
        );
        let modes = Modes::solve(&s).unwrap();
        let chart = mode_shapes_chart(&s, &modes);
        assert_eq!(chart.polylines.len(), MAX_MODES_DRAWN);
        assert_eq!(chart.subtitle.as_deref(), Some("the first 6 of 8 modes"));
        for (k, line) in chart.polylines.iter().enumerate() {
            assert_eq!(line.points.len(), 9, "mode {}: base and 8 floors", k + 1);
            assert_eq!(line.points[0], (0.0, 0.0));
            let roof = line.points[8];
            assert!(
                (roof.0 - 1.0).abs() < 1e-15 && (roof.1 - 24.0).abs() < 1e-12,
                "{roof:?}"
            );
            // Mode n crosses zero n - 1 times (Sturm sequence of the tridiagonal K).
            let crossings = line.points[1..]
                .windows(2)
                .filter(|w| w[0].0.signum() != w[1].0.signum())
                .count();
            assert_eq!(crossings, k, "mode {}", k + 1);
        }
        let svg = mode_shapes_svg(&s, &modes);
        assert!(svg.contains("mode 1, T = ") && svg.contains("elevation (m)"));
    }
}
