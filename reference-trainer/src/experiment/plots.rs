//! The figures: learning curves and the 2D heat map of the test grid (paper Fig. 10),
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

/// Post-adaptation score over the 2D test grid, training box outlined (Fig. 10).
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
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("goal x")
            .y_desc("goal y")
            .x_label_formatter(&tick)
            .y_label_formatter(&tick)
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(err)?;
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
    bar.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(label)
        .y_label_formatter(&tick)
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(err)?;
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
    /// A solid line: every chart's but Fig. 8's.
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
    /// points (Fig. 8's N_epoch), of which one alone would not show.
    markers: bool,
    /// An x range the axis covers even where no point is yet (Fig. 8's planned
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
    /// of a few points (Fig. 8's N_epoch).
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
    chart
        .configure_mesh()
        .x_desc(c.x_desc)
        .y_desc(c.y_desc)
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(err)?;
    if let Some((a, b)) = c.shade_x {
        let shade = RGBColor(0, 200, 0).mix(0.08);
        chart
            .draw_series(std::iter::once(Rectangle::new([(a, y_lo), (b, y_hi)], shade.filled())))
            .map_err(err)?
            .label(TRAINING_RANGE)
            .legend(swatch(RGBColor(0, 200, 0).mix(0.25).filled()));
    }
    for (i, band) in c.bands.iter().enumerate() {
        let outline: Vec<(f64, f64)> =
            band.points.iter().map(|&(x, lo, _)| (x, lo)).chain(band.points.iter().rev().map(|&(x, _, hi)| (x, hi))).collect();
        let drawn = chart.draw_series(std::iter::once(Polygon::new(outline, band.color.mix(0.2).filled()))).map_err(err)?;
        // One legend entry says what every band is; its sample is grey, as
        // each band takes its line's colour.
        if i == 0 {
            drawn.label(SEED_BAND).legend(swatch(GREY.mix(0.3).filled()));
        }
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
    // The legend goes where it hides the least of the data, in the chart's
    // own corner where that hides none.
    let legend = legend_size(c)?;
    let (area_w, area_h) = chart.plotting_area().dim_in_pixel();
    let (area_w, area_h) = (area_w as i32, area_h as i32);
    let base = chart.plotting_area().get_base_pixel();
    let pixel = |p: (f64, f64)| {
        let (x, y) = chart.backend_coord(&p);
        (x - base.0, y - base.1)
    };
    let ink = Ink::of_chart(c, (area_w, area_h), pixel);
    let (x, y) = ink.least_covered(legend, corner(&c.legend, legend, (area_w, area_h)));
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::Coordinate(x, y))
        .margin(LEGEND_MARGIN)
        .legend_area_size(LEGEND_SAMPLE)
        .label_font(("sans-serif", LEGEND_FONT))
        .draw()
        .map_err(err)?;
    area.present().map_err(err)
}

/// The legend's sample of a shaded area (the training range, a seed band): a
/// filled swatch as wide as a line's sample.
fn swatch(style: ShapeStyle) -> impl Fn((i32, i32)) -> Rectangle<(i32, i32)> {
    move |(x, y)| Rectangle::new([(x, y - 6), (x + 20, y + 6)], style)
}

/// The legend box of a chart in pixels, as plotters lays it out: the labels'
/// text, a margin around it and a sample before each label.
fn legend_size(c: &LineChart<'_>) -> Result<(i32, i32)> {
    let font: TextStyle = ("sans-serif", LEGEND_FONT).into_font().into();
    let mut text = MultiLineText::<_, &str>::new((0, 0), &font);
    if c.shade_x.is_some() {
        text.push_line(TRAINING_RANGE);
    }
    if !c.bands.is_empty() {
        text.push_line(SEED_BAND);
    }
    c.lines.iter().for_each(|l| text.push_line(l.label.as_str()));
    let (w, h) = text.estimate_dimension().map_err(err)?;
    Ok((w + LEGEND_SAMPLE + 2 * LEGEND_MARGIN, h + 2 * LEGEND_MARGIN))
}

/// A tick label in its shortest form to four decimals: "200", "0.5", "-50",
/// where plotters writes "200.0".
fn tick(v: &f64) -> String {
    let s = format!("{v:.4}");
    let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.') } else { &s };
    if s == "-0" { "0".into() } else { s.into() }
}

/// The legend's label of the shaded training range.
const TRAINING_RANGE: &str = "training range";
/// The legend's label of the bands around the lines: each line's seeds, lowest to highest.
const SEED_BAND: &str = "band: the seeds' range (min to max)";
/// The legend's text size, margin and sample width (plotters' layout).
const LEGEND_FONT: u32 = 14;
const LEGEND_MARGIN: i32 = 10;
const LEGEND_SAMPLE: i32 = 30;
/// How much a pixel of line, and of seed band, weighs against the legend
/// covering it: a line hidden matters more than a shaded range.
const LINE_INK: u32 = 8;
const BAND_INK: u32 = 1;

/// The top-left pixel where plotters would lay out a legend box of `dim` at
/// `position` in a plotting area of `area` pixels.
fn corner(position: &SeriesLabelPosition, dim: (i32, i32), area: (i32, i32)) -> (i32, i32) {
    use SeriesLabelPosition::*;
    let x = match position {
        UpperLeft | MiddleLeft | LowerLeft => 5,
        UpperMiddle | MiddleMiddle | LowerMiddle => (area.0 - dim.0) / 2,
        UpperRight | MiddleRight | LowerRight => area.0 - dim.0 - 5,
        Coordinate(x, _) => *x,
    };
    let y = match position {
        UpperLeft | UpperMiddle | UpperRight => 5,
        MiddleLeft | MiddleMiddle | MiddleRight => (area.1 - dim.1) / 2,
        LowerLeft | LowerMiddle | LowerRight => area.1 - dim.1 - 5,
        Coordinate(_, y) => *y,
    };
    (x, y)
}

/// Where a chart's data lies, pixel by pixel of its plotting area, weighted,
/// to place the legend where it covers the least of it.
struct Ink {
    width: i32,
    height: i32,
    weight: Vec<u32>,
}

impl Ink {
    fn new(width: i32, height: i32) -> Ink {
        let (w, h) = (width.max(0), height.max(0));
        Ink { width: w, height: h, weight: vec![0; (w * h) as usize] }
    }

    /// The data of a chart, pixel by pixel: its seed bands filled, its lines
    /// (and markers) drawn; `pixel` maps a value to the plotting area's pixels.
    fn of_chart(c: &LineChart<'_>, area: (i32, i32), pixel: impl Fn((f64, f64)) -> (i32, i32)) -> Ink {
        let mut ink = Ink::new(area.0, area.1);
        for band in &c.bands {
            for pair in band.points.windows(2) {
                let ((x0, lo0, hi0), (x1, lo1, hi1)) = (pair[0], pair[1]);
                let columns = (pixel((x1, lo1)).0 - pixel((x0, lo0)).0).abs().max(1);
                for k in 0..=columns {
                    let t = f64::from(k) / f64::from(columns);
                    let x = x0 + t * (x1 - x0);
                    ink.segment(pixel((x, lo0 + t * (lo1 - lo0))), pixel((x, hi0 + t * (hi1 - hi0))), BAND_INK);
                }
            }
        }
        for line in &c.lines {
            for pair in line.points.windows(2) {
                ink.segment(pixel(pair[0]), pixel(pair[1]), LINE_INK);
            }
            if c.markers {
                line.points.iter().for_each(|&p| ink.dot(pixel(p), 4, LINE_INK));
            }
        }
        ink
    }

    /// Adds `weight` at a pixel; pixels outside the area are dropped.
    fn add(&mut self, (x, y): (i32, i32), weight: u32) {
        if (0..self.width).contains(&x) && (0..self.height).contains(&y) {
            self.weight[(y * self.width + x) as usize] += weight;
        }
    }

    /// The pixels of the segment from `a` to `b`, a pixel apart.
    fn segment(&mut self, a: (i32, i32), b: (i32, i32), weight: u32) {
        let steps = (b.0 - a.0).abs().max((b.1 - a.1).abs()).max(1);
        for k in 0..=steps {
            let t = f64::from(k) / f64::from(steps);
            let p = (f64::from(a.0) + t * f64::from(b.0 - a.0), f64::from(a.1) + t * f64::from(b.1 - a.1));
            self.add((p.0.round() as i32, p.1.round() as i32), weight);
        }
    }

    /// The pixels of a filled square of half-side `r` around `c`.
    fn dot(&mut self, c: (i32, i32), r: i32, weight: u32) {
        for dy in -r..=r {
            for dx in -r..=r {
                self.add((c.0 + dx, c.1 + dy), weight);
            }
        }
    }

    /// The top-left corner of a `dim` box inside the area, 5 pixels from its
    /// edges, that covers the least weight: `preferred` if nothing is lighter,
    /// else the lightest place on a 5-pixel grid (the nearest to `preferred`
    /// among equals). `preferred` itself where the box does not fit.
    fn least_covered(&self, dim: (i32, i32), preferred: (i32, i32)) -> (i32, i32) {
        let (max_x, max_y) = (self.width - dim.0 - 5, self.height - dim.1 - 5);
        if max_x < 5 || max_y < 5 {
            return preferred;
        }
        // Summed-area table: sum[(y, x)] is the weight above and left of (x, y).
        let stride = (self.width + 1) as usize;
        let mut sum = vec![0u64; stride * (self.height + 1) as usize];
        for y in 0..self.height as usize {
            for x in 0..self.width as usize {
                let w = u64::from(self.weight[y * self.width as usize + x]);
                sum[(y + 1) * stride + x + 1] = w + sum[y * stride + x + 1] + sum[(y + 1) * stride + x] - sum[y * stride + x];
            }
        }
        let covered = |(x, y): (i32, i32)| {
            let (x0, y0, x1, y1) = (x as usize, y as usize, (x + dim.0) as usize, (y + dim.1) as usize);
            sum[y1 * stride + x1] + sum[y0 * stride + x0] - sum[y0 * stride + x1] - sum[y1 * stride + x0]
        };
        let distance = |(x, y): (i32, i32)| (i64::from(x - preferred.0).pow(2) + i64::from(y - preferred.1).pow(2), y, x);
        let grid = |max: i32| (5..max).step_by(5).chain(std::iter::once(max));
        let mut best = (preferred.0.clamp(5, max_x), preferred.1.clamp(5, max_y));
        let mut best_key = (covered(best), distance(best));
        for y in grid(max_y) {
            for x in grid(max_x) {
                let key = (covered((x, y)), distance((x, y)));
                if key < best_key {
                    (best, best_key) = ((x, y), key);
                }
            }
        }
        best
    }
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
        Line::solid("mean after adaptation", BLUE, band.iter().map(|b| (b.task_x, b.post)).collect()),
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
/// with its seeds' min–max band, training range shaded (the paper's Figs. 4, 6, 7 and 9).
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
/// task (the paper's Fig. 8): a colour per task, solid for the first strategy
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
        chart
            .configure_mesh()
            .x_desc("epoch")
            .y_desc(y_desc)
            .x_label_formatter(&tick)
            .y_label_formatter(&tick)
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(err)?;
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_are_the_shortest_exact_form() {
        let cases = [(200.0, "200"), (0.5, "0.5"), (-50.0, "-50"), (12.25, "12.25"), (0.1 + 0.2, "0.3"), (-1e-5, "0"), (0.0, "0")];
        for (v, want) in cases {
            assert_eq!(tick(&v), want, "{v}");
        }
    }

    #[test]
    fn a_chart_with_bands_says_in_its_legend_what_they_are() {
        fonts();
        let line = || vec![Line::solid("RMRL-GTS (5 seeds)", BLUE, vec![(0.0, 1.0), (1.0, 2.0)])];
        let plain = LineChart::new("t", "x", "y", line(), SeriesLabelPosition::UpperRight);
        let band = Band { color: BLUE, points: vec![(0.0, 0.5, 1.5), (1.0, 1.5, 2.5)] };
        let banded = LineChart::new("t", "x", "y", line(), SeriesLabelPosition::UpperRight).with_bands(vec![band]);
        let ((w0, h0), (w1, h1)) = (legend_size(&plain).unwrap(), legend_size(&banded).unwrap());
        // The box the legend is placed by holds one line more, and the band's
        // label, longer than the line's, sets its width.
        assert!(h1 > h0, "{h1} ≤ {h0}: no room for the band's entry");
        assert!(w1 > w0, "{w1} ≤ {w0}: the band's label is wider than the line's");
    }

    #[test]
    fn corners_are_plotters_layout() {
        let (dim, area) = ((100, 40), (800, 400));
        assert_eq!(corner(&SeriesLabelPosition::UpperRight, dim, area), (695, 5));
        assert_eq!(corner(&SeriesLabelPosition::LowerLeft, dim, area), (5, 355));
        assert_eq!(corner(&SeriesLabelPosition::MiddleRight, dim, area), (695, 180));
        assert_eq!(corner(&SeriesLabelPosition::Coordinate(7, 9), dim, area), (7, 9));
    }

    #[test]
    fn the_legend_keeps_its_corner_where_it_hides_nothing_or_everything() {
        let (dim, preferred) = ((100, 40), (695, 5));
        assert_eq!(Ink::new(800, 400).least_covered(dim, preferred), preferred);
        // Ink everywhere: no place is better, so the corner stays.
        let mut ink = Ink::new(800, 400);
        (0..400).for_each(|y| ink.segment((0, y), (799, y), 1));
        assert_eq!(ink.least_covered(dim, preferred), preferred);
    }

    #[test]
    fn the_legend_moves_to_the_nearest_place_that_hides_no_data() {
        // One inked pixel at (50, 50) under a 20 × 20 box preferred at (40, 40).
        // A box at (x, y) covers x..x+20, so it misses the pixel from x = 30 or
        // 55 (or the same in y); (40, 30) and (30, 40) are both 10 away, and
        // among equals the higher place wins.
        let mut ink = Ink::new(200, 200);
        ink.add((50, 50), 1);
        assert_eq!(ink.least_covered((20, 20), (40, 40)), (40, 30));
    }

    #[test]
    fn the_legend_leaves_a_line_it_would_cover() {
        // A line near the top of the area: an upper-right legend moves
        // below it and stays at the right edge.
        let mut ink = Ink::new(800, 400);
        ink.segment((0, 30), (799, 30), LINE_INK);
        let (x, y) = ink.least_covered((100, 40), (695, 5));
        assert_eq!(x, 695);
        assert!(y > 30, "the box at y = {y} covers the line at y = 30");
        assert_eq!(y, 35, "the nearest place below the line");
        // A band of seeds weighs less than a line. A 100 × 60 box in an area
        // 100 high (y from 5 to 35) must cover the line at y = 20 (100 pixels,
        // 800 weighed) or part of the band at rows 75..80 (500 pixels, 500
        // weighed): from y = 25 on it covers the whole band and no line.
        let mut ink = Ink::new(800, 100);
        ink.segment((0, 20), (799, 20), LINE_INK);
        (75..80).for_each(|y| ink.segment((0, y), (799, y), BAND_INK));
        assert_eq!(ink.least_covered((100, 60), (695, 5)), (695, 25));
    }
}
