//! The page's charts, generic over plotters' `DrawingBackend` (drawn as SVG strings here and
//! in the page; tested natively with `SVGBackend::with_string`).
//!
//! On wasm, plotters measures text through the DOM, so these run on the page's main thread; the
//! worker computes, and hands long series over already decimated ([`decimate`]).
//! Colours are the Okabe–Ito hues, which colour-blind readers can tell apart, the light ones
//! darkened to at least 3:1 against the white ground; each series also has its own marker.

mod frame;
mod ticks;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use frame::{marker, Entry, Frame, LinearChart, Ticks, DASHES, TEXT_SIZE};

mod inputs;

pub use inputs::{
    allan_svg, correlogram_svg, decimated, deviation_title, grid_svg, lines_svg, AllanLineData,
    ChartOptions, Decimated, LineData,
};

use crate::allan::AllanCurve;
use crate::error::{Error, Result};

/// Okabe–Ito black, blue, vermillion and bluish green; its reddish purple and orange darkened
/// to 4.2:1 against white (2.25:1 for the orange), and grey for its sky blue (2.3:1).
pub const PALETTE: [RGBColor; 7] = [
    RGBColor(0, 0, 0),
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(184, 92, 146),
    RGBColor(170, 110, 0),
    RGBColor(110, 110, 110),
];

/// Markers drawn along a time plot's line, so that lines are told apart without colour.
const LINE_MARKERS: usize = 12;

const FONT: &str = "sans-serif";

fn plot_error<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> Error {
    Error::InvalidInput {
        what: "plot::svg",
        message: e.to_string(),
    }
}

/// `x` reduced to the minimum and maximum of each of `columns` equal runs, in order of
/// occurrence (so a line through them shows every excursion): at most `2·columns` values,
/// with their sample indices.
pub fn decimate(x: &[f64], columns: usize) -> (Vec<f64>, Vec<f64>) {
    let columns = columns.max(1);
    // In u128: 2·columns wraps a 32-bit usize from 2^31 columns (the binding takes a u32).
    if x.len() as u128 <= 2 * columns as u128 {
        return ((0..x.len()).map(|i| i as f64).collect(), x.to_vec());
    }
    let (mut index, mut value) = (Vec::new(), Vec::new());
    for c in 0..columns {
        let (start, end) = (
            run_start(c, x.len(), columns),
            run_start(c + 1, x.len(), columns),
        );
        let run = &x[start..end];
        let (mut lo, mut hi) = (0, 0);
        for (i, v) in run.iter().enumerate() {
            if *v < run[lo] {
                lo = i;
            }
            if *v > run[hi] {
                hi = i;
            }
        }
        for i in if lo <= hi { [lo, hi] } else { [hi, lo] } {
            index.push((start + i) as f64);
            value.push(run[i]);
        }
    }
    (index, value)
}

/// The first sample of run `c` (0 ≤ c ≤ `columns`) of `columns` equal runs over `len` samples:
/// ⌊c·len / columns⌋. The product is taken in u128: in usize it wraps on wasm32 (32 bits) from
/// about 4.77e6 samples at 900 columns. The quotient is at most `len`, so it fits a usize.
fn run_start(c: usize, len: usize, columns: usize) -> usize {
    (c as u128 * len as u128 / columns as u128) as usize
}

/// A named line of a time plot: x in seconds, y in the signal's unit.
pub struct Line<'a> {
    /// Legend text.
    pub name: &'a str,
    /// Abscissae.
    pub x: &'a [f64],
    /// Ordinates.
    pub y: &'a [f64],
}

/// The largest |value| an axis spans: beyond it `hi - lo` overflows and plotters' tick search
/// never ends (bug 7 of the bad-input report), so values are clamped to it on the axis (a
/// point beyond it is drawn at the edge).
pub const AXIS_LIMIT: f64 = 1e300;

fn finite_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .map(|v| v.clamp(-AXIS_LIMIT, AXIS_LIMIT))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo <= f64::EPSILON * hi.abs().max(1.0) {
        return (lo - 0.5, hi + 0.5);
    }
    let pad = 0.04 * (hi - lo);
    (lo - pad, hi + pad)
}

/// Overlaid time series.
///
/// # Errors
/// What the backend reports.
pub fn draw_lines<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    lines: &[Line],
    x_label: &str,
    y_label: &str,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let (x0, x1) = finite_range(lines.iter().flat_map(|l| l.x.iter().copied()));
    let (y0, y1) = finite_range(lines.iter().flat_map(|l| l.y.iter().copied()));
    let frame = Frame {
        x_title: x_label,
        y_title: y_label,
        ticks: Ticks::Mesh,
        x_log: false,
        y_log: false,
        legend: if lines.len() > 1 {
            lines
                .iter()
                .enumerate()
                .map(|(k, l)| Entry {
                    name: l.name,
                    color: PALETTE[k % PALETTE.len()],
                    marker: Some(k),
                    dash: None,
                })
                .collect()
        } else {
            Vec::new()
        },
    };
    let mut chart = frame.open(root, x0..x1, y0..y1)?;
    for (k, line) in lines.iter().enumerate() {
        let color = PALETTE[k % PALETTE.len()];
        // Points beyond the axis (only past ±AXIS_LIMIT) are drawn at its edge: their pixel
        // coordinates would overflow plotters' integer arithmetic.
        let point = |i: usize| (line.x[i].clamp(x0, x1), line.y[i].clamp(y0, y1));
        let n = line.x.len().min(line.y.len());
        chart
            .draw_series(LineSeries::new((0..n).map(point), color.stroke_width(1)))
            .map_err(plot_error)?;
        if lines.len() > 1 && n > 0 {
            // Markers along the line, each series' shifted so that equal lines show both.
            let shift = (k as f64 + 0.5) / lines.len() as f64;
            chart
                .draw_series((0..LINE_MARKERS).map(|j| {
                    let i = (((j as f64 + shift) / LINE_MARKERS as f64) * n as f64) as usize;
                    marker(k, point(i.min(n - 1)), color)
                }))
                .map_err(plot_error)?;
        }
    }
    frame.close(root, &mut chart)
}

/// A correlogram: stems at lags 1…, the ±band as dashed lines.
///
/// # Errors
/// What the backend reports.
pub fn draw_correlogram<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    values: &[f64],
    band: &[f64],
    y_label: &str,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let lags = values.len().saturating_sub(1).max(1);
    let top = values[1.min(values.len())..]
        .iter()
        .chain(band)
        .fold(0.1f64, |m, v| m.max(v.abs()))
        .min(AXIS_LIMIT)
        * 1.1;
    let frame = Frame {
        x_title: "lag",
        y_title: y_label,
        ticks: Ticks::Mesh,
        x_log: false,
        y_log: false,
        legend: Vec::new(),
    };
    let mut chart = frame.open(root, 0.0..lags as f64 + 0.5, -top..top)?;
    let clamped: Vec<f64> = values.iter().map(|v| v.clamp(-top, top)).collect();
    draw_stems(&mut chart, &clamped)?;
    let band_line = |sign: f64| {
        DashedLineSeries::new(
            (1..band.len()).map(move |k| (k as f64, (sign * band[k]).clamp(-top, top))),
            6,
            4,
            PALETTE[2].stroke_width(1),
        )
    };
    chart.draw_series(band_line(1.0)).map_err(plot_error)?;
    chart.draw_series(band_line(-1.0)).map_err(plot_error)?;
    frame.close(root, &mut chart)
}

/// The correlogram's stems at lags 1…, each topped by a dot.
fn draw_stems<DB: DrawingBackend>(chart: &mut LinearChart<'_, DB>, values: &[f64]) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let blue = PALETTE[1];
    chart
        .draw_series((1..values.len()).map(|k| {
            PathElement::new(
                vec![(k as f64, 0.0), (k as f64, values[k])],
                blue.stroke_width(2),
            )
        }))
        .map_err(plot_error)?;
    chart
        .draw_series(
            (1..values.len()).map(|k| Circle::new((k as f64, values[k]), 3, blue.filled())),
        )
        .map_err(plot_error)?;
    Ok(())
}

/// A named Allan curve, with the fitted model's deviation if any.
pub struct AllanLine<'a> {
    /// Legend text.
    pub name: &'a str,
    /// The curve (its `low`/`high` drawn as error bars when present).
    pub curve: &'a AllanCurve,
    /// The model's deviation at each τ.
    pub fitted: Option<&'a [f64]>,
    /// Drawn dashed, without markers or intervals (a model term's own curve).
    pub dashed: bool,
}

/// The largest ratio of a log axis' ends.
const LOG_SPAN: f64 = 1e200;

/// A log–log chart.
type LogChart<'a, DB> = ChartContext<'a, DB, Cartesian2d<LogCoord<f64>, LogCoord<f64>>>;

/// What a log axis can show: finite and positive.
fn positive(v: &f64) -> bool {
    v.is_finite() && *v > 0.0
}

/// The smallest and largest positive finite value.
fn positive_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values
        .filter(positive)
        .fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v), b.max(v)))
}

/// The (τ, value) pairs a log–log chart can show.
fn positive_points(tau: &[f64], values: &[f64]) -> Vec<(f64, f64)> {
    tau.iter()
        .zip(values)
        .filter(|(t, d)| positive(t) && positive(d))
        .map(|(t, d)| (*t, *d))
        .collect()
}

/// Log–log Allan deviations with their intervals and fitted models (dashed).
///
/// # Errors
/// What the backend reports.
pub fn draw_allan<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    lines: &[AllanLine],
    y_title: &str,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let (t0, t1) = positive_range(lines.iter().flat_map(|l| l.curve.tau.iter().copied()));
    let (d0, d1) = positive_range(lines.iter().flat_map(|l| {
        let c = l.curve;
        c.dev.iter().chain(&c.low).chain(&c.high).copied()
    }));
    let (t0, t1, d0, d1) = if t0.is_finite() && d0.is_finite() {
        (t0 / 1.3, t1 * 1.3, d0 / 1.5, d1 * 1.5)
    } else {
        (0.1, 10.0, 0.1, 10.0)
    };
    // A log axis over more than LOG_SPAN decades is cut at its top end: beyond a ratio of
    // about 1e308 plotters' count of decades overflows and its tick search never ends.
    let (t0, d0) = (t0.max(t1 / LOG_SPAN), d0.max(d1 / LOG_SPAN));
    let frame = Frame {
        x_title: "τ (s)",
        y_title,
        ticks: Ticks::Mesh,
        x_log: true,
        y_log: true,
        legend: lines
            .iter()
            .enumerate()
            .map(|(k, l)| Entry {
                name: l.name,
                color: PALETTE[k % PALETTE.len()],
                marker: (!l.dashed).then_some(k),
                dash: l.dashed.then(|| dash_of(lines, k)),
            })
            .collect(),
    };
    let mut chart = frame.open(root, (t0..t1).log_scale(), (d0..d1).log_scale())?;
    for (k, line) in lines.iter().enumerate() {
        draw_allan_line(&mut chart, line, k, dash_of(lines, k))?;
    }
    frame.close(root, &mut chart)
}

/// The dash pattern of line `k` if it is dashed: the next of [`DASHES`] among the dashed lines.
fn dash_of(lines: &[AllanLine], k: usize) -> (u32, u32) {
    let before = lines[..k].iter().filter(|l| l.dashed).count();
    DASHES[before % DASHES.len()]
}

/// Allan curve `k`: the deviation as a line with its marker at each τ, its interval as error
/// bars (when the curve has one), the fitted model as a dashed line (when given).
fn draw_allan_line<'a, DB: DrawingBackend + 'a>(
    chart: &mut LogChart<'a, DB>,
    line: &AllanLine,
    k: usize,
    dash: (u32, u32),
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let color = PALETTE[k % PALETTE.len()];
    let c = line.curve;
    let points = positive_points(&c.tau, &c.dev);
    if line.dashed {
        let (dash, gap) = dash;
        chart
            .draw_series(DashedLineSeries::new(
                points,
                dash,
                gap,
                color.stroke_width(2),
            ))
            .map_err(plot_error)?;
        return Ok(());
    }
    chart
        .draw_series(LineSeries::new(points.clone(), color.stroke_width(2)))
        .map_err(plot_error)?;
    chart
        .draw_series(points.iter().map(|p| marker(k, *p, color)))
        .map_err(plot_error)?;
    if c.low.len() == c.tau.len() {
        chart
            .draw_series(
                (0..c.tau.len())
                    .filter(|&i| positive(&c.low[i]) && positive(&c.high[i]))
                    .map(|i| {
                        ErrorBar::new_vertical(
                            c.tau[i],
                            c.low[i],
                            c.dev[i],
                            c.high[i],
                            color.stroke_width(1),
                            6,
                        )
                    }),
            )
            .map_err(plot_error)?;
    }
    if let Some(fitted) = line.fitted {
        let dashed = positive_points(&c.tau, fitted);
        chart
            .draw_series(DashedLineSeries::new(
                dashed,
                6,
                4,
                color.mix(0.8).stroke_width(1),
            ))
            .map_err(plot_error)?;
    }
    Ok(())
}

/// What each cell of the order grid writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GridCells {
    /// The criterion itself (whole numbers from 100 up, else tenths).
    #[default]
    Value,
    /// The difference from the grid's lowest (Δ, "0" in the lowest cell, "+0.05" …): criteria of
    /// 1e5 written whole hide near-ties (four orders within 0.14 all written "-149849").
    Delta,
}

/// The criterion over the (p, q) grid as a heat map (lighter: lower), the chosen cell outlined,
/// each cell writing its value (the chart has no title: the page names the criterion in its
/// caption). [`draw_grid_cells`] writes the difference from the lowest instead.
///
/// # Errors
/// What the backend reports.
pub fn draw_grid<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    values: &[Vec<Option<f64>>],
    chosen: (usize, usize),
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    draw_grid_cells(root, values, chosen, GridCells::Value)
}

/// [`draw_grid`], each cell writing what `cells` says.
///
/// # Errors
/// What the backend reports.
pub fn draw_grid_cells<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    values: &[Vec<Option<f64>>],
    chosen: (usize, usize),
    cells: GridCells,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let rows = values.len().max(1);
    let cols = values.first().map_or(1, Vec::len).max(1);
    let (lo, hi) = values
        .iter()
        .flatten()
        .flatten()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(*v), b.max(*v))
        });
    let frame = Frame {
        x_title: "q (MA order)",
        y_title: "p (AR order)",
        ticks: Ticks::Cells {
            columns: cols,
            rows,
        },
        x_log: false,
        y_log: false,
        legend: Vec::new(),
    };
    let x_range = -0.5..cols as f64 - 0.5;
    let mut chart = frame.open(root, x_range, -0.5..rows as f64 - 0.5)?;
    // Whole numbers when every value is 100 or more in size (a criterion's tenths are noise
    // there, and "-67046.0" reads as a false digit), else tenths.
    let decimals = if values.iter().flatten().flatten().all(|v| v.abs() >= 100.0) {
        0
    } else {
        1
    };
    let label = |v: f64| match cells {
        GridCells::Value => format!("{v:.decimals$}"),
        GridCells::Delta => delta_label(v - lo),
    };
    for (p, row) in values.iter().enumerate() {
        for (q, v) in row.iter().enumerate() {
            draw_cell(&mut chart, (p, q), *v, (lo, hi), v.map(label))?;
        }
    }
    let (cp, cq) = (chosen.0 as f64, chosen.1 as f64);
    chart
        .draw_series(std::iter::once(Rectangle::new(
            [(cq - 0.48, cp - 0.48), (cq + 0.48, cp + 0.48)],
            PALETTE[2].stroke_width(3),
        )))
        .map_err(plot_error)?;
    frame.close(root, &mut chart)
}

/// A difference from the grid's lowest criterion: "0" there, hundredths below 10 (a difference
/// of 2 is the usual bar for a real preference, so near-ties must read apart), tenths below 100,
/// whole numbers above.
fn delta_label(delta: f64) -> String {
    if delta == 0.0 {
        "0".into()
    } else if delta < 10.0 {
        format!("+{delta:.2}")
    } else if delta < 100.0 {
        format!("+{delta:.1}")
    } else {
        format!("+{delta:.0}")
    }
}

/// Cell (p, q) of the grid: coloured by its value within `lo..hi` (grey where the fit failed),
/// its `label` (or "failed") written in it.
fn draw_cell<DB: DrawingBackend>(
    chart: &mut LinearChart<'_, DB>,
    (p, q): (usize, usize),
    v: Option<f64>,
    (lo, hi): (f64, f64),
    label: Option<String>,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let (x, y) = (q as f64, p as f64);
    let fill = match v {
        Some(v) if hi > lo => {
            // Blue (high) to light yellow (low): the best cells stand out.
            let t = ((v - lo) / (hi - lo)).clamp(0.0, 1.0).sqrt();
            let mix = |a: u8, b: u8| (a as f64 + (b as f64 - a as f64) * t) as u8;
            RGBColor(mix(255, 0), mix(247, 114), mix(188, 178))
        }
        Some(_) => RGBColor(255, 247, 188),
        None => RGBColor(220, 220, 220),
    };
    chart
        .draw_series(std::iter::once(Rectangle::new(
            [(x - 0.5, y - 0.5), (x + 0.5, y + 0.5)],
            fill.filled(),
        )))
        .map_err(plot_error)?;
    let text = label.unwrap_or_else(|| "failed".to_string());
    let dark = matches!(fill, RGBColor(r, _, _) if r < 110);
    let style = TextStyle::from((FONT, TEXT_SIZE - 1.0).into_font())
        .color(if dark { &WHITE } else { &BLACK })
        .pos(Pos::new(HPos::Center, VPos::Center));
    chart
        .draw_series(std::iter::once(Text::new(text, (x, y), style)))
        .map_err(plot_error)?;
    Ok(())
}

/// Runs `draw` on an SVG of `width × height` and returns the SVG text.
///
/// # Errors
/// What `draw` reports.
pub fn svg(
    width: u32,
    height: u32,
    draw: impl FnOnce(&DrawingArea<SVGBackend, Shift>) -> Result<()>,
) -> Result<String> {
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, (width, height)).into_drawing_area();
        draw(&root)?;
    }
    Ok(text)
}

#[cfg(test)]
mod tests;
