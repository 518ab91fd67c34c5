//! The frame every chart shares: a white ground, 12 px margins, a 36 px band under the x axis
//! for its tick labels and title, a band of the chart's width left of the y axis, tick labels
//! and axis titles in 13 px sans-serif, a light grid (or one integer label per cell), and the
//! legend on a light box. The charts differ only in their ranges and what they draw inside.

use plotters::chart::SeriesAnno;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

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

/// A chart's frame: its axis titles, the width of the y tick labels' band, its ticks and
/// where its legend goes (`None`: no legend).
pub(super) struct Frame<'t> {
    /// Title under the x axis.
    pub x_title: &'t str,
    /// Title left of the y axis (drawn rotated).
    pub y_title: &'t str,
    /// Width of the band left of the y axis, px.
    pub y_label_width: u32,
    /// Which tick labels.
    pub ticks: Ticks,
    /// The legend's position, if the chart has one.
    pub legend: Option<SeriesLabelPosition>,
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
        let mut chart = ChartBuilder::on(root)
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(self.y_label_width)
            .build_cartesian_2d(x, y)
            .map_err(plot_error)?;
        let integer = |v: &f64| format!("{:.0}", v);
        let mut mesh = chart.configure_mesh();
        match self.ticks {
            Ticks::Mesh => mesh.light_line_style(RGBColor(235, 235, 235)),
            Ticks::Cells { columns, rows } => mesh
                .disable_mesh()
                .x_labels(columns)
                .y_labels(rows)
                .x_label_formatter(&integer)
                .y_label_formatter(&integer),
        };
        mesh.x_desc(self.x_title)
            .y_desc(self.y_title)
            .label_style((FONT, 13))
            .draw()
            .map_err(plot_error)?;
        Ok(chart)
    }

    /// Draws the legend (if the frame has one) and presents `root`.
    pub(super) fn close<'a, DB, CT>(
        &self,
        root: &DrawingArea<DB, Shift>,
        chart: &mut ChartContext<'a, DB, CT>,
    ) -> Result<()>
    where
        DB: DrawingBackend + 'a,
        DB::ErrorType: 'static,
        CT: CoordTranslate,
    {
        if let Some(position) = &self.legend {
            chart
                .configure_series_labels()
                .position(position.clone())
                .background_style(WHITE.mix(0.85))
                .border_style(RGBColor(200, 200, 200))
                .label_font((FONT, 13))
                .draw()
                .map_err(plot_error)?;
        }
        root.present().map_err(plot_error)
    }
}

/// Names a series in the legend, marked by a short line of its colour.
pub(super) fn legend_entry<'a, DB: DrawingBackend + 'a>(
    series: &mut SeriesAnno<'a, DB>,
    name: &str,
    color: RGBColor,
) {
    series
        .label(name)
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2)));
}
