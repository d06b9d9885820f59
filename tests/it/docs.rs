//! The README and the reference in docs/ name files of the repository and link to each
//! other's headings. Every file path they name (in backticks or as a link) must exist, and
//! every link between them must land on a heading, so that a file moved or deleted, or a
//! heading renamed, shows here and not to a reader.

use std::collections::HashSet;
use std::path::{Path, PathBuf};

/// Where the repository's own files live: a code span starting with one of these names a file.
const REPOSITORY_FOLDERS: [&str; 9] = [
    "src/",
    "tests/",
    "captures/",
    "models/",
    "shaders/",
    "benches/",
    "docs/",
    ".ci/",
    "vendor/",
];

/// Folders the docs name that axiscal writes rather than the repository holds (the demo's
/// output); each must be git-ignored, which the test checks.
const WRITTEN_BY_AXISCAL: [&str; 1] = ["captures/demo/"];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The README and every markdown file of docs/, as paths relative to the repository root.
fn documents() -> Vec<PathBuf> {
    let mut documents = vec![PathBuf::from("README.md")];
    let mut pages: Vec<PathBuf> = std::fs::read_dir(root().join("docs"))
        .expect("a docs/ folder")
        .map(|entry| entry.expect("a docs/ entry").path())
        .filter(|path| path.extension().is_some_and(|e| e == "md"))
        .map(|path| PathBuf::from("docs").join(path.file_name().expect("a file name")))
        .collect();
    pages.sort();
    documents.extend(pages);
    documents
}

/// A markdown text with its fenced code blocks blanked out (their lines kept, empty, so that
/// line numbers stay those of the file).
fn prose(text: &str) -> String {
    let mut fenced = false;
    let mut kept = Vec::new();
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            kept.push("");
        } else {
            kept.push(if fenced { "" } else { line });
        }
    }
    kept.join("\n")
}

/// The 1-based line of a byte offset.
fn line_of(text: &str, offset: usize) -> usize {
    text[..offset].matches('\n').count() + 1
}

/// The inline code spans (`...`) of a text with their byte offsets; a span may run over a
/// line break, as in a paragraph.
fn code_spans(text: &str) -> Vec<(usize, &str)> {
    let mut spans = Vec::new();
    let mut offset = 0;
    for (index, part) in text.split('`').enumerate() {
        if index % 2 == 1 {
            spans.push((offset, part));
        }
        offset += part.len() + 1;
    }
    spans
}

/// The targets of a text's links and images, `[text](target)`, with their byte offsets.
fn link_targets(text: &str) -> Vec<(usize, &str)> {
    text.match_indices("](")
        .filter_map(|(at, _)| {
            let rest = &text[at + 2..];
            rest.find(')').map(|end| (at, &rest[..end]))
        })
        .collect()
}

/// A heading's anchor as GitHub makes it: lower case, punctuation dropped, spaces as hyphens.
fn anchor(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || matches!(c, ' ' | '-' | '_'))
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

/// Every anchor of a markdown text's headings, a repeated heading numbered as GitHub does.
fn anchors(text: &str) -> HashSet<String> {
    let mut found = HashSet::new();
    for line in prose(text).lines() {
        let Some(heading) = line.strip_prefix('#') else {
            continue;
        };
        let base = anchor(heading.trim_start_matches('#'));
        let mut name = base.clone();
        let mut repeat = 0;
        while found.contains(&name) {
            repeat += 1;
            name = format!("{base}-{repeat}");
        }
        found.insert(name);
    }
    found
}

/// Whether a repository path exists; a `*` in its last part matches any run of characters.
fn exists(path: &str) -> bool {
    if !path.contains('*') {
        return root().join(path).exists();
    }
    let (folder, pattern) = path.rsplit_once('/').unwrap_or(("", path));
    let (before, after) = pattern.split_once('*').expect("a star");
    std::fs::read_dir(root().join(folder)).is_ok_and(|entries| {
        entries.filter_map(Result::ok).any(|entry| {
            let name = entry.file_name().to_string_lossy().into_owned();
            name.len() >= before.len() + after.len()
                && name.starts_with(before)
                && name.ends_with(after)
        })
    })
}

#[test]
fn every_file_the_docs_name_exists() {
    let mut missing = Vec::new();
    let mut named = 0;
    for document in documents() {
        let text = std::fs::read_to_string(root().join(&document)).expect("a readable page");
        let prose = prose(&text);
        for (offset, span) in code_spans(&prose) {
            let number = line_of(&prose, offset);
            let is_path = REPOSITORY_FOLDERS.iter().any(|f| span.starts_with(f))
                && !span.contains(char::is_whitespace);
            if !is_path || WRITTEN_BY_AXISCAL.contains(&span) {
                continue;
            }
            named += 1;
            if !exists(span) {
                missing.push(format!("{}:{number}: `{span}`", document.display()));
            }
        }
    }
    assert!(
        named > 100,
        "only {named} paths found: is the scan still right?"
    );
    assert!(
        missing.is_empty(),
        "paths the docs name that the repository lacks:\n{}",
        missing.join("\n")
    );
}

#[test]
fn every_link_lands_on_a_file_and_a_heading() {
    let mut broken = Vec::new();
    let mut checked = 0;
    for document in documents() {
        let text = std::fs::read_to_string(root().join(&document)).expect("a readable page");
        let folder = document.parent().unwrap_or(Path::new(""));
        let prose = prose(&text);
        for (offset, target) in link_targets(&prose) {
            let number = line_of(&prose, offset);
            if target.contains("://") || target.starts_with("mailto:") {
                continue;
            }
            checked += 1;
            let (file, heading) = target.split_once('#').unwrap_or((target, ""));
            let path = if file.is_empty() {
                document.clone()
            } else {
                folder.join(file)
            };
            let at = format!("{}:{number}: ({target})", document.display());
            if !root().join(&path).exists() {
                broken.push(format!("{at}: no file {}", path.display()));
                continue;
            }
            if heading.is_empty() {
                continue;
            }
            let page = std::fs::read_to_string(root().join(&path)).expect("a readable page");
            if !anchors(&page).contains(heading) {
                broken.push(format!("{at}: no heading #{heading} in {}", path.display()));
            }
        }
    }
    assert!(
        checked > 50,
        "only {checked} links found: is the scan still right?"
    );
    assert!(
        broken.is_empty(),
        "links that land nowhere:\n{}",
        broken.join("\n")
    );
}

#[test]
fn what_axiscal_writes_is_git_ignored() {
    let ignored = std::fs::read_to_string(root().join(".gitignore")).expect(".gitignore");
    for folder in WRITTEN_BY_AXISCAL {
        assert!(
            ignored.lines().any(|line| line.trim() == folder),
            "{folder} is named as axiscal's output but .gitignore does not ignore it"
        );
    }
}

#[test]
fn anchors_are_made_as_github_makes_them() {
    assert_eq!(
        anchor(" The paper's (`--method paper`)"),
        "the-papers---method-paper"
    );
    assert_eq!(anchor("Format versions (JSON)"), "format-versions-json");
    let page = "# A\n```\n# not a heading\n```\n## A\n";
    let found = anchors(page);
    assert!(found.contains("a") && found.contains("a-1"));
    assert!(!found.contains("not-a-heading"));
}
