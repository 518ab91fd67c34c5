//! Every Rust item the core names in an error has a JS name in the binding's table, so that a
//! JS user never reads `arma::fit` where the function is `fitArma`.

use std::fs;
use std::path::Path;

/// The `"module::item"` (or `"a::b::item"`) literals of a source file: the `what` of its
/// errors (paths into other crates, `crate::…` in serde attributes, are not error names).
fn item_paths(text: &str, into: &mut Vec<String>) {
    let quotes: Vec<usize> = text.match_indices('"').map(|(i, _)| i).collect();
    for pair in quotes.windows(2) {
        let part = &text[pair[0] + 1..pair[1]];
        let words: Vec<&str> = part.split("::").collect();
        let plain =
            |w: &&str| !w.is_empty() && w.chars().all(|c| c.is_ascii_lowercase() || c == '_');
        if words.len() >= 2 && words.iter().all(plain) && words[0] != "crate" {
            into.push(part.to_string());
        }
    }
}

fn sources(dir: &Path, into: &mut Vec<String>) {
    for entry in fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            sources(&path, into);
        } else if path.extension().is_some_and(|e| e == "rs") && !path.ends_with("wasm.rs") {
            item_paths(&fs::read_to_string(&path).unwrap(), into);
        }
    }
}

#[test]
fn every_item_named_in_an_error_has_a_js_name() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut named = Vec::new();
    sources(&root.join("src"), &mut named);
    named.sort();
    named.dedup();
    assert!(named.len() > 20, "found only {named:?}");
    // The table's entries as `("rust::path","js name")`, whatever rustfmt's line breaks.
    let binding: String = fs::read_to_string(root.join("src/wasm.rs"))
        .unwrap()
        .split_whitespace()
        .collect();
    let missing: Vec<&String> = named
        .iter()
        .filter(|item| !binding.contains(&format!("(\"{item}\",\"")))
        .collect();
    assert!(missing.is_empty(), "no JS name for {missing:?}");
}
