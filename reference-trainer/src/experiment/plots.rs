//! The figures: learning curves and the 2D heat map of the test grid (paper Fig. 9),
//! each as PNG and SVG.

use crate::error::{Error, Result};
use crate::experiment::metrics::{CurvePoint, SeedBand};
use crate::train::eval::EvalRecord;
use crate::train::state::{EpochRecord, TaskRecord};
use plotters::prelude::*;
use plotters::style::colors::colormaps::ViridisRGB;
use plotters::style::{FontStyle, register_font};
use rmrl_gts_core::Space;
use std::path::{Path, PathBuf};
use std::sync::Once;

/// `Error::Plot` of a formatted message.
macro_rules! plot {
    ($($arg:tt)*) => { Error::Plot(format!($($arg)*)) };
}

type PlotResult = Result<()>;

fn fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // DejaVu Sans ships in assets/ with its licence.
        let _ = register_font("sans-serif", FontStyle::Normal, include_bytes!("../../assets/DejaVuSans.ttf"));
    });
}

fn err<E: std::fmt::Display>(e: E) -> Error {
    Error::Plot(e.to_string())
}

/// "1 seed", "5 seeds": how a figure names the seeds behind a curve.
pub fn seeds(n: usize) -> String {
    format!("{n} seed{}", if n == 1 { "" } else { "s" })
}

/// The file `stem.ext`. `Path::with_extension` would cut a stem at its last dot
/// ("scores_L0.5_200" into "scores_L0.png").
pub fn figure_file(stem: &Path, ext: &str) -> PathBuf {
    let mut name = stem.as_os_str().to_owned();
    name.push(".");
    name.push(ext);
    PathBuf::from(name)
}

/// Renders the same generic drawing `$draw(area)` to `stem.png` and `stem.svg`.
macro_rules! render {
    ($stem:expr, $size:expr, $draw:expr) => {{
        fonts();
        let stem: &Path = $stem;
        // Every error names the figure file it was drawing or writing.
        let (png, svg) = (figure_file(stem, "png"), figure_file(stem, "svg"));
        $draw(BitMapBackend::new(&png, $size).into_drawing_area()).map_err(|e| plot!("{}: {e}", png.display()))?;
        $draw(SVGBackend::new(&svg, $size).into_drawing_area()).map_err(|e| plot!("{}: {e}", svg.display()))
    }};
}

/// The smallest and largest of some values, which must be finite and at least
/// one: plotters loops forever on an empty or non-finite axis range.
fn range(values: impl Iterator<Item = f64>) -> Result<(f64, f64)> {
    let mut span: Option<(f64, f64)> = None;
    for x in values {
        if !x.is_finite() {
            return Err(plot!("a value to plot is not finite ({x})"));
        }
        span = Some(span.map_or((x, x), |(lo, hi)| (lo.min(x), hi.max(x))));
    }
    span.ok_or_else(|| Error::Plot("no rows to plot".into()))
}

/// Post-adaptation score over the 2D test grid, training box outlined (Fig. 9).
pub fn navigation_heatmap(records: &[EvalRecord], half_width: f64, title: &str, stem: &Path) -> PlotResult {
    fn draw<DB: DrawingBackend>(
        area: DrawingArea<DB, plotters::coord::Shift>,
        records: &[EvalRecord],
        half_width: f64,
        title: &str,
    ) -> PlotResult
    where
        DB::ErrorType: 'static,
    {
        area.fill(&WHITE).map_err(err)?;
        let (main, bar) = area.split_horizontally(560);
        let (lo, hi) = range(records.iter().map(|r| r.post))?;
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
        let box_corners = [
            (-half_width, -half_width),
            (half_width, -half_width),
            (half_width, half_width),
            (-half_width, half_width),
            (-half_width, -half_width),
        ];
        chart.draw_series(std::iter::once(PathElement::new(box_corners.to_vec(), RGBColor(0, 200, 0).stroke_width(3)))).map_err(err)?;
        colour_bar(&bar, lo, hi, "score after adaptation")?;
        area.present().map_err(err)
    }
    render!(stem, (720, 600), |a| draw(a, records, half_width, title))
}

/// A vertical viridis colour bar for values in [lo, hi].
fn colour_bar<DB: DrawingBackend>(area: &DrawingArea<DB, plotters::coord::Shift>, lo: f64, hi: f64, label: &str) -> PlotResult
where
    DB::ErrorType: 'static,
{
    let span = (hi - lo).max(1e-9);
    let mut bar = ChartBuilder::on(area)
        .margin_top(52)
        .margin_bottom(48)
        .margin_right(60)
        .y_label_area_size(0)
        .right_y_label_area_size(56)
        .build_cartesian_2d(0.0..1.0, lo..lo + span)
        .map_err(err)?;
    bar.configure_mesh().disable_mesh().disable_x_axis().y_desc(label).label_style(("sans-serif", 13)).draw().map_err(err)?;
    bar.draw_series((0..100).map(|k| {
        let (a, b) = (lo + span * k as f64 / 100.0, lo + span * (k + 1) as f64 / 100.0);
        Rectangle::new([(0.0, a), (1.0, b)], ViridisRGB::get_color_normalized(a, lo, hi).filled())
    }))
    .map_err(err)?;
    Ok(())
}

/// One labelled line of a chart.
struct Line {
    label: String,
    color: RGBColor,
    points: Vec<(f64, f64)>,
    /// Dashed, for a second strategy where colour already tells the tasks apart.
    dashed: bool,
}

impl Line {
    /// A solid line: every chart's but Fig. 9's.
    fn solid(label: impl Into<String>, color: RGBColor, points: Vec<(f64, f64)>) -> Line {
        Line { label: label.into(), color, points, dashed: false }
    }
}

/// A shaded band of y over x (min and max over seeds): (x, low, high) points.
struct Band {
    color: RGBColor,
    points: Vec<(f64, f64, f64)>,
}

/// A chart of lines, optionally with a shaded band of x (a training range)
/// and bands of y around the lines.
struct LineChart<'a> {
    title: &'a str,
    x_desc: &'a str,
    y_desc: &'a str,
    lines: Vec<Line>,
    shade_x: Option<(f64, f64)>,
    bands: Vec<Band>,
    legend: SeriesLabelPosition,
    /// A dot at every point, and room around the x range: for lines of a few
    /// points (Fig. 9's N_epoch), of which one alone would not show.
    markers: bool,
    /// An x range the axis covers even where no point is yet (Fig. 9's planned
    /// N_epoch, while a campaign is partial).
    x_span: Option<(f64, f64)>,
}

impl<'a> LineChart<'a> {
    /// A chart of plain lines: no shaded range, no bands, no markers.
    fn new(title: &'a str, x_desc: &'a str, y_desc: &'a str, lines: Vec<Line>, legend: SeriesLabelPosition) -> LineChart<'a> {
        LineChart { title, x_desc, y_desc, lines, shade_x: None, bands: Vec::new(), legend, markers: false, x_span: None }
    }

    /// The training range `[a, b]` of x, shaded.
    fn shaded(self, range: (f64, f64)) -> LineChart<'a> {
        LineChart { shade_x: Some(range), ..self }
    }

    /// Bands of y around the lines (the seeds' range).
    fn with_bands(self, bands: Vec<Band>) -> LineChart<'a> {
        LineChart { bands, ..self }
    }

    /// A dot at every point and an x axis covering at least `span`: for lines
    /// of a few points (Fig. 9's N_epoch).
    fn with_markers_over(self, span: (f64, f64)) -> LineChart<'a> {
        LineChart { markers: true, x_span: Some(span), ..self }
    }

    /// Writes the chart as `stem.png` and `stem.svg`, 900 × 520.
    fn render(&self, stem: &Path) -> PlotResult {
        render!(stem, (900, 520), |a| draw_lines(a, self))
    }
}

const GREY: RGBColor = RGBColor(120, 120, 120);
const BLUE: RGBColor = RGBColor(31, 119, 180);

fn draw_lines<DB: DrawingBackend>(area: DrawingArea<DB, plotters::coord::Shift>, c: &LineChart<'_>) -> PlotResult
where
    DB::ErrorType: 'static,
{
    area.fill(&WHITE).map_err(err)?;
    let band = c.bands.iter().flat_map(|b| b.points.iter().flat_map(|&(x, lo, hi)| [(x, lo), (x, hi)]));
    let points = || c.lines.iter().flat_map(|l| l.points.iter().copied()).chain(band.clone());
    let (x_lo, x_hi) = range(points().map(|(x, _)| x).chain(c.x_span.into_iter().flat_map(|(a, b)| [a, b])))?;
    let x_pad = if c.markers { 0.08 * (x_hi - x_lo).max(x_hi.abs().max(1.0)) } else { 0.0 };
    let (x_lo, x_hi) = (x_lo - x_pad, x_hi + x_pad);
    let (lo, hi) = range(points().map(|(_, y)| y))?;
    let pad = 0.05 * (hi - lo).max(1.0);
    let (y_lo, y_hi) = (lo - pad, hi + pad);
    let mut chart = ChartBuilder::on(&area)
        .caption(c.title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x_lo..x_hi.max(x_lo + 1.0), y_lo..y_hi)
        .map_err(err)?;
    chart.configure_mesh().x_desc(c.x_desc).y_desc(c.y_desc).label_style(("sans-serif", 14)).draw().map_err(err)?;
    if let Some((a, b)) = c.shade_x {
        let shade = RGBColor(0, 200, 0).mix(0.08);
        chart
            .draw_series(std::iter::once(Rectangle::new([(a, y_lo), (b, y_hi)], shade.filled())))
            .map_err(err)?
            .label("training range")
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 20, y + 6)], RGBColor(0, 200, 0).mix(0.25).filled()));
    }
    for band in &c.bands {
        let outline: Vec<(f64, f64)> =
            band.points.iter().map(|&(x, lo, _)| (x, lo)).chain(band.points.iter().rev().map(|&(x, _, hi)| (x, hi))).collect();
        chart.draw_series(std::iter::once(Polygon::new(outline, band.color.mix(0.2).filled()))).map_err(err)?;
    }
    for line in &c.lines {
        let color = line.color;
        if c.markers {
            // Hollow dots for dashed lines: told apart where a line has one point.
            let dot = if line.dashed { color.stroke_width(2) } else { color.filled() };
            chart.draw_series(line.points.iter().map(|&p| Circle::new(p, 4, dot))).map_err(err)?;
        }
        let points = line.points.iter().copied();
        let drawn = if line.dashed {
            chart.draw_series(DashedLineSeries::new(points, 8, 5, color.stroke_width(2)))
        } else {
            chart.draw_series(LineSeries::new(points, color.stroke_width(2)))
        };
        // The legend's sample in two strokes, with a gap between them when dashed.
        let (first_end, second_start) = if line.dashed { (8, 12) } else { (10, 10) };
        drawn.map_err(err)?.label(line.label.as_str()).legend(move |(x, y)| {
            EmptyElement::at((x, y))
                + PathElement::new(vec![(0, 0), (first_end, 0)], color.stroke_width(2))
                + PathElement::new(vec![(second_start, 0), (20, 0)], color.stroke_width(2))
        });
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(c.legend.clone())
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(err)?;
    area.present().map_err(err)
}

/// Mean pre- and post-adaptation return per epoch.
pub fn learning_curve(epochs: &[EpochRecord], title: &str, stem: &Path) -> PlotResult {
    let line = |label: &str, color, f: fn(&EpochRecord) -> f64| {
        Line::solid(label, color, epochs.iter().map(|e| (f64::from(e.epoch), f(e))).collect())
    };
    let lines = vec![line("before adaptation", GREY, |e| e.mean_pre), line("after adaptation", BLUE, |e| e.mean_post)];
    LineChart::new(title, "epoch", "mean return", lines, SeriesLabelPosition::LowerRight).render(stem)
}

/// Several runs' post-adaptation curves on one chart.
pub fn compare_curves(series: &[(String, Vec<EpochRecord>)], title: &str, stem: &Path) -> PlotResult {
    let lines = series
        .iter()
        .enumerate()
        .map(|(i, (label, epochs))| {
            Line::solid(label.clone(), series_color(i), epochs.iter().map(|e| (f64::from(e.epoch), e.mean_post)).collect())
        })
        .collect();
    LineChart::new(title, "epoch", "mean return after adaptation", lines, SeriesLabelPosition::LowerRight).render(stem)
}

/// Score per target velocity, before and after adaptation, training range shaded.
pub fn velocity_scores(records: &[EvalRecord], top: f64, title: &str, stem: &Path) -> PlotResult {
    let line =
        |label: &str, color, f: fn(&EvalRecord) -> f64| Line::solid(label, color, records.iter().map(|r| (r.task_x, f(r))).collect());
    let lines = vec![line("before adaptation", GREY, |r| r.pre), line("after adaptation", BLUE, |r| r.post)];
    LineChart::new(title, "target velocity", "score (mean return)", lines, SeriesLabelPosition::UpperRight).shaded((0.0, top)).render(stem)
}

/// Mean score per target velocity over seeds, with the seeds' min–max band.
pub fn velocity_band(band: &[SeedBand], top: f64, title: &str, stem: &Path) -> PlotResult {
    let lines = vec![
        Line::solid("mean before adaptation", GREY, band.iter().map(|b| (b.task_x, b.pre)).collect()),
        Line::solid("mean after adaptation (band: the seeds' range)", BLUE, band.iter().map(|b| (b.task_x, b.post)).collect()),
    ];
    let bands = vec![Band { color: BLUE, points: band.iter().map(|b| (b.task_x, b.post_min, b.post_max)).collect() }];
    LineChart::new(title, "target velocity", "score (mean return)", lines, SeriesLabelPosition::UpperRight)
        .shaded((0.0, top))
        .with_bands(bands)
        .render(stem)
}

/// Okabe and Ito's colour-blind-safe palette without its yellow, too pale on white:
/// vermillion, bluish green, reddish purple, blue, orange, sky blue, black.
const SERIES: [RGBColor; 7] = [
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(0, 114, 178),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
];

/// The colour of the `i`-th of several series: [`SERIES`], then plotters' palette.
fn series_color(i: usize) -> RGBColor {
    SERIES.get(i).copied().unwrap_or_else(|| {
        let (r, g, b) = Palette99::pick(i).rgb();
        RGBColor(r, g, b)
    })
}

/// Several arms' seed-mean post-adaptation score against task difficulty, each
/// with its seeds' min–max band, training range shaded (the paper's Figs. 6–8).
pub fn score_curves(series: &[(String, Vec<CurvePoint>)], x_desc: &str, shade_x: (f64, f64), title: &str, stem: &Path) -> PlotResult {
    let mut lines = Vec::new();
    let mut bands = Vec::new();
    for (i, (label, curve)) in series.iter().enumerate() {
        let color = series_color(i);
        lines.push(Line::solid(label.clone(), color, curve.iter().map(|p| (p.difficulty, p.post)).collect()));
        bands.push(Band { color, points: curve.iter().map(|p| (p.difficulty, p.post_min, p.post_max)).collect() });
    }
    LineChart::new(title, x_desc, "score after adaptation", lines, SeriesLabelPosition::UpperRight)
        .shaded(shade_x)
        .with_bands(bands)
        .render(stem)
}

/// One arm's training curve: its label and (epoch, seed mean, seed min, seed max) points.
pub type TrainingCurve = (String, Vec<(f64, f64, f64, f64)>);

/// Arms' training curves, each a line with its band of seeds.
pub fn training_curves(series: &[TrainingCurve], title: &str, stem: &Path) -> PlotResult {
    band_curves(series, "training return after adaptation", SeriesLabelPosition::LowerRight, title, stem)
}

/// Per arm, the running count of epochs whose p = 0 fell on never-sampled bins
/// only, against the epoch: seed mean, with the seeds' range as a band.
pub fn overshoot_curves(series: &[TrainingCurve], title: &str, stem: &Path) -> PlotResult {
    band_curves(series, "epochs so far with p = 0 on never-sampled bins only", SeriesLabelPosition::UpperLeft, title, stem)
}

fn band_curves(series: &[TrainingCurve], y_desc: &str, legend: SeriesLabelPosition, title: &str, stem: &Path) -> PlotResult {
    let mut lines = Vec::new();
    let mut bands = Vec::new();
    for (i, (label, points)) in series.iter().enumerate() {
        let color = series_color(i);
        lines.push(Line::solid(label.clone(), color, points.iter().map(|p| (p.0, p.1)).collect()));
        bands.push(Band { color, points: points.iter().map(|p| (p.0, p.2, p.3)).collect() });
    }
    LineChart::new(title, "epoch", y_desc, lines, legend).with_bands(bands).render(stem)
}

/// One strategy's seed-mean score at one task against N_epoch: (N_epoch, score) points.
pub struct EpochSeries {
    pub strategy: String,
    pub task: f64,
    pub points: Vec<(f64, f64)>,
    /// The seeds behind each point, in `points` order.
    pub seeds: Vec<usize>,
}

/// "5 seeds" when every point has as many, else "seeds 5/1 at N_epoch 200/600".
fn seeds_at(s: &EpochSeries) -> String {
    if s.seeds.windows(2).all(|w| w[0] == w[1]) {
        return seeds(s.seeds.first().copied().unwrap_or(0));
    }
    let join = |v: Vec<String>| v.join("/");
    format!(
        "seeds {} at N_epoch {}",
        join(s.seeds.iter().map(usize::to_string).collect()),
        join(s.points.iter().map(|p| p.0.to_string()).collect())
    )
}

/// Seed-mean scores at fixed tasks against N_epoch, one line per strategy and
/// task (the paper's Fig. 9): a colour per task, solid for the first strategy
/// and dashed for the others, so a task's strategies sit side by side. The x
/// axis spans `planned`, the N_epoch range of the plan's arms, also while some
/// are not run yet.
pub fn scores_against_epochs(series: &[EpochSeries], planned: (f64, f64), title: &str, stem: &Path) -> PlotResult {
    let (mut tasks, mut strategies): (Vec<f64>, Vec<&str>) = (Vec::new(), Vec::new());
    for s in series {
        if !tasks.contains(&s.task) {
            tasks.push(s.task);
        }
        if !strategies.contains(&s.strategy.as_str()) {
            strategies.push(&s.strategy);
        }
    }
    let lines = series
        .iter()
        .map(|s| Line {
            label: format!("{}, at {} ({})", s.strategy, s.task, seeds_at(s)),
            color: series_color(tasks.iter().position(|&t| t == s.task).expect("listed above")),
            points: s.points.clone(),
            dashed: strategies[0] != s.strategy,
        })
        .collect();
    LineChart::new(title, "N_epoch", "score after adaptation", lines, SeriesLabelPosition::MiddleRight)
        .with_markers_over(planned)
        .render(stem)
}

/// Every training task of a run: epoch against the task's difficulty in the
/// engine's space (the velocity itself, or max(|x|, |y|) for 2D tasks),
/// coloured by the post-adaptation score (the paper's Fig. 5).
pub fn training_samples(records: &[TaskRecord], space: &Space, title: &str, stem: &Path) -> PlotResult {
    fn draw<DB: DrawingBackend>(
        area: DrawingArea<DB, plotters::coord::Shift>,
        records: &[TaskRecord],
        space: &Space,
        title: &str,
    ) -> PlotResult
    where
        DB::ErrorType: 'static,
    {
        area.fill(&WHITE).map_err(err)?;
        let (main, bar) = area.split_horizontally(780);
        let y_of = |r: &TaskRecord| space.difficulty([r.task_x, r.task_y, r.task_z.unwrap_or(0.0)]);
        let (lo, hi) = range(records.iter().map(|r| r.post))?;
        let y_max = records.iter().map(y_of).fold(0.0, f64::max);
        let last = records.iter().map(|r| r.epoch).max().unwrap_or(0) + 1;
        let mut chart = ChartBuilder::on(&main)
            .caption(title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..f64::from(last), 0.0..y_max * 1.02)
            .map_err(err)?;
        let y_desc = if space.dim() == 2 { "task difficulty max(|x|, |y|)" } else { "target velocity" };
        chart.configure_mesh().x_desc("epoch").y_desc(y_desc).label_style(("sans-serif", 14)).draw().map_err(err)?;
        chart
            .draw_series(
                records
                    .iter()
                    .map(|r| Circle::new((f64::from(r.epoch), y_of(r)), 3, ViridisRGB::get_color_normalized(r.post, lo, hi).filled())),
            )
            .map_err(err)?;
        colour_bar(&bar, lo, hi, "score after adaptation")?;
        area.present().map_err(err)
    }
    render!(stem, (940, 520), |a| draw(a, records, space, title))
}
