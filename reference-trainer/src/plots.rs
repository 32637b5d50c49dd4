//! The figures: learning curves and the 2D heat map of the test grid (paper Fig. 9),
//! each as PNG and SVG.

use crate::eval::EvalRecord;
use crate::trainer::EpochRecord;
use plotters::prelude::*;
use plotters::style::colors::colormaps::ViridisRGB;
use plotters::style::{FontStyle, register_font};
use std::path::Path;
use std::sync::Once;

type PlotResult = Result<(), String>;

fn fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // DejaVu Sans ships in assets/ with its licence.
        let _ = register_font("sans-serif", FontStyle::Normal, include_bytes!("../assets/DejaVuSans.ttf"));
    });
}

fn err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// Renders the same generic drawing `$draw(area)` to `stem.png` and `stem.svg`.
macro_rules! render {
    ($stem:expr, $size:expr, $draw:expr) => {{
        fonts();
        let stem: &Path = $stem;
        $draw(BitMapBackend::new(&stem.with_extension("png"), $size).into_drawing_area())?;
        $draw(SVGBackend::new(&stem.with_extension("svg"), $size).into_drawing_area())
    }};
}

/// Mean pre- and post-adaptation return per epoch.
pub fn learning_curve(epochs: &[EpochRecord], title: &str, stem: &Path) -> PlotResult {
    fn draw<DB: DrawingBackend>(area: DrawingArea<DB, plotters::coord::Shift>, epochs: &[EpochRecord], title: &str) -> PlotResult
    where
        DB::ErrorType: 'static,
    {
        area.fill(&WHITE).map_err(err)?;
        let (lo, hi) = epochs.iter().flat_map(|e| [e.mean_pre, e.mean_post]).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
        let pad = 0.05 * (hi - lo).max(1.0);
        let last = epochs.last().map_or(1, |e| e.epoch + 1);
        let mut chart = ChartBuilder::on(&area)
            .caption(title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(0u32..last, (lo - pad)..(hi + pad))
            .map_err(err)?;
        chart.configure_mesh().x_desc("epoch").y_desc("mean return").label_style(("sans-serif", 14)).draw().map_err(err)?;
        for (label, color, f) in [
            ("before adaptation", RGBColor(120, 120, 120), (|e: &EpochRecord| e.mean_pre) as fn(&EpochRecord) -> f64),
            ("after adaptation", RGBColor(31, 119, 180), |e: &EpochRecord| e.mean_post),
        ] {
            chart
                .draw_series(LineSeries::new(epochs.iter().map(|e| (e.epoch, f(e))), color.stroke_width(2)))
                .map_err(err)?
                .label(label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
        }
        chart.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).position(SeriesLabelPosition::LowerRight).label_font(("sans-serif", 14)).draw().map_err(err)?;
        area.present().map_err(err)
    }
    render!(stem, (900, 520), |a| draw(a, epochs, title))
}

/// Post-adaptation score over the 2D test grid, training box outlined (Fig. 9).
pub fn navigation_heatmap(records: &[EvalRecord], half_width: f64, title: &str, stem: &Path) -> PlotResult {
    fn draw<DB: DrawingBackend>(area: DrawingArea<DB, plotters::coord::Shift>, records: &[EvalRecord], half_width: f64, title: &str) -> PlotResult
    where
        DB::ErrorType: 'static,
    {
        area.fill(&WHITE).map_err(err)?;
        let (main, bar) = area.split_horizontally(560);
        let (lo, hi) = records.iter().map(|r| r.post).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
        let span = (hi - lo).max(1e-9);
        let cell = 0.125;
        let mut chart = ChartBuilder::on(&main)
            .caption(title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(44)
            .build_cartesian_2d(-3.0 - cell..3.0 + cell, -3.0 - cell..3.0 + cell)
            .map_err(err)?;
        chart.configure_mesh().disable_mesh().x_desc("goal x").y_desc("goal y").label_style(("sans-serif", 14)).draw().map_err(err)?;
        chart
            .draw_series(records.iter().map(|r| {
                let color = ViridisRGB::get_color_normalized(r.post, lo, hi);
                Rectangle::new([(r.task_x - cell, r.task_y - cell), (r.task_x + cell, r.task_y + cell)], color.filled())
            }))
            .map_err(err)?;
        let box_corners = [(-half_width, -half_width), (half_width, -half_width), (half_width, half_width), (-half_width, half_width), (-half_width, -half_width)];
        chart.draw_series(std::iter::once(PathElement::new(box_corners.to_vec(), RGBColor(0, 200, 0).stroke_width(3)))).map_err(err)?;
        let mut legend = ChartBuilder::on(&bar)
            .margin_top(52)
            .margin_bottom(48)
            .margin_right(60)
            .y_label_area_size(0)
            .right_y_label_area_size(56)
            .build_cartesian_2d(0.0..1.0, lo..hi)
            .map_err(err)?;
        legend.configure_mesh().disable_mesh().disable_x_axis().y_desc("score after adaptation").label_style(("sans-serif", 13)).draw().map_err(err)?;
        legend
            .draw_series((0..100).map(|k| {
                let (a, b) = (lo + span * k as f64 / 100.0, lo + span * (k + 1) as f64 / 100.0);
                Rectangle::new([(0.0, a), (1.0, b)], ViridisRGB::get_color_normalized(a, lo, hi).filled())
            }))
            .map_err(err)?;
        area.present().map_err(err)
    }
    render!(stem, (720, 600), |a| draw(a, records, half_width, title))
}

/// Several runs' post-adaptation curves on one chart.
pub fn compare_curves(series: &[(String, Vec<EpochRecord>)], title: &str, stem: &Path) -> PlotResult {
    fn draw<DB: DrawingBackend>(area: DrawingArea<DB, plotters::coord::Shift>, series: &[(String, Vec<EpochRecord>)], title: &str) -> PlotResult
    where
        DB::ErrorType: 'static,
    {
        area.fill(&WHITE).map_err(err)?;
        let all = series.iter().flat_map(|(_, e)| e.iter().map(|r| r.mean_post));
        let (lo, hi) = all.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
        let pad = 0.05 * (hi - lo).max(1.0);
        let last = series.iter().flat_map(|(_, e)| e.last().map(|r| r.epoch + 1)).max().unwrap_or(1);
        let mut chart = ChartBuilder::on(&area)
            .caption(title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(0u32..last, (lo - pad)..(hi + pad))
            .map_err(err)?;
        chart.configure_mesh().x_desc("epoch").y_desc("mean return after adaptation").label_style(("sans-serif", 14)).draw().map_err(err)?;
        for (i, (label, epochs)) in series.iter().enumerate() {
            let color = Palette99::pick(i).to_rgba();
            chart
                .draw_series(LineSeries::new(epochs.iter().map(|e| (e.epoch, e.mean_post)), color.stroke_width(2)))
                .map_err(err)?
                .label(label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
        }
        chart.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).position(SeriesLabelPosition::LowerRight).label_font(("sans-serif", 14)).draw().map_err(err)?;
        area.present().map_err(err)
    }
    render!(stem, (900, 520), |a| draw(a, series, title))
}
