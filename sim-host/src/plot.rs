//! The paper's figures from a sweep: one line per method, mean over seeds, PNG and SVG.
//!
//! Text is drawn with DejaVu Sans embedded in the binary (`assets/`, Bitstream Vera licence),
//! so plotting needs no font installed.

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::coord::ranged1d::ValueFormatter;
use plotters::prelude::*;
use sotl_firmware::Method;

use crate::config::Experiment;
use crate::error::SimError;
use crate::sweep::{SweepRow, mean_over_seeds};

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

fn register_font() -> Result<(), SimError> {
    let mut result = Ok(());
    REGISTER.call_once(|| {
        result = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
            .map_err(|_| SimError::Plot("embedded font does not parse".into()));
    });
    result
}

/// One figure: a metric against the number of cars.
#[derive(Clone, Copy, Debug)]
pub struct Figure {
    /// File stem (`speed` → `speed.png`, `speed.svg`).
    pub stem: &'static str,
    /// Y axis label.
    pub label: &'static str,
    /// Reads the value of a row.
    pub value: fn(&SweepRow) -> f64,
    /// Y range starts at 0 and ends at this value, or at the data's maximum when `None`.
    pub y_max: Option<f64>,
    /// Logarithmic y axis from [`LOG_FLOOR`] (smaller values are drawn at the floor).
    pub log: bool,
}

/// Lowest value of a logarithmic axis.
pub const LOG_FLOOR: f64 = 0.01;

/// The figures of `experiment`: speed, stopped fraction and waiting time (the paper's),
/// plus, for B, average cars against initial cars and throughput.
#[must_use]
pub fn figures(experiment: Experiment) -> Vec<Figure> {
    let mut f = vec![
        Figure {
            stem: "speed",
            label: "mean speed (patches/tick)",
            value: |r| r.summary.avg_speed,
            y_max: Some(1.0),
            log: false,
        },
        Figure {
            stem: "stopped",
            label: "fraction of cars stopped",
            value: |r| r.summary.stopped_fraction,
            y_max: Some(1.0),
            log: false,
        },
        Figure {
            stem: "wait",
            label: "mean waiting time (ticks)",
            value: |r| r.summary.avg_wait,
            y_max: None,
            log: false,
        },
    ];
    // Gridlocked runs wait thousands of ticks; a log axis keeps the free-flowing ones visible.
    f.push(Figure {
        stem: "wait-log",
        label: "mean waiting time (ticks, log)",
        value: |r| r.summary.avg_wait,
        y_max: None,
        log: true,
    });
    if experiment == Experiment::B {
        f.push(Figure {
            stem: "cars",
            label: "average cars",
            value: |r| r.summary.avg_cars,
            y_max: None,
            log: false,
        });
        f.push(Figure {
            stem: "throughput",
            label: "cars leaving per tick",
            value: |r| r.summary.throughput,
            y_max: None,
            log: false,
        });
    }
    f
}

/// Draws every figure of the sweep into `dir` as PNG and SVG; returns the files written.
///
/// # Errors
/// [`SimError::Plot`] when drawing fails, [`SimError::Io`] when `dir` cannot be written.
pub fn plot_sweep(
    dir: &Path,
    experiment: Experiment,
    methods: &[Method],
    rows: &[SweepRow],
) -> Result<Vec<PathBuf>, SimError> {
    register_font()?;
    std::fs::create_dir_all(dir)?;
    let mut written = Vec::new();
    for fig in figures(experiment) {
        let lines = mean_over_seeds(rows, methods, fig.value);
        let x_label = if experiment == Experiment::B { "initial cars (c_max)" } else { "cars" };
        let title = format!("Experiment {}: {}", experiment.name().to_uppercase(), fig.label);
        let png = dir.join(format!("{}.png", fig.stem));
        let svg = dir.join(format!("{}.svg", fig.stem));
        draw(BitMapBackend::new(&png, (900, 600)).into_drawing_area(), &title, x_label, &fig, &lines)?;
        draw(SVGBackend::new(&svg, (900, 600)).into_drawing_area(), &title, x_label, &fig, &lines)?;
        written.push(png);
        written.push(svg);
    }
    Ok(written)
}

/// The colour of each method, stable across figures.
fn colour(m: Method) -> RGBColor {
    match m {
        Method::Marching => RGBColor(31, 119, 180),
        Method::Optim => RGBColor(255, 127, 14),
        Method::SotlRequest => RGBColor(44, 160, 44),
        Method::SotlPhase => RGBColor(214, 39, 40),
        Method::SotlPlatoon => RGBColor(148, 103, 189),
        Method::CutOff => RGBColor(140, 86, 75),
        Method::NoCorr => RGBColor(127, 127, 127),
    }
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    x_label: &str,
    fig: &Figure,
    lines: &[(Method, Vec<(u32, f64)>)],
) -> Result<(), SimError>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| SimError::Plot(e.to_string());
    root.fill(&WHITE).map_err(err)?;
    let x_max = lines.iter().flat_map(|(_, p)| p.iter().map(|&(c, _)| c)).max().unwrap_or(1).max(1);
    let x_min = lines.iter().flat_map(|(_, p)| p.iter().map(|&(c, _)| c)).min().unwrap_or(0).min(x_max - 1);
    let data_max = lines.iter().flat_map(|(_, p)| p.iter().map(|&(_, v)| v)).fold(0.0f64, f64::max);
    let y_max = fig.y_max.unwrap_or(if data_max > 0.0 { data_max * 1.05 } else { 1.0 });
    let mut builder = ChartBuilder::on(&root);
    builder.caption(title, ("sans-serif", 24)).margin(12).x_label_area_size(45).y_label_area_size(65);
    if fig.log {
        let top = (data_max * 1.5).max(LOG_FLOOR * 10.0);
        let mut chart =
            builder.build_cartesian_2d(x_min..x_max, (LOG_FLOOR..top).log_scale()).map_err(err)?;
        mesh_and_lines(&mut chart, x_label, fig, lines, |v| v.max(LOG_FLOOR)).map_err(err)?;
        legend(&mut chart).map_err(err)?;
    } else {
        let mut chart = builder.build_cartesian_2d(x_min..x_max, 0.0..y_max).map_err(err)?;
        mesh_and_lines(&mut chart, x_label, fig, lines, |v| v).map_err(err)?;
        legend(&mut chart).map_err(err)?;
    }
    root.present().map_err(err)?;
    Ok(())
}

type Chart<'a, DB, Y> = ChartContext<'a, DB, Cartesian2d<plotters::coord::types::RangedCoordu32, Y>>;

fn mesh_and_lines<'a, DB: DrawingBackend + 'a, Y: Ranged<ValueType = f64> + ValueFormatter<f64>>(
    chart: &mut Chart<'a, DB, Y>,
    x_label: &str,
    fig: &Figure,
    lines: &[(Method, Vec<(u32, f64)>)],
    clamp: impl Fn(f64) -> f64,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(fig.label)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .draw()?;
    for (method, points) in lines {
        let c = colour(*method);
        chart
            .draw_series(LineSeries::new(points.iter().map(|&(x, v)| (x, clamp(v))), c.stroke_width(2)))?
            .label(method.name())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
    }
    Ok(())
}

fn legend<'a, DB: DrawingBackend + 'a, Y: Ranged<ValueType = f64>>(
    chart: &mut Chart<'a, DB, Y>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 15))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
}
