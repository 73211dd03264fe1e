//! The workspace's shape, checked: no source file (tests aside) longer than 900 lines, and
//! no two modules of a crate that import each other.
//!
//! The detector, [`check`], is a pure function of the files' paths and texts, tested here
//! on small synthetic inputs; [`workspace_structure`] is a thin wrapper that reads
//! `core/src`, `src`, `rig/src` and `worker/src` and fails naming every offender.
//!
//! A file is a test file when it sits under a `tests/` directory, is named `tests.rs`, or
//! its name ends in `_tests.rs`; inline `#[cfg(test)] mod tests { … }` blocks count toward
//! their file's lines. A module refers to another module of its crate when it names it in
//! a `crate::…`, `super::…` or `self::…` path (`use` trees with braces included), or in a
//! relative path that starts with one of its own child modules; a path names the longest
//! module it reaches (`crate::a::b::Item` names `a::b`). Comments and string literals are
//! skipped. The crate root (`lib.rs`, `main.rs`) is left out: every module may use what
//! it declares, and it declares every module.

#![cfg(not(target_arch = "wasm32"))]
#![allow(clippy::expect_used)]

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Longest non-test source file allowed, in lines.
const MAX_LINES: usize = 900;

/// Source directories of the workspace's crates, relative to its root.
const SOURCE_DIRS: [&str; 4] = ["core/src", "src", "rig/src", "worker/src"];

/// One source file.
#[derive(Debug, Clone)]
struct Source {
    /// Its crate's source directory, e.g. `rig/src`.
    root: String,
    /// Its path within `root`, `/`-separated, e.g. `commands/run.rs`.
    path: String,
    /// Its text.
    text: String,
}

impl Source {
    fn new(root: &str, path: &str, text: &str) -> Self {
        Source {
            root: root.to_string(),
            path: path.to_string(),
            text: text.to_string(),
        }
    }

    /// The file's path from the workspace root.
    fn display(&self) -> String {
        format!("{}/{}", self.root, self.path)
    }
}

/// What the detector found.
#[derive(Debug, Default, PartialEq, Eq)]
struct Findings {
    /// Non-test files over [`MAX_LINES`]: path from the workspace root, lines.
    long_files: Vec<(String, usize)>,
    /// Pairs of files whose modules import each other, each pair in order.
    mutual_imports: Vec<(String, String)>,
}

impl Findings {
    fn is_clean(&self) -> bool {
        self.long_files.is_empty() && self.mutual_imports.is_empty()
    }
}

impl std::fmt::Display for Findings {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if !self.long_files.is_empty() {
            writeln!(f, "source files over {MAX_LINES} lines (tests aside):")?;
            for (path, lines) in &self.long_files {
                writeln!(f, "  {path}: {lines} lines")?;
            }
        }
        if !self.mutual_imports.is_empty() {
            writeln!(f, "modules that import each other:")?;
            for (a, b) in &self.mutual_imports {
                writeln!(f, "  {a} <-> {b}")?;
            }
        }
        Ok(())
    }
}

/// Whether `path` (within a source directory) is a test file.
fn is_test_file(path: &str) -> bool {
    let mut parts: Vec<&str> = path.split('/').collect();
    let name = parts.pop().unwrap_or_default();
    parts.contains(&"tests") || name == "tests.rs" || name.ends_with("_tests.rs")
}

/// The module path of a file: `a/b.rs` and `a/b/mod.rs` are `a::b`; `lib.rs` and
/// `main.rs` are the crate root (empty). `None` for a file that is not Rust.
fn module_of(path: &str) -> Option<Vec<String>> {
    let stem = path.strip_suffix(".rs")?;
    let mut parts: Vec<String> = stem.split('/').map(str::to_string).collect();
    if parts.last().is_some_and(|p| p == "mod") {
        parts.pop();
    }
    if parts.len() == 1 && (parts[0] == "lib" || parts[0] == "main") {
        parts.clear();
    }
    Some(parts)
}

#[derive(Debug, Clone, PartialEq, Eq)]
enum Token {
    Ident(String),
    PathSep,
    Open,
    Close,
    Comma,
    Star,
    Other(char),
}

/// Split Rust source into the tokens a path is made of, dropping comments and string and
/// character literals.
fn tokens(text: &str) -> Vec<Token> {
    let c: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    let at = |i: usize| c.get(i).copied().unwrap_or('\0');
    while i < c.len() {
        let ch = c[i];
        if ch == '/' && at(i + 1) == '/' {
            while i < c.len() && c[i] != '\n' {
                i += 1;
            }
        } else if ch == '/' && at(i + 1) == '*' {
            let mut depth = 0;
            while i < c.len() {
                if c[i] == '/' && at(i + 1) == '*' {
                    depth += 1;
                    i += 2;
                } else if c[i] == '*' && at(i + 1) == '/' {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
        } else if ch == 'r' && (at(i + 1) == '"' || (at(i + 1) == '#' && at(i + 2) != '[')) {
            // A raw string r"…" or r#"…"#.
            let mut j = i + 1;
            let mut hashes = 0;
            while at(j) == '#' {
                hashes += 1;
                j += 1;
            }
            if at(j) != '"' {
                out.push(Token::Ident("r".into()));
                i += 1;
                continue;
            }
            j += 1;
            loop {
                if j >= c.len() {
                    break;
                }
                if c[j] == '"' && (1..=hashes).all(|h| at(j + h) == '#') {
                    j += 1 + hashes;
                    break;
                }
                j += 1;
            }
            i = j;
        } else if ch == '"' {
            i += 1;
            while i < c.len() && c[i] != '"' {
                if c[i] == '\\' {
                    i += 1;
                }
                i += 1;
            }
            i += 1;
        } else if ch == '\'' {
            // A character literal ('x', '\n', '\u{..}') or a lifetime ('a).
            if at(i + 1) == '\\' {
                i += 2;
                while i < c.len() && c[i] != '\'' {
                    i += 1;
                }
                i += 1;
            } else if at(i + 2) == '\'' {
                i += 3;
            } else {
                i += 1;
            }
        } else if ch.is_whitespace() {
            i += 1;
        } else if ch.is_alphanumeric() || ch == '_' {
            let start = i;
            while i < c.len() && (c[i].is_alphanumeric() || c[i] == '_') {
                i += 1;
            }
            out.push(Token::Ident(c[start..i].iter().collect()));
        } else if ch == ':' && at(i + 1) == ':' {
            out.push(Token::PathSep);
            i += 2;
        } else {
            out.push(match ch {
                '{' => Token::Open,
                '}' => Token::Close,
                ',' => Token::Comma,
                '*' => Token::Star,
                _ => Token::Other(ch),
            });
            i += 1;
        }
    }
    out
}

/// Parse the rest of a path or `use` tree from `toks[*i]`, `prefix` being what it has
/// named so far; push every full path named into `out`.
fn parse_tree(toks: &[Token], i: &mut usize, mut prefix: Vec<String>, out: &mut Vec<Vec<String>>) {
    loop {
        match toks.get(*i) {
            Some(Token::Ident(s)) => {
                match s.as_str() {
                    "super" => {
                        prefix.pop();
                    }
                    "self" => {}
                    _ => prefix.push(s.clone()),
                }
                *i += 1;
                if toks.get(*i) == Some(&Token::PathSep) {
                    *i += 1;
                } else {
                    out.push(prefix);
                    return;
                }
            }
            Some(Token::Open) => {
                *i += 1;
                loop {
                    if toks.get(*i) == Some(&Token::Close) {
                        *i += 1;
                        break;
                    }
                    parse_tree(toks, i, prefix.clone(), out);
                    match toks.get(*i) {
                        Some(Token::Comma) => *i += 1,
                        Some(Token::Close) => {
                            *i += 1;
                            break;
                        }
                        _ => break,
                    }
                }
                return;
            }
            _ => {
                out.push(prefix);
                return;
            }
        }
    }
}

/// The module paths that the file of module `module` names (unresolved: each may run on
/// into an item). `children` are the modules directly below `module`.
fn named_paths(module: &[String], text: &str, children: &BTreeSet<String>) -> Vec<Vec<String>> {
    let toks = tokens(text);
    let mut out = Vec::new();
    for start in 0..toks.len() {
        let Token::Ident(word) = &toks[start] else {
            continue;
        };
        if toks.get(start + 1) != Some(&Token::PathSep) {
            continue;
        }
        // Only the head of a path: not `a::crate`, not `$crate`.
        if start > 0 && matches!(toks[start - 1], Token::PathSep | Token::Other('$')) {
            continue;
        }
        let prefix = match word.as_str() {
            "crate" => Vec::new(),
            "super" | "self" => module.to_vec(),
            w if children.contains(w) => module.to_vec(),
            _ => continue,
        };
        let mut i = start;
        if word == "crate" {
            i += 2;
        }
        parse_tree(&toks, &mut i, prefix, &mut out);
    }
    out
}

/// The longest module of `modules` that `path` reaches.
fn resolve<'a>(modules: &BTreeMap<&'a [String], &Source>, path: &[String]) -> Option<&'a [String]> {
    (1..=path.len())
        .rev()
        .find_map(|n| modules.get_key_value(&path[..n]).map(|(k, _)| *k))
}

/// Find the files over [`MAX_LINES`] and the pairs of modules that import each other.
fn check(sources: &[Source]) -> Findings {
    let mut findings = Findings::default();
    for s in sources {
        let lines = s.text.lines().count();
        if lines > MAX_LINES && !is_test_file(&s.path) {
            findings.long_files.push((s.display(), lines));
        }
    }
    // Per crate: module path → file, and each module's references.
    let mut crates: BTreeMap<&str, Vec<(Vec<String>, &Source)>> = BTreeMap::new();
    for s in sources {
        if let Some(m) = module_of(&s.path) {
            crates.entry(&s.root).or_default().push((m, s));
        }
    }
    for files in crates.values() {
        let modules: BTreeMap<&[String], &Source> = files
            .iter()
            .filter(|(m, _)| !m.is_empty())
            .map(|(m, s)| (m.as_slice(), *s))
            .collect();
        let mut refers: BTreeSet<(&[String], &[String])> = BTreeSet::new();
        for (&m, s) in &modules {
            let children: BTreeSet<String> = modules
                .keys()
                .filter(|k| k.len() == m.len() + 1 && k.starts_with(m))
                .filter_map(|k| k.last().cloned())
                .collect();
            for path in named_paths(m, &s.text, &children) {
                if let Some(target) = resolve(&modules, &path) {
                    if target != m {
                        refers.insert((m, target));
                    }
                }
            }
        }
        for &(a, b) in &refers {
            if a < b && refers.contains(&(b, a)) {
                findings
                    .mutual_imports
                    .push((modules[a].display(), modules[b].display()));
            }
        }
    }
    findings.long_files.sort();
    findings.mutual_imports.sort();
    findings
}

/// Every `.rs` file under `dir`, paths relative to `dir`, sorted.
fn rust_files(dir: &Path, rel: &str, out: &mut Vec<(String, String)>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", dir.display()))
        .map(|e| e.expect("directory entry").path())
        .collect();
    entries.sort();
    for path in entries {
        let name = path
            .file_name()
            .and_then(|n| n.to_str())
            .expect("UTF-8 file name")
            .to_string();
        let sub = if rel.is_empty() {
            name.clone()
        } else {
            format!("{rel}/{name}")
        };
        if path.is_dir() {
            rust_files(&path, &sub, out);
        } else if name.ends_with(".rs") {
            let text = std::fs::read_to_string(&path)
                .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
            out.push((sub, text));
        }
    }
}

#[test]
fn workspace_structure() {
    let workspace = Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("rig/ sits in the workspace");
    let mut sources = Vec::new();
    for root in SOURCE_DIRS {
        let mut files = Vec::new();
        rust_files(&workspace.join(root), "", &mut files);
        assert!(!files.is_empty(), "no source files under {root}");
        sources.extend(files.into_iter().map(|(path, text)| Source {
            root: root.to_string(),
            path,
            text,
        }));
    }
    let findings = check(&sources);
    assert!(findings.is_clean(), "\n{findings}");
}

fn lines(n: usize) -> String {
    "let x = 1;\n".repeat(n)
}

#[test]
fn a_file_of_901_lines_is_flagged_and_one_of_900_is_not() {
    let sources = [
        Source::new("core/src", "long.rs", &lines(901)),
        Source::new("core/src", "fits.rs", &lines(900)),
        Source::new("src", "components/deep.rs", &lines(1000)),
    ];
    let f = check(&sources);
    assert_eq!(
        f.long_files,
        vec![
            ("core/src/long.rs".to_string(), 901),
            ("src/components/deep.rs".to_string(), 1000)
        ]
    );
    assert!(f.mutual_imports.is_empty());
}

#[test]
fn test_files_may_be_long() {
    let sources = [
        Source::new("core/src", "tests/golden.rs", &lines(2000)),
        Source::new("core/src", "nurbs/tests.rs", &lines(2000)),
        Source::new("core/src", "sim_tests.rs", &lines(2000)),
    ];
    assert!(check(&sources).is_clean());
}

#[test]
fn two_modules_that_import_each_other_are_flagged() {
    let sources = [
        Source::new("src", "lib.rs", "pub mod a;\npub mod b;\n"),
        Source::new("src", "a.rs", "use crate::b::Thing;\n"),
        Source::new("src", "b.rs", "fn f() { super::a::other(); }\n"),
    ];
    let f = check(&sources);
    assert_eq!(
        f.mutual_imports,
        vec![("src/a.rs".to_string(), "src/b.rs".to_string())]
    );
    assert!(f.long_files.is_empty());
    assert_eq!(
        f.to_string(),
        "modules that import each other:\n  src/a.rs <-> src/b.rs\n"
    );
}

#[test]
fn a_one_way_import_is_not_flagged() {
    let sources = [
        Source::new("src", "lib.rs", "pub mod a;\npub mod b;\n"),
        Source::new("src", "a.rs", "use crate::b::Thing;\n"),
        Source::new("src", "b.rs", "pub struct Thing;\n"),
    ];
    assert!(check(&sources).is_clean());
}

#[test]
fn use_trees_nested_modules_and_mod_rs_are_resolved() {
    let sources = [
        Source::new("src", "components/mod.rs", "pub mod x;\npub mod y;\n"),
        Source::new(
            "src",
            "components/x.rs",
            "use crate::{io, components::{y::{Y, Z}, other}};\n",
        ),
        Source::new("src", "components/y.rs", "use super::x::X;\n"),
        Source::new("src", "io.rs", "pub fn f() {}\n"),
    ];
    let f = check(&sources);
    assert_eq!(
        f.mutual_imports,
        vec![(
            "src/components/x.rs".to_string(),
            "src/components/y.rs".to_string()
        )]
    );
}

#[test]
fn a_parent_naming_its_child_and_the_child_naming_the_parent_are_flagged() {
    let sources = [
        Source::new(
            "rig/src",
            "commands.rs",
            "pub mod run;\nfn d() { run::run(); }\n",
        ),
        Source::new("rig/src", "commands/run.rs", "use super::helper;\n"),
    ];
    let f = check(&sources);
    assert_eq!(
        f.mutual_imports,
        vec![(
            "rig/src/commands.rs".to_string(),
            "rig/src/commands/run.rs".to_string()
        )]
    );
}

#[test]
fn comments_strings_other_crates_and_other_source_dirs_do_not_count() {
    let sources = [
        Source::new(
            "src",
            "a.rs",
            "// use crate::b::Thing;\n/* crate::b */ const S: &str = \"crate::b::X\";\n\
             const R: &str = r#\"super::b\"#; use xytune_core::b::Y; fn f<'b>(c: &'b char) \
             -> bool { *c == '\"' }\n",
        ),
        Source::new("src", "b.rs", "use crate::a::A;\n"),
        Source::new("core/src", "a.rs", "use crate::b::B;\n"),
        Source::new("core/src", "c.rs", "use crate::a::A;\n"),
    ];
    assert!(check(&sources).is_clean(), "{}", check(&sources));
}

#[test]
fn the_crate_root_is_not_a_module_to_import() {
    // Every module may use what the root declares and re-exports.
    let sources = [
        Source::new(
            "core/src",
            "lib.rs",
            "pub mod a;\npub use a::A;\npub type Vec2 = ();\n",
        ),
        Source::new("core/src", "a.rs", "use crate::Vec2;\n"),
    ];
    assert!(check(&sources).is_clean());
}
