//! The first-throw map of the `generalize` scenario (issue #14): one panel per learner
//! over G, a dot at every unseen goal of every seed coloured by the error of the first
//! throw there, the learned goals as crosses.

use plotters::prelude::*;

use super::floor::viridis;
use super::{FigureError, fe, linear_chart};
use crate::metrics::median;

/// Top of the colour scale, mm: errors at or above it are yellow \[ours: about the model's
/// largest error over G\].
pub const FIRST_THROW_COLOUR_TOP_MM: f64 = 60.0;

/// (goal m, first-throw ‖e‖ mm) of every new goal of a learner's episodes.
pub type FirstThrows = Vec<([f64; 2], f64)>;

/// The first-throw map: per learner a panel over G = [100, 350] × [300, 420] mm with a dot
/// per (seed, unseen goal), colour from dark (0 mm) to yellow (≥
/// [`FIRST_THROW_COLOUR_TOP_MM`]) on a square-root scale, the `learned` goals as black
/// crosses; each panel's caption gives the learner and the median first-throw error.
pub fn first_throw_map(
    points: &[(String, FirstThrows)],
    learned: &[[f64; 2]],
    title: &str,
) -> Result<String, FigureError> {
    let mut out = String::new();
    {
        let n = points.len().max(1);
        let cols = n.min(3);
        let rows = n.div_ceil(cols);
        let size = (360 * cols as u32, 300 * rows as u32 + 40);
        let root = SVGBackend::with_string(&mut out, size).into_drawing_area();
        root.fill(&WHITE).map_err(fe)?;
        let root = root.titled(title, ("sans-serif", 18)).map_err(fe)?;
        let panels = root.split_evenly((rows, cols));
        for ((name, pts), area) in points.iter().zip(panels.iter()) {
            let errors: Vec<f64> = pts.iter().map(|p| p.1).collect();
            let caption = format!("{name}: median {:.1} mm", median(&errors));
            let mut chart = linear_chart(
                area,
                &caption,
                95.0..355.0,
                295.0..425.0,
                ("x [mm]", "y [mm]"),
            )?;
            chart
                .draw_series(pts.iter().map(|(g, e)| {
                    let t = (e / FIRST_THROW_COLOUR_TOP_MM).clamp(0.0, 1.0).sqrt();
                    Circle::new((g[0] * 1e3, g[1] * 1e3), 3, viridis(t).filled())
                }))
                .map_err(fe)?;
            chart
                .draw_series(
                    learned
                        .iter()
                        .map(|g| Cross::new((g[0] * 1e3, g[1] * 1e3), 7, BLACK.stroke_width(3))),
                )
                .map_err(fe)?;
        }
        root.present().map_err(fe)?;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_one_panel_per_learner_with_its_median() {
        let pts = vec![
            ("a".to_owned(), vec![([0.2, 0.35], 4.0), ([0.3, 0.4], 8.0)]),
            ("b".to_owned(), vec![([0.2, 0.35], 50.0)]),
        ];
        let svg = first_throw_map(&pts, &[[0.13, 0.32]], "t").unwrap();
        assert!(svg.contains("a: median 6.0 mm") && svg.contains("b: median 50.0 mm"));
        assert!(svg.starts_with("<svg"));
    }
}
