//! The exported JS API, run in headless Chromium by `wasm-pack test --headless --chrome`.
#![cfg(target_arch = "wasm32")]

use gyrokit::wasm;
use js_sys::{Array, Float64Array, Object, Reflect};
use wasm_bindgen::{JsCast, JsValue};
use wasm_bindgen_test::*;

wasm_bindgen_test_configure!(run_in_browser);

fn get(object: &JsValue, key: &str) -> JsValue {
    Reflect::get(object, &JsValue::from_str(key)).unwrap()
}

/// A series as the JS API takes it, a `Float64Array`.
fn series(values: &[f64]) -> JsValue {
    Float64Array::from(values).into()
}

/// Bytes as the JS API takes them, a `Uint8Array`.
fn u8s(bytes: &[u8]) -> JsValue {
    js_sys::Uint8Array::from(bytes).into()
}

/// The message of the JS `Error` an export throws.
fn error_message<T: std::fmt::Debug>(result: Result<T, wasm::Failure>) -> String {
    let value: JsValue = result.expect_err("an error").into();
    assert!(value.is_instance_of::<js_sys::Error>());
    get(&value, "message").as_string().unwrap()
}

#[wasm_bindgen_test]
fn parse_csv_returns_columns_as_float64_arrays() {
    let table = wasm::parse_csv(u8s(b"t,gyro\n0,1.5\n0.5,2.5\n1,4\n"), JsValue::UNDEFINED).unwrap();
    let columns: Vec<String> = Array::from(&get(&table, "columns"))
        .iter()
        .map(|c| c.as_string().unwrap())
        .collect();
    assert_eq!(columns, ["t", "gyro"]);
    let data = Array::from(&get(&table, "data"));
    let gyro: Float64Array = data.get(1).dyn_into().expect("a Float64Array");
    assert_eq!(gyro.to_vec(), vec![1.5, 2.5, 4.0]);
    assert_eq!(get(&table, "rows").as_f64(), Some(3.0));
    assert_eq!(get(&table, "sampleRate").as_f64(), Some(2.0));
    assert_eq!(get(&table, "timeColumn").as_string().as_deref(), Some("t"));
}

#[wasm_bindgen_test]
fn parse_csv_errors_name_line_and_column() {
    let message = error_message(wasm::parse_csv(
        u8s(b"a,b\n1,2\n3,x4\n"),
        JsValue::UNDEFINED,
    ));
    assert_eq!(
        message,
        "CSV line 3, column 2 (b): expected a number, found \"x4\""
    );
}

#[wasm_bindgen_test]
fn unknown_options_are_errors() {
    let options = js_sys::JSON::parse(r#"{"delimter": ";"}"#).unwrap();
    let message = error_message(wasm::parse_csv(u8s(b"1\n"), options));
    assert_eq!(
        message,
        "option `delimter`: parseCsv has no such option (known: delimiter, header, comment, onBadRow, timeColumn, sizeHint, fileName)"
    );
    let options = js_sys::JSON::parse(r#"{"header": "yes"}"#).unwrap();
    let message = error_message(wasm::parse_csv(u8s(b"1\n"), options));
    assert_eq!(
        message,
        "option `header`: invalid type: string \"yes\", expected a boolean"
    );
    let options = js_sys::JSON::parse(r#"{"delimiter": ";", "header": false}"#).unwrap();
    let table = wasm::parse_csv(u8s(b"1;2\n"), options).unwrap();
    assert_eq!(Array::from(&get(&table, "data")).length(), 2);
}

/// A string, an ArrayBuffer or a number array is refused, not read as other bytes (the
/// report's #141-#145: 'the input is empty', 'no data rows').
#[wasm_bindgen_test]
fn csv_bytes_must_be_a_uint8array() {
    let buffer = js_sys::Uint8Array::from(&b"x\n1\n"[..]).buffer();
    for (value, found) in [
        (JsValue::from_str("x\n1\n"), "a string"),
        (buffer.into(), "an ArrayBuffer"),
        (Array::of2(&300.into(), &10.into()).into(), "an Array"),
    ] {
        let message = error_message(wasm::parse_csv(value.clone(), JsValue::UNDEFINED));
        assert!(
            message.starts_with("parseCsv: the bytes must be a Uint8Array, found")
                && message.contains(found),
            "{message}"
        );
        let mut parser = wasm::JsCsvParser::new(JsValue::UNDEFINED).unwrap();
        let message = error_message(parser.push(value));
        assert!(
            message.starts_with("CsvParser.push: the bytes must be a Uint8Array"),
            "{message}"
        );
    }
}

#[wasm_bindgen_test]
fn csv_parser_streams_chunks() {
    let mut parser = wasm::JsCsvParser::new(JsValue::UNDEFINED).unwrap();
    parser.push(u8s(b"x\n1")).unwrap();
    parser.push(u8s(b"0\n2")).unwrap();
    let table = parser.finish().unwrap();
    let x: Float64Array = Array::from(&get(&table, "data")).get(0).dyn_into().unwrap();
    assert_eq!(x.to_vec(), vec![10.0, 2.0]);
    assert!(parser.finish().is_err());
}

/// The JS parser moves rows into its Float64Arrays after every chunk (growing them with no size
/// hint, sized by it otherwise): the same table as `parseCsv`, time analysis included.
#[wasm_bindgen_test]
fn csv_parser_drains_into_the_same_table() {
    let mut text = String::from("time,gx\n");
    for i in 0..20_000 {
        let gap = if i >= 12_345 { 0.5 } else { 0.0 };
        text.push_str(&format!(
            "{:.3},{}\n",
            f64::from(i) * 0.01 + gap,
            (i * 37) % 1000
        ));
    }
    let bytes = text.as_bytes();
    let whole = wasm::parse_csv(u8s(bytes), JsValue::UNDEFINED).unwrap();
    let json = |v: &JsValue| js_sys::JSON::stringify(v).unwrap().as_string().unwrap();
    for (options, chunk) in [
        ("{}", 997),
        ("{}", 1 << 16),
        (&*format!(r#"{{"sizeHint": {}}}"#, bytes.len()), 4093),
        // A hint 100× too big (allocated, then trimmed), and one far beyond any file (on wasm32
        // its row count saturates near 4e8: allocated lazily or refused, the table is the same).
        (&*format!(r#"{{"sizeHint": {}}}"#, 100 * bytes.len()), 4093),
        (r#"{"sizeHint": 1e15}"#, 4093),
    ] {
        let mut parser = wasm::JsCsvParser::new(js_sys::JSON::parse(options).unwrap()).unwrap();
        for piece in bytes.chunks(chunk) {
            parser.push(u8s(piece)).unwrap();
        }
        let table = parser.finish().unwrap();
        assert_eq!(json(&table), json(&whole), "{options} in chunks of {chunk}");
        let data = Array::from(&get(&table, "data"));
        let gx: Float64Array = data.get(1).dyn_into().unwrap();
        assert_eq!(gx.length(), 20_000);
        assert_eq!(gx.get_index(19_999), f64::from((19_999 * 37) % 1000));
        // The array holds the rows and little more: sized once to the hint when it is right
        // (2 % over), trimmed when it was far too big.
        let held = gx.buffer().byte_length() as usize / 8;
        assert!(
            held <= 20_000 + 20_000 / 16 + 1024,
            "{options}: {held} values held for 20 000 rows"
        );
    }
    let warnings = Array::from(&get(&whole, "warnings"));
    assert!(warnings.get(0).as_string().unwrap().contains("row 12346"));
}

#[wasm_bindgen_test]
fn describe_and_difference() {
    let d = wasm::describe(series(&[1.0, 2.0, 3.0, 4.0])).unwrap();
    assert_eq!(get(&d, "n").as_f64(), Some(4.0));
    assert_eq!(get(&d, "mean").as_f64(), Some(2.5));
    assert!((get(&d, "variance").as_f64().unwrap() - 5.0 / 3.0).abs() < 1e-15);
    let message = error_message(wasm::describe(series(&[1.0, f64::NAN])));
    assert_eq!(
        message,
        "describe: x has NaN at index 1, not a finite number"
    );
    // Whole numbers are checked, not wrapped into u32.
    for bad in [-1.0, 1.5, f64::NAN, 4_294_967_297.0] {
        let message = error_message(wasm::difference(series(&[1.0, 2.0, 3.0]), Some(bad)));
        assert!(message.starts_with("option `order`"), "{bad}: {message}");
    }
    assert_eq!(
        wasm::difference(series(&[1.0, 4.0, 9.0]), None)
            .unwrap()
            .to_vec(),
        vec![3.0, 5.0]
    );
    assert_eq!(
        wasm::difference(series(&[1.0, 4.0, 9.0]), Some(2.0))
            .unwrap()
            .to_vec(),
        vec![2.0]
    );
}

fn js_numbers(value: &JsValue) -> Vec<f64> {
    Array::from(value)
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect()
}

fn ar1(n: usize) -> Vec<f64> {
    let model = gyrokit::arma::ArmaModel {
        ar: vec![0.5],
        ma: vec![],
        sigma2: 1.0,
    };
    gyrokit::arma::simulate::simulate_arma(&model, n, 7).unwrap()
}

#[wasm_bindgen_test]
fn correlograms_equal_the_core() {
    let x = ar1(400);
    let a = wasm::acf(series(&x), 10.0).unwrap();
    assert_eq!(
        js_numbers(&get(&a, "values")),
        gyrokit::stats::acf(&x, 10).unwrap().values
    );
    assert_eq!(js_numbers(&get(&a, "band")).len(), 11);
    let p = wasm::pacf(series(&x), 10.0).unwrap();
    assert_eq!(
        js_numbers(&get(&p, "values")),
        gyrokit::stats::pacf(&x, 10).unwrap().values
    );
    assert_eq!(
        error_message(wasm::pacf(series(&x), 300.0)),
        "pacf: nlags = 300 is too large for 400 values (at most 199)"
    );
}

#[wasm_bindgen_test]
fn hypothesis_tests_return_plain_objects() {
    let x = ar1(500);
    let adf = wasm::adf_test(series(&x), JsValue::UNDEFINED).unwrap();
    let core = gyrokit::stats::adf_test(&x, &Default::default()).unwrap();
    assert_eq!(get(&adf, "statistic").as_f64(), Some(core.statistic));
    assert_eq!(get(&adf, "pValue").as_f64(), Some(core.p_value));
    assert_eq!(get(&adf, "usedLag").as_f64(), Some(core.used_lag as f64));
    let crit = get(&adf, "criticalValues");
    assert_eq!(get(&crit, "5%").as_f64(), Some(core.critical_values.five));

    let opts = js_sys::JSON::parse(r#"{"autolag": "BIC", "maxLag": 4}"#).unwrap();
    let adf = wasm::adf_test(series(&x), opts).unwrap();
    assert_eq!(get(&adf, "maxLag").as_f64(), Some(4.0));
    let opts = js_sys::JSON::parse(r#"{"regression": "ct"}"#).unwrap();
    assert_eq!(
        error_message(wasm::adf_test(series(&x), opts)),
        "option `regression`: unknown variant `ct`, expected `c`"
    );

    let opts = js_sys::JSON::parse(r#"{"nlags": "legacy"}"#).unwrap();
    let kpss = wasm::kpss_test(series(&x), opts).unwrap();
    assert_eq!(
        get(&kpss, "statistic").as_f64(),
        Some(
            gyrokit::stats::kpss_test(&x, gyrokit::stats::KpssLags::Legacy)
                .unwrap()
                .statistic
        )
    );
    let opts = js_sys::JSON::parse(r#"{"nlags": 3}"#).unwrap();
    assert_eq!(
        get(&wasm::kpss_test(series(&x), opts).unwrap(), "lags").as_f64(),
        Some(3.0)
    );

    let opts = js_sys::JSON::parse(r#"{"modelDf": 2}"#).unwrap();
    let lb = wasm::ljung_box(series(&x), 6.0, opts).unwrap();
    assert_eq!(js_numbers(&get(&lb, "statistics")).len(), 6);
    assert!(get(&lb, "pValue").as_f64().unwrap() > 0.0);

    let jb = wasm::jarque_bera(series(&x)).unwrap();
    assert!(get(&jb, "kurtosis").as_f64().unwrap() > 1.0);
    assert_eq!(
        wasm::detrend(series(&[1.0, 2.0, 3.0]))
            .unwrap()
            .to_vec()
            .len(),
        3
    );
    assert!(wasm::demean(series(&[1.0, 3.0])).unwrap().to_vec() == vec![-1.0, 1.0]);
}

#[wasm_bindgen_test]
fn csv_options_skip_time_column_and_size_hint() {
    let options = js_sys::JSON::parse(
        r#"{"onBadRow": "skip", "timeColumn": "first-increasing", "sizeHint": 40}"#,
    )
    .unwrap();
    let table = wasm::parse_csv(u8s(b"a,tick\n5,0\n2,x\n3,0.5\n4,1\n"), options).unwrap();
    assert_eq!(get(&table, "rows").as_f64(), Some(3.0));
    assert_eq!(
        get(&table, "timeColumn").as_string().as_deref(),
        Some("tick")
    );
    assert_eq!(get(&table, "sampleRate").as_f64(), Some(2.0));
    let warnings = Array::from(&get(&table, "warnings"));
    assert_eq!(
        warnings.get(0).as_string().as_deref(),
        Some("skipped 1 bad row (line 3)")
    );

    let options = js_sys::JSON::parse(r#"{"timeColumn": false}"#).unwrap();
    let table = wasm::parse_csv(u8s(b"t,x\n0,1\n1,2\n"), options).unwrap();
    assert!(get(&table, "sampleRate").is_undefined());
    let options = js_sys::JSON::parse(r#"{"onBadRow": "drop"}"#).unwrap();
    assert_eq!(
        error_message(wasm::parse_csv(u8s(b"1\n"), options)),
        "option `onBadRow`: unknown variant `drop`, expected `error` or `skip`"
    );
}

#[wasm_bindgen_test]
fn fit_arma_and_simulate_arma() {
    let model = js_sys::JSON::parse(r#"{"ar": [0.6, -0.3], "ma": [0.4], "sigma2": 2.0}"#).unwrap();
    let x = wasm::simulate_arma(model.clone(), 3000.0, 11.0)
        .unwrap()
        .to_vec();
    // The same seed gives the same series as the native core (bit for bit).
    let core = gyrokit::arma::simulate::simulate_arma(
        &gyrokit::arma::ArmaModel {
            ar: vec![0.6, -0.3],
            ma: vec![0.4],
            sigma2: 2.0,
        },
        3000,
        11,
    )
    .unwrap();
    assert_eq!(x, core);

    let options = js_sys::JSON::parse(r#"{"p": 2, "q": 1}"#).unwrap();
    let fit = wasm::fit_arma(series(&x), options).unwrap();
    let ar = js_numbers(&get(&fit, "ar"));
    assert!(
        (ar[0] - 0.6).abs() < 0.1 && (ar[1] + 0.3).abs() < 0.1,
        "{ar:?}"
    );
    assert_eq!(get(&fit, "converged").as_bool(), Some(true));
    assert_eq!(get(&fit, "method").as_string().as_deref(), Some("mle"));
    let residuals: Float64Array = get(&fit, "residuals").dyn_into().unwrap();
    assert_eq!(residuals.length(), 3000);
    assert_eq!(js_numbers(&get(&fit, "stdErrors")).len(), 4);

    let options =
        js_sys::JSON::parse(r#"{"p": 2, "q": 1, "method": "hannan-rissanen", "longArOrder": 6}"#)
            .unwrap();
    let hr = wasm::fit_arma(series(&x), options).unwrap();
    assert!(get(&hr, "logLikelihood").as_f64().unwrap().is_finite());

    let options = js_sys::JSON::parse(r#"{"p": 1}"#).unwrap();
    assert_eq!(
        error_message(wasm::fit_arma(series(&x), options)),
        "option `q`: is required"
    );
    let options = js_sys::JSON::parse(r#"{"p": 1, "q": 0, "method": "ml"}"#).unwrap();
    assert_eq!(
        error_message(wasm::fit_arma(series(&x), options)),
        "option `method`: unknown variant `ml`, expected one of `mle`, `hannan-rissanen`, `rls`"
    );
    let options = js_sys::JSON::parse(r#"{"p": 1, "q": 0}"#).unwrap();
    assert_eq!(
        error_message(wasm::fit_arma(series(&[1.0; 100]), options)),
        "fitArma: x is constant: there is nothing to model"
    );
    let bad = js_sys::JSON::parse(r#"{"ar": [1.2]}"#).unwrap();
    assert!(error_message(wasm::simulate_arma(bad, 10.0, 1.0)).contains("not stationary"));
    assert_eq!(
        error_message(wasm::simulate_arma(JsValue::UNDEFINED, 10.0, 1.0)),
        "option `model`: is required: an ARMA model { ar, ma, sigma2 }"
    );
    let typo = js_sys::JSON::parse(r#"{"ar": [0.5], "sigma": 2}"#).unwrap();
    assert!(error_message(wasm::simulate_arma(typo, 10.0, 1.0)).starts_with("option `sigma`"));
}

#[wasm_bindgen_test]
fn select_arma_order_grid() {
    let model = js_sys::JSON::parse(r#"{"ar": [0.6], "ma": [0.5], "sigma2": 1.0}"#).unwrap();
    let x = wasm::simulate_arma(model, 2000.0, 5.0).unwrap().to_vec();
    let options = js_sys::JSON::parse(r#"{"maxP": 2, "maxQ": 2}"#).unwrap();
    let selection = wasm::select_arma_order(series(&x), options).unwrap();
    let bic = Array::from(&get(&selection, "bic"));
    assert_eq!(bic.length(), 3);
    assert_eq!(Array::from(&bic.get(0)).length(), 3);
    let best = get(&get(&selection, "best"), "bic");
    assert_eq!(
        (get(&best, "p").as_f64(), get(&best, "q").as_f64()),
        (Some(1.0), Some(1.0))
    );
    assert_eq!(Array::from(&get(&selection, "failures")).length(), 0);
    let options = js_sys::JSON::parse(r#"{"maxP": 1, "maxQ": 1, "maxR": 1}"#).unwrap();
    assert_eq!(
        error_message(wasm::select_arma_order(series(&x), options)),
        "option `maxR`: selectArmaOrder has no such option (known: maxP, maxQ, method, includeMean)"
    );
}

#[wasm_bindgen_test]
fn kalman_filter_methods_and_errors() {
    let model = js_sys::JSON::parse(
        r#"{"ar": [-0.5671, -0.2613, -0.0697], "ma": [-0.9963], "sigma2": 5.812}"#,
    )
    .unwrap();
    let x = wasm::simulate_arma(model.clone(), 2000.0, 3.0)
        .unwrap()
        .to_vec();
    let z: Vec<f64> = x
        .iter()
        .enumerate()
        .map(|(k, v)| v + if k % 2 == 0 { 0.7 } else { -0.7 })
        .collect();
    let run = |options: &str| {
        wasm::kalman_filter(
            series(&z),
            model.clone(),
            js_sys::JSON::parse(options).unwrap(),
        )
    };
    let colored = run(r#"{"method": "colored", "r": 0.49}"#).unwrap();
    let exact = run(r#"{"method": "exact", "r": 0.49}"#).unwrap();
    let a: Float64Array = get(&colored, "estimate").dyn_into().unwrap();
    let b: Float64Array = get(&exact, "estimate").dyn_into().unwrap();
    let worst = a
        .to_vec()
        .iter()
        .zip(b.to_vec())
        .map(|(p, q)| (p - q).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-9, "colored vs exact {worst}");
    assert!(get(&exact, "logLikelihood").as_f64().unwrap().is_finite());
    let smoothed = run(r#"{"method": "exact", "r": 0.49, "smooth": true}"#).unwrap();
    assert_eq!(
        Float64Array::from(get(&smoothed, "estimate")).length(),
        2000
    );
    // Without r: the paper's eq. (27), 1 % of the mean square of z.
    let default_r = run(r#"{"method": "classic"}"#).unwrap();
    let mean_square = z.iter().map(|v| v * v).sum::<f64>() / z.len() as f64;
    assert!((get(&default_r, "r").as_f64().unwrap() - 0.01 * mean_square).abs() < 1e-12);
    let adaptive = run(r#"{"method": "adaptive", "rho": 0.5, "r": 0.49}"#).unwrap();
    assert!(get(&adaptive, "qClipped").as_f64().is_some());

    assert_eq!(
        error_message(run(r#"{"method": "adaptive"}"#)),
        "option `rho`: is required for 'adaptive' (the paper gives no value for eq. (23))"
    );
    assert_eq!(
        error_message(run(r#"{"method": "kalman"}"#)),
        "option `method`: unknown variant `kalman`, expected one of `classic`, `colored`, `adaptive`, `exact`"
    );
    assert_eq!(error_message(run(r#"{}"#)), "option `method`: is required");
    assert!(error_message(run(r#"{"method": "classic", "smooth": true}"#)).contains("smoother"));
    assert!(error_message(run(r#"{"method": "exact", "r": -1}"#)).contains("positive"));
    let bad = js_sys::JSON::parse(r#"{"ar": [1.1]}"#).unwrap();
    let e = wasm::kalman_filter(
        series(&z),
        bad,
        js_sys::JSON::parse(r#"{"method": "exact"}"#).unwrap(),
    );
    assert!(error_message(e).contains("not stationary"));
}

#[wasm_bindgen_test]
fn allan_deviation_with_intervals_and_errors() {
    // NBS14's 1000-point set: SP 1065's oadev at τ = 1, 10, 100.
    let mut n: u64 = 1_234_567_890;
    let y: Vec<f64> = (0..1000)
        .map(|_| {
            let v = n as f64 / 2_147_483_647.0;
            n = 16807 * n % 2_147_483_647;
            v
        })
        .collect();
    let run =
        |options: &str| wasm::allan_deviation(series(&y), js_sys::JSON::parse(options).unwrap());
    let curve = run(r#"{"rate": 1, "taus": [1, 10, 100]}"#).unwrap();
    let floats = |key: &str| -> Vec<f64> {
        Array::from(&get(&curve, key))
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect()
    };
    assert_eq!(floats("tau"), [1.0, 10.0, 100.0]);
    for (got, want) in floats("dev")
        .iter()
        .zip([2.922319e-01, 9.159953e-02, 3.241343e-02])
    {
        assert!((got - want).abs() < 1e-6 * want, "{got} vs {want}");
    }
    assert_eq!(get(&curve, "kind").as_string().as_deref(), Some("oadev"));
    let (low, high, dev) = (floats("low"), floats("high"), floats("dev"));
    for k in 0..3 {
        assert!(low[k] < dev[k] && dev[k] < high[k]);
    }
    assert!(floats("edf").iter().all(|e| *e > 1.0));
    // At τ = 10, 100 block means leave white rate noise (α 0) or flicker phase (1) within the
    // lag-1 estimate's spread: both are kept, the interval takes the wider (0), and the type is
    // not called identified. At τ = 100 only 10 remain: every type is kept, and the interval
    // takes the widest (α = −2 for oadev). (allan::uncertainty's nbs14 test, natively.)
    assert_eq!(floats("alpha"), [0.0, 0.0, -2.0]);
    let identified: Vec<bool> = Array::from(&get(&curve, "alphaIdentified"))
        .iter()
        .map(|v| v.as_bool().unwrap())
        .collect();
    assert_eq!(identified, [true, false, false]);
    let ranges: Vec<f64> = Array::from(&get(&curve, "alphaRange"))
        .iter()
        .flat_map(|r| {
            Array::from(&r)
                .iter()
                .map(|v| v.as_f64().unwrap())
                .collect::<Vec<_>>()
        })
        .collect();
    assert_eq!(ranges, [0.0, 0.0, 0.0, 1.0, -2.0, 2.0]);
    // The other kinds and grids by name; intervals skipped with confidence: null.
    let decade =
        run(r#"{"rate": 2, "kind": "mdev", "taus": "decade", "confidence": null}"#).unwrap();
    assert_eq!(Array::from(&get(&decade, "low")).length(), 0);
    assert_eq!(Array::from(&get(&decade, "tau")).get(0).as_f64(), Some(0.5));

    assert_eq!(error_message(run(r#"{}"#)), "option `rate`: is required");
    assert!(error_message(run(r#"{"rate": 1, "kind": "avar"}"#)).contains("`oadev`"));
    assert!(error_message(run(r#"{"rate": 1, "taus": "weekly"}"#)).contains("'octave'"));
    assert!(error_message(run(r#"{"rate": 1, "dataType": "freq"}"#)).contains("`phase`"));
    assert!(error_message(run(r#"{"rate": 1, "confidence": 2}"#)).contains("(0, 1)"));
    assert!(error_message(run(r#"{"rate": 1, "tau": [1]}"#)).contains("no such option"));
}

#[wasm_bindgen_test]
fn simulate_gyro_fit_noise_model_units_and_kalibr() {
    let options = js_sys::JSON::parse(
        r#"{"rate": 100, "n": 200000, "seed": 5, "angleRandomWalk": 0.01, "rateRandomWalk": 0.002}"#,
    )
    .unwrap();
    let y = wasm::simulate_gyro(options.clone()).unwrap();
    assert_eq!(y.length(), 200_000);
    assert_eq!(y.to_vec(), wasm::simulate_gyro(options).unwrap().to_vec());
    let curve = wasm::allan_deviation(
        series(&y.to_vec()),
        js_sys::JSON::parse(r#"{"rate": 100}"#).unwrap(),
    )
    .unwrap();
    let model = wasm::fit_noise_model(curve.clone(), JsValue::UNDEFINED).unwrap();
    let n = get(&get(&model, "angleRandomWalk"), "value")
        .as_f64()
        .unwrap();
    assert!((n / 0.01 - 1.0).abs() < 0.05, "N = {n}");
    assert!(get(&model, "rateRamp").is_null());
    assert_eq!(
        get(&model, "method").as_string().as_deref(),
        Some("weighted")
    );
    // Through JSON and back (NaN becomes null), as an exported report would.
    let text = js_sys::JSON::stringify(&curve).unwrap();
    let again = wasm::fit_noise_model(
        js_sys::JSON::parse(&String::from(text)).unwrap(),
        JsValue::UNDEFINED,
    )
    .unwrap();
    let json = |v: &JsValue| String::from(js_sys::JSON::stringify(v).unwrap());
    assert_eq!(json(&again), json(&model), "the model read back from JSON");
    let slopes = wasm::fit_noise_model(
        curve.clone(),
        js_sys::JSON::parse(r#"{"method": "slopes", "terms": ["angleRandomWalk"]}"#).unwrap(),
    )
    .unwrap();
    assert!(get(&slopes, "rateRandomWalk").is_null());

    let gyro = wasm::convert_noise_model(
        model.clone(),
        js_sys::JSON::parse(r#"{"rateUnit": "deg/s"}"#).unwrap(),
    )
    .unwrap();
    let converted = get(&gyro, "angleRandomWalk");
    assert_eq!(get(&converted, "unit").as_string().as_deref(), Some("°/√h"));
    assert!((get(&converted, "value").as_f64().unwrap() - 60.0 * n).abs() < 1e-12);
    let yaml = wasm::kalibr_yaml(
        model.clone(),
        js_sys::JSON::parse(r#"{"rateUnit": "rad/s", "rate": 100}"#).unwrap(),
    )
    .unwrap();
    assert!(yaml.contains("gyroscope_noise_density:") && yaml.contains("update_rate: 100"));

    let bad = |json: &str| wasm::simulate_gyro(js_sys::JSON::parse(json).unwrap());
    assert_eq!(
        error_message(bad(r#"{"rate": 100, "n": 10}"#)),
        "option `seed`: is required"
    );
    assert_eq!(
        error_message(bad(
            r#"{"rate": 100, "n": 10, "seed": 1, "biasInstability": -1}"#
        )),
        "option `biasInstability`: a noise coefficient must be finite and ≥ 0, found -1"
    );
    assert!(error_message(bad(r#"{"rate": 100, "n": 1.5, "seed": 1}"#)).starts_with("option `n`"));
    assert!(
        error_message(bad(r#"{"rate": 100, "n": 10, "seed": 1, "flicker": 1}"#))
            .contains("unknown field `flicker`")
    );
    let mdev = wasm::allan_deviation(
        series(&y.to_vec()),
        js_sys::JSON::parse(r#"{"rate": 100, "kind": "mdev"}"#).unwrap(),
    )
    .unwrap();
    assert!(error_message(wasm::fit_noise_model(mdev, JsValue::UNDEFINED)).contains("oadev"));
    assert!(error_message(wasm::fit_noise_model(
        curve,
        js_sys::JSON::parse(r#"{"terms": ["flicker"]}"#).unwrap()
    ))
    .starts_with("option `terms[0]`: unknown variant `flicker`"));
    assert!(error_message(wasm::convert_noise_model(
        model,
        js_sys::JSON::parse(r#"{"rateUnit": "rpm"}"#).unwrap()
    ))
    .contains("`deg/s`"));
}

#[path = "common/numbers.rs"]
mod numbers;

/// The vector reader (wasm only) gives every cell its correctly rounded value, in one piece and
/// streamed in odd chunks.
#[wasm_bindgen_test]
fn csv_cells_are_correctly_rounded_by_the_vector_reader() {
    use gyrokit::io::csv::{parse_csv, CsvOptions, CsvParser};
    let (text, want) = numbers::numeric_csv(5_000, 0x2545_f491_4f6c_dd1d);
    let whole = parse_csv(&text, CsvOptions::default()).unwrap();
    let mut parser = CsvParser::new(CsvOptions::default());
    for chunk in text.chunks(4093) {
        parser.push(chunk).unwrap();
    }
    let streamed = parser.finish().unwrap();
    for table in [whole, streamed] {
        for (got, want) in table.data.iter().zip(&want) {
            assert_eq!(got.len(), want.len());
            for (row, (g, w)) in got.iter().zip(want).enumerate() {
                assert_eq!(g.to_bits(), w.to_bits(), "row {row}: {g} vs {w}");
            }
        }
    }
}

/// Whether the JS value an export returned is the core's result serialised by serde (the form
/// of a native JSON report): the same keys, strings and booleans, numbers bit for bit (NaN as
/// `null`), arrays and `Float64Array`s alike.
fn same_as_core(js: &JsValue, core: &serde_json::Value, path: &str) -> Result<(), String> {
    use serde_json::Value;
    let differ = || Err(format!("{path}: {js:?} vs {core}"));
    match core {
        Value::Null => {
            let nan = js.as_f64().is_some_and(f64::is_nan);
            if js.is_null() || js.is_undefined() || nan {
                Ok(())
            } else {
                differ()
            }
        }
        Value::Bool(b) => (js.as_bool() == Some(*b))
            .then_some(())
            .ok_or(())
            .or_else(|_| differ()),
        Value::Number(n) => match (js.as_f64(), n.as_f64()) {
            (Some(a), Some(b)) if a.to_bits() == b.to_bits() || a == b => Ok(()),
            _ => differ(),
        },
        Value::String(s) => (js.as_string().as_deref() == Some(s.as_str()))
            .then_some(())
            .ok_or(())
            .or_else(|_| differ()),
        Value::Array(items) => {
            let values: Vec<JsValue> = if let Some(a) = js.dyn_ref::<Float64Array>() {
                a.to_vec().into_iter().map(JsValue::from).collect()
            } else if Array::is_array(js) {
                Array::from(js).iter().collect()
            } else {
                return differ();
            };
            if values.len() != items.len() {
                return Err(format!(
                    "{path}: {} values vs {}",
                    values.len(),
                    items.len()
                ));
            }
            for (i, (v, item)) in values.iter().zip(items).enumerate() {
                same_as_core(v, item, &format!("{path}[{i}]"))?;
            }
            Ok(())
        }
        Value::Object(map) => {
            let keys: Vec<String> = js_sys::Object::keys(js.unchecked_ref::<js_sys::Object>())
                .iter()
                .map(|k| k.as_string().unwrap())
                .collect();
            let mut want: Vec<&String> = map.keys().collect();
            let mut got: Vec<&String> = keys.iter().collect();
            want.sort();
            got.sort();
            if want != got {
                return Err(format!("{path}: keys {got:?} vs {want:?}"));
            }
            for (key, item) in map {
                same_as_core(&get(js, key), item, &format!("{path}.{key}"))?;
            }
            Ok(())
        }
    }
}

/// A core result as serde writes it.
fn v<T: serde::Serialize>(result: gyrokit::Result<T>) -> serde_json::Value {
    serde_json::to_value(result.unwrap()).unwrap()
}

/// Every export, table-driven: the wasm result on an input equals the core's result on the same
/// input, the options read by serde from the same JSON text in both.
#[wasm_bindgen_test]
fn every_export_equals_the_core() {
    use gyrokit::{allan, arma, io::csv, kalman, pipeline, plot, series, stats};
    use serde_json::{from_str, to_value, Value};
    let js = |text: &str| js_sys::JSON::parse(text).unwrap();
    let x = ar1(600);
    let walk: Vec<f64> = x
        .iter()
        .scan(100.0, |s, v| {
            *s += v;
            Some(*s)
        })
        .collect();
    let paper = r#"{"ar": [-0.5671, -0.2613, -0.0697], "ma": [-0.9963], "sigma2": 5.812}"#;
    let model: arma::ArmaModel = from_str(paper).unwrap();
    let z = arma::simulate::simulate_arma(&model, 1500, 4).unwrap();
    let csv_text = b"time,gx,gy\n0,1.5,2\n0.01,2.5,3\n0.02,4,-1\n0.03,4.5,0\n";
    let gyro =
        r#"{"rate": 50, "n": 20000, "seed": 3, "angleRandomWalk": 0.02, "biasInstability": 0.005}"#;
    let y = allan::simulate::simulate_gyro(
        50.0,
        20_000,
        3,
        &from_str::<allan::simulate::SimulateOptions>(gyro)
            .unwrap()
            .noise,
    )
    .unwrap();
    let curve_core = allan::allan_deviation(&y, &allan::AllanOptions::new(50.0)).unwrap();
    let curve_js = wasm::allan_deviation(series(&y), js(r#"{"rate": 50}"#)).unwrap();
    let fit_core = allan::noise_model::fit_noise_model(
        &curve_core,
        Default::default(),
        allan::terms::Terms::splat(true),
    )
    .unwrap();
    let fit_js = wasm::fit_noise_model(curve_js.clone(), JsValue::UNDEFINED).unwrap();
    let settings = r#"{"rate": 10, "maxP": 1, "maxQ": 1}"#;
    let lines = r#"[{"name": "a", "x": [0, 1, 2], "y": [1, -1, 0.5]}]"#;
    let grid = r#"[[1.5, 2.5], [null, 0.5]]"#;
    let cases: Vec<(&str, JsValue, Value)> = vec![
        (
            "parseCsv",
            wasm::parse_csv(u8s(csv_text), js(r#"{"header": true}"#)).unwrap(),
            v(csv::parse_csv(
                csv_text,
                from_str(r#"{"header": true}"#).unwrap(),
            )),
        ),
        (
            "describe",
            wasm::describe(series(&x)).unwrap(),
            v(series::describe(&x)),
        ),
        (
            "difference",
            wasm::difference(series(&walk), Some(2.0)).unwrap().into(),
            v(series::difference(&walk, 2)),
        ),
        (
            "demean",
            wasm::demean(series(&x)).unwrap().into(),
            v(series::demean(&x)),
        ),
        (
            "detrend",
            wasm::detrend(series(&walk)).unwrap().into(),
            v(series::detrend(&walk)),
        ),
        (
            "acf",
            wasm::acf(series(&x), 12.0).unwrap(),
            v(stats::acf(&x, 12)),
        ),
        (
            "pacf",
            wasm::pacf(series(&x), 12.0).unwrap(),
            v(stats::pacf(&x, 12)),
        ),
        (
            "adfTest",
            wasm::adf_test(series(&x), js(r#"{"autolag": "BIC"}"#)).unwrap(),
            v(stats::adf_test(
                &x,
                &from_str(r#"{"autolag": "BIC"}"#).unwrap(),
            )),
        ),
        (
            "kpssTest",
            wasm::kpss_test(series(&x), js(r#"{"nlags": 5}"#)).unwrap(),
            v(stats::kpss_test(
                &x,
                from_str::<stats::KpssOptions>(r#"{"nlags": 5}"#)
                    .unwrap()
                    .nlags,
            )),
        ),
        (
            "ljungBox",
            wasm::ljung_box(series(&x), 8.0, js(r#"{"modelDf": 1}"#)).unwrap(),
            v(stats::ljung_box(&x, 8, 1)),
        ),
        (
            "jarqueBera",
            wasm::jarque_bera(series(&x)).unwrap(),
            v(stats::jarque_bera(&x)),
        ),
        (
            "fitArma",
            wasm::fit_arma(series(&x), js(r#"{"p": 1, "q": 1}"#)).unwrap(),
            v(arma::fit(&x, &from_str(r#"{"p": 1, "q": 1}"#).unwrap())),
        ),
        (
            "fitArma hannan-rissanen",
            wasm::fit_arma(
                series(&x),
                js(r#"{"p": 1, "q": 1, "method": "hannan-rissanen", "longArOrder": 6}"#),
            )
            .unwrap(),
            v(arma::fit(
                &x,
                &from_str(r#"{"p": 1, "q": 1, "method": "hannan-rissanen", "longArOrder": 6}"#)
                    .unwrap(),
            )),
        ),
        (
            "selectArmaOrder",
            wasm::select_arma_order(series(&x), js(r#"{"maxP": 2, "maxQ": 1}"#)).unwrap(),
            {
                let o: arma::select::SelectOptions = from_str(r#"{"maxP": 2, "maxQ": 1}"#).unwrap();
                v(arma::select::select_order(
                    &x,
                    o.max_p,
                    o.max_q,
                    &o.template(),
                ))
            },
        ),
        (
            "simulateArma",
            wasm::simulate_arma(js(paper), 700.0, 9.0).unwrap().into(),
            v(arma::simulate::simulate_arma(&model, 700, 9)),
        ),
        (
            "kalmanFilter classic",
            wasm::kalman_filter(
                series(&z),
                js(paper),
                js(r#"{"method": "classic", "r": 2}"#),
            )
            .unwrap(),
            v(kalman::run(
                &z,
                &model,
                &from_str(r#"{"method": "classic", "r": 2}"#).unwrap(),
            )),
        ),
        (
            "kalmanFilter colored",
            wasm::kalman_filter(series(&z), js(paper), js(r#"{"method": "colored"}"#)).unwrap(),
            v(kalman::run(
                &z,
                &model,
                &from_str(r#"{"method": "colored"}"#).unwrap(),
            )),
        ),
        (
            "kalmanFilter adaptive",
            wasm::kalman_filter(
                series(&z),
                js(paper),
                js(r#"{"method": "adaptive", "rho": 0.5, "r": 2}"#),
            )
            .unwrap(),
            v(kalman::run(
                &z,
                &model,
                &from_str(r#"{"method": "adaptive", "rho": 0.5, "r": 2}"#).unwrap(),
            )),
        ),
        (
            "kalmanFilter exact smooth",
            wasm::kalman_filter(
                series(&z),
                js(paper),
                js(r#"{"method": "exact", "smooth": true, "r": 2}"#),
            )
            .unwrap(),
            v(kalman::run(
                &z,
                &model,
                &from_str(r#"{"method": "exact", "smooth": true, "r": 2}"#).unwrap(),
            )),
        ),
        (
            "analyze",
            wasm::analyze(series(&walk), js(settings), JsValue::UNDEFINED).unwrap(),
            v(pipeline::analyze(
                &walk,
                &from_str(settings).unwrap(),
                &mut |_, _| {},
            )),
        ),
        (
            "analyzeNoise",
            wasm::analyze_noise(series(&walk), js(settings)).unwrap(),
            v(pipeline::noise(&walk, &from_str(settings).unwrap())),
        ),
        (
            "allanDeviation",
            curve_js.clone(),
            to_value(&curve_core).unwrap(),
        ),
        (
            "allanDeviation mdev decade",
            wasm::allan_deviation(
                series(&y),
                js(r#"{"rate": 50, "kind": "mdev", "taus": "decade", "confidence": null}"#),
            )
            .unwrap(),
            v(allan::allan_deviation(
                &y,
                &from_str(r#"{"rate": 50, "kind": "mdev", "taus": "decade", "confidence": null}"#)
                    .unwrap(),
            )),
        ),
        (
            "fitNoiseModel",
            fit_js.clone(),
            to_value(&fit_core).unwrap(),
        ),
        (
            "fitNoiseModel slopes",
            wasm::fit_noise_model(curve_js.clone(), js(r#"{"method": "slopes"}"#)).unwrap(),
            v(allan::noise_model::fit_noise_model(
                &curve_core,
                allan::noise_model::FitMethod::Slopes,
                allan::terms::Terms::splat(true),
            )),
        ),
        (
            "simulateGyro",
            wasm::simulate_gyro(js(gyro)).unwrap().into(),
            to_value(&y).unwrap(),
        ),
        (
            "convertNoiseModel",
            wasm::convert_noise_model(
                fit_js.clone(),
                js(r#"{"rateUnit": "rad/s", "system": "si"}"#),
            )
            .unwrap(),
            to_value(allan::units::convert(
                &fit_core,
                allan::units::RateUnit::RadPerSecond,
                allan::units::UnitSystem::Si,
            ))
            .unwrap(),
        ),
        (
            "kalibrYaml",
            wasm::kalibr_yaml(fit_js.clone(), js(r#"{"rateUnit": "rad/s", "rate": 50}"#))
                .unwrap()
                .into(),
            v(allan::units::kalibr_yaml(
                &fit_core,
                allan::units::RateUnit::RadPerSecond,
                50.0,
            )),
        ),
        (
            "decimate",
            wasm::decimate(series(&z), 37.0).unwrap(),
            to_value(plot::decimated(&z, 37)).unwrap(),
        ),
        (
            "plotLines",
            wasm::plot_lines(js(lines), js(r#"{"xLabel": "t"}"#))
                .unwrap()
                .into(),
            v(plot::lines_svg(
                &from_str::<Vec<plot::LineData>>(lines).unwrap(),
                &from_str(r#"{"xLabel": "t"}"#).unwrap(),
            )),
        ),
        (
            "plotCorrelogram",
            wasm::plot_correlogram(
                series(&[1.0, 0.5, -0.2]),
                series(&[0.0, 0.3, 0.3]),
                JsValue::UNDEFINED,
            )
            .unwrap()
            .into(),
            v(plot::correlogram_svg(
                &[1.0, 0.5, -0.2],
                &[0.0, 0.3, 0.3],
                &Default::default(),
            )),
        ),
        (
            "plotGrid",
            wasm::plot_grid(js(grid), series(&[1.0, 1.0]), JsValue::UNDEFINED)
                .unwrap()
                .into(),
            v(plot::grid_svg(
                &from_str::<Vec<Vec<Option<f64>>>>(grid).unwrap(),
                (1, 1),
                &Default::default(),
            )),
        ),
    ];
    let mcap: &[u8] = include_bytes!("data/logs/ros2_zstd.mcap");
    let ulog: &[u8] = include_bytes!("data/logs/px4.ulg");
    let mut cases = cases;
    for (name, bytes) in [("parseLog mcap", mcap), ("parseLog ulog", ulog)] {
        cases.push((
            name,
            wasm::parse_log(u8s(bytes), JsValue::UNDEFINED).unwrap(),
            v(gyrokit::io::log::parse_log(bytes, Default::default())),
        ));
    }
    // The IMU config writers: three gyro axes and one accelerometer model, each format.
    let imu_js = js_sys::Object::new();
    Reflect::set(
        &imu_js,
        &"gyro".into(),
        &Array::of3(&fit_js, &fit_js, &fit_js),
    )
    .unwrap();
    Reflect::set(&imu_js, &"accel".into(), &fit_js).unwrap();
    let fit_value = to_value(&fit_core).unwrap();
    let imu_core: allan::config::ConfigInput = serde_json::from_value(serde_json::json!({
        "gyro": [fit_value.clone(), fit_value.clone(), fit_value.clone()],
        "accel": fit_value,
    }))
    .unwrap();
    for (name, options) in [
        (
            "filterConfig kalibr",
            r#"{"format": "kalibr", "rate": 50, "rateUnit": "deg/h", "accelUnit": "mg"}"#,
        ),
        (
            "filterConfig openvins",
            r#"{"format": "openvins", "rate": 50, "rateUnit": "deg/h", "accelUnit": "mg", "topic": "/imu"}"#,
        ),
        (
            "filterConfig vins-fusion",
            r#"{"format": "vins-fusion", "rate": 50, "rateUnit": "rad/s", "accelUnit": "g", "inflation": 10}"#,
        ),
        (
            "filterConfig px4",
            r#"{"format": "px4", "rateUnit": "deg/s", "accelUnit": "m/s^2", "predictUs": 4000}"#,
        ),
        (
            "filterConfig gauss-markov",
            r#"{"format": "gauss-markov", "rateUnit": "deg/h", "accelUnit": "ug"}"#,
        ),
    ] {
        cases.push((
            name,
            wasm::filter_config(imu_js.clone().into(), js(options))
                .unwrap()
                .into(),
            v(allan::config::filter_config(
                &imu_core,
                &from_str(options).unwrap(),
            )),
        ));
    }
    let kalibr_imu =
        r#"{"rate": 400, "rateUnit": "rad/s", "accelUnit": "m/s^2", "topic": "/imu0"}"#;
    cases.push((
        "kalibrYaml imu",
        wasm::kalibr_yaml(imu_js.clone().into(), js(kalibr_imu))
            .unwrap()
            .into(),
        v(allan::config::kalibr_config(
            &imu_core,
            &from_str(kalibr_imu).unwrap(),
        )),
    ));
    let accel = r#"{"sensor": "accel", "accelUnit": "mg", "system": "gyro"}"#;
    cases.push((
        "convertNoiseModel accel",
        wasm::convert_noise_model(fit_js.clone(), js(accel)).unwrap(),
        v(allan::units::convert_with(
            &fit_core,
            &from_str(accel).unwrap(),
        )),
    ));
    cases.push((
        "incrementsToRate",
        wasm::increments_to_rate(series(&x), js(r#"{"unit": "deg", "rate": 400}"#)).unwrap(),
        v(allan::units::increments_to_rate(
            &x,
            allan::units::IncrementUnit::Deg,
            400.0,
        )),
    ));
    let failures: Vec<String> = cases
        .iter()
        .filter_map(|(name, js, core)| same_as_core(js, core, name).err())
        .collect();
    assert!(
        failures.is_empty(),
        "{} of {} exports differ:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
}

/// The JS LogReader, fed the pieces it asks for, gives parseLog's table.
#[wasm_bindgen_test]
fn log_reader_streams_what_it_asks_for() {
    let json = |v: &JsValue| String::from(js_sys::JSON::stringify(v).unwrap());
    for bytes in [
        &include_bytes!("data/logs/ros2_zstd_split.mcap")[..],
        &include_bytes!("data/logs/ros1_lz4_split.bag")[..],
        &include_bytes!("data/logs/px4.ulg")[..],
    ] {
        let whole = wasm::parse_log(u8s(bytes), JsValue::UNDEFINED).unwrap();
        let mut reader = wasm::JsLogReader::new(
            JsValue::UNDEFINED,
            Some(bytes.len() as f64),
            JsValue::UNDEFINED,
        )
        .unwrap();
        while let Some(offset) = reader.next_offset() {
            let start = offset as usize;
            let end = (start + 4096).min(bytes.len());
            reader.push(u8s(&bytes[start..end])).unwrap();
        }
        let streamed = reader.finish().unwrap();
        assert_eq!(json(&streamed), json(&whole));
        assert!(error_message(reader.finish()).contains("finish() was already called"));
    }
    let message = error_message(wasm::parse_log(
        u8s(b"not a log at all"),
        JsValue::UNDEFINED,
    ));
    assert!(
        message.starts_with("parseLog: the first bytes"),
        "{message}"
    );
    // Bytes that are not a Uint8Array are refused by name, not read as other bytes.
    let message = error_message(wasm::parse_log(
        JsValue::from_str("#ROSBAG"),
        JsValue::UNDEFINED,
    ));
    assert!(
        message.starts_with("parseLog: the bytes must be a Uint8Array, found a string"),
        "{message}"
    );
    let mut reader = wasm::JsLogReader::new(JsValue::UNDEFINED, None, JsValue::UNDEFINED).unwrap();
    let message = error_message(reader.push(Array::of2(&300.into(), &10.into()).into()));
    assert!(
        message.starts_with("LogReader.push: the bytes must be a Uint8Array, found an Array"),
        "{message}"
    );
}

/// Two JS LogReaders side by side (shares 0 and 1 of 2), the second's bytes appended by the
/// first, give parseLog's table; bytes that are not a share are refused and the first reads
/// those chunks itself; a bad share option is named.
#[wasm_bindgen_test]
fn log_readers_side_by_side_give_one_readers_table() {
    let json = |v: &JsValue| String::from(js_sys::JSON::stringify(v).unwrap());
    let share = |k: u32| {
        let o = Object::new();
        Reflect::set(&o, &"index".into(), &k.into()).unwrap();
        Reflect::set(&o, &"of".into(), &2.into()).unwrap();
        JsValue::from(o)
    };
    let feed = |r: &mut wasm::JsLogReader, bytes: &[u8]| {
        while let Some(offset) = r.next_offset() {
            let start = offset as usize;
            let end = (start + 4096).min(bytes.len());
            r.push(u8s(&bytes[start..end])).unwrap();
        }
    };
    for bytes in [
        &include_bytes!("data/logs/ros2_zstd.mcap")[..],
        &include_bytes!("data/logs/ros1_bz2.bag")[..],
    ] {
        let whole = json(&wasm::parse_log(u8s(bytes), JsValue::UNDEFINED).unwrap());
        for garbled in [false, true] {
            let size = Some(bytes.len() as f64);
            let mut first = wasm::JsLogReader::new(JsValue::UNDEFINED, size, share(0)).unwrap();
            feed(&mut first, bytes);
            assert_eq!(first.shares_pending(), 1);
            let mut second = wasm::JsLogReader::new(JsValue::UNDEFINED, size, share(1)).unwrap();
            feed(&mut second, bytes);
            let part = second.finish_share().unwrap();
            if garbled {
                part.set_index(3, 0);
                assert!(first.append_share(part.into()).is_err());
                first.read_rest();
                feed(&mut first, bytes);
            } else {
                first.append_share(part.into()).unwrap();
            }
            assert_eq!(first.shares_pending(), 0);
            assert_eq!(json(&first.finish().unwrap()), whole, "garbled {garbled}");
        }
    }
    let o = Object::new();
    Reflect::set(&o, &"index".into(), &2.into()).unwrap();
    Reflect::set(&o, &"of".into(), &2.into()).unwrap();
    let message =
        error_message(wasm::JsLogReader::new(JsValue::UNDEFINED, None, o.into()).map(|_| ()));
    assert!(message.contains("share 2 of 2"), "{message}");
}
