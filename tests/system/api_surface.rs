//! The library's public surface, pinned: every `pub` declaration of a publicly reachable
//! module of `src/` (functions and methods, types, traits, consts and statics, modules,
//! re-exports, struct fields), read from the source text, must equal the maintained list in
//! `tests/system/api_surface.txt`. A change to the surface is then deliberate: rerun with
//! `DSS_NN_BLESS_API=1 cargo test --release --test system -- api_surface` and review the
//! list's diff (and `CHANGELOG.md`). rustdoc's JSON would be exact but needs a nightly
//! toolchain; this scanner reads a module as public when every module on its path is
//! declared `pub mod` (items of private modules reach the surface only through the `pub use`
//! lines counted here), and counts what is declared, not what rustdoc would show (e.g. a
//! `pub` method of a type that is not re-exported still counts).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

const LIST: &str = "tests/system/api_surface.txt";

/// The file of module `name` declared in the module file `parent`.
fn module_file(parent: &Path, name: &str) -> Option<PathBuf> {
    let dir = if parent
        .file_name()
        .is_some_and(|f| f == "mod.rs" || f == "lib.rs")
    {
        parent.parent().unwrap().to_path_buf()
    } else {
        parent.with_extension("")
    };
    [
        dir.join(format!("{name}.rs")),
        dir.join(name).join("mod.rs"),
    ]
    .into_iter()
    .find(|p| p.exists())
}

/// The code lines of a file: comments and `#[cfg(test)]` modules left out, continuation
/// lines of a statement joined.
fn code_lines(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut lines = text.lines().peekable();
    while let Some(line) = lines.next() {
        let t = line.trim();
        if t.starts_with("#[cfg(test)]") {
            break; // test modules come last in this crate's files
        }
        if t.starts_with("//") || t.is_empty() {
            continue;
        }
        let mut stmt = t.to_string();
        // a `pub use` over several lines
        if stmt.starts_with("pub use") {
            while !stmt.ends_with(';') {
                match lines.next() {
                    Some(l) => {
                        stmt.push(' ');
                        stmt.push_str(l.trim());
                    }
                    None => break,
                }
            }
        }
        out.push(stmt);
    }
    out
}

/// `kind name` of a `pub` declaration line, `None` for anything else.
fn item(line: &str) -> Option<String> {
    let rest = line.strip_prefix("pub ")?;
    let rest = rest
        .trim_start_matches("const unsafe ")
        .trim_start_matches("unsafe ");
    let word = |s: &str| -> String {
        s.chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect()
    };
    for kind in ["fn", "struct", "enum", "trait", "type", "static", "mod"] {
        if let Some(r) = rest.strip_prefix(&format!("{kind} ")) {
            return Some(format!("{kind} {}", word(r)));
        }
    }
    if let Some(r) = rest.strip_prefix("const ") {
        if let Some(r) = r.strip_prefix("fn ") {
            return Some(format!("fn {}", word(r)));
        }
        return Some(format!("const {}", word(r)));
    }
    if let Some(r) = rest.strip_prefix("use ") {
        let r: String = r.split_whitespace().collect::<Vec<_>>().join(" ");
        return Some(format!("use {}", r.trim_end_matches(';')));
    }
    // a field `pub name: Type,`
    let name = word(rest);
    (!name.is_empty() && rest[name.len()..].trim_start().starts_with(':'))
        .then(|| format!("field {name}"))
}

/// Every public declaration, `module kind name`, sorted.
fn surface() -> Vec<String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut todo = vec![(root.join("lib.rs"), "dss_nn".to_string())];
    let mut items = Vec::new();
    while let Some((file, module)) = todo.pop() {
        let text = std::fs::read_to_string(&file).unwrap();
        for line in code_lines(&text) {
            let Some(it) = item(&line) else { continue };
            if let Some(name) = it.strip_prefix("mod ") {
                // an inline `pub mod x { .. }` stays in this file
                if !line.trim_end().ends_with('{')
                    && let Some(f) = module_file(&file, name)
                {
                    todo.push((f, format!("{module}::{name}")));
                }
            }
            items.push(format!("{module} {it}"));
        }
    }
    items.sort();
    items
}

#[test]
fn public_surface_is_the_maintained_list() {
    let now = surface();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(LIST);
    let text = now.join("\n") + "\n";
    if std::env::var_os("DSS_NN_BLESS_API").is_some() {
        std::fs::write(&path, &text).unwrap();
        return;
    }
    let listed = std::fs::read_to_string(&path).unwrap_or_default();
    let listed: Vec<&str> = listed.lines().collect();
    let added: Vec<&String> = now
        .iter()
        .filter(|i| !listed.contains(&i.as_str()))
        .collect();
    let removed: Vec<&&str> = listed
        .iter()
        .filter(|i| !now.iter().any(|n| n == **i))
        .collect();
    assert!(
        added.is_empty() && removed.is_empty(),
        "the public surface changed (review, then rerun with DSS_NN_BLESS_API=1):\n\
         added:\n  {}\nremoved:\n  {}",
        added
            .iter()
            .map(|s| s.as_str())
            .collect::<Vec<_>>()
            .join("\n  "),
        removed.iter().map(|s| **s).collect::<Vec<_>>().join("\n  ")
    );
}

#[test]
fn the_scanner_reads_declarations() {
    assert_eq!(item("pub fn dare(a: &M) -> R {"), Some("fn dare".into()));
    assert_eq!(
        item("pub const fn id(self) -> &'static str {"),
        Some("fn id".into())
    );
    assert_eq!(item("pub const ALL: &[K] = &[];"), Some("const ALL".into()));
    assert_eq!(item("pub struct Setup {"), Some("struct Setup".into()));
    assert_eq!(
        item("pub weight_bound: f64,"),
        Some("field weight_bound".into())
    );
    assert_eq!(item("pub(crate) fn hidden() {}"), None);
    assert_eq!(
        item("pub use kinds::{ControllerKind, LoopKind};"),
        Some("use kinds::{ControllerKind, LoopKind}".into())
    );
    let lines = code_lines(
        "pub use a::{\n    b,\n    c,\n};\n// pub fn no()\npub fn yes() {}\n#[cfg(test)]\nmod tests {\n    pub fn t() {}\n}\n",
    );
    assert_eq!(lines, ["pub use a::{ b, c, };", "pub fn yes() {}"]);
    // the counts per kind of item, as docs/architecture.md quotes them
    let mut counts: BTreeMap<String, usize> = BTreeMap::new();
    for i in surface() {
        *counts
            .entry(i.split(' ').nth(1).unwrap().to_string())
            .or_default() += 1;
    }
    eprintln!("public items: {counts:?}");
    assert!(counts["fn"] > 100 && counts["struct"] > 20, "{counts:?}");
}
