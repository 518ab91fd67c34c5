//! The charts as a caller asks for them: owned lines and curves read from plain data (a report
//! read back, the page's decimated series), a size and labels with the page's defaults, and one
//! function per chart that returns its SVG text.

use serde::{Deserialize, Serialize};

use crate::allan::{nullable_floats, AllanCurve, Kind};
use crate::error::{Error, Result};
use crate::plot::{
    decimate, draw_allan, draw_correlogram, draw_grid_cells, draw_lines, svg, AllanLine, GridCells,
    Line,
};

/// The size (pixels) and labels of a chart; absent sizes take each chart's default.
#[derive(Debug, Clone, PartialEq, Eq, Default, Deserialize)]
#[serde(default, rename_all = "camelCase", deny_unknown_fields)]
pub struct ChartOptions {
    /// Width, at most [`MAX_CHART_SIZE`].
    pub width: Option<u32>,
    /// Height, at most [`MAX_CHART_SIZE`].
    pub height: Option<u32>,
    /// Title of the x axis.
    pub x_label: String,
    /// Title of the y axis.
    pub y_label: String,
    /// The unit of the deviations (Allan chart).
    pub unit: String,
    /// What each cell writes (order grid): its value, or its difference from the lowest.
    pub cells: GridCells,
}

/// The largest width or height (pixels) of a chart: a chart is an SVG for a page, and a larger
/// one only costs time and memory.
pub const MAX_CHART_SIZE: u32 = 10_000;

impl ChartOptions {
    /// The width and height, or the defaults; each within 1..=[`MAX_CHART_SIZE`].
    fn size(&self, width: u32, height: u32) -> Result<(u32, u32)> {
        let size = (self.width.unwrap_or(width), self.height.unwrap_or(height));
        for (name, value) in [("width", size.0), ("height", size.1)] {
            if value == 0 || value > MAX_CHART_SIZE {
                return Err(Error::InvalidOption {
                    name: name.into(),
                    message: format!("{name} = {value} px is outside 1..={MAX_CHART_SIZE} px"),
                });
            }
        }
        Ok(size)
    }
}

/// One line of [`lines_svg`].
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(default)]
pub struct LineData {
    /// Legend text.
    pub name: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates.
    pub y: Vec<f64>,
}

/// One curve of [`allan_svg`]: an Allan curve and, optionally, the fitted model's deviation at
/// each of its τ (drawn only when it has one value per τ).
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct AllanLineData {
    /// Legend text.
    #[serde(default)]
    pub name: String,
    /// The curve.
    pub curve: AllanCurve,
    /// The fitted model's deviation per τ; absent or `null` for an axis with no fit.
    #[serde(default, deserialize_with = "absent_or_nullable_floats")]
    pub fitted: Vec<f64>,
    /// Drawn as a dashed line with no markers or intervals (a model term's own curve).
    #[serde(default)]
    pub dashed: bool,
}

/// [`nullable_floats`], or none for `null` (the page gives `fitted: null` for an axis whose model
/// could not be fitted: before, that refused the whole chart, and the page's run with it).
fn absent_or_nullable_floats<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> std::result::Result<Vec<f64>, D::Error> {
    struct Floats(Vec<f64>);
    impl<'de> Deserialize<'de> for Floats {
        fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
            nullable_floats(d).map(Floats)
        }
    }
    Ok(Option::<Floats>::deserialize(d)?.map_or_else(Vec::new, |f| f.0))
}

/// Overlaid time series (default 720 × 300).
///
/// # Errors
/// [`Error::InvalidOption`] for a width or height outside 1..=[`MAX_CHART_SIZE`]; what the
/// backend reports.
pub fn lines_svg(lines: &[LineData], options: &ChartOptions) -> Result<String> {
    let lines: Vec<Line> = lines
        .iter()
        .map(|l| Line {
            name: &l.name,
            x: &l.x,
            y: &l.y,
        })
        .collect();
    let (width, height) = options.size(720, 300)?;
    svg(width, height, |root| {
        draw_lines(root, &lines, &options.x_label, &options.y_label)
    })
}

/// A correlogram with its band (default 360 × 240).
///
/// # Errors
/// [`Error::InvalidOption`] for a width or height outside 1..=[`MAX_CHART_SIZE`]; what the
/// backend reports.
pub fn correlogram_svg(values: &[f64], band: &[f64], options: &ChartOptions) -> Result<String> {
    let (width, height) = options.size(360, 240)?;
    svg(width, height, |root| {
        draw_correlogram(root, values, band, &options.y_label)
    })
}

/// Allan deviations with intervals and fitted models (default 720 × 420); the y title is
/// `options.y_label`, or when it is empty the curves' kind and unit ([`deviation_title`]; a
/// wavelet variance is drawn the same way under its own title).
///
/// # Errors
/// [`Error::InvalidOption`] for a width or height outside 1..=[`MAX_CHART_SIZE`]; what the
/// backend reports.
pub fn allan_svg(lines: &[AllanLineData], options: &ChartOptions) -> Result<String> {
    let lines: Vec<AllanLine> = lines
        .iter()
        .map(|l| AllanLine {
            name: &l.name,
            curve: &l.curve,
            fitted: (l.fitted.len() == l.curve.tau.len()).then_some(l.fitted.as_slice()),
            dashed: l.dashed,
        })
        .collect();
    let (width, height) = options.size(720, 420)?;
    let y_title = if options.y_label.is_empty() {
        let kinds: Vec<Kind> = lines.iter().map(|l| l.curve.kind).collect();
        deviation_title(&kinds, &options.unit)
    } else {
        options.y_label.clone()
    };
    svg(width, height, |root| draw_allan(root, &lines, &y_title))
}

/// The y title of curves of `kinds` in `unit` (the rate samples'): "Allan deviation (°/s)",
/// "Modified Allan deviation", "Hadamard deviation", or "Time deviation (°)", tdev being
/// τ·mdev/√3, in unit·s ("°/s" becomes "°"); "Deviation" when the kinds differ.
pub fn deviation_title(kinds: &[Kind], unit: &str) -> String {
    let first = kinds.first().copied().unwrap_or_default();
    let (name, unit) = if kinds.iter().any(|&k| k != first) {
        // tdev beside the others has no one unit.
        let unit = if kinds.contains(&Kind::Tdev) {
            ""
        } else {
            unit
        };
        ("Deviation", unit.to_string())
    } else {
        match first {
            Kind::Adev | Kind::Oadev => ("Allan deviation", unit.to_string()),
            Kind::Mdev => ("Modified Allan deviation", unit.to_string()),
            Kind::Hdev | Kind::Ohdev => ("Hadamard deviation", unit.to_string()),
            Kind::Tdev => match unit.strip_suffix("/s") {
                Some(angle) => ("Time deviation", angle.to_string()),
                None if unit.is_empty() => ("Time deviation", String::new()),
                None => ("Time deviation", format!("{unit}·s")),
            },
        }
    };
    if unit.is_empty() {
        name.to_string()
    } else {
        format!("{name} ({unit})")
    }
}

/// The AIC or BIC grid (`values[p][q]`, `None` where a cell failed) as a heat map with the
/// chosen cell outlined (default 360 × 260), each cell writing what `options.cells` says.
///
/// # Errors
/// [`Error::InvalidOption`] for a width or height outside 1..=[`MAX_CHART_SIZE`]; what the
/// backend reports.
pub fn grid_svg(
    values: &[Vec<Option<f64>>],
    chosen: (usize, usize),
    options: &ChartOptions,
) -> Result<String> {
    let (width, height) = options.size(360, 260)?;
    svg(width, height, |root| {
        draw_grid_cells(root, values, chosen, options.cells)
    })
}

/// A long series cut to `columns` runs, each drawn by its minimum and maximum (in their order):
/// the sample indices and the values, bulk series (`Float64Array`s in JS).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Decimated {
    /// The index of each value kept.
    #[serde(serialize_with = "crate::series::bulk")]
    pub index: Vec<f64>,
    /// The values kept.
    #[serde(serialize_with = "crate::series::bulk")]
    pub value: Vec<f64>,
}

/// [`decimate`] as a [`Decimated`].
pub fn decimated(x: &[f64], columns: usize) -> Decimated {
    let (index, value) = decimate(x, columns);
    Decimated { index, value }
}
