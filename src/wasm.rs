//! The JavaScript API (wasm32 only): converts arguments and results, calls the core, nothing more.
//!
//! Series cross as `Float64Array` (wasm-bindgen copies a `&[f64]` argument in with
//! `Float64Array.prototype.set`, so a plain `number[]` works too; a non-number becomes NaN and is
//! reported by index). Small results are plain objects via serde-wasm-bindgen. Errors become a JS
//! `Error` through wasm-bindgen's `From<E: std::error::Error> for JsError`, once, at `?`.
//! The names and keys are the contract of `shared/design/API.md`.

use js_sys::{Array, Float64Array, Object, Reflect};
use serde::Deserialize;
use wasm_bindgen::prelude::*;

use crate::allan;
use crate::arma::{self, ArmaModel, ArmaSpec, LongArMethod, Method};
use crate::error::Error;
use crate::io::csv::{self, BadRows, CsvOptions, CsvTable, Delimiter, TimeColumn};
use crate::kalman;
use crate::pipeline;
use crate::plot;
use crate::series;
use crate::stats::{self, AdfOptions, AutoLag, KpssLags};

/// `parseCsv(bytes, options?)`: the whole file at once.
#[wasm_bindgen(js_name = parseCsv)]
pub fn parse_csv(bytes: &[u8], options: JsValue) -> Result<JsValue, JsError> {
    let options = csv_options(options)?;
    let mut table = csv::parse_csv(bytes, options)?;
    let data = std::mem::take(&mut table.data)
        .iter()
        .map(|column| Float64Array::from(column.as_slice()))
        .collect();
    Ok(table_to_js(table, data))
}

/// `new CsvParser(options?)`, `.push(chunk)`, `.finish()`: the same parser, fed in chunks.
///
/// After each chunk the rows read are moved out of wasm memory into the `Float64Array`s that
/// `finish` returns, so the peak is about the columns once (plus the time column, which the
/// parser keeps for its analysis) instead of twice: wasm memory never shrinks, and a copy at
/// the end would hold every value in it and in JS at once.
#[wasm_bindgen(js_name = CsvParser)]
pub struct JsCsvParser {
    inner: Option<csv::CsvParser>,
    columns: JsColumns,
}

/// The rows drained so far: a `Float64Array` a column, its length the capacity.
#[derive(Default)]
struct JsColumns {
    arrays: Vec<Float64Array>,
    rows: usize,
}

impl JsColumns {
    /// Runs `take` with a sink that appends the rows it is given (see
    /// [`csv::CsvParser::drain_rows`]) to the arrays.
    fn take_rows<R>(
        &mut self,
        expected: Option<usize>,
        take: impl FnOnce(&mut dyn FnMut(usize, &[f64])) -> R,
    ) -> R {
        let mut added = 0;
        let result = take(&mut |column, values| added = self.append(expected, column, values));
        self.rows += added;
        result
    }

    /// Writes `values` after the rows of `column` (columns come in order, each drain the same
    /// number of values), growing its array to the expected rows, or by half, when it is full.
    fn append(&mut self, expected: Option<usize>, column: usize, values: &[f64]) -> usize {
        if column == self.arrays.len() {
            self.arrays.push(Float64Array::new_with_length(0));
        }
        let Some(array) = self.arrays.get_mut(column) else {
            return 0;
        };
        let rows = self.rows as u32;
        let needed = self.rows + values.len();
        if (array.length() as usize) < needed {
            let capacity = match expected {
                Some(e) if e >= needed => e,
                _ => needed + needed / 2,
            };
            // A typed array's length is at most 2³² − 1 here; a size hint far off the truth
            // must not wrap it.
            let capacity = capacity.min(u32::MAX as usize);
            let grown = Float64Array::new_with_length(capacity as u32);
            grown.set(&array.subarray(0, rows), 0);
            *array = grown;
        }
        array.subarray(rows, needed as u32).copy_from(values);
        values.len()
    }

    /// The columns, `rows` long (a view when the array has room left).
    fn finish(self) -> Vec<Float64Array> {
        let rows = self.rows as u32;
        self.arrays
            .into_iter()
            .map(|a| {
                if a.length() == rows {
                    a
                } else {
                    a.subarray(0, rows)
                }
            })
            .collect()
    }
}

#[wasm_bindgen(js_class = CsvParser)]
impl JsCsvParser {
    /// A parser with the options of `parseCsv`.
    #[wasm_bindgen(constructor)]
    pub fn new(options: JsValue) -> Result<JsCsvParser, JsError> {
        Ok(JsCsvParser {
            inner: Some(csv::CsvParser::new(csv_options(options)?).draining()),
            columns: JsColumns::default(),
        })
    }

    /// Feeds the next chunk (a `Uint8Array`).
    pub fn push(&mut self, chunk: &[u8]) -> Result<(), JsError> {
        let parser = self.inner.as_mut().ok_or(Error::State(FINISHED))?;
        parser.push(chunk)?;
        let expected = parser.expected_rows();
        self.columns
            .take_rows(expected, |sink| parser.drain_rows(sink));
        Ok(())
    }

    /// Ends the input; returns what `parseCsv` returns.
    pub fn finish(&mut self) -> Result<JsValue, JsError> {
        let parser = self.inner.take().ok_or(Error::State(FINISHED))?;
        let mut columns = std::mem::take(&mut self.columns);
        let expected = parser.expected_rows();
        let table = columns.take_rows(expected, |sink| parser.finish_draining(sink))?;
        Ok(table_to_js(table, columns.finish()))
    }
}

const FINISHED: &str = "CsvParser: finish() was already called";

/// `describe(x)`: `{ n, mean, variance, std, min, max, skewness, kurtosis }`.
#[wasm_bindgen]
pub fn describe(x: &[f64]) -> Result<JsValue, JsError> {
    Ok(to_js(&series::describe(x)?)?)
}

/// `difference(x, order = 1)`: the `order`-th difference, `n - order` values.
#[wasm_bindgen]
pub fn difference(x: &[f64], order: Option<u32>) -> Result<Float64Array, JsError> {
    let d = series::difference(x, order.unwrap_or(1) as usize)?;
    Ok(Float64Array::from(d.as_slice()))
}

/// `demean(x)`: `x` minus its mean.
#[wasm_bindgen]
pub fn demean(x: &[f64]) -> Result<Float64Array, JsError> {
    Ok(Float64Array::from(series::demean(x)?.as_slice()))
}

/// `detrend(x)`: `x` minus its least-squares line.
#[wasm_bindgen]
pub fn detrend(x: &[f64]) -> Result<Float64Array, JsError> {
    Ok(Float64Array::from(series::detrend(x)?.as_slice()))
}

/// `acf(x, nlags)`: `{ values, band }`, statsmodels `acf(x, nlags, fft=True, adjusted=False)`.
#[wasm_bindgen]
pub fn acf(x: &[f64], nlags: u32) -> Result<JsValue, JsError> {
    Ok(to_js(&stats::acf(x, nlags as usize)?)?)
}

/// `pacf(x, nlags)`: `{ values, band }`, statsmodels `pacf(x, nlags, method='ywm')`.
#[wasm_bindgen]
pub fn pacf(x: &[f64], nlags: u32) -> Result<JsValue, JsError> {
    Ok(to_js(&stats::pacf(x, nlags as usize)?)?)
}

/// `adfTest(x, { maxLag?, autolag?, regression? })`: statsmodels `adfuller(x, regression='c')`.
#[wasm_bindgen(js_name = adfTest)]
pub fn adf_test(x: &[f64], options: JsValue) -> Result<JsValue, JsError> {
    #[derive(Deserialize)]
    #[serde(rename_all = "camelCase")]
    struct Js {
        max_lag: Option<u32>,
        autolag: Option<String>,
        regression: Option<String>,
    }
    let js: Option<Js> = options_of(options, "adfTest", &["maxLag", "autolag", "regression"])?;
    let mut adf = AdfOptions::default();
    if let Some(js) = js {
        constant_regression(js.regression.as_deref())?;
        adf.max_lag = js.max_lag.map(|m| m as usize);
        if let Some(name) = js.autolag {
            adf.autolag = AutoLag::from_name(&name)?;
        }
    }
    Ok(to_js(&stats::adf_test(x, &adf)?)?)
}

/// `kpssTest(x, { nlags?, regression? })`: statsmodels `kpss(x, regression='c', nlags='auto')`.
#[wasm_bindgen(js_name = kpssTest)]
pub fn kpss_test(x: &[f64], options: JsValue) -> Result<JsValue, JsError> {
    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Lags {
        Count(u32),
        Name(String),
    }
    #[derive(Deserialize)]
    struct Js {
        nlags: Option<Lags>,
        regression: Option<String>,
    }
    let js: Option<Js> = options_of(options, "kpssTest", &["nlags", "regression"])?;
    let mut lags = KpssLags::Auto;
    if let Some(js) = js {
        constant_regression(js.regression.as_deref())?;
        lags = match js.nlags {
            None => KpssLags::Auto,
            Some(Lags::Count(n)) => KpssLags::Fixed(n as usize),
            Some(Lags::Name(name)) if name == "auto" => KpssLags::Auto,
            Some(Lags::Name(name)) if name == "legacy" => KpssLags::Legacy,
            Some(Lags::Name(name)) => {
                return Err(Error::InvalidOption {
                    name: "nlags".into(),
                    message: format!("expected 'auto', 'legacy' or a number, found {name:?}"),
                }
                .into())
            }
        };
    }
    Ok(to_js(&stats::kpss_test(x, lags)?)?)
}

/// `ljungBox(x, lags, { modelDf? })`: statsmodels `acorr_ljungbox(x, lags, model_df)`.
#[wasm_bindgen(js_name = ljungBox)]
pub fn ljung_box(x: &[f64], lags: u32, options: JsValue) -> Result<JsValue, JsError> {
    #[derive(Deserialize)]
    #[serde(rename_all = "camelCase")]
    struct Js {
        model_df: Option<u32>,
    }
    let js: Option<Js> = options_of(options, "ljungBox", &["modelDf"])?;
    let model_df = js.and_then(|j| j.model_df).unwrap_or(0) as usize;
    Ok(to_js(&stats::ljung_box(x, lags as usize, model_df)?)?)
}

/// `jarqueBera(x)`: `{ statistic, pValue, skewness, kurtosis }`, statsmodels `jarque_bera`.
#[wasm_bindgen(js_name = jarqueBera)]
pub fn jarque_bera(x: &[f64]) -> Result<JsValue, JsError> {
    Ok(to_js(&stats::jarque_bera(x)?)?)
}

/// `fitArma(x, { p, q, method?, longArOrder?, longArMethod?, includeMean? })`: `{ ar, ma, sigma2,
/// logLikelihood, aic, bic, stdErrors?, mean?, residuals: Float64Array, converged, message?,
/// method }`.
#[wasm_bindgen(js_name = fitArma)]
pub fn fit_arma(x: &[f64], options: JsValue) -> Result<JsValue, JsError> {
    #[derive(Deserialize)]
    #[serde(rename_all = "camelCase")]
    struct Js {
        p: Option<u32>,
        q: Option<u32>,
        method: Option<String>,
        long_ar_order: Option<u32>,
        long_ar_method: Option<String>,
        include_mean: Option<bool>,
    }
    let keys = [
        "p",
        "q",
        "method",
        "longArOrder",
        "longArMethod",
        "includeMean",
    ];
    let js: Js = options_of(options, "fitArma", &keys)?.ok_or_else(|| Error::InvalidOption {
        name: "fitArma options".into(),
        message: "p and q are required".into(),
    })?;
    let required = |v: Option<u32>, name: &str| {
        v.ok_or_else(|| Error::InvalidOption {
            name: name.into(),
            message: "is required".into(),
        })
    };
    let mut spec = ArmaSpec::new(required(js.p, "p")? as usize, required(js.q, "q")? as usize);
    if let Some(m) = js.method {
        spec.method = Method::from_name(&m)?;
    }
    spec.long_ar_order = js.long_ar_order.map(|m| m as usize);
    if let Some(m) = js.long_ar_method {
        spec.long_ar_method = LongArMethod::from_name(&m)?;
    }
    spec.include_mean = js.include_mean.unwrap_or(false);
    let fitted = arma::fit(x, &spec)?;
    let object = to_js(&fitted)?;
    let residuals = Float64Array::from(fitted.residuals.as_slice());
    Reflect::set(&object, &JsValue::from_str("residuals"), &residuals)
        .map_err(|_| Error::State("fitArma: could not set the residuals"))?;
    Ok(object)
}

/// `selectArmaOrder(x, { maxP, maxQ, method?, includeMean? })`: `{ aic: (number|null)[][],
/// bic, best: { aic: { p, q }, bic: { p, q } }, failures: { p, q, message }[] }`.
#[wasm_bindgen(js_name = selectArmaOrder)]
pub fn select_arma_order(x: &[f64], options: JsValue) -> Result<JsValue, JsError> {
    #[derive(Deserialize)]
    #[serde(rename_all = "camelCase")]
    struct Js {
        max_p: Option<u32>,
        max_q: Option<u32>,
        method: Option<String>,
        include_mean: Option<bool>,
    }
    let keys = ["maxP", "maxQ", "method", "includeMean"];
    let js: Option<Js> = options_of(options, "selectArmaOrder", &keys)?;
    let (max_p, max_q, method, include_mean) = match js {
        Some(j) => (j.max_p, j.max_q, j.method, j.include_mean),
        None => (None, None, None, None),
    };
    let mut template = ArmaSpec::new(0, 0);
    if let Some(m) = method {
        template.method = Method::from_name(&m)?;
    }
    template.include_mean = include_mean.unwrap_or(false);
    let selection = arma::select::select_order(
        x,
        max_p.unwrap_or(4) as usize,
        max_q.unwrap_or(2) as usize,
        &template,
    )?;
    Ok(to_js(&selection)?)
}

/// `kalmanFilter(z, { ar, ma, sigma2 }, { method, r?, rho?, smooth? })`: `{ estimate,
/// innovations, innovationVariance, variance }` as `Float64Array`s, `logLikelihood` (exact), and
/// `qClipped`, `pClipped` (adaptive). `r` absent: the paper's eq. (27) with r = 0.1.
#[wasm_bindgen(js_name = kalmanFilter)]
pub fn kalman_filter(z: &[f64], model: JsValue, options: JsValue) -> Result<JsValue, JsError> {
    #[derive(Deserialize)]
    struct Js {
        method: Option<String>,
        r: Option<f64>,
        rho: Option<f64>,
        smooth: Option<bool>,
    }
    let model = arma_model(model, "kalmanFilter")?;
    let js: Js = options_of(options, "kalmanFilter", &["method", "r", "rho", "smooth"])?
        .ok_or_else(|| Error::InvalidOption {
            name: "method".into(),
            message: "is required: 'classic', 'colored', 'adaptive' or 'exact'".into(),
        })?;
    let method = match js.method.as_deref() {
        Some("classic") => kalman::Method::Classic,
        Some("colored") => kalman::Method::Colored,
        Some("exact") => kalman::Method::Exact,
        Some("adaptive") => kalman::Method::Adaptive {
            rho: js.rho.ok_or_else(|| Error::InvalidOption {
                name: "rho".into(),
                message: "is required for 'adaptive' (the paper gives no value for eq. (23))"
                    .into(),
            })?,
        },
        other => {
            return Err(Error::InvalidOption {
                name: "method".into(),
                message: format!(
                    "expected 'classic', 'colored', 'adaptive' or 'exact', found {other:?}"
                ),
            }
            .into())
        }
    };
    let r =
        js.r.unwrap_or_else(|| kalman::paper_measurement_noise(z, 0.1));
    let smooth = js.smooth.unwrap_or(false);
    let out = match (smooth, method) {
        (false, _) => kalman::filter(z, &model, method, r)?,
        (true, kalman::Method::Exact) => kalman::smooth(z, &model, r)?,
        (true, _) => {
            return Err(Error::InvalidOption {
                name: "smooth".into(),
                message: "the smoother is that of the exact filter: use method 'exact'".into(),
            }
            .into())
        }
    };
    let object = Object::new();
    let set = |key: &str, value: JsValue| {
        // Setting a property on a fresh plain object cannot fail.
        let _ = Reflect::set(&object, &JsValue::from_str(key), &value);
    };
    let array = |v: &[f64]| JsValue::from(Float64Array::from(v));
    set("estimate", array(&out.estimate));
    set("innovations", array(&out.innovations));
    set("innovationVariance", array(&out.innovation_variance));
    set("variance", array(&out.variance));
    set("r", JsValue::from_f64(r));
    if let Some(ll) = out.log_likelihood {
        set("logLikelihood", JsValue::from_f64(ll));
    }
    if let (Some(q), Some(p)) = (out.q_clipped, out.p_clipped) {
        set("qClipped", JsValue::from_f64(q as f64));
        set("pClipped", JsValue::from_f64(p as f64));
    }
    Ok(object.into())
}

/// `analyze(x, settings?, onProgress?)`: the paper's method end to end (`pipeline::analyze`);
/// the report as a plain object, each filter's `estimate` a `Float64Array`. `onProgress(stage,
/// fraction)` is called as the work advances.
#[wasm_bindgen]
pub fn analyze(x: &[f64], settings: JsValue, on_progress: JsValue) -> Result<JsValue, JsError> {
    let settings: pipeline::Settings = if settings.is_undefined() || settings.is_null() {
        pipeline::Settings::default()
    } else {
        serde_wasm_bindgen::from_value(settings).map_err(|e| Error::InvalidOption {
            name: "analyze settings".into(),
            message: e.to_string(),
        })?
    };
    let callback = on_progress.dyn_into::<js_sys::Function>().ok();
    let mut progress = |stage: &str, fraction: f64| {
        if let Some(f) = &callback {
            // A throwing callback must not stop the analysis.
            let _ = f.call2(
                &JsValue::NULL,
                &JsValue::from_str(stage),
                &JsValue::from_f64(fraction),
            );
        }
    };
    let report = pipeline::analyze(x, &settings, &mut progress)?;
    let object = to_js(&report)?;
    let filters =
        Array::from(&Reflect::get(&object, &JsValue::from_str("filters")).unwrap_or_default());
    for (i, f) in report.filters.iter().enumerate() {
        let _ = Reflect::set(
            &filters.get(i as u32),
            &JsValue::from_str("estimate"),
            &Float64Array::from(f.estimate.as_slice()),
        );
    }
    Ok(object)
}

/// `decimate(x, columns)`: `{ index, value }` (`Float64Array`s), the minimum and maximum of
/// each of `columns` runs of `x`, for drawing a long series.
#[wasm_bindgen]
pub fn decimate(x: &[f64], columns: u32) -> JsValue {
    let (index, value) = plot::decimate(x, columns as usize);
    let object = Object::new();
    let _ = Reflect::set(
        &object,
        &"index".into(),
        &Float64Array::from(index.as_slice()),
    );
    let _ = Reflect::set(
        &object,
        &"value".into(),
        &Float64Array::from(value.as_slice()),
    );
    object.into()
}

/// The size and labels of a chart.
#[derive(Deserialize, Default)]
#[serde(default, rename_all = "camelCase")]
struct ChartOptions {
    width: Option<u32>,
    height: Option<u32>,
    x_label: Option<String>,
    y_label: Option<String>,
    unit: Option<String>,
    criterion: Option<String>,
}

fn chart_options(options: JsValue) -> Result<ChartOptions, Error> {
    let keys = ["width", "height", "xLabel", "yLabel", "unit", "criterion"];
    Ok(options_of(options, "chart", &keys)?.unwrap_or_default())
}

/// `x` or `y` of a line: a `Float64Array` or an array of numbers.
fn floats_of(object: &JsValue, key: &str) -> Vec<f64> {
    let value = Reflect::get(object, &JsValue::from_str(key)).unwrap_or_default();
    if value.is_undefined() || value.is_null() {
        return Vec::new();
    }
    Float64Array::new(&value).to_vec()
}

/// `plotLines([{ name, x, y }], { width?, height?, xLabel?, yLabel? })`: an SVG string.
#[wasm_bindgen(js_name = plotLines)]
pub fn plot_lines(lines: JsValue, options: JsValue) -> Result<String, JsError> {
    let o = chart_options(options)?;
    let lines = Array::from(&lines);
    let data: Vec<(String, Vec<f64>, Vec<f64>)> = lines
        .iter()
        .map(|l| {
            let name = Reflect::get(&l, &"name".into())
                .ok()
                .and_then(|n| n.as_string());
            (
                name.unwrap_or_default(),
                floats_of(&l, "x"),
                floats_of(&l, "y"),
            )
        })
        .collect();
    let lines: Vec<plot::Line> = data
        .iter()
        .map(|(name, x, y)| plot::Line { name, x, y })
        .collect();
    let (x_label, y_label) = (o.x_label.unwrap_or_default(), o.y_label.unwrap_or_default());
    Ok(plot::svg(
        o.width.unwrap_or(720),
        o.height.unwrap_or(300),
        |root| plot::draw_lines(root, &lines, &x_label, &y_label),
    )?)
}

/// `plotCorrelogram(values, band, { width?, height?, yLabel? })`: an SVG string.
#[wasm_bindgen(js_name = plotCorrelogram)]
pub fn plot_correlogram(values: &[f64], band: &[f64], options: JsValue) -> Result<String, JsError> {
    let o = chart_options(options)?;
    let label = o.y_label.unwrap_or_default();
    Ok(plot::svg(
        o.width.unwrap_or(360),
        o.height.unwrap_or(240),
        |root| plot::draw_correlogram(root, values, band, &label),
    )?)
}

/// `plotAllan([{ name, curve, fitted? }], { width?, height?, unit? })`: an SVG string; `curve` is
/// an `allanDeviation` result, `fitted` a `fitNoiseModel` result's `fitted`.
#[wasm_bindgen(js_name = plotAllan)]
pub fn plot_allan(lines: JsValue, options: JsValue) -> Result<String, JsError> {
    let o = chart_options(options)?;
    let mut data = Vec::new();
    for l in Array::from(&lines).iter() {
        let name = Reflect::get(&l, &"name".into())
            .ok()
            .and_then(|n| n.as_string());
        let curve = allan_curve(Reflect::get(&l, &"curve".into()).unwrap_or_default())?;
        let fitted = floats_of(&l, "fitted");
        data.push((name.unwrap_or_default(), curve, fitted));
    }
    let lines: Vec<plot::AllanLine> = data
        .iter()
        .map(|(name, curve, fitted)| plot::AllanLine {
            name,
            curve,
            fitted: (fitted.len() == curve.tau.len()).then_some(fitted.as_slice()),
        })
        .collect();
    let unit = o.unit.unwrap_or_default();
    Ok(plot::svg(
        o.width.unwrap_or(720),
        o.height.unwrap_or(420),
        |root| plot::draw_allan(root, &lines, &unit),
    )?)
}

/// `plotGrid(values, [p, q], { width?, height?, criterion? })`: the AIC or BIC grid (`values[p][q]`,
/// null where a cell failed) as an SVG heat map with the chosen cell outlined.
#[wasm_bindgen(js_name = plotGrid)]
pub fn plot_grid(values: JsValue, chosen: &[u32], options: JsValue) -> Result<String, JsError> {
    let o = chart_options(options)?;
    let values: Vec<Vec<Option<f64>>> =
        serde_wasm_bindgen::from_value(values).map_err(|e| Error::InvalidOption {
            name: "values".into(),
            message: e.to_string(),
        })?;
    let chosen = (
        chosen.first().copied().unwrap_or(0) as usize,
        chosen.get(1).copied().unwrap_or(0) as usize,
    );
    let criterion = o.criterion.unwrap_or_else(|| "BIC".into());
    Ok(plot::svg(
        o.width.unwrap_or(360),
        o.height.unwrap_or(260),
        |root| plot::draw_grid(root, &values, chosen, &criterion),
    )?)
}

/// `allanDeviation(y, { rate, kind?, taus?, dataType?, confidence? })`:
/// `{ kind, tau, dev, error, count, alpha, edf, low, high, confidence }` (plain arrays; NaN where
/// an interval does not exist). `confidence: null` skips the intervals.
#[wasm_bindgen(js_name = allanDeviation)]
pub fn allan_deviation(y: &[f64], options: JsValue) -> Result<JsValue, JsError> {
    #[derive(Deserialize)]
    #[serde(untagged)]
    enum JsTaus {
        Name(String),
        Values(Vec<f64>),
    }
    #[derive(Deserialize)]
    #[serde(rename_all = "camelCase")]
    struct Js {
        rate: Option<f64>,
        kind: Option<String>,
        taus: Option<JsTaus>,
        data_type: Option<String>,
        #[serde(default, deserialize_with = "present_or_null")]
        confidence: Option<Option<f64>>,
    }
    let keys = ["rate", "kind", "taus", "dataType", "confidence"];
    let js: Js = options_of(options, "allanDeviation", &keys)?.ok_or_else(rate_required)?;
    let mut options = allan::AllanOptions::new(js.rate.ok_or_else(rate_required)?);
    if let Some(kind) = js.kind {
        options.kind = allan::Kind::from_name(&kind)?;
    }
    match js.taus {
        None => {}
        Some(JsTaus::Name(name)) => options.taus = allan::Taus::from_name(&name)?,
        Some(JsTaus::Values(taus)) => options.taus = allan::Taus::Explicit(taus),
    }
    if let Some(data_type) = js.data_type {
        options.data_type = allan::DataType::from_name(&data_type)?;
    }
    if let Some(confidence) = js.confidence {
        options.confidence = confidence;
    }
    Ok(to_js(&allan::allan_deviation(y, &options)?)?)
}

/// `fitNoiseModel(allan, { method?, terms? })`: the five coefficients `{ value, low, high }` or
/// null, with `method`, `confidence` and `fitted` (the model's deviation at each τ).
#[wasm_bindgen(js_name = fitNoiseModel)]
pub fn fit_noise_model(allan: JsValue, options: JsValue) -> Result<JsValue, JsError> {
    #[derive(Deserialize)]
    struct Js {
        method: Option<String>,
        terms: Option<Vec<String>>,
    }
    let curve = allan_curve(allan)?;
    let js: Option<Js> = options_of(options, "fitNoiseModel", &["method", "terms"])?;
    let (method, names) = js.map_or((None, None), |j| (j.method, j.terms));
    let method = match method.as_deref() {
        None | Some("weighted") => allan::noise_model::FitMethod::Weighted,
        Some("slopes") => allan::noise_model::FitMethod::Slopes,
        Some(other) => {
            return Err(Error::InvalidOption {
                name: "method".into(),
                message: format!("expected 'weighted' or 'slopes', found {other:?}"),
            }
            .into())
        }
    };
    let mut terms = [true; 5];
    if let Some(names) = names {
        terms = [false; 5];
        for name in names {
            let j = TERMS
                .iter()
                .position(|t| *t == name)
                .ok_or_else(|| Error::InvalidOption {
                    name: "terms".into(),
                    message: format!("no term {name:?} (known: {})", TERMS.join(", ")),
                })?;
            terms[j] = true;
        }
    }
    Ok(to_js(&allan::noise_model::fit_noise_model(
        &curve, method, terms,
    )?)?)
}

/// The names of the five terms, in the order Q, N, B, K, R.
const TERMS: [&str; 5] = [
    "quantization",
    "angleRandomWalk",
    "biasInstability",
    "rateRandomWalk",
    "rateRamp",
];

/// `simulateGyro({ rate, n, seed, quantization?, angleRandomWalk?, biasInstability?,
/// rateRandomWalk?, rateRamp? })`: seeded rate samples (`Float64Array`).
#[wasm_bindgen(js_name = simulateGyro)]
pub fn simulate_gyro(options: JsValue) -> Result<Float64Array, JsError> {
    #[derive(Deserialize)]
    #[serde(rename_all = "camelCase")]
    struct Js {
        rate: Option<f64>,
        n: Option<f64>,
        seed: Option<f64>,
        quantization: Option<f64>,
        angle_random_walk: Option<f64>,
        bias_instability: Option<f64>,
        rate_random_walk: Option<f64>,
        rate_ramp: Option<f64>,
    }
    let keys = [&["rate", "n", "seed"][..], &TERMS[..]].concat();
    let js: Js =
        options_of(options, "simulateGyro", &keys)?.ok_or_else(|| Error::InvalidOption {
            name: "simulateGyro options".into(),
            message: "needs { rate, n, seed, … }".into(),
        })?;
    let required = |name: &str, v: Option<f64>| {
        v.ok_or_else(|| Error::InvalidOption {
            name: name.into(),
            message: "is required".into(),
        })
    };
    let rate = required("rate", js.rate)?;
    let n = required("n", js.n)?;
    if !(n.fract() == 0.0 && (1.0..=1e9).contains(&n)) {
        return Err(Error::InvalidOption {
            name: "n".into(),
            message: format!("expected a whole number of samples from 1 to 1e9, found {n}"),
        }
        .into());
    }
    let seed = seed_of(required("seed", js.seed)?)?;
    let noise = allan::simulate::GyroNoise {
        quantization: js.quantization.unwrap_or(0.0),
        angle_random_walk: js.angle_random_walk.unwrap_or(0.0),
        bias_instability: js.bias_instability.unwrap_or(0.0),
        rate_random_walk: js.rate_random_walk.unwrap_or(0.0),
        rate_ramp: js.rate_ramp.unwrap_or(0.0),
    };
    let y = allan::simulate::simulate_gyro(rate, n as usize, seed, &noise)?;
    Ok(Float64Array::from(y.as_slice()))
}

/// `convertNoiseModel(model, { rateUnit, system? })`: the coefficients of a `fitNoiseModel`
/// result (in `rateUnit`: 'deg/s', 'deg/h', 'rad/s') as `{ value, low, high, unit }` in the
/// `'gyro'` units (µrad, °/√h, °/h, °/h/√h, °/h², the default) or `'si'` ones (µrad,
/// rad/s/√Hz, rad/s, rad/s²/√Hz, rad/s²).
#[wasm_bindgen(js_name = convertNoiseModel)]
pub fn convert_noise_model(model: JsValue, options: JsValue) -> Result<JsValue, JsError> {
    let model = noise_model_of(model)?;
    let (unit, system) = unit_options(options, "convertNoiseModel", "system")?;
    let system = allan::units::UnitSystem::from_name(system.as_deref().unwrap_or("gyro"))?;
    Ok(to_js(&allan::units::convert(&model, unit, system))?)
}

/// `kalibrYaml(model, { rateUnit, rate })`: the gyroscope lines of a Kalibr `imu.yaml`.
#[wasm_bindgen(js_name = kalibrYaml)]
pub fn kalibr_yaml(model: JsValue, options: JsValue) -> Result<String, JsError> {
    #[derive(Deserialize)]
    #[serde(rename_all = "camelCase")]
    struct Js {
        rate_unit: Option<String>,
        rate: Option<f64>,
    }
    let model = noise_model_of(model)?;
    let js: Js = options_of(options, "kalibrYaml", &["rateUnit", "rate"])?.ok_or_else(|| {
        Error::InvalidOption {
            name: "kalibrYaml options".into(),
            message: "needs { rateUnit, rate }".into(),
        }
    })?;
    let unit = allan::units::RateUnit::from_name(js.rate_unit.as_deref().unwrap_or(""))?;
    let rate = js.rate.ok_or_else(rate_required)?;
    Ok(allan::units::kalibr_yaml(&model, unit, rate)?)
}

/// `{ rateUnit, <other>? }`.
fn unit_options(
    options: JsValue,
    function: &str,
    other: &str,
) -> Result<(allan::units::RateUnit, Option<String>), Error> {
    let keys = ["rateUnit", other];
    let value: Option<std::collections::HashMap<String, String>> =
        options_of(options, function, &keys)?;
    let value = value.unwrap_or_default();
    let unit = allan::units::RateUnit::from_name(value.get("rateUnit").map_or("", String::as_str))?;
    Ok((unit, value.get(other).cloned()))
}

/// A curve as `allanDeviation` returns it (NaN or null where a value does not exist, so that a
/// report read back from JSON works too).
fn allan_curve(value: JsValue) -> Result<allan::AllanCurve, Error> {
    #[derive(Deserialize)]
    struct Js {
        kind: String,
        rate: f64,
        tau: Vec<f64>,
        dev: Vec<f64>,
        error: Option<Vec<Option<f64>>>,
        count: Vec<f64>,
        alpha: Option<Vec<i32>>,
        edf: Option<Vec<Option<f64>>>,
        low: Option<Vec<Option<f64>>>,
        high: Option<Vec<Option<f64>>>,
        confidence: Option<f64>,
    }
    let keys = [
        "kind",
        "rate",
        "tau",
        "dev",
        "error",
        "count",
        "alpha",
        "edf",
        "low",
        "high",
        "confidence",
    ];
    let js: Js =
        options_of(value, "fitNoiseModel(allan)", &keys)?.ok_or_else(|| Error::InvalidOption {
            name: "allan".into(),
            message: "fitNoiseModel needs the result of allanDeviation".into(),
        })?;
    let n = js.tau.len();
    let floats = |name: &str, v: Option<Vec<Option<f64>>>| -> Result<Vec<f64>, Error> {
        let v: Vec<f64> = v
            .unwrap_or_default()
            .into_iter()
            .map(|x| x.unwrap_or(f64::NAN))
            .collect();
        if !v.is_empty() && v.len() != n {
            return Err(Error::InvalidOption {
                name: format!("allan.{name}"),
                message: format!("has {} values for {n} τ", v.len()),
            });
        }
        Ok(v)
    };
    if js.dev.len() != n || js.count.len() != n {
        return Err(Error::InvalidOption {
            name: "allan".into(),
            message: format!(
                "tau, dev and count must have the same length ({n}, {}, {})",
                js.dev.len(),
                js.count.len()
            ),
        });
    }
    Ok(allan::AllanCurve {
        kind: allan::Kind::from_name(&js.kind)?,
        rate: js.rate,
        error: floats("error", js.error)?,
        count: js.count.iter().map(|c| *c as usize).collect(),
        alpha: js.alpha.unwrap_or_default(),
        edf: floats("edf", js.edf)?,
        low: floats("low", js.low)?,
        high: floats("high", js.high)?,
        confidence: js.confidence.unwrap_or(f64::NAN),
        tau: js.tau,
        dev: js.dev,
    })
}

/// A `fitNoiseModel` result.
fn noise_model_of(value: JsValue) -> Result<allan::noise_model::NoiseModel, Error> {
    #[derive(Deserialize)]
    struct JsCoefficient {
        value: f64,
        low: Option<f64>,
        high: Option<f64>,
    }
    #[derive(Deserialize)]
    #[serde(rename_all = "camelCase")]
    struct Js {
        quantization: Option<JsCoefficient>,
        angle_random_walk: Option<JsCoefficient>,
        bias_instability: Option<JsCoefficient>,
        rate_random_walk: Option<JsCoefficient>,
        rate_ramp: Option<JsCoefficient>,
        method: Option<String>,
        confidence: Option<f64>,
        fitted: Option<Vec<Option<f64>>>,
    }
    let keys = [&TERMS[..], &["method", "confidence", "fitted"][..]].concat();
    let js: Js = options_of(value, "noise model", &keys)?.ok_or_else(|| Error::InvalidOption {
        name: "model".into(),
        message: "expected the result of fitNoiseModel".into(),
    })?;
    let c = |c: Option<JsCoefficient>| {
        c.map(|c| allan::noise_model::Coefficient {
            value: c.value,
            low: c.low.unwrap_or(f64::NAN),
            high: c.high.unwrap_or(f64::NAN),
        })
    };
    Ok(allan::noise_model::NoiseModel {
        quantization: c(js.quantization),
        angle_random_walk: c(js.angle_random_walk),
        bias_instability: c(js.bias_instability),
        rate_random_walk: c(js.rate_random_walk),
        rate_ramp: c(js.rate_ramp),
        method: match js.method.as_deref() {
            Some("slopes") => allan::noise_model::FitMethod::Slopes,
            _ => allan::noise_model::FitMethod::Weighted,
        },
        confidence: js.confidence.unwrap_or(f64::NAN),
        fitted: js
            .fitted
            .unwrap_or_default()
            .into_iter()
            .map(|x| x.unwrap_or(f64::NAN))
            .collect(),
    })
}

fn rate_required() -> Error {
    Error::InvalidOption {
        name: "rate".into(),
        message: "allanDeviation needs the sample rate in Hz: { rate }".into(),
    }
}

/// `Some(None)` for an explicit `null`, `Some(Some(v))` for a value (with `#[serde(default)]`, an
/// absent key stays `None`).
fn present_or_null<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> Result<Option<Option<f64>>, D::Error> {
    Option::<f64>::deserialize(d).map(Some)
}

/// `simulateArma({ ar, ma, sigma2 }, n, seed)`: a seeded sample, the same on every platform.
#[wasm_bindgen(js_name = simulateArma)]
pub fn simulate_arma(model: JsValue, n: u32, seed: f64) -> Result<Float64Array, JsError> {
    let model = arma_model(model, "simulateArma")?;
    let x = arma::simulate::simulate_arma(&model, n as usize, seed_of(seed)?)?;
    Ok(Float64Array::from(x.as_slice()))
}

/// A seed: a whole number from 0 to 2^53 (what a JS number holds exactly).
fn seed_of(seed: f64) -> Result<u64, Error> {
    if !(seed.is_finite() && seed >= 0.0 && seed.fract() == 0.0 && seed < 9_007_199_254_740_992.0) {
        return Err(Error::InvalidOption {
            name: "seed".into(),
            message: format!("expected a non-negative integer below 2^53, found {seed}"),
        });
    }
    Ok(seed as u64)
}

/// A `{ ar, ma, sigma2 }` object.
fn arma_model(value: JsValue, function: &str) -> Result<ArmaModel, Error> {
    #[derive(Deserialize)]
    struct Js {
        ar: Option<Vec<f64>>,
        ma: Option<Vec<f64>>,
        sigma2: Option<f64>,
    }
    let js: Js = options_of(value, function, &["ar", "ma", "sigma2"])?.ok_or_else(|| {
        Error::InvalidOption {
            name: "model".into(),
            message: format!("{function} needs a model {{ ar, ma, sigma2 }}"),
        }
    })?;
    Ok(ArmaModel {
        ar: js.ar.unwrap_or_default(),
        ma: js.ma.unwrap_or_default(),
        sigma2: js.sigma2.unwrap_or(1.0),
    })
}

/// Only the constant-only regression of the tests is implemented; say so for any other.
fn constant_regression(regression: Option<&str>) -> Result<(), Error> {
    match regression {
        None | Some("c") => Ok(()),
        Some(other) => Err(Error::InvalidOption {
            name: "regression".into(),
            message: format!("only 'c' (a constant) is implemented, found {other:?}"),
        }),
    }
}

/// A small result as a plain object: maps as objects, `None` as `null` (so a report survives
/// JSON and an unfitted grid cell reads `null`, as API.md says); NaN stays NaN.
fn to_js<T: serde::Serialize>(value: &T) -> Result<JsValue, serde_wasm_bindgen::Error> {
    let serializer = serde_wasm_bindgen::Serializer::new()
        .serialize_missing_as_null(true)
        .serialize_maps_as_objects(true);
    value.serialize(&serializer)
}

/// The options object of `parseCsv`, as written in JS.
#[derive(Deserialize)]
#[serde(rename_all = "camelCase")]
struct JsCsvOptions {
    delimiter: Option<String>,
    header: Option<bool>,
    /// A one-character string; `""` or `false` turns comments off.
    comment: Option<CommentOption>,
    /// `'error'` (default) or `'skip'`.
    on_bad_row: Option<String>,
    /// A column name, `'first-increasing'`, or `false`.
    time_column: Option<CommentOption>,
    /// Total bytes expected (e.g. `file.size`), for a single reservation of the columns.
    size_hint: Option<f64>,
}

/// A string, or `false` to turn the thing off.
#[derive(Deserialize)]
#[serde(untagged)]
enum CommentOption {
    Char(String),
    Off(bool),
}

fn csv_options(value: JsValue) -> Result<CsvOptions, Error> {
    let keys = [
        "delimiter",
        "header",
        "comment",
        "onBadRow",
        "timeColumn",
        "sizeHint",
    ];
    let Some(js) = options_of::<JsCsvOptions>(value, "parseCsv", &keys)? else {
        return Ok(CsvOptions::default());
    };
    let comment = match js.comment {
        None => CsvOptions::default().comment,
        Some(CommentOption::Off(false)) => None,
        Some(CommentOption::Char(s)) if s.is_empty() => None,
        Some(CommentOption::Char(s)) if s.len() == 1 && s.is_ascii() => Some(s.as_bytes()[0]),
        Some(other) => {
            let found = match other {
                CommentOption::Char(s) => format!("{s:?}"),
                CommentOption::Off(b) => b.to_string(),
            };
            return Err(Error::InvalidOption {
                name: "comment".into(),
                message: format!("expected one ASCII character, \"\" or false, found {found}"),
            });
        }
    };
    let on_bad_row = match js.on_bad_row.as_deref() {
        None | Some("error") => BadRows::Error,
        Some("skip") => BadRows::Skip,
        Some(other) => {
            return Err(Error::InvalidOption {
                name: "onBadRow".into(),
                message: format!("expected 'error' or 'skip', found {other:?}"),
            })
        }
    };
    let time_column = match js.time_column {
        None => TimeColumn::ByName,
        Some(CommentOption::Off(false)) => TimeColumn::Off,
        Some(CommentOption::Char(s)) if s == "first-increasing" => TimeColumn::FirstIncreasing,
        Some(CommentOption::Char(s)) if !s.is_empty() => TimeColumn::Named(s),
        Some(_) => {
            return Err(Error::InvalidOption {
                name: "timeColumn".into(),
                message: "expected a column name, 'first-increasing' or false".into(),
            })
        }
    };
    let size_hint = match js.size_hint {
        Some(n) if n.is_finite() && n >= 0.0 => Some(n as usize),
        None => None,
        Some(n) => {
            return Err(Error::InvalidOption {
                name: "sizeHint".into(),
                message: format!("expected a number of bytes, found {n}"),
            })
        }
    };
    Ok(CsvOptions {
        delimiter: js
            .delimiter
            .as_deref()
            .map(Delimiter::from_name)
            .transpose()?,
        header: js.header,
        comment,
        on_bad_row,
        time_column,
        size_hint,
    })
}

/// Reads an options object: `None` for `undefined`/`null`, an error naming the key for an
/// unknown key (serde-wasm-bindgen reads only a struct's own fields, so `deny_unknown_fields`
/// alone never fires) or a value of the wrong type.
fn options_of<T: serde::de::DeserializeOwned>(
    value: JsValue,
    function: &str,
    keys: &[&str],
) -> Result<Option<T>, Error> {
    if value.is_undefined() || value.is_null() {
        return Ok(None);
    }
    if !value.is_object() || Array::is_array(&value) {
        return Err(Error::InvalidOption {
            name: format!("{function} options"),
            message: "expected a plain object".into(),
        });
    }
    for key in Object::keys(value.unchecked_ref::<Object>()).iter() {
        let key = key.as_string().unwrap_or_default();
        if !keys.contains(&key.as_str()) {
            return Err(Error::InvalidOption {
                name: key,
                message: format!("{function} has no such option (known: {})", keys.join(", ")),
            });
        }
    }
    serde_wasm_bindgen::from_value(value)
        .map(Some)
        .map_err(|e| Error::InvalidOption {
            name: format!("{function} options"),
            message: e.to_string(),
        })
}

/// `{ columns, data: Float64Array[], rows, sampleRate?, timeColumn?, warnings }`.
fn table_to_js(table: CsvTable, data: Vec<Float64Array>) -> JsValue {
    let object = Object::new();
    let set = |key: &str, value: JsValue| {
        // Setting a property on a fresh plain object cannot fail.
        let _ = Reflect::set(&object, &JsValue::from_str(key), &value);
    };
    let columns: Array = table.columns.iter().map(|c| JsValue::from_str(c)).collect();
    let data: Array = data.into_iter().map(JsValue::from).collect();
    let warnings: Array = table
        .warnings
        .iter()
        .map(|w| JsValue::from_str(w))
        .collect();
    set("columns", columns.into());
    set("data", data.into());
    set("rows", JsValue::from_f64(table.rows as f64));
    if let Some(rate) = table.sample_rate {
        set("sampleRate", JsValue::from_f64(rate));
    }
    if let Some(i) = table.time_column {
        set("timeColumn", JsValue::from_str(&table.columns[i]));
    }
    set("warnings", warnings.into());
    object.into()
}
