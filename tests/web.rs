//! The exported JS API, run in headless Chromium by `wasm-pack test --headless --chrome`.
#![cfg(target_arch = "wasm32")]

use gyrokit::wasm;
use js_sys::{Array, Float64Array, Reflect};
use wasm_bindgen::{JsCast, JsValue};
use wasm_bindgen_test::*;

wasm_bindgen_test_configure!(run_in_browser);

fn get(object: &JsValue, key: &str) -> JsValue {
    Reflect::get(object, &JsValue::from_str(key)).unwrap()
}

fn error_message(result: Result<JsValue, wasm_bindgen::JsError>) -> String {
    let value: JsValue = result.expect_err("an error").into();
    get(&value, "message").as_string().unwrap()
}

#[wasm_bindgen_test]
fn parse_csv_returns_columns_as_float64_arrays() {
    let table = wasm::parse_csv(b"t,gyro\n0,1.5\n0.5,2.5\n1,4\n", JsValue::UNDEFINED).unwrap();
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
    let message = error_message(wasm::parse_csv(b"a,b\n1,2\n3,x4\n", JsValue::UNDEFINED));
    assert_eq!(
        message,
        "CSV line 3, column 2 (b): expected a number, found \"x4\""
    );
}

#[wasm_bindgen_test]
fn unknown_options_are_errors() {
    let options = js_sys::JSON::parse(r#"{"delimter": ";"}"#).unwrap();
    let message = error_message(wasm::parse_csv(b"1\n", options));
    assert_eq!(
        message,
        "option `delimter`: parseCsv has no such option (known: delimiter, header, comment)"
    );
    let options = js_sys::JSON::parse(r#"{"header": "yes"}"#).unwrap();
    let message = error_message(wasm::parse_csv(b"1\n", options));
    assert!(
        message.starts_with("option `parseCsv options`"),
        "{message}"
    );
    let options = js_sys::JSON::parse(r#"{"delimiter": ";", "header": false}"#).unwrap();
    let table = wasm::parse_csv(b"1;2\n", options).unwrap();
    assert_eq!(Array::from(&get(&table, "data")).length(), 2);
}

#[wasm_bindgen_test]
fn csv_parser_streams_chunks() {
    let mut parser = wasm::JsCsvParser::new(JsValue::UNDEFINED).unwrap();
    parser.push(b"x\n1").unwrap();
    parser.push(b"0\n2").unwrap();
    let table = parser.finish().unwrap();
    let x: Float64Array = Array::from(&get(&table, "data")).get(0).dyn_into().unwrap();
    assert_eq!(x.to_vec(), vec![10.0, 2.0]);
    assert!(parser.finish().is_err());
}

#[wasm_bindgen_test]
fn describe_and_difference() {
    let d = wasm::describe(&[1.0, 2.0, 3.0, 4.0]).unwrap();
    assert_eq!(get(&d, "n").as_f64(), Some(4.0));
    assert_eq!(get(&d, "mean").as_f64(), Some(2.5));
    assert!((get(&d, "variance").as_f64().unwrap() - 5.0 / 3.0).abs() < 1e-15);
    let message = error_message(wasm::describe(&[1.0, f64::NAN]));
    assert!(message.contains("index 1"), "{message}");
    assert_eq!(
        wasm::difference(&[1.0, 4.0, 9.0], None).unwrap().to_vec(),
        vec![3.0, 5.0]
    );
    assert_eq!(
        wasm::difference(&[1.0, 4.0, 9.0], Some(2))
            .unwrap()
            .to_vec(),
        vec![2.0]
    );
}
