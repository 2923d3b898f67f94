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

/// A module of the crate: its file and whether users reach it (`pub` on every step of its
/// path) and see it in the docs (no `#[doc(hidden)]` on the path).
#[derive(Debug, Clone)]
struct Module {
    file: PathBuf,
    public: bool,
    hidden: bool,
}

/// Every module of the crate by path (`dss_nn::sim`), private ones included.
fn modules() -> BTreeMap<String, Module> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut out = BTreeMap::new();
    let mut todo = vec![(
        "dss_nn".to_string(),
        Module {
            file: root.join("lib.rs"),
            public: true,
            hidden: false,
        },
    )];
    while let Some((path, m)) = todo.pop() {
        let text = std::fs::read_to_string(&m.file).unwrap();
        let mut hidden_next = false;
        for line in code_lines(&text) {
            if line == "#[doc(hidden)]" {
                hidden_next = true;
                continue;
            }
            let hidden = std::mem::take(&mut hidden_next);
            let (public, rest) = if let Some(r) = line.strip_prefix("pub mod ") {
                (true, r)
            } else if let Some(r) = line
                .strip_prefix("mod ")
                .or_else(|| line.strip_prefix("pub(crate) mod "))
                .or_else(|| line.strip_prefix("pub(super) mod "))
            {
                (false, r)
            } else {
                continue;
            };
            let Some(name) = rest.strip_suffix(';') else {
                continue; // inline modules stay in their file
            };
            if let Some(f) = module_file(&m.file, name) {
                todo.push((
                    format!("{path}::{name}"),
                    Module {
                        file: f,
                        public: m.public && public,
                        hidden: m.hidden || hidden,
                    },
                ));
            }
        }
        out.insert(path, m);
    }
    out
}

/// The names a `pub use` tree brings in: `(source path, exported name)`, e.g.
/// `a::{B, c::D as E}` gives `("a::B", "B")`, `("a::c::D", "E")`.
fn use_names(tree: &str) -> Vec<(String, String)> {
    fn walk(prefix: &str, t: &str, out: &mut Vec<(String, String)>) {
        let t = t.trim();
        if let Some(i) = t.find('{') {
            let head = t[..i].trim_end_matches("::");
            let inner = &t[i + 1..t.rfind('}').unwrap()];
            let prefix = join(prefix, head);
            let mut depth = 0;
            let mut start = 0;
            for (k, c) in inner.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    ',' if depth == 0 => {
                        walk(&prefix, &inner[start..k], out);
                        start = k + 1;
                    }
                    _ => {}
                }
            }
            walk(&prefix, &inner[start..], out);
        } else if !t.is_empty() {
            let (src, name) = match t.split_once(" as ") {
                Some((s, n)) => (s.trim(), n.trim()),
                None => (t, t.rsplit("::").next().unwrap()),
            };
            out.push((join(prefix, src), name.to_string()));
        }
    }
    fn join(a: &str, b: &str) -> String {
        match (a.is_empty(), b.is_empty()) {
            (true, _) => b.to_string(),
            (_, true) => a.to_string(),
            _ => format!("{a}::{b}"),
        }
    }
    let mut out = Vec::new();
    walk("", tree, &mut out);
    out
}

/// The lines of a file's top-level item `kind name` (from its declaration to the closing
/// brace in column 0) and of its inherent `impl` blocks.
fn item_blocks<'a>(text: &'a str, kind: &str, name: &str) -> Vec<&'a str> {
    let text = text.split("\n#[cfg(test)]").next().unwrap();
    let mut out = Vec::new();
    let mut inside = false;
    let decl = format!("pub {kind} {name}");
    for line in text.lines() {
        if !inside {
            let is_impl = line.starts_with("impl")
                && !line.contains(" for ")
                && line
                    .split(|c: char| !c.is_alphanumeric() && c != '_')
                    .any(|w| w == name);
            let is_decl = line.starts_with(&decl)
                && !line[decl.len()..].starts_with(|c: char| c.is_alphanumeric() || c == '_');
            inside = (is_impl || is_decl) && !line.ends_with(';') && !line.ends_with("}");
        } else if line == "}" {
            inside = false;
        } else {
            out.push(line);
        }
    }
    out
}

/// What a re-exported path is: `(declaring file, kind)`, following re-exports; `None` for
/// an item outside the crate.
fn resolve(
    mods: &BTreeMap<String, Module>,
    here: &str,
    path: &str,
    depth: usize,
) -> Option<(PathBuf, String, String)> {
    let mut segs: Vec<&str> = path.split("::").collect();
    let name = segs.pop()?;
    let mut module = here.to_string();
    for (i, s) in segs.iter().enumerate() {
        match *s {
            "crate" if i == 0 => module = "dss_nn".into(),
            "self" => {}
            "super" => module = module.rsplit_once("::")?.0.to_string(),
            s => module = format!("{module}::{s}"),
        }
    }
    if let Some(m) = mods.get(&format!("{module}::{name}")) {
        return Some((m.file.clone(), "mod".into(), name.into()));
    }
    let m = mods.get(&module)?;
    let text = std::fs::read_to_string(&m.file).unwrap();
    for line in code_lines(&text) {
        let Some(it) = item(&line) else { continue };
        if let Some(tree) = it.strip_prefix("use ") {
            if depth < 8
                && let Some((src, _)) = use_names(tree).into_iter().find(|(_, n)| n == name)
            {
                return resolve(mods, &module, &src, depth + 1);
            }
        } else if let Some((kind, n)) = it.split_once(' ')
            && n == name
            && kind != "field"
        {
            return Some((m.file.clone(), kind.into(), name.into()));
        }
    }
    None
}

/// Every public declaration, `module kind name` (with `[hidden]` after the module of a
/// `#[doc(hidden)]` path), sorted: the items declared in public modules, and the items
/// re-exported from private files under the path a user names them by (with the methods
/// and fields of a re-exported type).
fn surface() -> Vec<String> {
    let mods = modules();
    let mut items = Vec::new();
    for (path, m) in mods.iter().filter(|(_, m)| m.public) {
        let module = if m.hidden {
            format!("{path}[hidden]")
        } else {
            path.clone()
        };
        let text = std::fs::read_to_string(&m.file).unwrap();
        for line in code_lines(&text) {
            let Some(it) = item(&line) else { continue };
            let Some(tree) = it.strip_prefix("use ") else {
                items.push(format!("{module} {it}"));
                continue;
            };
            for (src, name) in use_names(tree) {
                match resolve(&mods, path, &src, 0) {
                    None => items.push(format!("{module} use {src}")),
                    Some((file, kind, n)) => {
                        items.push(format!("{module} {kind} {name}"));
                        // a type from a private file brings its fields and methods along
                        let declared_in_public = mods.values().any(|m| m.public && m.file == file);
                        if matches!(kind.as_str(), "struct" | "enum" | "trait")
                            && !declared_in_public
                        {
                            let text = std::fs::read_to_string(&file).unwrap();
                            for l in item_blocks(&text, &kind, &n) {
                                if let Some(it) = item(l.trim()) {
                                    items.push(format!("{module}::{name} {it}"));
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    items.sort();
    items
}

/// Every item a user can name, by the file that declares it: `(file, name)` -> its public
/// paths (declared in a public module, or re-exported by one).
fn paths_of_items() -> BTreeMap<(PathBuf, String), Vec<String>> {
    let mods = modules();
    let mut out: BTreeMap<(PathBuf, String), Vec<String>> = BTreeMap::new();
    for (path, m) in mods.iter().filter(|(_, m)| m.public) {
        let text = std::fs::read_to_string(&m.file).unwrap();
        for line in code_lines(&text) {
            let Some(it) = item(&line) else { continue };
            if let Some(tree) = it.strip_prefix("use ") {
                for (src, name) in use_names(tree) {
                    if let Some((file, _, n)) = resolve(&mods, path, &src, 0) {
                        out.entry((file, n))
                            .or_default()
                            .push(format!("{path}::{name}"));
                    }
                }
            } else if let Some((kind, n)) = it.split_once(' ')
                && !matches!(kind, "field" | "fn" | "mod")
            {
                // functions are left out: a method and a free function share the word
                out.entry((m.file.clone(), n.to_string()))
                    .or_default()
                    .push(format!("{path}::{n}"));
            }
        }
    }
    out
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
fn every_item_has_one_path() {
    let twice: Vec<String> = paths_of_items()
        .into_iter()
        .filter(|(_, p)| p.len() > 1)
        .map(|((f, n), p)| format!("{n} ({}): {}", f.display(), p.join(", ")))
        .collect();
    assert!(
        twice.is_empty(),
        "items reachable by more than one path:\n  {}",
        twice.join("\n  ")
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
    let hidden = surface().iter().filter(|i| i.contains("[hidden]")).count();
    eprintln!("public items: {counts:?}; of them in #[doc(hidden)] modules: {hidden}");
    assert_eq!(
        use_names("a::{B, c::{D as E, F}}"),
        [
            ("a::B".to_string(), "B".to_string()),
            ("a::c::D".into(), "E".into()),
            ("a::c::F".into(), "F".into())
        ]
    );
    assert!(counts["fn"] > 100 && counts["struct"] > 20, "{counts:?}");
}
