//! `glissade plot`: the study's figures, PNG and SVG, readable on their own (axes with units,
//! legend, 95 % error bars from the repetitions). Text uses DejaVu Sans from the `dejavu`
//! crate, so no system font is needed.

use std::path::Path;
use std::sync::Once;

use glissade_cot::crossing::Verdict;
use glissade_model::{Mode, RunSetup, TerrainKind};
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::analysis::Analysis;
use crate::error::StudyError;

pub(crate) const FONT: &str = "sans-serif";
const SIZE: (u32, u32) = (960, 640);
static REGISTER_FONT: Once = Once::new();

/// One curve: label and (slope, mean, 95 % half width) points.
struct Curve {
    label: String,
    points: Vec<(f64, f64, f64)>,
}

/// What one figure shows.
struct Figure {
    title: String,
    y_label: &'static str,
    curves: Vec<Curve>,
    zero_line: bool,
    /// Vertical marks: (angle, curve index).
    marks: Vec<(f64, usize)>,
    /// Where the legend goes (out of the curves' way).
    legend: SeriesLabelPosition,
}

pub(crate) fn register_font() -> Result<(), StudyError> {
    let mut result = Ok(());
    REGISTER_FONT.call_once(|| {
        result = plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular())
            .map_err(|_| StudyError::Output {
                what: "figures".into(),
                message: "the embedded DejaVu font could not be registered".into(),
            });
    });
    result
}

/// Long on purpose: one plotters chart (axes, curves, error bars, marks, legend) drawn in order.
fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, figure: &Figure) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |err: DrawingAreaErrorKind<DB::ErrorType>| format!("{err:?}");
    root.fill(&WHITE).map_err(e)?;
    let all: Vec<&(f64, f64, f64)> = figure.curves.iter().flat_map(|c| c.points.iter()).collect();
    let (mut x0, mut x1) = (0.0f64, 35.0f64);
    let (mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY);
    for &&(x, m, h) in &all {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(m - h);
        y1 = y1.max(m + h);
    }
    if !y0.is_finite() {
        (y0, y1) = (0.0, 1.0);
    }
    if figure.zero_line {
        y0 = y0.min(0.0);
        y1 = y1.max(0.0);
    }
    let pad = 0.08 * (y1 - y0).max(1e-3);
    let mut chart = ChartBuilder::on(&root)
        .caption(&figure.title, (FONT, 24))
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d((x0 - 1.0)..(x1 + 1.0), (y0 - pad)..(y1 + pad))
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("ramp slope (deg)")
        .y_desc(figure.y_label)
        .axis_desc_style((FONT, 18))
        .label_style((FONT, 14))
        .draw()
        .map_err(e)?;
    if figure.zero_line {
        chart
            .draw_series(LineSeries::new(
                [(x0 - 1.0, 0.0), (x1 + 1.0, 0.0)],
                BLACK.stroke_width(1),
            ))
            .map_err(e)?;
    }
    for (i, curve) in figure.curves.iter().enumerate() {
        let color = Palette99::pick(i).to_rgba();
        chart
            .draw_series(LineSeries::new(
                curve.points.iter().map(|p| (p.0, p.1)),
                color.stroke_width(2),
            ))
            .map_err(e)?
            .label(curve.label.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
        chart
            .draw_series(
                curve.points.iter().map(|&(x, m, h)| {
                    ErrorBar::new_vertical(x, m - h, m, m + h, color.filled(), 8)
                }),
            )
            .map_err(e)?;
        chart
            .draw_series(
                curve
                    .points
                    .iter()
                    .map(|&(x, m, _)| Circle::new((x, m), 4, color.filled())),
            )
            .map_err(e)?;
    }
    for &(angle, curve) in &figure.marks {
        let color = Palette99::pick(curve).to_rgba();
        chart
            .draw_series(LineSeries::new(
                [(angle, y0 - pad), (angle, y1 + pad)],
                color.stroke_width(1),
            ))
            .map_err(e)?;
        chart
            .draw_series([Text::new(
                format!("{angle:.1} deg"),
                (angle + 0.3, y1 - 0.07 * (curve as f64) * (y1 - y0)),
                (FONT, 14).into_font().color(&color),
            )])
            .map_err(e)?;
    }
    chart
        .configure_series_labels()
        .label_font((FONT, 14))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(figure.legend.clone())
        .draw()
        .map_err(e)?;
    root.present().map_err(e)?;
    Ok(())
}

fn save(out: &Path, stem: &str, figure: &Figure) -> Result<(), StudyError> {
    write_figure(&out.join(format!("{stem}.png")), |tmp| {
        draw(BitMapBackend::new(tmp, SIZE).into_drawing_area(), figure)
    })?;
    write_figure(&out.join(format!("{stem}.svg")), |tmp| {
        draw(SVGBackend::new(tmp, SIZE).into_drawing_area(), figure)
    })
}

/// Draws a figure into a temporary file beside `path` with `draw`, then renames it into
/// place: nothing half-drawn stays behind.
pub(crate) fn write_figure(
    path: &Path,
    draw: impl FnOnce(&Path) -> Result<(), String>,
) -> Result<(), StudyError> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("out");
    let tmp = path.with_extension(format!("tmp.{ext}"));
    let written = draw(&tmp)
        .map_err(StudyError::output(format!("drawing {}", path.display())))
        .and_then(|()| std::fs::rename(&tmp, path).map_err(StudyError::io(path)));
    if written.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    written
}

fn curves_by<F: Fn(&glissade_cot::stats::ConditionStats) -> Option<String>>(
    analysis: &Analysis,
    key: F,
) -> Vec<Curve> {
    let mut curves: Vec<Curve> = Vec::new();
    for c in &analysis.conditions {
        let (Some(label), Some(mean)) = (key(c), c.cot_mean) else {
            continue;
        };
        let half = c.cot_ci95_high.map_or(0.0, |h| h - mean);
        match curves.iter_mut().find(|cv| cv.label == label) {
            Some(cv) => cv.points.push((c.slope_deg, mean, half)),
            None => curves.push(Curve {
                label,
                points: vec![(c.slope_deg, mean, half)],
            }),
        }
    }
    for cv in &mut curves {
        cv.points.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    curves
}

/// Names of the figure files (without extension).
pub const FIGURES: [&str; 3] = ["walk_cot", "slide_cot", "delta_cot"];

/// What the figures of the regolith block are named: the main figures' names behind this.
pub const REGOLITH_PREFIX: &str = "regolith_";

/// Name of the granular-vs-rigid figure, drawn when the sweep has granular replays.
pub const GRANULAR_FIGURE: &str = "granular_vs_rigid_cot";

/// The walking, sliding and Delta CoT figures of the walking setup `setup` (and the sliding
/// runs on its actuators and ground), named `prefix` + [`FIGURES`].
///
/// Long on purpose: the three figures of a setup, one after the other.
fn draw_setup_figures(
    out: &Path,
    analysis: &Analysis,
    setup: RunSetup,
    prefix: &str,
) -> Result<(), StudyError> {
    let slide_setup = setup.without_walker();
    let ground = match setup.soil {
        Some(soil) if setup.terrain != TerrainKind::Rigid => {
            format!(" on {} {}", soil.label(), setup.terrain.label())
        }
        _ => String::new(),
    };
    let walk = Figure {
        title: format!(
            "Walking ({} walker, {} joints){ground}: Cost of Transport vs slope",
            setup.walker.map_or("-", |w| w.label()),
            setup.actuators
        ),
        y_label: "CoT = E / (m g d)  (-)",
        curves: curves_by(analysis, |c| {
            (c.mode == Mode::Walk && c.setup == setup).then(|| format!("v = {} m/s", c.speed_mps))
        }),
        zero_line: false,
        marks: Vec::new(),
        legend: SeriesLabelPosition::UpperLeft,
    };
    save(out, &format!("{prefix}{}", FIGURES[0]), &walk)?;
    let slide = Figure {
        title: format!(
            "Sliding ({} joints){ground}: Cost of Transport vs slope",
            setup.actuators
        ),
        y_label: "CoT = E / (m g d)  (-)",
        curves: curves_by(analysis, |c| {
            (c.mode == Mode::Slide && c.setup == slide_setup).then(|| format!("mu_s = {}", c.mu_s))
        }),
        zero_line: false,
        marks: Vec::new(),
        legend: SeriesLabelPosition::UpperRight,
    };
    save(out, &format!("{prefix}{}", FIGURES[1]), &slide)?;
    let mut marks = Vec::new();
    let curves = analysis
        .pairs
        .iter()
        .filter(|p| p.setup == setup)
        .enumerate()
        .map(|(i, p)| {
            if let Verdict::Crossings(c) = &p.verdict {
                marks.extend(c.iter().map(|x| (x.angle_deg, i)));
            }
            Curve {
                label: format!("v = {} m/s, mu_s = {}", p.speed_mps, p.mu_s),
                points: p
                    .slopes
                    .iter()
                    .zip(&p.delta)
                    .zip(&p.delta_half_width)
                    .map(|((s, d), h)| (*s, *d, *h))
                    .collect(),
            }
        })
        .collect();
    let delta = Figure {
        title: format!("Delta CoT = CoT(slide) - CoT(walk){ground}; below zero sliding is cheaper"),
        y_label: "Delta CoT  (-)",
        curves,
        zero_line: true,
        marks,
        legend: SeriesLabelPosition::LowerLeft,
    };
    save(out, &format!("{prefix}{}", FIGURES[2]), &delta)
}

/// Draws every figure of `analysis` into `out`: the main setup's, the regolith block's
/// (when the sweep has one) and the granular comparison (when it has replays).
pub fn draw_figures(out: &Path, analysis: &Analysis) -> Result<(), StudyError> {
    register_font()?;
    draw_setup_figures(out, analysis, analysis.main_setup, "")?;
    if let Some(regolith) = analysis.regolith_setup {
        draw_setup_figures(out, analysis, regolith, REGOLITH_PREFIX)?;
    }
    let granular_mu: Vec<f64> = analysis
        .conditions
        .iter()
        .filter(|c| c.mode == Mode::SlideGranular)
        .map(|c| c.mu_s)
        .collect();
    if granular_mu.is_empty() {
        return Ok(());
    }
    let versus = Figure {
        title: "Sliding on gravel (DEM replay) vs on the rigid ramp".into(),
        y_label: "CoT = E / (m g d)  (-)",
        curves: curves_by(analysis, |c| match c.mode {
            Mode::Slide
                if granular_mu.contains(&c.mu_s)
                    && c.setup == analysis.main_setup.without_walker() =>
            {
                Some(format!("rigid, mu_s = {}", c.mu_s))
            }
            Mode::SlideGranular => Some(format!("gravel, rigid-run mu_s = {}", c.mu_s)),
            _ => None,
        }),
        zero_line: false,
        marks: Vec::new(),
        legend: SeriesLabelPosition::UpperRight,
    };
    save(out, GRANULAR_FIGURE, &versus)
}
