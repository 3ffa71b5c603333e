//! Figures of SPEC §12 as SVG documents (plotters): reproductions of the paper's
//! Fig. 9/14 (error norm per throw with ε), Fig. 10 (measured apex in the x–y plane with
//! the goals), Fig. 11 (‖Δu‖ per throw) and Fig. 12/13 (α–β plane with the allowable
//! region of eq. 12 and 14 shaded, throw numbers), plus curves of many learners for the
//! leaderboard (median with a p10–p90 band), and the noise-floor map of issue #10 (three
//! heat maps over the goal plane), and the first-throw map of the `generalize` scenario
//! (issue #14: the first throw's error at every unseen goal over G, per learner).

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use throwlab_agents::model::ModelParams;

use crate::metrics::{EPSILON, quantile};
use crate::record::EpisodeLog;
use crate::scenario::Scenario;

mod first_throw;
mod floor;
mod learning;
pub use first_throw::{FIRST_THROW_COLOUR_TOP_MM, FirstThrows, first_throw_map};
pub use floor::floor_map;
pub use learning::{iqm_bands, learning_curves};

/// Error of a figure.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("figure failed: {0}")]
pub struct FigureError(pub String);

fn fe<E: std::fmt::Debug>(e: E) -> FigureError {
    FigureError(format!("{e:?}"))
}

const SIZE: (u32, u32) = (720, 480);

/// A titled chart with linear axes, labels and mesh: the frame every paper figure shares.
fn linear_chart<'a, 'b>(
    root: &'a DrawingArea<SVGBackend<'b>, plotters::coord::Shift>,
    title: &str,
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
    (x_desc, y_desc): (&str, &str),
) -> Result<
    ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    FigureError,
> {
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(55)
        .build_cartesian_2d(x, y)
        .map_err(fe)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .draw()
        .map_err(fe)?;
    Ok(chart)
}

/// The series legend of a chart at `position`, on a light box.
fn legend<'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, SVGBackend<'a>, CT>,
    position: SeriesLabelPosition,
) -> Result<(), FigureError> {
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(fe)
}

/// Colours of successive series.
pub const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// Fig. 9 / 14: ‖e‖ (mm) per throw with the tolerance ε.
pub fn error_per_throw(log: &EpisodeLog, title: &str) -> Result<String, FigureError> {
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(fe)?;
        let n = log.throws.len() as f64;
        let ymax = log
            .throws
            .iter()
            .filter_map(|r| r.error_norm)
            .fold(10.0f64, |m, e| m.max(e * 1e3))
            * 1.1;
        let mut chart = linear_chart(
            &root,
            title,
            0.5..n + 0.5,
            0.0..ymax,
            ("throw", "error norm |e| [mm]"),
        )?;
        let pts: Vec<(f64, f64)> = log
            .throws
            .iter()
            .filter_map(|r| r.error_norm.map(|e| (f64::from(r.throw), e * 1e3)))
            .collect();
        chart
            .draw_series(LineSeries::new(pts.clone(), PALETTE[0].stroke_width(2)))
            .map_err(fe)?
            .label("|e|")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], PALETTE[0]));
        chart
            .draw_series(pts.iter().map(|&p| Circle::new(p, 3, PALETTE[0].filled())))
            .map_err(fe)?;
        chart
            .draw_series(LineSeries::new(
                vec![(0.5, EPSILON * 1e3), (n + 0.5, EPSILON * 1e3)],
                RED.stroke_width(1),
            ))
            .map_err(fe)?
            .label("epsilon = 5 mm")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED));
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(fe)?;
        root.present().map_err(fe)?;
    }
    Ok(out)
}

/// Fig. 10: measured apex per throw in the x–y plane, numbered, with the goals and the
/// tolerance ε around them.
pub fn apex_plane(log: &EpisodeLog, title: &str) -> Result<String, FigureError> {
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(fe)?;
        let apexes: Vec<(u32, [f64; 2])> = log
            .throws
            .iter()
            .filter_map(|r| r.measured_apex.map(|a| (r.throw, a)))
            .collect();
        let goals: Vec<[f64; 2]> = {
            let mut g: Vec<[f64; 2]> = Vec::new();
            for r in &log.throws {
                if !g.contains(&r.goal) {
                    g.push(r.goal);
                }
            }
            g
        };
        let xs = apexes
            .iter()
            .map(|a| a.1[0])
            .chain(goals.iter().map(|g| g[0]));
        let ys = apexes
            .iter()
            .map(|a| a.1[1])
            .chain(goals.iter().map(|g| g[1]));
        let (x0, x1) = xs.fold((f64::MAX, f64::MIN), |(lo, hi), v| (lo.min(v), hi.max(v)));
        let (y0, y1) = ys.fold((f64::MAX, f64::MIN), |(lo, hi), v| (lo.min(v), hi.max(v)));
        let pad = 0.01;
        let mut chart = linear_chart(
            &root,
            title,
            (x0 - pad) * 1e3..(x1 + pad) * 1e3,
            (y0 - pad) * 1e3..(y1 + pad) * 1e3,
            ("x [mm]", "y [mm]"),
        )?;
        chart
            .draw_series(LineSeries::new(
                apexes.iter().map(|a| (a.1[0] * 1e3, a.1[1] * 1e3)),
                PALETTE[0].mix(0.4),
            ))
            .map_err(fe)?;
        for (throw, a) in &apexes {
            let p = (a[0] * 1e3, a[1] * 1e3);
            chart
                .draw_series([EmptyElement::at(p)
                    + Circle::new((0, 0), 3, PALETTE[0].filled())
                    + Text::new(format!("{throw}"), (4, -12), ("sans-serif", 11))])
                .map_err(fe)?;
        }
        for g in &goals {
            let p = (g[0] * 1e3, g[1] * 1e3);
            chart
                .draw_series([Cross::new(p, 8, RED.stroke_width(3))])
                .map_err(fe)?;
            // The tolerance ε drawn to scale around the goal.
            let ring: Vec<(f64, f64)> = (0..=64)
                .map(|k| {
                    let phi = f64::from(k) / 64.0 * std::f64::consts::TAU;
                    (
                        p.0 + EPSILON * 1e3 * phi.cos(),
                        p.1 + EPSILON * 1e3 * phi.sin(),
                    )
                })
                .collect();
            chart
                .draw_series(LineSeries::new(ring, RED.stroke_width(1)))
                .map_err(fe)?;
        }
        root.present().map_err(fe)?;
    }
    Ok(out)
}

/// Fig. 11: ‖Δũ‖ per throw.
pub fn delta_u_per_throw(log: &EpisodeLog, title: &str) -> Result<String, FigureError> {
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(fe)?;
        let n = log.throws.len() as f64;
        let ymax = log.throws.iter().fold(1e-3f64, |m, r| m.max(r.delta_u)) * 1.1;
        let mut chart = linear_chart(
            &root,
            title,
            0.5..n + 0.5,
            0.0..ymax,
            ("throw", "|du| (scaled u, SPEC 9)"),
        )?;
        let pts: Vec<(f64, f64)> = log
            .throws
            .iter()
            .map(|r| (f64::from(r.throw), r.delta_u))
            .collect();
        chart
            .draw_series(LineSeries::new(pts.clone(), PALETTE[2].stroke_width(2)))
            .map_err(fe)?;
        chart
            .draw_series(pts.iter().map(|&p| Circle::new(p, 3, PALETTE[2].filled())))
            .map_err(fe)?;
        root.present().map_err(fe)?;
    }
    Ok(out)
}

/// Fig. 12 / 13: the α–β plane with the allowable region of eq. 12 and 14 shaded and the
/// throws' (α, β) numbered.
pub fn alpha_beta_plane(
    log: &EpisodeLog,
    params: &ModelParams,
    title: &str,
) -> Result<String, FigureError> {
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(fe)?;
        let limits = params.actuator_limits();
        let (beta_max, slope) = (limits.beta_max(), limits.speed_row_slope());
        let pts: Vec<(u32, f64, f64)> = log
            .throws
            .iter()
            .map(|r| (r.throw, r.command.alpha, r.command.beta))
            .collect();
        let a_min = pts
            .iter()
            .map(|p| p.1)
            .fold(-1000.0f64, f64::min)
            .min(-slope * beta_max * 1.2)
            * 1.1;
        let b_max = pts.iter().map(|p| p.2).fold(beta_max, f64::max) * 1.15;
        let mut chart = linear_chart(
            &root,
            title,
            a_min..0.0,
            0.0..b_max,
            ("alpha [rad/s^3]", "beta [rad/s^2]"),
        )?;
        // Allowable region: 0 < β ≤ τmax/I and α ≤ −τmax β/(2 θ̇max I).
        let corner = -slope * beta_max;
        chart
            .draw_series([Polygon::new(
                vec![
                    (a_min, 0.0),
                    (0.0, 0.0),
                    (corner, beta_max),
                    (a_min, beta_max),
                ],
                RGBColor(200, 200, 200).mix(0.6).filled(),
            )])
            .map_err(fe)?
            .label("allowable region (eq. 12, 14)")
            .legend(|(x, y)| {
                Rectangle::new(
                    [(x, y - 5), (x + 20, y + 5)],
                    RGBColor(200, 200, 200).filled(),
                )
            });
        chart
            .draw_series(LineSeries::new(
                pts.iter().map(|p| (p.1, p.2)),
                PALETTE[0].mix(0.5),
            ))
            .map_err(fe)?;
        for &(throw, a, b) in &pts {
            chart
                .draw_series([EmptyElement::at((a, b))
                    + Circle::new((0, 0), 3, PALETTE[0].filled())
                    + Text::new(format!("{throw}"), (4, -12), ("sans-serif", 11))])
                .map_err(fe)?;
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(fe)?;
        root.present().map_err(fe)?;
    }
    Ok(out)
}

/// The paper's figures for one episode: (file name, SVG text).
pub fn paper_figures(
    log: &EpisodeLog,
    scenario: &Scenario,
    params: &ModelParams,
) -> Result<Vec<(String, String)>, FigureError> {
    let tag = format!(
        "{} / {} / {} / seed {}",
        log.learner, scenario.kind, scenario.preset, log.seed
    );
    Ok(vec![
        (
            "fig09_error_norm.svg".into(),
            error_per_throw(log, &format!("Error norm per throw ({tag})"))?,
        ),
        (
            "fig10_apex_plane.svg".into(),
            apex_plane(log, &format!("Measured apex ({tag})"))?,
        ),
        (
            "fig11_delta_u.svg".into(),
            delta_u_per_throw(log, &format!("Change of u per throw ({tag})"))?,
        ),
        (
            "fig12_alpha_beta.svg".into(),
            alpha_beta_plane(log, params, &format!("alpha-beta per throw ({tag})"))?,
        ),
    ])
}

/// Per-seed ‖e‖ (m) per throw of one learner, `None` where a throw had no measurement.
pub type SeedCurves = Vec<Vec<Option<f64>>>;

/// Error per throw of several learners on one scenario: the median over seeds with a
/// p10–p90 band, one colour per learner. `curves` holds (learner, per-seed ‖e‖ in m per
/// throw, `None` for a throw without measurement).
pub fn learner_curves(curves: &[(String, SeedCurves)], title: &str) -> Result<String, FigureError> {
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (900, 560)).into_drawing_area();
        root.fill(&WHITE).map_err(fe)?;
        let n = curves
            .iter()
            .flat_map(|c| c.1.iter().map(|s| s.len()))
            .max()
            .unwrap_or(1) as f64;
        // Per learner: (throw, median, p10, p90) in mm.
        type Band = Vec<(f64, f64, f64, f64)>;
        let stats: Vec<(String, Band)> = curves
            .iter()
            .map(|(name, seeds)| {
                let len = seeds.iter().map(|s| s.len()).max().unwrap_or(0);
                let pts = (0..len)
                    .filter_map(|t| {
                        let v: Vec<f64> = seeds
                            .iter()
                            .filter_map(|s| s.get(t).copied().flatten())
                            .map(|e| e * 1e3)
                            .collect();
                        (!v.is_empty()).then(|| {
                            (
                                t as f64 + 1.0,
                                quantile(&v, 0.5),
                                quantile(&v, 0.1),
                                quantile(&v, 0.9),
                            )
                        })
                    })
                    .collect();
                (name.clone(), pts)
            })
            .collect();
        let ymax = stats
            .iter()
            .flat_map(|s| s.1.iter().map(|p| p.3))
            .fold(10.0f64, f64::max)
            .min(200.0)
            * 1.05;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(50)
            .build_cartesian_2d(0.5..n + 0.5, (0.1f64..ymax).log_scale())
            .map_err(fe)?;
        chart
            .configure_mesh()
            .x_desc("throw")
            .y_desc("|e| [mm], median and p10-p90")
            .draw()
            .map_err(fe)?;
        for (k, (name, pts)) in stats.iter().enumerate() {
            let color = PALETTE[k % PALETTE.len()];
            let mut band: Vec<(f64, f64)> = pts.iter().map(|p| (p.0, p.2.max(0.1))).collect();
            band.extend(pts.iter().rev().map(|p| (p.0, p.3.clamp(0.1, ymax))));
            chart
                .draw_series([Polygon::new(band, color.mix(0.12).filled())])
                .map_err(fe)?;
            chart
                .draw_series(LineSeries::new(
                    pts.iter().map(|p| (p.0, p.1.clamp(0.1, ymax))),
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
                vec![(0.5, EPSILON * 1e3), (n + 0.5, EPSILON * 1e3)],
                RED,
            ))
            .map_err(fe)?;
        legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        root.present().map_err(fe)?;
    }
    Ok(out)
}

/// Performance profile (rliable's score distribution, for errors): per learner, the share
/// of `scores` (final errors, mm; +∞ for none) at or below τ, τ on a log axis from
/// `taus.0` to `taus.1` mm, one curve per learner, ε marked.
pub fn performance_profile(
    learners: &[(String, Vec<f64>)],
    taus: (f64, f64),
    title: &str,
) -> Result<String, FigureError> {
    let tau = crate::stats::log_taus(taus.0, taus.1, 200);
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (900, 560)).into_drawing_area();
        root.fill(&WHITE).map_err(fe)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(50)
            .build_cartesian_2d((taus.0..taus.1).log_scale(), 0.0..1.0)
            .map_err(fe)?;
        chart
            .configure_mesh()
            .x_desc("tau: final error [mm] (log)")
            .y_desc("share of episode segments with final error <= tau")
            .draw()
            .map_err(fe)?;
        for (k, (name, scores)) in learners.iter().enumerate() {
            let color = PALETTE[k % PALETTE.len()];
            let share = crate::stats::performance_profile(scores, &tau);
            chart
                .draw_series(LineSeries::new(
                    tau.iter().copied().zip(share),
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
                vec![(EPSILON * 1e3, 0.0), (EPSILON * 1e3, 1.0)],
                RED,
            ))
            .map_err(fe)?;
        legend(&mut chart, SeriesLabelPosition::LowerRight)?;
        root.present().map_err(fe)?;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::floor::{floor_panels, viridis};
    use super::*;
    use crate::floor::FloorMap;
    use crate::floor::{FloorConfig, FloorPoint};
    use throwlab_env::ArmCommand;

    /// A synthetic 3 × 2 map (no throws needed).
    fn map() -> FloorMap {
        let config = FloorConfig {
            grid: [3, 2],
            ..FloorConfig::default()
        };
        let points = config
            .goals()
            .into_iter()
            .enumerate()
            .map(|(index, goal)| FloorPoint {
                index,
                goal,
                command: ArmCommand::new(-2500.0, 200.0, -0.3),
                throws: 100,
                measured: 100,
                mean: goal,
                sd_x_mm: 0.5 + 0.1 * index as f64,
                sd_y_mm: 1.0 + 0.2 * index as f64,
                share_within: 1.0 - 0.05 * index as f64,
                offset_mm: 0.1,
                release_sd_ms: 0.01,
            })
            .collect();
        FloorMap {
            config,
            epsilon: EPSILON,
            points,
        }
    }

    /// The contents of the SVG's `<text>` elements, in document order.
    fn texts(svg: &str) -> Vec<String> {
        svg.split("<text")
            .skip(1)
            .map(|t| {
                let body = &t[t.find('>').expect("text tag closes") + 1..];
                body[..body.find("</text>").expect("text element ends")]
                    .trim()
                    .to_owned()
            })
            .collect()
    }

    #[test]
    fn floor_map_has_three_panels_of_labelled_cells() {
        let m = map();
        let svg = floor_map(&m).unwrap();
        assert!(svg.trim_start().starts_with("<svg"), "{}", &svg[..80]);
        assert!(svg.trim_end().ends_with("</svg>"));
        assert_eq!(svg.matches("<text").count(), svg.matches("</text>").count());
        let texts = texts(&svg);
        // Every panel's cell labels, in drawing order, are a subsequence of the texts.
        let expected: Vec<String> = floor_panels(&m)
            .into_iter()
            .flat_map(|p| p.labels)
            .collect();
        assert_eq!(expected.len(), 3 * 3 * 2);
        let mut it = texts.iter();
        for label in &expected {
            assert!(it.any(|t| t == label), "label {label} missing in {texts:?}");
        }
        // Cell labels have two decimals, axis ticks one: exactly 3 × nx × ny cell labels.
        let two_decimals = |t: &&String| t.split_once('.').is_some_and(|(_, d)| d.len() == 2);
        assert_eq!(texts.iter().filter(two_decimals).count(), 3 * 3 * 2);
        assert!(texts.iter().any(|t| t.contains("source all")));
        assert!(texts.iter().any(|t| t == "goal x [mm]"));
        // One filled cell per point and panel.
        let cells = svg.matches("<rect").count();
        assert!(cells >= 3 * 6, "{cells} rects");
    }

    #[test]
    fn viridis_runs_dark_to_yellow() {
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(1.0), RGBColor(253, 231, 37));
        assert_eq!(viridis(f64::NAN), viridis(0.0));
        assert_eq!(viridis(2.0), viridis(1.0));
    }
}
