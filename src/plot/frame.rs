//! The frame every chart shares: a white ground, the plot area boxed, a light grid (or one
//! integer label per cell), tick labels written by [`TickFormat`], and every text at least
//! 12 px. The bands around the plot area are sized from the text they hold: left of it the y
//! tick labels and, clear of them, the y title; under it the x tick labels and, under them, the
//! x title; right of it half the widest x label; above it the legend, in rows, so that it never
//! covers the data. The charts differ only in their ranges and what they draw inside.

use plotters::coord::ranged1d::{AsRangedCoord, BoldPoints, Ranged, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::element::{Drawable, PointCollection};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters_backend::{BackendCoord, DrawingErrorKind};

use super::ticks::{text_width, TickFormat};
use super::{plot_error, FONT};
use crate::error::Result;

/// A chart drawn by a [`Frame`] over the coordinate specs `X` and `Y`.
pub(super) type Chart<'a, DB, X, Y> = ChartContext<
    'a,
    DB,
    Cartesian2d<<X as AsRangedCoord>::CoordDescType, <Y as AsRangedCoord>::CoordDescType>,
>;

/// A linear chart (both axes `f64` ranges).
pub(super) type LinearChart<'a, DB> =
    ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The tick labels of the two axes.
pub(super) enum Ticks {
    /// plotters' default ticks (numbers), with a light grid behind the data.
    Mesh,
    /// One integer label per cell (`columns` on x, `rows` on y), no grid.
    Cells {
        /// Cells along x.
        columns: usize,
        /// Cells along y.
        rows: usize,
    },
}

/// A chart's frame: its axis titles, its ticks, whether each axis is logarithmic and its
/// legend (empty: none).
pub(super) struct Frame<'t> {
    /// Title under the x axis.
    pub x_title: &'t str,
    /// Title left of the y axis (drawn rotated).
    pub y_title: &'t str,
    /// Which tick labels.
    pub ticks: Ticks,
    /// The x axis is logarithmic.
    pub x_log: bool,
    /// The y axis is logarithmic.
    pub y_log: bool,
    /// The legend's entries, in order.
    pub legend: Vec<Entry<'t>>,
}

/// One entry of a legend: the series' name, colour and how its line is drawn.
pub(super) struct Entry<'t> {
    /// The name.
    pub name: &'t str,
    /// The colour.
    pub color: RGBColor,
    /// Its marker ([`marker`]'s index), if it has one.
    pub marker: Option<usize>,
    /// Its dash pattern (dash, gap, px) if it is drawn dashed, else solid.
    pub dash: Option<(u32, u32)>,
}

/// The dash patterns (dash, gap, px) of dashed series, one per series in turn, so that dashed
/// curves of one chart differ by their pattern as well as by their colour.
pub(super) const DASHES: [(u32, u32); 4] = [(6, 4), (2, 3), (12, 4), (8, 2)];

/// The size plotters is given for text: its SVG writes `font-size` as this over 1.24, so 16
/// is 12.9 px.
pub(super) const TEXT_SIZE: f64 = 16.0;

/// The font size (px) of the SVG's text.
pub(super) const TEXT_PX: f64 = TEXT_SIZE / 1.24;

/// Room around the chart, px.
const MARGIN: u32 = 10;

/// Tick length, px (plotters' default); the labels sit twice that from the axis.
const TICK: u32 = 5;

/// Space between an axis' tick labels and its title, px.
const GAP: u32 = 6;

/// The legend's mark (a short line, with the series' marker) and the space after an entry.
const LEGEND_MARK: f64 = 28.0;
const LEGEND_SPACE: f64 = 20.0;
const LEGEND_ROW: f64 = 22.0;

/// How an axis' tick values are written.
type Format<'f> = dyn Fn(&f64) -> String + 'f;

/// The labels plotters will write on an axis (its bold key points for at most `count`).
fn axis_labels<R: Ranged<ValueType = f64>>(
    axis: &R,
    count: usize,
    format: &dyn Fn(&f64) -> String,
) -> Vec<String> {
    axis.key_points(BoldPoints(count))
        .iter()
        .map(format)
        .collect()
}

/// The most labels (at most 11, plotters' default, at least 2) for which `fit` holds of
/// the labels plotters writes for that many, with those labels.
fn fitting<R: Ranged<ValueType = f64>>(
    axis: &R,
    format: &dyn Fn(&f64) -> String,
    fit: impl Fn(&[String]) -> bool,
) -> (usize, Vec<String>) {
    let mut count = 11;
    loop {
        let labels = axis_labels(axis, count, format);
        if count <= 2 || fit(&labels) {
            return (count, labels);
        }
        count -= 1;
    }
}

/// The labelled points of a log `axis` (of `count` labels, over `length` px) that are at least
/// 1.25 text heights from each other: the decades first, then the others from the lowest up. As
/// the bits of each point's value.
fn spaced_log_points<R: Ranged<ValueType = f64>>(axis: &R, count: usize, length: f64) -> Vec<u64> {
    let points = axis.key_points(BoldPoints(count));
    let decade = |v: f64| v > 0.0 && (v.log10() - v.log10().round()).abs() < 1e-9;
    let mut order: Vec<f64> = points.iter().copied().filter(|&v| decade(v)).collect();
    let mut rest: Vec<f64> = points.iter().copied().filter(|&v| !decade(v)).collect();
    rest.sort_by(f64::total_cmp);
    order.extend(rest);
    let mut kept: Vec<(f64, i32)> = Vec::new();
    for v in order {
        let at = axis.map(&v, (0, length as i32));
        if kept
            .iter()
            .all(|&(_, k)| f64::from((at - k).abs()) >= 1.25 * TEXT_PX)
        {
            kept.push((v, at));
        }
    }
    kept.into_iter().map(|(v, _)| v.to_bits()).collect()
}

/// The band left of the y axis: the y title (one line of text), a gap, the widest label and
/// twice a tick to the axis (where plotters puts the labels' right end).
fn band_left(y_labels: &[String]) -> u32 {
    (TEXT_PX + GAP as f64 + widest(y_labels)).ceil() as u32 + 2 * TICK
}

/// The widest of `labels` (px).
fn widest(labels: &[String]) -> f64 {
    labels
        .iter()
        .map(|l| text_width(l, TEXT_PX))
        .fold(0.0, f64::max)
}

/// The tick label format of an axis.
fn format_of<R: Ranged<ValueType = f64>>(axis: &R, log: bool) -> TickFormat {
    if log {
        TickFormat::log()
    } else {
        let r = axis.range();
        TickFormat::linear(r.start, r.end)
    }
}

/// The legend's entries laid out in rows across `width` px from x = 0: each entry's left edge
/// and row.
fn legend_layout(entries: &[Entry], width: f64) -> Vec<(f64, usize)> {
    let (mut x, mut row) = (0.0, 0);
    let mut out = Vec::new();
    for e in entries {
        let w = LEGEND_MARK + text_width(e.name, TEXT_PX);
        if x > 0.0 && x + w > width {
            x = 0.0;
            row += 1;
        }
        out.push((x, row));
        x += w + LEGEND_SPACE;
    }
    out
}

impl Frame<'_> {
    /// Fills `root` white and draws the frame over the ranges `x` and `y` (plotters' specs:
    /// `a..b`, or `(a..b).log_scale()`); returns the chart to draw the data on.
    pub(super) fn open<'a, DB, X, Y>(
        &self,
        root: &'a DrawingArea<DB, Shift>,
        x: X,
        y: Y,
    ) -> Result<Chart<'a, DB, X, Y>>
    where
        DB: DrawingBackend,
        DB::ErrorType: 'static,
        X: AsRangedCoord<Value = f64>,
        Y: AsRangedCoord<Value = f64>,
        X::CoordDescType: ValueFormatter<f64>,
        Y::CoordDescType: ValueFormatter<f64>,
    {
        root.fill(&WHITE).map_err(plot_error)?;
        let (x, y) = (X::CoordDescType::from(x), Y::CoordDescType::from(y));
        let (x_format, y_format) = (format_of(&x, self.x_log), format_of(&y, self.y_log));
        let integer = |v: &f64| TickFormat::linear(0.0, 1.0).label(v.round());
        let x_label = |v: &f64| x_format.label(*v);
        let y_label = |v: &f64| y_format.label(*v);
        let (x_text, y_text): (&Format, &Format) = match self.ticks {
            Ticks::Mesh => (&x_label, &y_label),
            Ticks::Cells { .. } => (&integer, &integer),
        };
        let (width, height) = root.dim_in_pixel();
        let (width, height) = (f64::from(width), f64::from(height));
        // Under: twice a tick, the labels, a gap, the x title.
        let under = 2 * TICK + (2.0 * TEXT_PX).ceil() as u32 + GAP + 2;
        // The y axis's length, estimated on the whole chart less its bands.
        let legend = legend_layout(&self.legend, width - f64::from(2 * MARGIN));
        let legend_rows = legend.last().map_or(0, |l| l.1 + 1) as f64;
        let y_room = height - f64::from(under + 2 * MARGIN) - legend_rows * LEGEND_ROW;
        let (x_count, y_count, x_labels, y_labels) = match self.ticks {
            Ticks::Mesh => {
                // As many labels as fit along each axis with room between them (plotters
                // takes at most 11).
                let (y_count, y_labels) = fitting(&y, y_text, |labels| {
                    labels.len() as f64 * (2.0 * TEXT_PX) <= y_room
                });
                let left = band_left(&y_labels);
                let (x_count, x_labels) = fitting(&x, x_text, |labels| {
                    let room = width - f64::from(left + MARGIN) - widest(labels) / 2.0;
                    labels.len() as f64 * (widest(labels) + 12.0) <= room
                });
                (x_count, y_count, x_labels, y_labels)
            }
            Ticks::Cells { columns, rows } => (
                columns,
                rows,
                axis_labels(&x, columns, x_text),
                axis_labels(&y, rows, y_text),
            ),
        };
        // On a log axis spanning about a decade, plotters labels every multiple, and they crowd
        // at the decade's top (0.009 on 0.01): a label too close to one kept is left blank (the
        // decades are kept first), its grid line stays.
        let kept = (self.y_log && matches!(self.ticks, Ticks::Mesh))
            .then(|| spaced_log_points(&y, y_count, y_room));
        let y_shown = |v: &f64| match &kept {
            Some(k) if !k.contains(&v.to_bits()) => String::new(),
            _ => y_text(v),
        };
        let y_labels = match &kept {
            Some(_) => axis_labels(&y, y_count, &y_shown),
            None => y_labels,
        };
        let left = band_left(&y_labels);
        // Right: half the widest x label, centred on the axis' end.
        let right = MARGIN.max((widest(&x_labels) / 2.0).ceil() as u32 + 2);
        let layout = legend_layout(&self.legend, width - f64::from(left + right));
        let rows = layout.last().map_or(0, |l| l.1 + 1);
        let top = MARGIN + (rows as f64 * LEGEND_ROW).ceil() as u32;
        let mut chart = ChartBuilder::on(root)
            .margin_top(top)
            .margin_bottom(MARGIN)
            .margin_left(MARGIN)
            .margin_right(right)
            .x_label_area_size(under)
            .y_label_area_size(left)
            .build_cartesian_2d(x, y)
            .map_err(plot_error)?;
        let font = (FONT, TEXT_SIZE).into_font();
        let mut mesh = chart.configure_mesh();
        match self.ticks {
            Ticks::Mesh => mesh.light_line_style(RGBColor(235, 235, 235)),
            Ticks::Cells { .. } => mesh.disable_mesh(),
        };
        mesh.x_labels(x_count)
            .y_labels(y_count)
            .x_label_formatter(x_text)
            .y_label_formatter(&y_shown)
            .x_desc(self.x_title)
            .y_desc(self.y_title)
            .label_style(font.clone())
            .axis_desc_style(font.clone())
            .draw()
            .map_err(plot_error)?;
        let area = chart.plotting_area();
        let (x0, y0) = area.get_base_pixel();
        let (w, h) = area.dim_in_pixel();
        root.draw(&Rectangle::new(
            [(x0, y0), (x0 + w as i32 - 1, y0 + h as i32 - 1)],
            RGBColor(120, 120, 120).stroke_width(1),
        ))
        .map_err(plot_error)?;
        for (e, (at, row)) in self.legend.iter().zip(layout) {
            let left = x0 + at.round() as i32;
            let middle = (MARGIN as f64 + (row as f64 + 0.5) * LEGEND_ROW).round() as i32;
            // The mark: a solid line, or the series' dashes over the same 22 px.
            let dashes: Vec<(i32, i32)> = match e.dash {
                None => vec![(0, 22)],
                Some((dash, gap)) => (0..22)
                    .step_by((dash + gap) as usize)
                    .map(|a| (a, (a + dash as i32).min(22)))
                    .collect(),
            };
            for (a, b) in dashes {
                root.draw(&PathElement::new(
                    vec![(left + a, middle), (left + b, middle)],
                    e.color.stroke_width(2),
                ))
                .map_err(plot_error)?;
            }
            if let Some(k) = e.marker {
                root.draw(&marker(k, (left + 11, middle), e.color))
                    .map_err(plot_error)?;
            }
            let style = TextStyle::from(font.clone())
                .color(&BLACK)
                .pos(Pos::new(HPos::Left, VPos::Center));
            root.draw_text(e.name, &style, (left + LEGEND_MARK as i32, middle))
                .map_err(plot_error)?;
        }
        Ok(chart)
    }

    /// Presents `root`.
    pub(super) fn close<'a, DB, CT>(
        &self,
        root: &DrawingArea<DB, Shift>,
        _chart: &mut ChartContext<'a, DB, CT>,
    ) -> Result<()>
    where
        DB: DrawingBackend + 'a,
        DB::ErrorType: 'static,
        CT: CoordTranslate,
    {
        root.present().map_err(plot_error)
    }
}

/// Marker `k` (a filled shape, one per series: disc, square, triangle, diamond, inverted
/// triangle, cross, pentagon) centred on `at`; series are told apart by it as well as by colour.
pub(super) fn marker<C>(k: usize, at: C, color: RGBColor) -> Marker<C> {
    Marker {
        at,
        shape: marker_shape(k),
        style: color.filled(),
    }
}

/// A filled shape of a fixed size in pixels, centred on a point of the chart.
pub(super) struct Marker<C> {
    at: C,
    shape: Vec<BackendCoord>,
    style: ShapeStyle,
}

impl<'a, C> PointCollection<'a, C> for &'a Marker<C> {
    type Point = &'a C;
    type IntoIter = std::iter::Once<&'a C>;
    fn point_iter(self) -> Self::IntoIter {
        std::iter::once(&self.at)
    }
}

impl<C, DB: DrawingBackend> Drawable<DB> for Marker<C> {
    fn draw<I: Iterator<Item = BackendCoord>>(
        &self,
        mut pos: I,
        backend: &mut DB,
        _: (u32, u32),
    ) -> std::result::Result<(), DrawingErrorKind<DB::ErrorType>> {
        if let Some((x, y)) = pos.next() {
            let outline = self.shape.iter().map(|(dx, dy)| (x + dx, y + dy));
            backend.fill_polygon(outline, &self.style)?;
        }
        Ok(())
    }
}

/// The outline of marker `k` around (0, 0), px.
fn marker_shape(k: usize) -> Vec<BackendCoord> {
    let polar = |n: usize, r: f64, turn: f64| -> Vec<BackendCoord> {
        (0..n)
            .map(|i| {
                let a = std::f64::consts::TAU * (i as f64 / n as f64 + turn);
                ((r * a.sin()).round() as i32, (-r * a.cos()).round() as i32)
            })
            .collect()
    };
    match k % 7 {
        0 => polar(12, 4.0, 0.0),
        1 => vec![(-4, -4), (4, -4), (4, 4), (-4, 4)],
        2 => polar(3, 5.0, 0.0),
        3 => polar(4, 5.0, 0.0),
        4 => polar(3, 5.0, 0.5),
        5 => vec![
            (-4, -2),
            (-2, -4),
            (0, -2),
            (2, -4),
            (4, -2),
            (2, 0),
            (4, 2),
            (2, 4),
            (0, 2),
            (-2, 4),
            (-4, 2),
            (-2, 0),
        ],
        _ => polar(5, 5.0, 0.0),
    }
}
