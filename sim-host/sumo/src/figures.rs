//! The comparison's figures from a `results.csv`, PNG and SVG:
//!
//! - `time_loss_<network>`: per controller, a bar at the seeds' mean of the mean time loss
//!   and a whisker from the lowest to the highest seed;
//! - `time_loss_vs_demand_<base>`: when networks are named `<base>@<demand>` (a demand sweep,
//!   `compare --name`), the mean time loss of each controller against the demand.
//!
//! Text is drawn with DejaVu Sans embedded in the binary (`sim-host/assets/`, Bitstream Vera
//! licence), so plotting needs no font installed.

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::SumoError;

static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

fn register_font() -> Result<(), SumoError> {
    let mut result = Ok(());
    REGISTER.call_once(|| {
        result = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
            .map_err(|_| SumoError::BadFont { path: PathBuf::from("sim-host/assets/DejaVuSans.ttf") });
    });
    result
}

/// One controller on one network: its mean time loss per seed.
#[derive(Clone, Debug, PartialEq)]
pub struct Bars {
    /// The network.
    pub network: String,
    /// The controller.
    pub controller: String,
    /// Mean time loss of each seed, s.
    pub losses: Vec<f64>,
}

impl Bars {
    fn mean(&self) -> f64 {
        self.losses.iter().sum::<f64>() / self.losses.len().max(1) as f64
    }

    fn range(&self) -> (f64, f64) {
        self.losses.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)))
    }
}

/// A `results.csv` line that is not what [`crate::results`] writes; `line` counts from 1.
#[derive(Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ResultsCsvError {
    /// The first line is not [`crate::results::HEADER`].
    #[error("line 1: not the header of results.csv")]
    NotHeader,
    /// A row without the network, controller or loss column.
    #[error("line {line}: too few fields")]
    TooFewFields {
        /// The line.
        line: usize,
    },
    /// A loss that is not a number.
    #[error("line {line}: `{value}` is not a number")]
    NotANumber {
        /// The line.
        line: usize,
        /// The field.
        value: String,
        /// The parser's refusal.
        #[source]
        source: std::num::ParseFloatError,
    },
}

/// Reads the mean time loss of each network, controller and seed of `csv`, in first-seen order.
///
/// # Errors
/// [`ResultsCsvError`] naming the line that is not a row of [`crate::results::HEADER`].
pub fn read(csv: &str) -> Result<Vec<Bars>, ResultsCsvError> {
    let mut lines = csv.lines();
    if lines.next() != Some(crate::results::HEADER) {
        return Err(ResultsCsvError::NotHeader);
    }
    let loss_column = crate::results::HEADER.split(',').position(|c| c == "mean_time_loss").unwrap_or(5);
    let mut out: Vec<Bars> = Vec::new();
    for (n, line) in lines.enumerate() {
        let fields: Vec<&str> = line.split(',').collect();
        let (Some(network), Some(controller), Some(loss)) =
            (fields.first(), fields.get(1), fields.get(loss_column))
        else {
            return Err(ResultsCsvError::TooFewFields { line: n + 2 });
        };
        let loss: f64 = loss.parse().map_err(|source| ResultsCsvError::NotANumber {
            line: n + 2,
            value: (*loss).to_owned(),
            source,
        })?;
        match out.iter_mut().find(|b| b.network == *network && b.controller == *controller) {
            Some(b) => b.losses.push(loss),
            None => out.push(Bars {
                network: (*network).to_owned(),
                controller: (*controller).to_owned(),
                losses: vec![loss],
            }),
        }
    }
    Ok(out)
}

/// Draws every figure of `bars` into `dir`; returns the files written.
///
/// # Errors
/// [`SumoError::Plot`] when drawing fails, [`SumoError::Io`] when `dir` cannot be made.
pub fn draw_all(dir: &Path, bars: &[Bars]) -> Result<Vec<PathBuf>, SumoError> {
    register_font()?;
    std::fs::create_dir_all(dir).map_err(SumoError::io(dir))?;
    let mut written = Vec::new();
    let mut networks: Vec<&str> = Vec::new();
    for b in bars {
        if !networks.contains(&b.network.as_str()) {
            networks.push(&b.network);
        }
    }
    for network in &networks {
        let of: Vec<&Bars> = bars.iter().filter(|b| b.network == *network).collect();
        let stem = dir.join(format!("time_loss_{}", crate::cosim::file_safe(network)));
        let title = format!("{network}: mean time loss per trip (bar: mean of seeds, whisker: range)");
        written.extend(draw_png_and_svg(&stem, (1400, 520), &title, &Figure::Bars(&of))?);
    }
    let mut bases: Vec<&str> = Vec::new();
    for n in &networks {
        if let Some((base, _)) = n.split_once('@')
            && !bases.contains(&base)
        {
            bases.push(base);
        }
    }
    for base in bases {
        let lines = demand_lines(bars, base);
        let stem = dir.join(format!("time_loss_vs_demand_{}", crate::cosim::file_safe(base)));
        let title = format!("{base}: mean time loss per trip against demand (mean of seeds)");
        written.extend(draw_png_and_svg(&stem, (1000, 600), &title, &Figure::Lines(&lines))?);
    }
    Ok(written)
}

/// One of the comparison's figures.
enum Figure<'a> {
    /// The bars of one network.
    Bars(&'a [&'a Bars]),
    /// Each controller's time loss against demand.
    Lines(&'a [(String, Vec<(f64, f64)>)]),
}

/// Writes `figure` of `size` pixels titled `title` as `stem.png` and `stem.svg`; returns the two
/// files.
fn draw_png_and_svg(
    stem: &Path,
    size: (u32, u32),
    title: &str,
    figure: &Figure,
) -> Result<[PathBuf; 2], SumoError> {
    let (png, svg) = (stem.with_extension("png"), stem.with_extension("svg"));
    draw(BitMapBackend::new(&png, size).into_drawing_area(), &png, title, figure)?;
    draw(SVGBackend::new(&svg, size).into_drawing_area(), &svg, title, figure)?;
    Ok([png, svg])
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    path: &Path,
    title: &str,
    figure: &Figure,
) -> Result<(), SumoError>
where
    DB::ErrorType: 'static,
{
    match figure {
        Figure::Bars(bars) => draw_bars(root, path, title, bars),
        Figure::Lines(lines) => draw_lines(root, path, title, lines),
    }
}

/// Per controller, `(demand, mean time loss)` over the networks `<base>@<demand>`, by demand.
fn demand_lines(bars: &[Bars], base: &str) -> Vec<(String, Vec<(f64, f64)>)> {
    let mut lines: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    for b in bars {
        let Some(demand) = b
            .network
            .strip_prefix(base)
            .and_then(|r| r.strip_prefix('@'))
            .and_then(|d| d.parse::<f64>().ok())
        else {
            continue;
        };
        match lines.iter_mut().find(|(c, _)| *c == b.controller) {
            Some((_, points)) => points.push((demand, b.mean())),
            None => lines.push((b.controller.clone(), vec![(demand, b.mean())])),
        }
    }
    for (_, points) in &mut lines {
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    lines
}

/// Hands out the colours in first-seen order: the project's controllers from one set, SUMO's
/// (`sumo:`) from the other.
#[derive(Default)]
struct Palette {
    project: usize,
    sumo: usize,
}

impl Palette {
    /// The next colour for `controller`, and whether it is one of SUMO's.
    fn next(&mut self, controller: &str) -> (RGBColor, bool) {
        let is_sumo = controller.starts_with("sumo:");
        let seen = if is_sumo { &mut self.sumo } else { &mut self.project };
        *seen += 1;
        (color(*seen - 1, is_sumo), is_sumo)
    }
}

fn color(i: usize, sumo: bool) -> RGBColor {
    const PROJECT: [RGBColor; 10] = [
        RGBColor(31, 119, 180),
        RGBColor(44, 160, 44),
        RGBColor(148, 103, 189),
        RGBColor(23, 190, 207),
        RGBColor(188, 189, 34),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(66, 66, 160),
        RGBColor(0, 110, 90),
        RGBColor(120, 160, 220),
    ];
    const SUMO: [RGBColor; 4] =
        [RGBColor(127, 127, 127), RGBColor(214, 39, 40), RGBColor(255, 127, 14), RGBColor(230, 85, 13)];
    if sumo { SUMO[i % SUMO.len()] } else { PROJECT[i % PROJECT.len()] }
}

fn plot_error<E: std::error::Error + Send + Sync + 'static>(
    path: &Path,
) -> impl Fn(DrawingAreaErrorKind<E>) -> SumoError + '_ {
    move |e| SumoError::Plot { path: path.to_owned(), source: Box::new(e) }
}

fn draw_bars<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    path: &Path,
    title: &str,
    bars: &[&Bars],
) -> Result<(), SumoError>
where
    DB::ErrorType: 'static,
{
    let err = plot_error::<DB::ErrorType>(path);
    root.fill(&WHITE).map_err(&err)?;
    let top = bars.iter().map(|b| b.range().1).fold(1.0_f64, f64::max) * 1.1;
    let n = u32::try_from(bars.len()).unwrap_or(u32::MAX).max(1);
    let labels: Vec<String> = bars.iter().map(|b| b.controller.clone()).collect();
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(65)
        .build_cartesian_2d((0..n - 1).into_segmented(), 0.0..top)
        .map_err(&err)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(labels.len())
        .x_label_formatter(&|x| match x {
            SegmentValue::CenterOf(i) => labels.get(*i as usize).cloned().unwrap_or_default(),
            SegmentValue::Exact(_) | SegmentValue::Last => String::new(),
        })
        .x_label_style(("sans-serif", 13))
        .y_desc("mean time loss, s")
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .draw()
        .map_err(&err)?;
    let mut palette = Palette::default();
    for (i, b) in (0u32..).zip(bars) {
        let (c, _) = palette.next(&b.controller);
        let bar = Rectangle::new(
            [(SegmentValue::Exact(i), 0.0), (SegmentValue::Exact(i + 1), b.mean())],
            c.filled(),
        );
        chart.draw_series(std::iter::once(bar)).map_err(&err)?;
        let (lo, hi) = b.range();
        let centre = || SegmentValue::CenterOf(i);
        let whisker = PathElement::new(vec![(centre(), lo), (centre(), hi)], BLACK.stroke_width(2));
        chart.draw_series(std::iter::once(whisker)).map_err(&err)?;
        for y in [lo, hi] {
            chart
                .draw_series(std::iter::once(Circle::new((centre(), y), 3, BLACK.filled())))
                .map_err(&err)?;
        }
    }
    root.present().map_err(&err)?;
    Ok(())
}

fn draw_lines<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    path: &Path,
    title: &str,
    lines: &[(String, Vec<(f64, f64)>)],
) -> Result<(), SumoError>
where
    DB::ErrorType: 'static,
{
    let err = plot_error::<DB::ErrorType>(path);
    root.fill(&WHITE).map_err(&err)?;
    let points = lines.iter().flat_map(|(_, p)| p.iter());
    let (x_min, x_max, y_max) = points.fold((f64::INFINITY, f64::NEG_INFINITY, 1.0_f64), |(a, b, c), p| {
        (a.min(p.0), b.max(p.0), c.max(p.1))
    });
    let (x_min, x_max) = if x_min.is_finite() && x_max > x_min { (x_min, x_max) } else { (0.0, 1.0) };
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(65)
        .build_cartesian_2d(x_min..x_max, 0.0..y_max * 1.1)
        .map_err(&err)?;
    chart
        .configure_mesh()
        .x_desc("demand, vehicles an hour")
        .y_desc("mean time loss, s")
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .draw()
        .map_err(&err)?;
    let mut palette = Palette::default();
    for (controller, points) in lines {
        let (c, is_sumo) = palette.next(controller);
        let style = if is_sumo { c.stroke_width(3) } else { c.stroke_width(2) };
        chart
            .draw_series(LineSeries::new(points.iter().copied(), style))
            .map_err(&err)?
            .label(controller.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
        chart.draw_series(points.iter().map(|p| Circle::new(*p, 3, c.filled()))).map_err(&err)?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .draw()
        .map_err(&err)?;
    root.present().map_err(&err)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::outputs::Metrics;
    use crate::results::{Row, to_csv};

    fn csv() -> String {
        let row = |network: &str, controller: &str, seed, loss| Row {
            network: network.into(),
            controller: controller.into(),
            seed,
            metrics: Metrics { trips: 10, mean_time_loss: loss, ..Metrics::default() },
        };
        to_csv(&[
            row("g@1200", "optim", 1, 10.0),
            row("g@1200", "optim", 2, 20.0),
            row("g@3600", "optim", 1, 40.0),
            row("g@1200", "sumo:actuated", 1, 12.0),
        ])
    }

    #[test]
    fn bars_keep_every_seed_and_give_mean_and_range() {
        let bars = read(&csv()).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(bars.len(), 3);
        assert_eq!(bars[0].losses, [10.0, 20.0]);
        assert_eq!((bars[0].mean(), bars[0].range()), (15.0, (10.0, 20.0)));
        assert_eq!(read("x\n"), Err(ResultsCsvError::NotHeader));
        let bad = format!("{}\ng,optim,1,10,3,x\n", crate::results::HEADER);
        assert!(matches!(read(&bad), Err(ResultsCsvError::NotANumber { line: 2, .. })), "{:?}", read(&bad));
    }

    #[test]
    fn a_demand_sweep_gives_one_line_per_controller_in_demand_order() {
        let bars = read(&csv()).unwrap_or_else(|e| panic!("{e}"));
        let lines = demand_lines(&bars, "g");
        assert_eq!(lines[0], ("optim".to_owned(), vec![(1200.0, 15.0), (3600.0, 40.0)]));
        assert_eq!(lines[1].1, [(1200.0, 12.0)]);
    }

    #[test]
    fn every_figure_is_written_as_png_and_svg() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/sotl-sumo-test-figures");
        let bars = read(&csv()).unwrap_or_else(|e| panic!("{e}"));
        let written = draw_all(&dir, &bars).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(written.len(), 6, "two networks' bars and one demand figure, each twice: {written:?}");
        assert!(written.iter().all(|p| std::fs::metadata(p).is_ok_and(|m| m.len() > 1000)));
    }
}
