//! The design documents under `docs/` are what the comments of the code cite: a document's
//! path, such as `docs/physics` with the markdown extension, followed by one or more section
//! marks (`5.2`, `2.3–2.4`, `9, 9.1`, each behind the section sign). These tests keep the
//! citations true:
//!
//! - every cited section is a heading of the cited document (a heading whose text begins with
//!   the section sign and the number);
//! - every citation names its document by its path under `docs/`, and no section mark stands
//!   without its document, so a reader always knows where to look;
//! - no comment names a document that is not in `docs/`, nor the design notes the code was
//!   first written against, which are not part of the repository;
//! - the documents' own cross-references resolve (there a mark without a document means a
//!   section of the same document).
//!
//! They read every crate (`src/`, `crates/`), `tests/` (the JSON reference data included:
//! its files name where they come from), `python/`, `slurm/`, `.ci/` and `build.rs`: Rust,
//! Python, JSON, TOML, shell and markdown files. The section sign,
//! the markdown extension and the words looked for are written with escapes or `concat!`
//! here, so that this file passes its own checks.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

/// The section sign.
const SECTION: char = '\u{a7}';
/// The markdown extension, with its dot.
const MD: &str = concat!(".", "md");
/// The directory of the design documents, relative to the crate root.
const DOCS: &str = "docs";
/// Directories whose sources, data and markdown are checked.
const SCANNED_DIRS: [&str; 7] = ["src", "crates", "tests", "python", "slurm", ".ci", "assets"];
/// The extensions of the files checked (markdown besides).
const SCANNED_EXTENSIONS: [&str; 7] = ["rs", "py", "pyi", "json", "toml", "sh", "sbatch"];
/// Directories never read: build output and caches.
const SKIPPED_DIRS: [&str; 4] = ["target", "__pycache__", ".pytest_cache", "node_modules"];
/// The word that named the design notes outside the repository.
const OUTSIDE_WORD: &str = concat!("sp", "ec");
/// A path fragment of those notes' location.
const OUTSIDE_PATH: &str = concat!("sha", "red/");
/// What may join the section marks of one citation.
const JOINERS: [&str; 5] = [",", "–", "-", "and", "or"];

/// One section mark in a text, at a line (from 1): the document it belongs to, if a document
/// name precedes its run of marks (`explicit` when that name is written as a path under
/// `docs/`), and its number (empty if the sign has none).
#[derive(Debug, Clone, PartialEq, Eq)]
struct Reference {
    line: usize,
    document: Option<String>,
    explicit: bool,
    section: String,
}

/// The design documents by name (file name without the extension), each with the section
/// numbers of its headings.
type Documents = BTreeMap<String, BTreeSet<String>>;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// A path relative to the crate root, for messages.
fn relative(path: &Path) -> String {
    path.strip_prefix(root())
        .unwrap_or(path)
        .display()
        .to_string()
}

fn is_source(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| SCANNED_EXTENSIONS.contains(&e))
        || path
            .file_name()
            .is_some_and(|name| name == "run" || name == "rerun-check")
}

fn is_markdown(path: &Path) -> bool {
    path.extension().is_some_and(|e| e == &MD[1..])
}

/// Every Rust source and markdown file under `dir`, recursively, in a fixed order.
fn files_under(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    let mut paths: Vec<PathBuf> = entries
        .map(|e| e.expect("a readable directory entry").path())
        .collect();
    paths.sort();
    for path in paths {
        if path.is_dir() {
            let skipped = path
                .file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| SKIPPED_DIRS.contains(&n));
            if !skipped {
                files_under(&path, out);
            }
        } else if is_source(&path) || is_markdown(&path) {
            out.push(path);
        }
    }
}

/// The files whose citations are checked.
fn scanned_files() -> Vec<PathBuf> {
    let mut files = Vec::new();
    for dir in SCANNED_DIRS {
        files_under(&root().join(dir), &mut files);
    }
    files.push(root().join("build.rs"));
    assert!(
        files.len() > 100,
        "found only {} files to check; is the crate root right?",
        files.len()
    );
    files
}

fn read(path: &Path) -> String {
    fs::read_to_string(path).unwrap_or_else(|e| panic!("cannot read {}: {e}", relative(path)))
}

fn document_path(name: &str) -> PathBuf {
    root().join(DOCS).join(format!("{name}{MD}"))
}

fn documents() -> Documents {
    let mut paths: Vec<PathBuf> = fs::read_dir(root().join(DOCS))
        .expect("the docs directory exists")
        .map(|e| e.expect("a readable directory entry").path())
        .filter(|p| is_markdown(p))
        .collect();
    paths.sort();
    assert!(!paths.is_empty(), "no documents in {DOCS}/");
    paths
        .iter()
        .map(|path| {
            let name = path.file_stem().unwrap().to_string_lossy().into_owned();
            (name, headings(&read(path)))
        })
        .collect()
}

/// The text of a markdown heading line (one or more `#`, then a space), if it is one.
fn heading_text(line: &str) -> Option<&str> {
    let hashes = line.len() - line.trim_start_matches('#').len();
    if hashes == 0 {
        return None;
    }
    line[hashes..].strip_prefix(' ')
}

/// The section numbers of a markdown text's headings: a heading whose text is the section
/// sign, `5`, then ` The substep` gives `5`.
fn headings(text: &str) -> BTreeSet<String> {
    text.lines()
        .filter_map(heading_text)
        .filter_map(|title| title.strip_prefix(SECTION))
        .filter_map(section_number)
        .map(|(number, _)| number)
        .collect()
}

/// A section number at the start of `text`: digits, then any number of `.` and digits (a
/// trailing dot, the end of a sentence, is not part of it). Returns it and its length.
fn section_number(text: &str) -> Option<(String, usize)> {
    let bytes = text.as_bytes();
    let digits = |from: usize| {
        bytes[from..]
            .iter()
            .take_while(|b| b.is_ascii_digit())
            .count()
    };
    let mut end = digits(0);
    if end == 0 {
        return None;
    }
    while bytes.get(end) == Some(&b'.') && digits(end + 1) > 0 {
        end += 1 + digits(end + 1);
    }
    Some((text[..end].to_owned(), end))
}

/// Spaces (not line breaks) at the start of `text`, in bytes.
fn spaces(text: &str) -> usize {
    text.len() - text.trim_start_matches(' ').len()
}

/// Every section mark of `text`. A document name (letters, digits, `_`, `-`) with the
/// markdown extension, optionally closed by a backtick, followed by a run of marks joined by
/// [`JOINERS`], owns those marks; every other mark has no document.
fn references(text: &str) -> Vec<Reference> {
    let line_of = |at: usize| text[..at].matches('\n').count() + 1;
    let mut owned = BTreeSet::new();
    let mut found = Vec::new();
    for (at, _) in text.match_indices(MD) {
        let stem_len = text[..at]
            .bytes()
            .rev()
            .take_while(|b| b.is_ascii_alphanumeric() || *b == b'_' || *b == b'-')
            .count();
        if stem_len == 0 {
            continue;
        }
        let name = &text[at - stem_len..at];
        let explicit = text[..at - stem_len].ends_with(&format!("{DOCS}/"));
        let mut next = at + MD.len();
        if text[next..].starts_with('`') {
            next += 1;
        }
        let mut first = true;
        loop {
            let mut probe = next + spaces(&text[next..]);
            if !first {
                let Some(joiner) = JOINERS.iter().find(|j| text[probe..].starts_with(**j)) else {
                    break;
                };
                probe += joiner.len();
                probe += spaces(&text[probe..]);
            }
            if !text[probe..].starts_with(SECTION) {
                break;
            }
            let number_at = probe + SECTION.len_utf8();
            let Some((section, len)) = section_number(&text[number_at..]) else {
                break;
            };
            owned.insert(probe);
            found.push(Reference {
                line: line_of(probe),
                document: Some(name.to_owned()),
                explicit,
                section,
            });
            next = number_at + len;
            first = false;
        }
    }
    for (at, _) in text.match_indices(SECTION) {
        if !owned.contains(&at) {
            let number_at = at + SECTION.len_utf8();
            let section = section_number(&text[number_at..]).map_or(String::new(), |(n, _)| n);
            found.push(Reference {
                line: line_of(at),
                document: None,
                explicit: false,
                section,
            });
        }
    }
    found.sort_by_key(|r| r.line);
    found
}

/// What is wrong with the section marks of `text` (read from `path`): for a source
/// (`own = None`) every mark needs an explicit document; in document `own` a mark without a
/// document means a section of `own`, and a sign without a number is prose.
fn reference_problems(path: &Path, text: &str, docs: &Documents, own: Option<&str>) -> Vec<String> {
    let mut problems = Vec::new();
    for reference in references(text) {
        let place = format!("{}:{}", relative(path), reference.line);
        let mark = format!("{SECTION}{}", reference.section);
        let document = match (&reference.document, own) {
            (Some(document), None) if !reference.explicit => {
                problems.push(format!(
                    "{place}: cites {document}{MD} {mark}; write it as {DOCS}/{document}{MD} {mark}"
                ));
                continue;
            }
            (Some(document), _) => document.as_str(),
            (None, Some(own)) => {
                if reference.section.is_empty() {
                    continue;
                }
                own
            }
            (None, None) => {
                problems.push(format!(
                    "{place}: section mark {mark} without its document; write it as \
                     {DOCS}/<name>{MD} {mark}"
                ));
                continue;
            }
        };
        match docs.get(document) {
            None => problems.push(format!(
                "{place}: cites {DOCS}/{document}{MD}, which does not exist"
            )),
            Some(sections) if !sections.contains(&reference.section) => problems.push(format!(
                "{place}: cites {DOCS}/{document}{MD} {mark}, which is not a heading there"
            )),
            Some(_) => {}
        }
    }
    problems
}

/// The commentary of a file, one entry per line (numbered from 1): for Rust sources the text
/// after `//` (doc comments included; user-visible strings are not commentary), for
/// Python its comments and docstrings, for TOML and shell scripts their comments, for
/// markdown and JSON (whose strings are notes) the whole line.
fn commentary(path: &Path, text: &str) -> Vec<(usize, String)> {
    let extension = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or_default();
    // Inside a Python docstring (a line with an odd number of triple quotes opens or
    // closes one).
    let mut in_docstring = false;
    text.lines()
        .enumerate()
        .filter_map(|(i, line)| {
            let comment = match extension {
                "rs" => line.find("//").map(|at| &line[at + 2..]),
                "py" | "pyi" => {
                    let quotes = line.matches(concat!("\"", "\"\"")).count();
                    let docstring = in_docstring || quotes > 0;
                    in_docstring ^= quotes % 2 == 1;
                    if docstring {
                        Some(line)
                    } else {
                        line.find('#').map(|at| &line[at + 1..])
                    }
                }
                "toml" | "sh" | "sbatch" | "" => line.find('#').map(|at| &line[at + 1..]),
                _ => Some(line),
            };
            comment.map(|c| (i + 1, c.to_owned()))
        })
        .collect()
}

/// Every path-like word of `line` that ends in the markdown extension (the bare extension
/// alone is not one).
fn markdown_paths(line: &str) -> Vec<String> {
    let is_path_char = |c: char| c.is_ascii_alphanumeric() || "_-./".contains(c);
    let mut paths = Vec::new();
    for (at, _) in line.match_indices(MD) {
        let end = at + MD.len();
        if line[end..].starts_with(|c: char| c.is_ascii_alphanumeric() || c == '_') {
            continue;
        }
        let start = line[..at]
            .char_indices()
            .rev()
            .take_while(|&(_, c)| is_path_char(c))
            .last()
            .map_or(at, |(i, _)| i);
        let path = &line[start..end];
        if !path.trim_end_matches(MD).trim_end_matches('/').is_empty() {
            paths.push(path.to_owned());
        }
    }
    paths
}

/// Whether `word` (lower case) occurs in `line` as a whole word, ignoring case: letters,
/// digits and `_` continue a word.
fn has_word(line: &str, word: &str) -> bool {
    let lower = line.to_lowercase();
    let is_word = |c: char| c.is_alphanumeric() || c == '_';
    lower.match_indices(word).any(|(at, _)| {
        let before = lower[..at].chars().next_back();
        let after = lower[at + word.len()..].chars().next();
        !before.is_some_and(is_word) && !after.is_some_and(is_word)
    })
}

/// What in `path`'s commentary refers outside the repository's documents: the old notes'
/// name or location, or a markdown file that does not exist in the repository.
fn outside_problems(path: &Path, text: &str, docs: &Documents) -> Vec<String> {
    let mut problems = Vec::new();
    for (line, comment) in commentary(path, text) {
        let place = format!("{}:{line}", relative(path));
        if has_word(&comment, OUTSIDE_WORD) {
            problems.push(format!(
                "{place}: says `{OUTSIDE_WORD}`, the name of the design notes outside the \
                 repository; cite the document under {DOCS}/ instead"
            ));
        }
        if comment.contains(OUTSIDE_PATH) {
            problems.push(format!("{place}: names a path outside the repository"));
        }
        for cited in markdown_paths(&comment) {
            let under_docs = cited
                .trim_start_matches("../")
                .strip_prefix(&format!("{DOCS}/"));
            let known = match under_docs {
                Some(rest) => rest
                    .strip_suffix(MD)
                    .is_some_and(|name| docs.contains_key(name)),
                // Another markdown file of the repository (tests/reference/README.md, a data
                // set's notes), named from the root or from the citing file's folder.
                None => {
                    root().join(&cited).is_file()
                        || path.parent().is_some_and(|dir| dir.join(&cited).is_file())
                }
            };
            if !known {
                problems.push(format!(
                    "{place}: cites {cited}, which is neither a document under {DOCS}/ nor \
                     a markdown file of the repository"
                ));
            }
        }
    }
    problems
}

fn assert_none(problems: Vec<String>, what: &str) {
    assert!(problems.is_empty(), "{what}:\n{}", problems.join("\n"));
}

#[test]
fn every_cited_section_is_a_heading_in_docs() {
    let docs = documents();
    let mut problems = Vec::new();
    let mut cited = 0;
    for path in scanned_files() {
        let text = read(&path);
        cited += references(&text).iter().filter(|r| r.explicit).count();
        problems.extend(
            reference_problems(&path, &text, &docs, None)
                .into_iter()
                .filter(|p| !p.contains("without its document")),
        );
    }
    assert_none(problems, "citations of sections that do not exist");
    // The code cites well over a hundred sections; far fewer would mean the scan is broken.
    assert!(cited > 100, "found only {cited} citations");
}

#[test]
fn no_section_mark_stands_without_its_document() {
    let docs = documents();
    let mut problems = Vec::new();
    for path in scanned_files() {
        problems.extend(
            reference_problems(&path, &read(&path), &docs, None)
                .into_iter()
                .filter(|p| p.contains("without its document")),
        );
    }
    assert_none(
        problems,
        "section marks that do not say which document they mean",
    );
}

#[test]
fn no_comment_cites_a_document_outside_the_repository() {
    let docs = documents();
    let mut problems = Vec::new();
    for path in scanned_files() {
        problems.extend(outside_problems(&path, &read(&path), &docs));
    }
    assert_none(problems, "references to documents that are not in docs/");
}

#[test]
fn the_documents_cross_references_resolve() {
    let docs = documents();
    let mut problems = Vec::new();
    for name in docs.keys() {
        let path = document_path(name);
        let text = read(&path);
        // Headings define sections; every other line may refer to them.
        let prose: Vec<&str> = text
            .lines()
            .map(|line| {
                if heading_text(line).is_some() {
                    ""
                } else {
                    line
                }
            })
            .collect();
        problems.extend(reference_problems(
            &path,
            &prose.join("\n"),
            &docs,
            Some(name),
        ));
        for (line, content) in commentary(&path, &text) {
            let place = format!("{}:{line}", relative(&path));
            for cited in markdown_paths(&content) {
                if !root().join(DOCS).join(&cited).exists() && !root().join(&cited).exists() {
                    problems.push(format!(
                        "{place}: names {cited}, which is not in the repository"
                    ));
                }
            }
            if has_word(&content, OUTSIDE_WORD) || content.contains(OUTSIDE_PATH) {
                problems.push(format!("{place}: refers to notes outside the repository"));
            }
        }
    }
    assert_none(
        problems,
        "cross-references of the documents that do not resolve",
    );
}

#[test]
fn every_document_numbers_each_of_its_sections_once() {
    for name in documents().keys() {
        let mut seen = BTreeSet::new();
        for line in read(&document_path(name)).lines() {
            let Some(title) = heading_text(line).and_then(|t| t.strip_prefix(SECTION)) else {
                continue;
            };
            let (number, _) = section_number(title)
                .unwrap_or_else(|| panic!("{name}: heading `{line}` has a sign but no number"));
            assert!(
                seen.insert(number.clone()),
                "{name}: section {number} twice"
            );
        }
    }
}

#[test]
fn a_citation_owns_every_mark_of_its_run_and_no_other() {
    let s = SECTION;
    let text = format!(
        "as {DOCS}/physics{MD} {s}5.1–{s}5.2, {s}7 and {s}8.\n\
         (`{DOCS}/control{MD}` {s}9.1) then {s}4, see control{MD} {s}6.1."
    );
    let found: Vec<(usize, Option<String>, bool, String)> = references(&text)
        .into_iter()
        .map(|r| (r.line, r.document, r.explicit, r.section))
        .collect();
    let mark = |line: usize, document: Option<&str>, explicit: bool, section: &str| {
        (
            line,
            document.map(str::to_owned),
            explicit,
            section.to_owned(),
        )
    };
    assert_eq!(
        found,
        [
            mark(1, Some("physics"), true, "5.1"),
            mark(1, Some("physics"), true, "5.2"),
            mark(1, Some("physics"), true, "7"),
            mark(1, Some("physics"), true, "8"),
            mark(2, Some("control"), true, "9.1"),
            mark(2, Some("control"), false, "6.1"),
            mark(2, None, false, "4"),
        ]
    );
}

#[test]
fn a_missing_heading_a_lone_mark_and_an_outside_document_are_reported() {
    let docs = documents();
    let s = SECTION;
    let fake = root().join("src").join("example.rs");
    let text = format!("// {DOCS}/physics{MD} {s}99.1 and {s}5\n// {s}3, physics{MD} {s}5\n");
    let problems = reference_problems(&fake, &text, &docs, None);
    assert_eq!(problems.len(), 3, "{problems:?}");
    assert!(problems[0].contains("99.1") && problems[0].contains("not a heading"));
    assert!(problems.iter().any(|p| p.contains("without its document")));
    assert!(problems.iter().any(|p| p.contains("write it as")));

    let outside = format!("// see {OUTSIDE_WORD} physics{MD}, ../{OUTSIDE_WORD}/physics{MD}\n");
    let problems = outside_problems(&fake, &outside, &docs);
    assert_eq!(problems.len(), 3, "{problems:?}");
    let fine = format!("// see `{DOCS}/physics{MD}` and ../../{DOCS}/control{MD}\n");
    assert_none(outside_problems(&fake, &fine, &docs), "a correct comment");
    let data_notes = format!("// see tests/reference/README{MD}\n");
    assert_none(
        outside_problems(&fake, &data_notes, &docs),
        "the data's notes",
    );
    let missing = format!("// see tests/reference/MISSING{MD}\n");
    assert_eq!(outside_problems(&fake, &missing, &docs).len(), 1);
    assert!(!has_word("match_the_x", "x") && has_word("the X's", "x"));
}
