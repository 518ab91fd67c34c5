//! Helpers shared by the golden tests: reading the stored reference files.
#![allow(dead_code)]

use std::path::PathBuf;

use serde_json::Value;

/// `tests/data/<dir>/<name>.json`, parsed (floats exactly, with serde_json's `float_roundtrip`).
pub fn load(dir: &str, name: &str) -> Value {
    let path: PathBuf = [env!("CARGO_MANIFEST_DIR"), "tests", "data", dir]
        .iter()
        .collect::<PathBuf>()
        .join(format!("{name}.json"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap()
}

/// An array of numbers; `null` (a value the reference could not give) reads as NaN.
pub fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap_or(f64::NAN))
        .collect()
}
