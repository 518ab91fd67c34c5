//! The JavaScript API (wasm32 only): converts, calls the core, converts back; nothing more.
//!
//! - In: series as a `Float64Array` or a `number[]`, copied in with a fallible allocation
//!   ([`series_in`]: a series too big for wasm memory is an error naming its size); whole numbers
//!   as `f64`, checked here, since wasm-bindgen would wrap them into `u32`; every options object
//!   into the core's own options type through serde ([`options`]), so that the core owns every
//!   default, name and check. Unknown keys are refused with the list of known ones, read from
//!   the type itself ([`field_names`]).
//! - Out: the core's result types through serde-wasm-bindgen ([`to_js`]); their bulk series
//!   (the fields the core marks with `series::bulk`) become one `Float64Array` each ([`Bulk`]).
//! - Errors: the core's [`Error`] speaks Rust; [`Failure`] turns it into a JS `Error` once, at
//!   `?`, mapping Rust names to the JS ones (`arma::fit` → `fitArma`, `long_ar_order` →
//!   `longArOrder`).
//!
//! The names and keys are the contract of `docs/api.md`.

use js_sys::{Array, Float64Array, Object, Uint8Array};
use serde::de::DeserializeOwned;
use serde::Serialize;
use wasm_bindgen::prelude::*;

use crate::allan::{self, noise_model::NoiseModel};
use crate::arma::{self, select::SelectOptions, ArmaModel, ArmaSpec};
use crate::error::{camel_backticks, option_name, Error, NO_SUCH_OPTION};
use crate::io::csv::{self, CsvOptions};
use crate::io::log;
use crate::kalman::{self, KalmanOptions};
use crate::pipeline::{self, Settings};
use crate::plot::{self, AllanLineData, ChartOptions, LineData};
use crate::series::{self, Bulk};
use crate::stats::{self, AdfOptions, KpssOptions, LjungBoxOptions};

// ---- conversions --------------------------------------------------------------------------

/// A JS `Error` made from the core's error, its Rust names mapped to the JS ones.
#[derive(Debug)]
pub struct Failure(String);

impl Failure {
    /// The message the JS `Error` carries.
    pub fn message(&self) -> &str {
        &self.0
    }
}

impl From<Error> for Failure {
    fn from(e: Error) -> Self {
        Failure(js_message(&e))
    }
}

impl From<serde_wasm_bindgen::Error> for Failure {
    fn from(e: serde_wasm_bindgen::Error) -> Self {
        Failure(format!("could not convert the result: {e}"))
    }
}

impl From<Failure> for JsValue {
    fn from(f: Failure) -> JsValue {
        js_sys::Error::new(&f.0).into()
    }
}

/// The JS function for each Rust item that errors name.
const JS_NAMES: &[(&str, &str)] = &[
    ("allan::allan_deviation", "allanDeviation"),
    (
        "allan::config",
        "the config writer (filterConfig, kalibrYaml)",
    ),
    (
        "allan::edf_greenhall",
        "allanDeviation (degrees of freedom)",
    ),
    ("allan::fit_noise_model", "fitNoiseModel"),
    ("allan::noise_id", "allanDeviation (noise identification)"),
    ("allan::simulate_gyro", "simulateGyro"),
    ("allan::units::convert", "convertNoiseModel"),
    ("allan::units::increments_to_rate", "incrementsToRate"),
    ("allan::units::kalibr_yaml", "kalibrYaml"),
    ("arma::fit", "fitArma"),
    ("arma::hannan_rissanen", "fitArma (Hannan–Rissanen)"),
    ("arma::select_order", "selectArmaOrder"),
    ("arma::simulate_arma", "simulateArma"),
    ("arma::state_space", "the ARMA model"),
    ("io::csv::parse_csv", "parseCsv"),
    ("io::csv::push", "CsvParser.push"),
    ("io::log::parse_log", "parseLog"),
    ("io::log::push", "LogReader.push"),
    ("io::log::append_share", "LogReader.appendShare"),
    ("io::log::finish_share", "LogReader.finishShare"),
    (
        "kalman::estimate_r",
        "kalmanFilter (R by maximum likelihood)",
    ),
    ("kalman::filter", "kalmanFilter"),
    ("kalman::smooth", "kalmanFilter (smooth)"),
    ("noise::detect_outliers", "detectOutliers"),
    ("noise::fit_gmwm", "fitGmwm"),
    ("noise::goodness_of_fit", "fitGmwm (goodness of fit)"),
    (
        "noise::goodness_of_fit_projected",
        "fitGmwm (goodness of fit)",
    ),
    ("noise::simulate", "the GMWM bootstrap (simulation)"),
    ("noise::wavelet_variance", "waveletVariance"),
    ("pipeline::analyze", "analyze"),
    ("pipeline::noise", "analyzeNoise"),
    ("plot::svg", "chart"),
    ("series::demean", "demean"),
    ("series::describe", "describe"),
    ("series::detrend", "detrend"),
    ("series::difference", "difference"),
    ("stats::acf", "acf"),
    ("stats::adf_test", "adfTest"),
    ("stats::autocovariance", "acf"),
    ("stats::jarque_bera", "jarqueBera"),
    ("stats::kpss_test", "kpssTest"),
    ("stats::ols", "least squares"),
    ("stats::pacf", "pacf"),
    ("stats::yule_walker", "Yule–Walker"),
];

/// The message a JS user reads: option names in camelCase, functions by their JS names.
fn js_message(e: &Error) -> String {
    match e {
        Error::InvalidOption { name, message } => {
            format!(
                "option `{}`: {}",
                option_name(name, message),
                camel_backticks(message)
            )
        }
        Error::InvalidInput { what, message } => {
            let name = JS_NAMES.iter().find(|(rust, _)| rust == what);
            format!(
                "{}: {}",
                name.map_or(*what, |(_, js)| js),
                camel_backticks(message)
            )
        }
        other => other.to_string(),
    }
}

/// On wasm32 a bulk series crosses to JS as one `Float64Array`; for any other serializer (JSON
/// made inside wasm, say) it stays the plain sequence it is natively.
impl Serialize for Bulk<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        if std::any::type_name::<S>().contains("serde_wasm_bindgen") {
            serde_wasm_bindgen::preserve::serialize(&Float64Array::from(self.0), s)
        } else {
            s.collect_seq(self.0)
        }
    }
}

/// A result as a plain object: maps as objects, `None` as `null` (so that a report survives
/// JSON and an unfitted grid cell reads `null`); NaN stays NaN.
fn to_js<T: Serialize>(value: &T) -> Result<JsValue, Failure> {
    let serializer = serde_wasm_bindgen::Serializer::new()
        .serialize_missing_as_null(true)
        .serialize_maps_as_objects(true);
    Ok(value.serialize(&serializer)?)
}

/// Reads an options object (`undefined` or `null`: `{}`) into the core's type `T`. Keys that
/// `T` does not have are refused, naming the known ones (serde-wasm-bindgen reads only a
/// struct's own fields, so `deny_unknown_fields` alone would never see them); a value of the
/// wrong type is refused naming its key.
fn options<T: DeserializeOwned>(value: JsValue, function: &str) -> Result<T, Error> {
    let value = if value.is_undefined() || value.is_null() {
        Object::new().into()
    } else if !value.is_object() || Array::is_array(&value) {
        return Err(Error::InvalidOption {
            name: format!("{function} options"),
            message: "expected a plain object".into(),
        });
    } else {
        value
    };
    if let Some(known) = field_names::<T>() {
        for key in Object::keys(value.unchecked_ref::<Object>()).iter() {
            let key = key.as_string().unwrap_or_default();
            if !known.contains(&key.as_str()) {
                let known = known.join(", ");
                return Err(Error::InvalidOption {
                    name: key,
                    message: format!("{function} {NO_SUCH_OPTION} (known: {known})"),
                });
            }
        }
    }
    from_js(value, function)
}

/// An argument that must be given (a model, a curve), read as [`options`] reads one.
fn required<T: DeserializeOwned>(value: JsValue, what: &str, hint: &str) -> Result<T, Error> {
    if value.is_undefined() || value.is_null() {
        return Err(Error::InvalidOption {
            name: what.into(),
            message: format!("is required: {hint}"),
        });
    }
    options(value, what)
}

/// Reads a value into `T` by serde, a failure naming the key where it happened.
fn from_js<T: DeserializeOwned>(value: JsValue, what: &str) -> Result<T, Error> {
    let deserializer = serde_wasm_bindgen::Deserializer::from(value);
    serde_path_to_error::deserialize(deserializer).map_err(|e| {
        let path = e.path().to_string();
        // serde-wasm-bindgen's errors are JS `Error`s, whose text starts "Error: ".
        let text = e.into_inner().to_string();
        let message = text
            .strip_prefix("Error: ")
            .unwrap_or(&text)
            .replace("unit value", "null");
        if let Some(field) = message
            .strip_prefix("missing field `")
            .and_then(|m| m.strip_suffix('`'))
        {
            let name = if path == "." {
                field.to_string()
            } else {
                format!("{path}.{field}")
            };
            return Error::InvalidOption {
                name,
                message: "is required".into(),
            };
        }
        let name = if path == "." { what.to_string() } else { path };
        Error::InvalidOption { name, message }
    })
}

/// The field names of a struct type `T`, read from its `Deserialize` impl (which hands them to
/// `deserialize_struct`); `None` for a type that is not a plain struct.
fn field_names<T: DeserializeOwned>() -> Option<&'static [&'static str]> {
    use serde::de::{self, Visitor};
    struct Probe(Option<&'static [&'static str]>);
    impl<'de> de::Deserializer<'de> for &mut Probe {
        type Error = de::value::Error;
        fn deserialize_any<V: Visitor<'de>>(self, _: V) -> Result<V::Value, Self::Error> {
            Err(de::Error::custom("probe"))
        }
        fn deserialize_struct<V: Visitor<'de>>(
            self,
            _: &'static str,
            fields: &'static [&'static str],
            _: V,
        ) -> Result<V::Value, Self::Error> {
            self.0 = Some(fields);
            Err(de::Error::custom("probe"))
        }
        serde::forward_to_deserialize_any! {
            bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf
            option unit unit_struct newtype_struct seq tuple tuple_struct map enum identifier
            ignored_any
        }
    }
    let mut probe = Probe(None);
    let _ = T::deserialize(&mut probe);
    probe.0
}

/// A whole number from JS (a count, an order, a lag): finite, ≥ 0, whole and below 2^53.
fn whole(value: f64, name: &str) -> Result<usize, Error> {
    let invalid = |message: String| Error::InvalidOption {
        name: name.into(),
        message,
    };
    if !(value.is_finite() && value >= 0.0 && value.fract() == 0.0 && value < 2f64.powi(53)) {
        return Err(invalid(format!(
            "expected a whole number ≥ 0, found {value}"
        )));
    }
    usize::try_from(value as u64).map_err(|_| invalid(format!("{value} is too large here")))
}

/// A seed: a whole number from 0 to 2^53 (what a JS number holds exactly).
fn seed(value: f64) -> Result<u64, Error> {
    if !(value.is_finite() && value >= 0.0 && value.fract() == 0.0 && value < 2f64.powi(53)) {
        return Err(Error::InvalidOption {
            name: "seed".into(),
            message: format!("expected a non-negative integer below 2^53, found {value}"),
        });
    }
    Ok(value as u64)
}

fn series_out(values: Vec<f64>) -> Float64Array {
    Float64Array::from(values.as_slice())
}

/// A series argument copied into wasm memory. A `Float64Array` is copied with a fallible
/// allocation (wasm-bindgen's own copy of a `&[f64]` aborts the module when memory runs out,
/// or throws "offset is out of bounds" past 4 GiB, before the core can refuse the size); a
/// `number[]` or another typed array goes through `new Float64Array(value)` first, as
/// wasm-bindgen's copy coerced it.
fn series_in(value: &JsValue, function: &str, name: &str) -> Result<Vec<f64>, Failure> {
    let bigint = value.is_instance_of::<js_sys::BigInt64Array>()
        || value.is_instance_of::<js_sys::BigUint64Array>();
    let array = if let Some(a) = value.dyn_ref::<Float64Array>() {
        a.clone()
    } else if !bigint && (Array::is_array(value) || js_sys::ArrayBuffer::is_view(value)) {
        Float64Array::new(value)
    } else {
        let found = if value.is_null() {
            "null".to_string()
        } else if bigint {
            "a BigInt array (convert it: Float64Array.from(x, Number))".to_string()
        } else {
            value.js_typeof().as_string().unwrap_or_default()
        };
        return Err(Failure(format!(
            "{function}: {name} must be a Float64Array or an array of numbers, found {found}"
        )));
    };
    let n = array.length() as usize;
    let mut out = zeroed(n).ok_or_else(|| {
        Failure(format!(
            "{function}: {name} has {n} values ({:.1} GB), more than the wasm module's memory \
             can hold (wasm32: one block of at most 2 GiB, 268 435 455 values; 4 GiB in all, \
             and the work needs more beside it)",
            n as f64 * 8e-9
        ))
    })?;
    array.copy_to(&mut out);
    Ok(out)
}

/// `n` zeros in a buffer allocated fallibly (`vec![0; n]` aborts the module when it cannot).
fn zeroed<T: Clone + Default>(n: usize) -> Option<Vec<T>> {
    let mut out = Vec::new();
    out.try_reserve_exact(n).ok()?;
    out.resize(n, T::default());
    Some(out)
}

// ---- data ---------------------------------------------------------------------------------

/// A bytes argument, which must be a `Uint8Array` (a Node `Buffer` is one). wasm-bindgen's
/// `&[u8]` also took a string, an `ArrayBuffer` or an array of numbers and read them as other
/// bytes (a string as none, an ArrayBuffer as none, 300 as 44): the CSV reader then reported a
/// file that was not the one given (the report's cases #141–#145).
fn bytes_arg(value: &JsValue, what: &'static str) -> Result<Vec<u8>, Error> {
    let mut out = Vec::new();
    bytes_arg_into(value, what, &mut out)?;
    Ok(out)
}

/// [`bytes_arg`] into `out`, whose memory is reused: a reader fed piece after piece allocates
/// and zeroes its copy of a piece once, not at every piece.
fn bytes_arg_into(value: &JsValue, what: &'static str, out: &mut Vec<u8>) -> Result<(), Error> {
    if let Some(bytes) = value.dyn_ref::<js_sys::Uint8Array>() {
        // Copied fallibly: `to_vec` aborts the module when the bytes do not fit.
        let n = bytes.length() as usize;
        out.truncate(n);
        out.try_reserve_exact(n - out.len())
            .map_err(|_| Error::InvalidInput {
                what,
                message: format!(
                    "the bytes are {n} ({:.1} GB), more than the wasm module's memory can hold \
                 (wasm32: one block of at most 2 GiB); read the file in chunks (CsvParser, \
                 LogReader)",
                    n as f64 * 1e-9
                ),
            })?;
        out.resize(n, 0);
        bytes.copy_to(out);
        return Ok(());
    }
    Err(not_bytes(value, what))
}

/// Why `value` is not a bytes argument (a `Uint8Array`), naming what it is.
fn not_bytes(value: &JsValue, what: &'static str) -> Error {
    let found = if value.is_string() {
        "a string: encode it first, new TextEncoder().encode(text)".to_string()
    } else if value.is_instance_of::<js_sys::ArrayBuffer>() {
        "an ArrayBuffer: wrap it, new Uint8Array(buffer)".to_string()
    } else if Array::is_array(value) {
        "an Array: make it a Uint8Array (its values must be bytes 0…255)".to_string()
    } else if value.is_undefined() || value.is_null() {
        "nothing".to_string()
    } else {
        format!("a {}", value.js_typeof().as_string().unwrap_or_default())
    };
    Error::InvalidInput {
        what,
        message: format!("the bytes must be a Uint8Array, found {found}"),
    }
}

/// `parseCsv(bytes, options?)`: the whole file at once.
#[wasm_bindgen(js_name = parseCsv)]
pub fn parse_csv(
    #[wasm_bindgen(unchecked_param_type = "Uint8Array")] bytes: JsValue,
    options: JsValue,
) -> Result<JsValue, Failure> {
    let bytes = bytes_arg(&bytes, "io::csv::parse_csv")?;
    let options: CsvOptions = self::options(options, "parseCsv")?;
    to_js(&csv::parse_csv(&bytes, options)?)
}

/// `new CsvParser(options?)`, `.push(chunk)`, `.finish()`: the same parser, fed in chunks.
///
/// After each chunk the rows read move out of wasm memory into the `Float64Array`s that
/// `finish` returns, so the peak is about the columns once (plus the time column, which the
/// parser keeps for its analysis) instead of twice: wasm memory never shrinks, and a copy at
/// the end would hold every value in it and in JS at once.
#[wasm_bindgen(js_name = CsvParser)]
pub struct JsCsvParser {
    inner: Option<csv::CsvParser>,
    columns: JsColumns,
    /// The pushed chunk, copied out of JS memory (its buffer reused from push to push).
    piece: Vec<u8>,
}

/// The rows drained so far: a `Float64Array` a column, its length the capacity.
#[derive(Default)]
struct JsColumns {
    arrays: Vec<Float64Array>,
    rows: usize,
    /// An array of the hinted size could not be allocated: the hint is not tried again (each
    /// failed try costs the engine a last-resort collection).
    hint_failed: bool,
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
        let hint = expected.filter(|_| !self.hint_failed);
        let Some(array) = self.arrays.get_mut(column) else {
            return 0;
        };
        let rows = self.rows as u32;
        let needed = self.rows + values.len();
        if (array.length() as usize) < needed {
            // Sized once to the rows the size hint implies (growing with the estimate, which
            // moves as the bytes come, copied every column a few dozen times: a third of a
            // 0.5 GB parse); a hint too big to allocate falls back to growth by half, and one
            // too big is trimmed at the end.
            let hinted = hint.filter(|&e| e >= needed);
            let at_hint = hinted.and_then(try_float64_array);
            self.hint_failed |= hinted.is_some() && at_hint.is_none();
            let grown = at_hint
                .or_else(|| try_float64_array(needed + needed / 2))
                .unwrap_or_else(|| {
                    Float64Array::new_with_length(needed.min(u32::MAX as usize) as u32)
                });
            grown.set(&array.subarray(0, rows), 0);
            *array = grown;
        }
        array.subarray(rows, needed as u32).copy_from(values);
        values.len()
    }

    /// The columns, `rows` long (a view when the array has a little room left; a copy when a
    /// wrong size hint left much more).
    fn finish(self) -> Array {
        let rows = self.rows as u32;
        self.arrays
            .into_iter()
            .map(|a| {
                if a.length() == rows {
                    a
                } else if a.length() - rows > rows / 16 + 1024 {
                    try_float64_array(rows as usize).map_or_else(
                        || a.subarray(0, rows),
                        |exact| {
                            exact.set(&a.subarray(0, rows), 0);
                            exact
                        },
                    )
                } else {
                    a.subarray(0, rows)
                }
            })
            .collect()
    }
}

/// A zeroed `Float64Array` of `len` values, or `None` when JS cannot allocate it (a length
/// over 2³² − 1, or no memory): `new_with_length` would throw through the module.
fn try_float64_array(len: usize) -> Option<Float64Array> {
    try_typed_array(Float64Array::new_with_length(0).constructor(), len)
}

/// A typed array of `len` elements made by `constructor` (fallibly, as above).
fn try_typed_array<T: JsCast>(constructor: js_sys::Function, len: usize) -> Option<T> {
    let len = u32::try_from(len).ok()?;
    let array = js_sys::Reflect::construct(&constructor, &Array::of1(&len.into())).ok()?;
    array.dyn_into().ok()
}

#[wasm_bindgen(js_class = CsvParser)]
impl JsCsvParser {
    /// A parser with the options of `parseCsv`.
    #[wasm_bindgen(constructor)]
    pub fn new(options: JsValue) -> Result<JsCsvParser, Failure> {
        let options: CsvOptions = self::options(options, "CsvParser")?;
        Ok(JsCsvParser {
            inner: Some(csv::CsvParser::new(options).draining()),
            columns: JsColumns::default(),
            piece: Vec::new(),
        })
    }

    /// Feeds the next chunk (a `Uint8Array`).
    pub fn push(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "Uint8Array")] chunk: JsValue,
    ) -> Result<(), Failure> {
        let parser = self.inner.as_mut().ok_or(Error::State(FINISHED))?;
        bytes_arg_into(&chunk, "io::csv::push", &mut self.piece)?;
        parser.push(&self.piece)?;
        let expected = parser.hinted_rows();
        self.columns
            .take_rows(expected, |sink| parser.drain_rows(sink));
        Ok(())
    }

    /// Ends the input; returns what `parseCsv` returns.
    pub fn finish(&mut self) -> Result<JsValue, Failure> {
        let parser = self.inner.take().ok_or(Error::State(FINISHED))?;
        self.piece = Vec::new(); // its memory, for the table
        let mut columns = std::mem::take(&mut self.columns);
        let expected = parser.hinted_rows();
        let table = columns.take_rows(expected, |sink| parser.finish_draining(sink))?;
        // The table's own columns are empty (drained): its data are the JS arrays.
        let object = to_js(&table)?;
        js_sys::Reflect::set(&object, &"data".into(), &columns.finish())
            .map_err(|_| Error::State("CsvParser: could not hand over the columns"))?;
        Ok(object)
    }
}

const FINISHED: &str = "CsvParser: finish() was already called";

/// `parseLog(bytes, { topic?, stamp?, verifyCrc? })`: a ROS 1 bag, an MCAP file or a PX4 ULog
/// read whole; what `parseCsv` returns (the IMU topic's columns with their roles, axes and
/// units) plus `format`, `topics`, `topic`, `stamp`, `startNs`, and `integrity` (MCAP chunk
/// CRCs) and `statedVariance` (the Imu covariances' diagonals) when the file has them.
#[wasm_bindgen(js_name = parseLog)]
pub fn parse_log(
    #[wasm_bindgen(unchecked_param_type = "Uint8Array")] bytes: JsValue,
    options: JsValue,
) -> Result<JsValue, Failure> {
    let bytes = bytes_arg(&bytes, "io::log::parse_log")?;
    let options: log::LogOptions = self::options(options, "parseLog")?;
    to_js(&log::parse_log(&bytes, options)?)
}

/// `new LogReader(options?, fileSize?, share?)`, `.nextOffset()`, `.push(chunk)`, `.finish()`:
/// the same reader fed in pieces, never the whole file: push the bytes that start at
/// `nextOffset()` (it may jump, to an index at the end and then to the chunks that hold the
/// topic) until it is `undefined`, then `finish()`.
///
/// Side by side (one reader per worker): `share: { index, of }` takes that share of an indexed
/// log's chunks. Share k > 0 ends with `finishShare()` (a `Uint8Array`); share 0, its own chunks
/// read, takes each in turn while `sharesPending()` is above 0 with `appendShare(bytes)`, or,
/// when one fails or never comes, `readRest()` and reads those chunks itself; then `finish()`.
#[wasm_bindgen(js_name = LogReader)]
pub struct JsLogReader {
    inner: Option<log::LogReader>,
    /// The pushed piece, copied out of JS memory.
    piece: Vec<u8>,
}

#[wasm_bindgen(js_class = LogReader)]
impl JsLogReader {
    /// A reader with the options of `parseLog`; `fileSize` (bytes) lets it read an index.
    #[wasm_bindgen(constructor)]
    pub fn new(
        options: JsValue,
        file_size: Option<f64>,
        share: JsValue,
    ) -> Result<JsLogReader, Failure> {
        let options: log::LogOptions = self::options(options, "LogReader")?;
        let size = file_size.map(|s| whole(s, "fileSize")).transpose()?;
        let share = if share.is_undefined() || share.is_null() {
            log::Share::WHOLE
        } else {
            let s: ShareOption = self::options(share, "LogReader share")?;
            log::Share::new(s.index, s.of)?
        };
        Ok(JsLogReader {
            inner: Some(log::LogReader::with_share(
                options,
                size.map(|s| s as u64),
                share,
            )),
            piece: Vec::new(),
        })
    }

    /// Share 0, its own chunks read: the shares still to append (0: none, or not split).
    #[wasm_bindgen(js_name = sharesPending)]
    pub fn shares_pending(&self) -> usize {
        self.inner
            .as_ref()
            .map_or(0, log::LogReader::shares_pending)
    }

    /// Share 0: appends the next share's `finishShare()` bytes.
    #[wasm_bindgen(js_name = appendShare)]
    pub fn append_share(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "Uint8Array")] bytes: JsValue,
    ) -> Result<(), Failure> {
        let reader = self.inner.as_mut().ok_or(Error::State(LOG_FINISHED))?;
        let Some(bytes) = bytes.dyn_ref::<Uint8Array>() else {
            return Err(not_bytes(&bytes, "io::log::append_share").into());
        };
        // Copied in pieces straight into the columns: a share of 6.5 M samples is 0.4 GB.
        let len = bytes.length() as usize;
        Ok(reader.append_share_from(len, &mut |at, out| {
            bytes
                .subarray(at as u32, (at + out.len()) as u32)
                .copy_to(out);
        })?)
    }

    /// Share 0: the chunks of the shares not appended are read here (`nextOffset()` asks).
    #[wasm_bindgen(js_name = readRest)]
    pub fn read_rest(&mut self) {
        if let Some(r) = self.inner.as_mut() {
            r.read_rest();
        }
    }

    /// A share k > 0: what it read, for share 0's `appendShare`.
    #[wasm_bindgen(js_name = finishShare)]
    pub fn finish_share(&mut self) -> Result<Uint8Array, Failure> {
        let reader = self.inner.take().ok_or(Error::State(LOG_FINISHED))?;
        self.piece = Vec::new();
        let share = reader.finish_share()?;
        let len = share.encoded_len();
        let out: Uint8Array = try_typed_array(Uint8Array::new_with_length(0).constructor(), len)
            .ok_or(Error::InvalidInput {
                what: "io::log::finish_share",
                message: format!("{len} bytes for the share could not be allocated"),
            })?;
        let mut at = 0u32;
        share.encode(|piece| {
            let end = at + piece.len() as u32;
            out.subarray(at, end).copy_from(piece);
            at = end;
        });
        Ok(out)
    }

    /// The offset of the next bytes wanted, or `undefined` when the reader needs no more.
    #[wasm_bindgen(js_name = nextOffset)]
    pub fn next_offset(&self) -> Option<f64> {
        self.inner.as_ref()?.next_offset().map(|o| o as f64)
    }

    /// Feeds the bytes that start at `nextOffset()`.
    pub fn push(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "Uint8Array")] chunk: JsValue,
    ) -> Result<(), Failure> {
        let reader = self.inner.as_mut().ok_or(Error::State(LOG_FINISHED))?;
        bytes_arg_into(&chunk, "io::log::push", &mut self.piece)?;
        Ok(reader.push(&self.piece)?)
    }

    /// Ends the input; returns what `parseLog` returns.
    pub fn finish(&mut self) -> Result<JsValue, Failure> {
        let reader = self.inner.take().ok_or(Error::State(LOG_FINISHED))?;
        self.piece = Vec::new(); // its memory, for the table
        to_js(&reader.finish()?)
    }
}

const LOG_FINISHED: &str = "LogReader: finish() was already called";

/// `{ index, of }` of `new LogReader(…, share)`.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct ShareOption {
    index: usize,
    of: usize,
}

/// `describe(x)`: `{ n, mean, variance, std, min, max, skewness, kurtosis }`.
#[wasm_bindgen]
pub fn describe(
    #[wasm_bindgen(unchecked_param_type = "Float64Array | number[]")] x: JsValue,
) -> Result<JsValue, Failure> {
    let x = &series_in(&x, "describe", "x")?;
    to_js(&series::describe(x)?)
}

/// `difference(x, order = 1)`: the `order`-th difference, `n - order` values.
#[wasm_bindgen]
pub fn difference(
    #[wasm_bindgen(unchecked_param_type = "Float64Array | number[]")] x: JsValue,
    order: Option<f64>,
) -> Result<Float64Array, Failure> {
    let x = &series_in(&x, "difference", "x")?;
    let order = whole(order.unwrap_or(1.0), "order")?;
    Ok(series_out(series::difference(x, order)?))
}

/// `demean(x)`: `x` minus its mean.
#[wasm_bindgen]
pub fn demean(
    #[wasm_bindgen(unchecked_param_type = "Float64Array | number[]")] x: JsValue,
) -> Result<Float64Array, Failure> {
    let x = &series_in(&x, "demean", "x")?;
    Ok(series_out(series::demean(x)?))
}

/// `detrend(x)`: `x` minus its least-squares line.
#[wasm_bindgen]
pub fn detrend(
    #[wasm_bindgen(unchecked_param_type = "Float64Array | number[]")] x: JsValue,
) -> Result<Float64Array, Failure> {
    let x = &series_in(&x, "detrend", "x")?;
    Ok(series_out(series::detrend(x)?))
}

// ---- identification -----------------------------------------------------------------------

/// `acf(x, nlags)`: `{ values, band }`, statsmodels `acf(x, nlags, fft=True, adjusted=False)`.
#[wasm_bindgen]
pub fn acf(
    #[wasm_bindgen(unchecked_param_type = "Float64Array | number[]")] x: JsValue,
    nlags: f64,
) -> Result<JsValue, Failure> {
    let x = &series_in(&x, "acf", "x")?;
    to_js(&stats::acf(x, whole(nlags, "nlags")?)?)
}

/// `pacf(x, nlags)`: `{ values, band }`, statsmodels `pacf(x, nlags, method='ywm')`.
#[wasm_bindgen]
pub fn pacf(
    #[wasm_bindgen(unchecked_param_type = "Float64Array | number[]")] x: JsValue,
    nlags: f64,
) -> Result<JsValue, Failure> {
    let x = &series_in(&x, "pacf", "x")?;
    to_js(&stats::pacf(x, whole(nlags, "nlags")?)?)
}

/// `adfTest(x, { maxLag?, autolag?, regression? })`: statsmodels `adfuller(x, regression='c')`.
#[wasm_bindgen(js_name = adfTest)]
pub fn adf_test(
    #[wasm_bindgen(unchecked_param_type = "Float64Array | number[]")] x: JsValue,
    options: JsValue,
) -> Result<JsValue, Failure> {
    let x = &series_in(&x, "adfTest", "x")?;
    let options: AdfOptions = self::options(options, "adfTest")?;
    to_js(&stats::adf_test(x, &options)?)
}

/// `kpssTest(x, { nlags?, regression? })`: statsmodels `kpss(x, regression='c', nlags='auto')`.
#[wasm_bindgen(js_name = kpssTest)]
pub fn kpss_test(
    #[wasm_bindgen(unchecked_param_type = "Float64Array | number[]")] x: JsValue,
    options: JsValue,
) -> Result<JsValue, Failure> {
    let x = &series_in(&x, "kpssTest", "x")?;
    let options: KpssOptions = self::options(options, "kpssTest")?;
    to_js(&stats::kpss_test(x, options.nlags)?)
}

/// `ljungBox(x, lags, { modelDf? })`: statsmodels `acorr_ljungbox(x, lags, model_df)`.
#[wasm_bindgen(js_name = ljungBox)]
pub fn ljung_box(
    #[wasm_bindgen(unchecked_param_type = "Float64Array | number[]")] x: JsValue,
    lags: f64,
    options: JsValue,
) -> Result<JsValue, Failure> {
    let x = &series_in(&x, "ljungBox", "x")?;
    let options: LjungBoxOptions = self::options(options, "ljungBox")?;
    to_js(&stats::ljung_box(
        x,
        whole(lags, "lags")?,
        options.model_df,
    )?)
}

/// `jarqueBera(x)`: `{ statistic, pValue, skewness, kurtosis }`, statsmodels `jarque_bera`.
#[wasm_bindgen(js_name = jarqueBera)]
pub fn jarque_bera(
    #[wasm_bindgen(unchecked_param_type = "Float64Array | number[]")] x: JsValue,
) -> Result<JsValue, Failure> {
    let x = &series_in(&x, "jarqueBera", "x")?;
    to_js(&stats::jarque_bera(x)?)
}

// ---- ARMA ---------------------------------------------------------------------------------

/// `fitArma(x, { p, q, method?, longArOrder?, longArMethod?, includeMean? })`: `{ ar, ma,
/// sigma2, logLikelihood, aic, bic, stdErrors?, mean?, residuals: Float64Array, converged,
/// message?, method }`.
#[wasm_bindgen(js_name = fitArma)]
pub fn fit_arma(
    #[wasm_bindgen(unchecked_param_type = "Float64Array | number[]")] x: JsValue,
    options: JsValue,
) -> Result<JsValue, Failure> {
    let x = &series_in(&x, "fitArma", "x")?;
    let spec: ArmaSpec = self::options(options, "fitArma")?;
    to_js(&arma::fit(x, &spec)?)
}

/// `selectArmaOrder(x, { maxP?, maxQ?, method?, includeMean? })`: `{ aic: (number|null)[][],
/// bic, best: { aic: { p, q }, bic: { p, q } }, failures: { p, q, message }[] }`.
#[wasm_bindgen(js_name = selectArmaOrder)]
pub fn select_arma_order(
    #[wasm_bindgen(unchecked_param_type = "Float64Array | number[]")] x: JsValue,
    options: JsValue,
) -> Result<JsValue, Failure> {
    let x = &series_in(&x, "selectArmaOrder", "x")?;
    let o: SelectOptions = self::options(options, "selectArmaOrder")?;
    to_js(&arma::select::select_order(
        x,
        o.max_p,
        o.max_q,
        &o.template(),
    )?)
}

/// `simulateArma({ ar, ma, sigma2 }, n, seed)`: a seeded sample, the same on every platform.
#[wasm_bindgen(js_name = simulateArma)]
pub fn simulate_arma(model: JsValue, n: f64, seed: f64) -> Result<Float64Array, Failure> {
    let model: ArmaModel = required(model, "model", MODEL)?;
    let x = arma::simulate::simulate_arma(&model, whole(n, "n")?, self::seed(seed)?)?;
    Ok(series_out(x))
}

const MODEL: &str = "an ARMA model { ar, ma, sigma2 }";
const NOISE_MODEL: &str = "the result of fitNoiseModel";

// ---- Kalman filters -----------------------------------------------------------------------

/// `kalmanFilter(z, { ar, ma, sigma2 }, { method, r?, rho?, smooth? })`: `{ estimate,
/// innovations, innovationVariance, variance }` as `Float64Array`s, `r`, `logLikelihood`
/// (exact), `qClipped`, `pClipped` (adaptive).
#[wasm_bindgen(js_name = kalmanFilter)]
pub fn kalman_filter(
    #[wasm_bindgen(unchecked_param_type = "Float64Array | number[]")] z: JsValue,
    model: JsValue,
    options: JsValue,
) -> Result<JsValue, Failure> {
    let z = &series_in(&z, "kalmanFilter", "z")?;
    let model: ArmaModel = required(model, "model", MODEL)?;
    let options: KalmanOptions = self::options(options, "kalmanFilter")?;
    to_js(&kalman::run(z, &model, &options)?)
}

// ---- the paper's pipeline -----------------------------------------------------------------

/// `analyze(x, settings?, onProgress?)`: the paper's method end to end (`pipeline::analyze`);
/// `onProgress(stage, fraction)` is called as the work advances.
#[wasm_bindgen]
pub fn analyze(
    #[wasm_bindgen(unchecked_param_type = "Float64Array | number[]")] x: JsValue,
    settings: JsValue,
    on_progress: JsValue,
) -> Result<JsValue, Failure> {
    let x = &series_in(&x, "analyze", "x")?;
    let settings: Settings = options(settings, "analyze")?;
    let callback = on_progress.dyn_into::<js_sys::Function>().ok();
    let mut progress = |stage: pipeline::Stage, fraction: f64| {
        if let Some(f) = &callback {
            // A throwing callback must not stop the analysis.
            let _ = f.call2(&JsValue::NULL, &stage.name().into(), &fraction.into());
        }
    };
    to_js(&pipeline::analyze(x, &settings, &mut progress)?)
}

/// `analyzeNoise(x, settings?)`: the sensor's noise model alone (`pipeline::noise`), equal to
/// the `"raw"` entry of `analyze(x, settings).allan`.
#[wasm_bindgen(js_name = analyzeNoise)]
pub fn analyze_noise(
    #[wasm_bindgen(unchecked_param_type = "Float64Array | number[]")] x: JsValue,
    settings: JsValue,
) -> Result<JsValue, Failure> {
    let x = &series_in(&x, "analyzeNoise", "x")?;
    let settings: Settings = options(settings, "analyzeNoise")?;
    to_js(&pipeline::noise(x, &settings)?)
}

// ---- Allan variance and noise models ------------------------------------------------------

/// `allanDeviation(y, { rate, kind?, taus?, dataType?, confidence? })`: `{ kind, rate, tau,
/// dev, error, count, alpha, edf, low, high, confidence }` (NaN where an interval does not
/// exist). `confidence: null` skips the intervals.
#[wasm_bindgen(js_name = allanDeviation)]
pub fn allan_deviation(
    #[wasm_bindgen(unchecked_param_type = "Float64Array | number[]")] y: JsValue,
    options: JsValue,
) -> Result<JsValue, Failure> {
    let y = &series_in(&y, "allanDeviation", "y")?;
    let options: allan::AllanOptions = self::options(options, "allanDeviation")?;
    to_js(&allan::allan_deviation(y, &options)?)
}

/// `fitNoiseModel(allan, { method?, terms? })`: the five coefficients `{ value, low, high }` or
/// null, with `method`, `confidence` and `fitted` (the model's deviation at each τ).
#[wasm_bindgen(js_name = fitNoiseModel)]
pub fn fit_noise_model(curve: JsValue, options: JsValue) -> Result<JsValue, Failure> {
    let curve: allan::AllanCurve = required(curve, "allan", "the result of allanDeviation")?;
    let o: allan::noise_model::FitOptions = self::options(options, "fitNoiseModel")?;
    to_js(&allan::noise_model::fit_noise_model(
        &curve,
        o.method,
        o.allowed(),
    )?)
}

/// `simulateGyro({ rate, n, seed, quantization?, angleRandomWalk?, biasInstability?,
/// rateRandomWalk?, rateRamp? })`: seeded rate samples (`Float64Array`).
#[wasm_bindgen(js_name = simulateGyro)]
pub fn simulate_gyro(options: JsValue) -> Result<Float64Array, Failure> {
    let o: allan::simulate::SimulateOptions = self::options(options, "simulateGyro")?;
    Ok(series_out(allan::simulate::simulate_gyro(
        o.rate, o.n, o.seed, &o.noise,
    )?))
}

/// `convertNoiseModel(model, { sensor?, rateUnit?, accelUnit?, system? })`: the coefficients of
/// a `fitNoiseModel` result as `{ value, low, high, unit, name }` in the `'gyro'` units (the
/// default; an accelerometer's navigation units) or `'si'` ones. `sensor: 'accel'` takes
/// `accelUnit` (`'m/s^2' | 'g' | 'mg' | 'ug'`), the gyro (default) `rateUnit`.
#[wasm_bindgen(js_name = convertNoiseModel)]
pub fn convert_noise_model(model: JsValue, options: JsValue) -> Result<JsValue, Failure> {
    if model.is_object() && !Array::is_array(&model) {
        let keys: Vec<String> = Object::keys(model.unchecked_ref::<Object>())
            .iter()
            .filter_map(|k| k.as_string())
            .collect();
        NoiseModel::check_keys(
            keys.iter().map(String::as_str),
            "allan::units::convert",
            "model",
        )?;
    }
    let model: NoiseModel = required(model, "model", NOISE_MODEL)?;
    let o: allan::units::ConvertOptions = self::options(options, "convertNoiseModel")?;
    to_js(&allan::units::convert_with(&model, &o)?)
}

/// `kalibrYaml(models, { rate, rateUnit?, accelUnit?, topic?, inflation? })`: a Kalibr
/// `imu.yaml`; `models` is one gyro model (with `{ rateUnit, rate }` only, the text of before,
/// unchanged) or `{ gyro, accel }`, each a model or one per axis.
#[wasm_bindgen(js_name = kalibrYaml)]
pub fn kalibr_yaml(models: JsValue, options: JsValue) -> Result<String, Failure> {
    let models: allan::config::ConfigInput = required(models, "model", CONFIG_MODELS)?;
    let o: allan::config::KalibrOptions = self::options(options, "kalibrYaml")?;
    Ok(allan::config::kalibr_config(&models, &o)?)
}

/// `filterConfig(models, { format, rate?, rateUnit?, accelUnit?, topic?, inflation?, predictUs?
/// })`: the configuration file `format` names (`'kalibr' | 'openvins' | 'vins-fusion' | 'px4' |
/// 'gauss-markov'`) for `{ gyro, accel }` models (an axis of an array may be `null`: no model,
/// named in a WARNING line), as a string that states its convention; `rate` is required by
/// kalibr, openvins and vins-fusion (whose keys are per sample at that rate).
#[wasm_bindgen(js_name = filterConfig)]
pub fn filter_config(models: JsValue, options: JsValue) -> Result<String, Failure> {
    let models: allan::config::ConfigInput = required(models, "models", CONFIG_MODELS)?;
    let o: allan::config::ConfigOptions = self::options(options, "filterConfig")?;
    Ok(allan::config::filter_config(&models, &o)?)
}

/// `incrementsToRate(x, { unit, rate })`: per-sample increments Δθ (`'rad'`, `'deg'`) or Δv
/// (`'m/s'`) as rates `Δ·rate`: `{ rates: Float64Array, unit: 'rad/s' | 'deg/s' | 'm/s^2',
/// sensor }`, ready for `allanDeviation`.
#[wasm_bindgen(js_name = incrementsToRate)]
pub fn increments_to_rate(
    #[wasm_bindgen(unchecked_param_type = "Float64Array | number[]")] x: JsValue,
    options: JsValue,
) -> Result<JsValue, Failure> {
    let x = &series_in(&x, "incrementsToRate", "x")?;
    let o: allan::units::IncrementOptions = required(options, "options", "{ unit, rate }")?;
    to_js(&allan::units::increments_to_rate(x, o.unit, o.rate)?)
}

const CONFIG_MODELS: &str =
    "a fitNoiseModel result, or { gyro, accel } of fitNoiseModel or fitGmwm results (null for an axis without one)";

/// `waveletVariance(y, { rate, robust?, confidence?, efficiency? })`: `{ tau, wv, low, high,
/// robust }`, the Haar MODWT wavelet variance at τ_j = 2^(j−1)/rate (wv = oadev²/2).
#[wasm_bindgen(js_name = waveletVariance)]
pub fn wavelet_variance(
    #[wasm_bindgen(unchecked_param_type = "Float64Array | number[]")] y: JsValue,
    options: JsValue,
) -> Result<JsValue, Failure> {
    let y = &series_in(&y, "waveletVariance", "y")?;
    let options: crate::noise::WaveletOptions = self::options(options, "waveletVariance")?;
    to_js(&crate::noise::wavelet_variance(y, &options)?)
}

/// `fitGmwm(y, { rate, model?, robust?, seed?, bootstrap?, confidence?, efficiency? })`:
/// `{ model, terms, objective, gof, implied, candidates? }`, the GMWM fit of QN, WN, RW, DR and
/// GM terms (`model: 'auto'` by default).
#[wasm_bindgen(js_name = fitGmwm)]
pub fn fit_gmwm(
    #[wasm_bindgen(unchecked_param_type = "Float64Array | number[]")] y: JsValue,
    options: JsValue,
) -> Result<JsValue, Failure> {
    let y = &series_in(&y, "fitGmwm", "y")?;
    let options: crate::noise::GmwmOptions = self::options(options, "fitGmwm")?;
    to_js(&crate::noise::fit_gmwm(y, &options)?)
}

// ---- charts -------------------------------------------------------------------------------

/// `decimate(x, columns)`: `{ index, value }` (`Float64Array`s), the minimum and maximum of
/// each of `columns` runs of `x`, for drawing a long series.
#[wasm_bindgen]
pub fn decimate(
    #[wasm_bindgen(unchecked_param_type = "Float64Array | number[]")] x: JsValue,
    columns: f64,
) -> Result<JsValue, Failure> {
    let x = &series_in(&x, "decimate", "x")?;
    to_js(&plot::decimated(x, whole(columns, "columns")?))
}

/// `plotLines([{ name, x, y }], { width?, height?, xLabel?, yLabel? })`: an SVG string.
#[wasm_bindgen(js_name = plotLines)]
pub fn plot_lines(lines: JsValue, options: JsValue) -> Result<String, Failure> {
    let lines: Vec<LineData> = from_js(lines, "lines")?;
    let options: ChartOptions = self::options(options, "plotLines")?;
    Ok(plot::lines_svg(&lines, &options)?)
}

/// `plotCorrelogram(values, band, { width?, height?, yLabel? })`: an SVG string.
#[wasm_bindgen(js_name = plotCorrelogram)]
pub fn plot_correlogram(
    #[wasm_bindgen(unchecked_param_type = "Float64Array | number[]")] values: JsValue,
    #[wasm_bindgen(unchecked_param_type = "Float64Array | number[]")] band: JsValue,
    options: JsValue,
) -> Result<String, Failure> {
    let values = &series_in(&values, "plotCorrelogram", "values")?;
    let band = &series_in(&band, "plotCorrelogram", "band")?;
    let options: ChartOptions = self::options(options, "plotCorrelogram")?;
    Ok(plot::correlogram_svg(values, band, &options)?)
}

/// `plotAllan([{ name, curve, fitted? }], { width?, height?, unit? })`: an SVG string; `curve` is
/// an `allanDeviation` result, `fitted` a `fitNoiseModel` result's `fitted`.
#[wasm_bindgen(js_name = plotAllan)]
pub fn plot_allan(lines: JsValue, options: JsValue) -> Result<String, Failure> {
    let lines: Vec<AllanLineData> = from_js(lines, "lines")?;
    let options: ChartOptions = self::options(options, "plotAllan")?;
    Ok(plot::allan_svg(&lines, &options)?)
}

/// `plotGrid(values, [p, q], { width?, height?, cells? })`: the AIC or BIC grid (`values[p][q]`,
/// null where a cell failed) as an SVG heat map with the chosen cell outlined, each cell writing
/// its value (`cells: 'value'`, the default) or its difference from the lowest (`'delta'`).
#[wasm_bindgen(js_name = plotGrid)]
pub fn plot_grid(
    values: JsValue,
    #[wasm_bindgen(unchecked_param_type = "Float64Array | number[]")] chosen: JsValue,
    options: JsValue,
) -> Result<String, Failure> {
    let chosen = &series_in(&chosen, "plotGrid", "chosen")?;
    let values: Vec<Vec<Option<f64>>> = from_js(values, "values")?;
    let cell = |i: usize| chosen.get(i).map_or(Ok(0), |&v| whole(v, "chosen"));
    let options: ChartOptions = self::options(options, "plotGrid")?;
    Ok(plot::grid_svg(&values, (cell(0)?, cell(1)?), &options)?)
}
