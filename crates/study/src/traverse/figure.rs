//! The traverse figure (PNG and SVG): for each record, the course's elevation profile with
//! the stretches coloured by what the robot did there (walk, lie down, slide, stand up), and
//! under them the cumulative joint energy of every record against the surface path.

use std::path::Path;

use glissade_model::Course;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::StudyError;
use crate::figures::{FONT, register_font, write_figure};
use crate::traverse::record::TraverseRecord;

const WIDTH: u32 = 1100;
const PROFILE_ROW: u32 = 150;
const ENERGY_PANEL: u32 = 360;

fn activity_colour(activity: &str) -> RGBColor {
    match activity {
        "walk" => RGBColor(31, 119, 180),
        "slide" => RGBColor(214, 39, 40),
        "lie-down" => RGBColor(255, 127, 14),
        _ => RGBColor(44, 160, 44),
    }
}

fn label(record: &TraverseRecord) -> String {
    let outcome = match record.cot {
        Some(cot) => format!("{:.0} J, CoT {cot:.2}", record.energy_j),
        None => format!("{} ({:.0} J)", record.status.label(), record.energy_j),
    };
    format!(
        "{} at mu_s {}: {outcome}",
        record.policy.label(),
        record.mu_s
    )
}

/// Long on purpose: one chart per record row, then the energy panel, drawn in order.
fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    course: &Course,
    records: &[TraverseRecord],
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |err: DrawingAreaErrorKind<DB::ErrorType>| format!("{err:?}");
    root.fill(&WHITE).map_err(e)?;
    let rows = records.len() as u32;
    let (profiles, energy) = root.split_vertically(PROFILE_ROW * rows);
    let samples: Vec<(f64, f64, f64)> = course
        .sample_arclengths(1e-3)
        .into_iter()
        .map(|s| {
            let p = course.at(s).position;
            (s, p.x, p.z)
        })
        .collect();
    let (x_max, z_min) = samples
        .iter()
        .fold((0.0f64, 0.0f64), |(x, z), p| (x.max(p.1), z.min(p.2)));
    let at = |s: f64| {
        let p = course.at(s).position;
        (p.x, p.z)
    };
    for (row, record) in profiles
        .split_evenly((records.len(), 1))
        .into_iter()
        .zip(records)
    {
        let mut chart = ChartBuilder::on(&row)
            .caption(label(record), (FONT, 16))
            .margin(8)
            .x_label_area_size(28)
            .y_label_area_size(60)
            .build_cartesian_2d(-0.2..(x_max + 0.2), (z_min - 0.3)..0.5)
            .map_err(e)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("horizontal distance (m)")
            .y_desc("height (m)")
            .axis_desc_style((FONT, 13))
            .label_style((FONT, 11))
            .draw()
            .map_err(e)?;
        chart
            .draw_series(LineSeries::new(
                samples.iter().map(|p| (p.1, p.2)),
                RGBColor(160, 160, 160).stroke_width(6),
            ))
            .map_err(e)?;
        for entry in &record.timeline {
            let colour = activity_colour(&entry.activity);
            let n = 40;
            let points = (0..=n)
                .map(|k| at(entry.start_m + (entry.end_m - entry.start_m) * k as f64 / n as f64));
            chart
                .draw_series(LineSeries::new(points, colour.stroke_width(6)))
                .map_err(e)?;
        }
        if let Some(last) = record.energy_profile.last() {
            chart
                .draw_series(std::iter::once(Cross::new(
                    at(last.arclength_m),
                    6,
                    BLACK.stroke_width(2),
                )))
                .map_err(e)?;
        }
        for activity in ["walk", "lie-down", "slide", "stand-up"] {
            let colour = activity_colour(activity);
            chart
                .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())
                .map_err(e)?
                .label(activity)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(6))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font((FONT, 11))
            .background_style(WHITE.mix(0.8))
            .draw()
            .map_err(e)?;
    }
    let e_max = records
        .iter()
        .flat_map(|r| r.energy_profile.iter().map(|s| s.energy_j))
        .fold(1.0f64, f64::max);
    let mut chart = ChartBuilder::on(&energy)
        .caption("cumulative joint energy along the path", (FONT, 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..course.length(), 0.0..(1.05 * e_max))
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("distance along the surface (m)")
        .y_desc("energy (J)")
        .axis_desc_style((FONT, 14))
        .label_style((FONT, 12))
        .draw()
        .map_err(e)?;
    for (i, record) in records.iter().enumerate() {
        let colour = Palette99::pick(i).to_rgba();
        chart
            .draw_series(LineSeries::new(
                record
                    .energy_profile
                    .iter()
                    .map(|s| (s.arclength_m, s.energy_j)),
                colour.stroke_width(2),
            ))
            .map_err(e)?
            .label(format!("{} (mu_s {})", record.policy.label(), record.mu_s))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .label_font((FONT, 12))
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(e)?;
    root.present().map_err(e)
}

/// Draws the figure of `records` on `course` to `png` and, next to it, the same as SVG;
/// each is written to a temporary file first and renamed into place.
pub fn draw_traverse_figure(
    png: &Path,
    course: &Course,
    records: &[TraverseRecord],
) -> Result<(), StudyError> {
    register_font()?;
    if records.is_empty() {
        return Err(StudyError::Output {
            what: "traverse figure".into(),
            message: "no traverse to draw".into(),
        });
    }
    let size = (WIDTH, PROFILE_ROW * records.len() as u32 + ENERGY_PANEL);
    write_figure(&png.with_extension("png"), |tmp| {
        draw(
            BitMapBackend::new(tmp, size).into_drawing_area(),
            course,
            records,
        )
    })?;
    write_figure(&png.with_extension("svg"), |tmp| {
        draw(
            SVGBackend::new(tmp, size).into_drawing_area(),
            course,
            records,
        )
    })
}
