//! The repository documents itself: every relative link in the README, the
//! top-level guides and docs/ resolves to a file of the checkout (and a
//! `#heading` to a heading of it), and no document points outside the checkout.

use std::fs;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap().to_path_buf()
}

fn documents() -> Vec<PathBuf> {
    let root = root();
    let mut found: Vec<PathBuf> = ["README.md", "ARCHITECTURE.md", "CONTRIBUTING.md"].iter().map(|f| root.join(f)).collect();
    for entry in fs::read_dir(root.join("docs")).unwrap().flatten() {
        if entry.path().extension().is_some_and(|e| e == "md") {
            found.push(entry.path());
        }
    }
    found
}

/// The targets of the Markdown links `[text](target)` and `![alt](target)` outside code blocks.
fn links(text: &str) -> Vec<(usize, String)> {
    let mut found = Vec::new();
    let mut in_code = false;
    for (n, line) in text.lines().enumerate() {
        if line.trim_start().starts_with("```") {
            in_code = !in_code;
            continue;
        }
        if in_code {
            continue;
        }
        let mut rest = line;
        while let Some(at) = rest.find("](") {
            rest = &rest[at + 2..];
            if let Some(end) = rest.find(')') {
                found.push((n + 1, rest[..end].to_string()));
                rest = &rest[end..];
            }
        }
    }
    found
}

/// GitHub's anchor of a heading: lower case, spaces to '-', other punctuation dropped.
fn anchor(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .collect()
}

fn anchors(text: &str) -> Vec<String> {
    let mut in_code = false;
    let mut found = Vec::new();
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            in_code = !in_code;
        } else if !in_code && line.starts_with('#') {
            found.push(anchor(line.trim_start_matches('#')));
        }
    }
    found
}

#[test]
fn the_link_scanner_and_anchors_worked_by_hand() {
    let text = "See [a](docs/A.md#the-two-commands) and ![f](x.png).\n```\n[not](a link)\n```\n";
    assert_eq!(links(text), [(1, "docs/A.md#the-two-commands".to_string()), (1, "x.png".to_string())]);
    assert_eq!(anchor(" Campaigns: the paper's experiments"), "campaigns-the-papers-experiments");
}

#[test]
fn every_relative_link_of_the_docs_resolves_inside_the_checkout() {
    let root = root().canonicalize().unwrap();
    let docs = documents();
    assert!(docs.len() >= 10, "{docs:?}");
    let mut broken = Vec::new();
    let mut checked = 0;
    for doc in &docs {
        let text = fs::read_to_string(doc).unwrap();
        let name = doc.strip_prefix(&root).unwrap_or(doc).display().to_string();
        if text.contains("../shared") {
            broken.push(format!("{name}: refers to ../shared, which a clone does not have"));
        }
        for (line, target) in links(&text) {
            if target.starts_with("http://") || target.starts_with("https://") || target.starts_with("mailto:") {
                continue;
            }
            checked += 1;
            let (file, heading) = target.split_once('#').map_or((target.as_str(), None), |(f, h)| (f, Some(h)));
            let path = if file.is_empty() { doc.clone() } else { doc.parent().unwrap().join(file) };
            match path.canonicalize() {
                Ok(p) if !p.starts_with(&root) => broken.push(format!("{name}:{line}: {target} leaves the checkout")),
                Ok(p) => {
                    if let Some(h) = heading {
                        let headings = anchors(&fs::read_to_string(&p).unwrap_or_default());
                        if !headings.iter().any(|a| a == h) {
                            broken.push(format!("{name}:{line}: {target}: no heading #{h}"));
                        }
                    }
                }
                Err(_) => broken.push(format!("{name}:{line}: {target} does not exist")),
            }
        }
    }
    assert!(checked >= 20, "only {checked} links checked");
    assert!(broken.is_empty(), "broken links:\n{}", broken.join("\n"));
}
