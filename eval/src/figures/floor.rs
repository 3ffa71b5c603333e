//! The noise-floor map (`throwlab floor`): three heat-map panels over the goal plane
//! (share within ε of the throws' own mean, sd x, sd y), one cell per grid point.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::{FigureError, fe, linear_chart};
use crate::floor::FloorMap;
/// The viridis colour map (five stops, linear between them) at `t` ∈ [0, 1]: dark violet
/// at 0, yellow at 1.
pub(super) fn viridis(t: f64) -> RGBColor {
    const STOPS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let x = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    } * 4.0;
    let k = (x.floor() as usize).min(3);
    let f = x - k as f64;
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    let mix = |p: f64, q: f64| (p + (q - p) * f).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// One heat-map panel of the floor map: caption, colour range and a label per point.
pub(super) struct FloorPanel {
    pub(super) caption: String,
    pub(super) range: (f64, f64),
    pub(super) values: Vec<f64>,
    pub(super) labels: Vec<String>,
}

/// The three panels of [`floor_map`]: share within ε of the mean (colour 0 to 1), sd x
/// and sd y (mm, colour 0 to the larger sd rounded up to 0.5 mm, the same for both).
pub(super) fn floor_panels(map: &FloorMap) -> [FloorPanel; 3] {
    let sd_top = map
        .points
        .iter()
        .map(|p| p.sd_x_mm.max(p.sd_y_mm))
        .fold(0.5f64, f64::max);
    let sd_top = (sd_top * 2.0).ceil() / 2.0;
    let panel = |caption: String, range, values: Vec<f64>| FloorPanel {
        caption,
        range,
        labels: values.iter().map(|v| format!("{v:.2}")).collect(),
        values,
    };
    let sd_caption = |axis: &str| format!("sd {axis} [mm] (colour 0 dark to {sd_top} yellow)");
    [
        panel(
            format!(
                "share within {} mm of own mean (colour 0 dark to 1 yellow)",
                map.epsilon * 1e3
            ),
            (0.0, 1.0),
            map.points.iter().map(|p| p.share_within).collect(),
        ),
        panel(
            sd_caption("x"),
            (0.0, sd_top),
            map.points.iter().map(|p| p.sd_x_mm).collect(),
        ),
        panel(
            sd_caption("y"),
            (0.0, sd_top),
            map.points.iter().map(|p| p.sd_y_mm).collect(),
        ),
    ]
}

/// The noise-floor map (issue #10) as one SVG: three heat maps side by side over the goal
/// plane (x, y in mm), one cell per grid point with its value written in it: the share of
/// the repeated throws within ε of their own mean, and their sd in x and in y (mm).
/// Cells are centred on their goals and span half the grid spacing to each side, so they
/// tile the region without overlapping.
pub fn floor_map(map: &FloorMap) -> Result<String, FigureError> {
    let c = &map.config;
    let [nx, ny] = c.grid;
    let title = format!(
        "Noise floor: preset {}, source {}, learner {} ({} learning throws), {} throws per goal, seed {}",
        c.preset, c.source, c.learner, c.learning_throws, c.throws, c.seed
    );
    // Cell size along an axis, mm: the grid spacing, or the region's width (10 mm if 0)
    // for a single point.
    let cell = |r: [f64; 2], n: usize| {
        let w = (r[1] - r[0]) * 1e3;
        if n > 1 {
            w / (n - 1) as f64
        } else if w > 0.0 {
            w
        } else {
            10.0
        }
    };
    let (dx, dy) = (cell(c.region.x, nx), cell(c.region.y, ny));
    let centre = |r: [f64; 2], n: usize| {
        if n > 1 {
            r[0] * 1e3
        } else {
            0.5 * (r[0] + r[1]) * 1e3
        }
    };
    let (x0, y0) = (centre(c.region.x, nx), centre(c.region.y, ny));
    let x_range = x0 - dx / 2.0..x0 + dx * (nx as f64 - 0.5);
    let y_range = y0 - dy / 2.0..y0 + dy * (ny as f64 - 0.5);
    let size = (1500u32, 560u32);
    // Label font: fits four characters into a cell of the ~420 × 440 px plot area.
    let cell_px = (420.0 / nx as f64).min(2.8 * 440.0 / ny as f64);
    let font = (cell_px / 2.8).clamp(6.0, 14.0);
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, size).into_drawing_area();
        root.fill(&WHITE).map_err(fe)?;
        let body = root.titled(&title, ("sans-serif", 20)).map_err(fe)?;
        let panels = body.split_evenly((1, 3));
        for (area, panel) in panels.iter().zip(floor_panels(map)) {
            let mut chart = linear_chart(
                area,
                &panel.caption,
                x_range.clone(),
                y_range.clone(),
                ("goal x [mm]", "goal y [mm]"),
            )?;
            let (lo, hi) = panel.range;
            for (p, (v, label)) in map
                .points
                .iter()
                .zip(panel.values.iter().zip(&panel.labels))
            {
                let (cx, cy) = (p.goal[0] * 1e3, p.goal[1] * 1e3);
                let colour = viridis((v - lo) / (hi - lo));
                let corners = [
                    (cx - dx / 2.0, cy - dy / 2.0),
                    (cx + dx / 2.0, cy + dy / 2.0),
                ];
                chart
                    .draw_series([
                        Rectangle::new(corners, colour.filled()),
                        Rectangle::new(corners, WHITE.stroke_width(1)),
                    ])
                    .map_err(fe)?;
                let luminance = 0.299 * f64::from(colour.0)
                    + 0.587 * f64::from(colour.1)
                    + 0.114 * f64::from(colour.2);
                let ink = if luminance > 140.0 { BLACK } else { WHITE };
                let style = TextStyle::from(("sans-serif", font).into_font())
                    .pos(Pos::new(HPos::Center, VPos::Center))
                    .color(&ink);
                chart
                    .draw_series([Text::new(label.clone(), (cx, cy), style)])
                    .map_err(fe)?;
            }
        }
        root.present().map_err(fe)?;
    }
    Ok(out)
}
