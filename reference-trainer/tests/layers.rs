//! The trainer's layers use only those below them (ARCHITECTURE.md):
//! numerics → algorithm → train → experiment → cli. Every `crate::` path in a
//! layer's sources must name its own layer or one below; this test reads the
//! sources, so a new upward import fails it with the file and line.

use std::fs;
use std::path::{Path, PathBuf};

const LAYERS: [&str; 5] = ["numerics", "algorithm", "train", "experiment", "cli"];

fn layer_of(module: &str) -> Option<usize> {
    LAYERS.iter().position(|l| *l == module)
}

fn sources(dir: &Path, found: &mut Vec<PathBuf>) {
    for entry in fs::read_dir(dir).unwrap().flatten() {
        let path = entry.path();
        if path.is_dir() {
            sources(&path, found);
        } else if path.extension().is_some_and(|e| e == "rs") {
            found.push(path);
        }
    }
}

/// The layer modules a source text names through `crate::`, with their lines.
fn uses(text: &str) -> Vec<(usize, &str)> {
    let mut named = Vec::new();
    for (line, code) in text.lines().enumerate() {
        let mut rest = code;
        while let Some(at) = rest.find("crate::") {
            rest = &rest[at + "crate::".len()..];
            let module = rest.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_')).next().unwrap_or("");
            if layer_of(module).is_some() {
                named.push((line + 1, module));
            }
        }
    }
    named
}

#[test]
fn the_scanner_finds_what_a_file_names() {
    let text = "use crate::train::state::State;\n// [`x`](crate::experiment::io) and crate::numerics::simd\nuse rmrl_gts_core::Space;";
    assert_eq!(uses(text), [(1, "train"), (2, "experiment"), (2, "numerics")]);
}

#[test]
fn no_layer_uses_one_above_it() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    sources(&src, &mut files);
    let mut upward = Vec::new();
    let mut checked = 0;
    for file in &files {
        let relative = file.strip_prefix(&src).unwrap();
        let top = relative.components().next().unwrap().as_os_str().to_str().unwrap();
        let Some(own) = layer_of(top.trim_end_matches(".rs")) else { continue };
        checked += 1;
        for (line, module) in uses(&fs::read_to_string(file).unwrap()) {
            if layer_of(module).unwrap() > own {
                upward.push(format!("{}:{line}: layer {} uses {module}", relative.display(), LAYERS[own]));
            }
        }
    }
    assert!(checked >= 30, "found only {checked} layer sources under {}", src.display());
    assert!(upward.is_empty(), "upward imports:\n{}", upward.join("\n"));
}
