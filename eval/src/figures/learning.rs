//! Learning curves on the `budget` scenario (issue #12): error against throw on a log
//! axis, per learner the IQM over seeds with its 95 % stratified-bootstrap band
//! (rliable's way), ε marked.
//!
//! At each of about 40 log-spaced throws t the score of a seed is its error at budget t
//! (median ‖e‖ of its measured throws t − 4 … t, as [`crate::metrics`] defines it): a
//! bootstrap at all 400 throws of 10 learners would cost seconds, and the window takes out
//! the single-throw noise that would otherwise hide the trend.

use plotters::prelude::*;

use super::{FigureError, PALETTE, SeedCurves, fe, legend};
use crate::metrics::{EPSILON, median};
use crate::stats::{iqm, iqm_ci, seed_of};

/// The throws the curve is drawn at: 1…8, then about 12 per decade up to `n`.
fn grid(n: usize) -> Vec<usize> {
    let mut t: Vec<usize> = (1..=n.min(8)).collect();
    let mut x = 8.0f64;
    while (x as usize) < n {
        x *= 10f64.powf(1.0 / 12.0);
        let v = (x.round() as usize).min(n);
        if t.last() != Some(&v) {
            t.push(v);
        }
    }
    t
}

/// Per learner: (throw, IQM mm, CI low mm, CI high mm) at the grid throws.
pub fn iqm_bands(curves: &[(String, SeedCurves)], intervals: bool) -> Vec<(String, Vec<[f64; 4]>)> {
    curves
        .iter()
        .map(|(name, seeds)| {
            let n = seeds.iter().map(Vec::len).max().unwrap_or(0);
            let pts = grid(n)
                .into_iter()
                .filter_map(|t| {
                    let scores: Vec<f64> = seeds
                        .iter()
                        .filter_map(|s| {
                            let w: Vec<f64> = s[t.saturating_sub(5)..t.min(s.len())]
                                .iter()
                                .flatten()
                                .map(|e| e * 1e3)
                                .collect();
                            (!w.is_empty()).then(|| median(&w))
                        })
                        .collect();
                    if scores.is_empty() {
                        return None;
                    }
                    let ci = if intervals {
                        iqm_ci(
                            &[&scores],
                            seed_of(&format!("{name}/curve/{t}"), &[&scores]),
                        )
                    } else {
                        [f64::NAN; 2]
                    };
                    Some([t as f64, iqm(&scores), ci[0], ci[1]])
                })
                .collect();
            (name.clone(), pts)
        })
        .collect()
}

/// The learning-curve figure of one (budget scenario, preset).
pub fn learning_curves(
    curves: &[(String, SeedCurves)],
    title: &str,
) -> Result<String, FigureError> {
    let bands = iqm_bands(curves, true);
    let n = bands
        .iter()
        .flat_map(|b| b.1.iter().map(|p| p[0]))
        .fold(2.0f64, f64::max);
    let ymax = bands
        .iter()
        .flat_map(|b| {
            b.1.iter()
                .map(|p| if p[3].is_finite() { p[3] } else { p[1] })
        })
        .fold(10.0f64, f64::max)
        .min(300.0)
        * 1.1;
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (900, 560)).into_drawing_area();
        root.fill(&WHITE).map_err(fe)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(50)
            .build_cartesian_2d((1.0f64..n).log_scale(), (0.5f64..ymax).log_scale())
            .map_err(fe)?;
        chart
            .configure_mesh()
            .x_desc("throw (log)")
            .y_desc("|e| [mm]: IQM over seeds, 95 % CI")
            .draw()
            .map_err(fe)?;
        let clamp = |v: f64| v.clamp(0.5, ymax);
        for (k, (name, pts)) in bands.iter().enumerate() {
            let color = PALETTE[k % PALETTE.len()];
            let mut band: Vec<(f64, f64)> = pts
                .iter()
                .filter(|p| p[2].is_finite())
                .map(|p| (p[0], clamp(p[2])))
                .collect();
            band.extend(
                pts.iter()
                    .rev()
                    .filter(|p| p[3].is_finite())
                    .map(|p| (p[0], clamp(p[3]))),
            );
            chart
                .draw_series([Polygon::new(band, color.mix(0.15).filled())])
                .map_err(fe)?;
            chart
                .draw_series(LineSeries::new(
                    pts.iter().map(|p| (p[0], clamp(p[1]))),
                    color.stroke_width(2),
                ))
                .map_err(fe)?
                .label(name.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
        }
        chart
            .draw_series(LineSeries::new(
                vec![(1.0, EPSILON * 1e3), (n, EPSILON * 1e3)],
                RED,
            ))
            .map_err(fe)?;
        legend(&mut chart, SeriesLabelPosition::LowerLeft)?;
        root.present().map_err(fe)?;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_is_increasing_and_ends_at_the_budget() {
        let g = grid(400);
        assert!(g.windows(2).all(|w| w[0] < w[1]));
        assert_eq!(g.first(), Some(&1));
        assert_eq!(g.last(), Some(&400));
        assert!(g.len() < 50);
    }

    #[test]
    fn bands_bracket_the_iqm_and_follow_the_errors() {
        // Seed i's error falls as 50 mm / t, plus i µm.
        let seeds: SeedCurves = (0..16)
            .map(|i| {
                (1..=64)
                    .map(|t| Some(0.05 / t as f64 + i as f64 * 1e-6))
                    .collect()
            })
            .collect();
        let b = iqm_bands(&[("a".into(), seeds)], true);
        let pts = &b[0].1;
        assert!(pts.windows(2).all(|w| w[1][1] < w[0][1]), "IQM falls");
        for p in pts {
            assert!(p[2] <= p[1] && p[1] <= p[3], "{p:?}");
        }
        let svg = learning_curves(
            &b.iter()
                .map(|_| ("a".to_owned(), vec![vec![Some(0.01); 8]]))
                .collect::<Vec<_>>(),
            "t",
        )
        .unwrap();
        assert!(svg.contains("<svg"));
    }
}
