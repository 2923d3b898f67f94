//! The crate's layering (docs/architecture.md) as a test: every top-level module of `src/`
//! uses only modules below it in `LAYERS` (so no import cycle can form), and no source file
//! is longer than 700 lines. Paths are read from the source text (`crate::x` in code lines,
//! `use crate::{x, ...}` groups); comments, doc links included, do not count.

use std::collections::BTreeSet;
use std::fs;
use std::path::{Path, PathBuf};

/// Bottom-up; a module may use any module listed before it.
const LAYERS: [&str; 15] = [
    "config",
    "io",
    "lti",
    "model",
    "design",
    "nn",
    "truth",
    "signal",
    "controller",
    "realtime",
    "scenario",
    "sim",
    "export",
    "sweep",
    "plot",
];

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The top-level modules a file's code names through `crate::`.
fn used_modules(text: &str) -> BTreeSet<String> {
    let code: String = text
        .lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .collect::<Vec<_>>()
        .join("\n");
    let mut used = BTreeSet::new();
    let ident = |s: &str| -> String {
        s.chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect()
    };
    for (i, _) in code.match_indices("crate::") {
        let rest = &code[i + "crate::".len()..];
        if let Some(group) = rest.strip_prefix('{') {
            // `use crate::{a, b::c, d::{e, f}}`: the first segment of each top-level item
            let mut depth = 0;
            let mut item_start = true;
            for (j, c) in group.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' if depth == 0 => break,
                    '}' => depth -= 1,
                    ',' if depth == 0 => item_start = true,
                    c if item_start && (c.is_ascii_alphabetic() || c == '_') => {
                        used.insert(ident(&group[j..]));
                        item_start = false;
                    }
                    _ => {}
                }
            }
        } else {
            used.insert(ident(rest));
        }
    }
    used
}

#[test]
fn modules_only_use_lower_layers_and_files_stay_short() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut violations = Vec::new();
    let mut seen = BTreeSet::new();
    for (level, module) in LAYERS.iter().enumerate() {
        let (file, dir) = (src.join(format!("{module}.rs")), src.join(module));
        let mut files = Vec::new();
        if file.exists() {
            files.push(file);
        }
        if dir.is_dir() {
            rust_files(&dir, &mut files);
        }
        assert!(!files.is_empty(), "module `{module}` has no source");
        for f in &files {
            let text = fs::read_to_string(f).unwrap();
            let lines = text.lines().count();
            if lines > 700 {
                violations.push(format!("{}: {lines} lines (max 700)", f.display()));
            }
            for used in used_modules(&text) {
                if used == *module {
                    continue;
                }
                match LAYERS.iter().position(|m| *m == used) {
                    Some(l) if l < level => {}
                    Some(_) => violations.push(format!(
                        "{}: `{module}` uses `{used}`, a module above it",
                        f.display()
                    )),
                    None => violations.push(format!(
                        "{}: `{module}` uses `{used}`, which is not in LAYERS",
                        f.display()
                    )),
                }
            }
            seen.insert(module.to_string());
        }
    }
    // every top-level module of the library is placed in a layer
    for e in fs::read_dir(&src).unwrap() {
        let p = e.unwrap().path();
        let name = p.file_stem().unwrap().to_string_lossy().to_string();
        if matches!(name.as_str(), "lib" | "main" | "cli") {
            continue;
        }
        assert!(seen.contains(&name), "src/{name} is in no layer of LAYERS");
    }
    assert!(violations.is_empty(), "{}", violations.join("\n"));
}

#[test]
fn the_path_reader_sees_groups_and_skips_comments() {
    let text = "//! [`x`](crate::plot::X)\nuse crate::{lti::A, nn::{B, C}, config};\nfn f() { crate::sim::run(); }\n";
    let used: Vec<String> = used_modules(text).into_iter().collect();
    assert_eq!(used, ["config", "lti", "nn", "sim"]);
}

/// The text of the registration list `name! { ... }` in `file`.
fn registry(file: &str, name: &str) -> String {
    let text = fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(file)).unwrap();
    let start = text
        .find(&format!("\n{name}! {{"))
        .unwrap_or_else(|| panic!("{file} has no `{name}!` list"));
    let end = text[start..].find("\n}").unwrap() + start;
    text[start..end].to_string()
}

/// Every type of `src/` that implements `trait_name`, with its file.
fn implementors(trait_name: &str) -> Vec<(String, PathBuf)> {
    let mut files = Vec::new();
    rust_files(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("src"),
        &mut files,
    );
    let needle = format!("{trait_name} for ");
    let mut out = Vec::new();
    for f in files {
        for line in fs::read_to_string(&f).unwrap().lines() {
            // `impl Spec for T` or `impl super::Spec for T`
            let head = line
                .strip_prefix("impl ")
                .map(|r| r.rsplit("::").next().unwrap_or(r));
            if let Some(rest) = head.and_then(|h| h.strip_prefix(&needle)) {
                let ty: String = rest
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                out.push((ty, f.clone()));
            }
        }
    }
    out
}

/// A kind is one unit: every implementation of a kind's trait is registered on its line of
/// the kind's list (a kind file without its registration line is a failing test, not a
/// kind that silently never runs), and the list names nothing else.
#[test]
fn every_kind_is_registered_once() {
    for (trait_name, file, list, arrow) in [
        (
            "ControllerSpec",
            "src/controller/kinds/mod.rs",
            "kinds",
            false,
        ),
        ("SignalSpec", "src/signal/kinds.rs", "signals", true),
        ("TruthSpec", "src/truth/models.rs", "truths", true),
    ] {
        let reg = registry(file, list);
        let kinds = implementors(trait_name);
        assert!(kinds.len() >= 4, "{trait_name}: {kinds:?}");
        let lines: Vec<&str> = reg
            .lines()
            .map(str::trim)
            .filter(|l| l.contains("=>"))
            .collect();
        assert_eq!(
            lines.len(),
            kinds.len(),
            "{file}: the `{list}!` list has {} kinds, {} types implement {trait_name}: {kinds:?}",
            lines.len(),
            kinds.len()
        );
        for (ty, f) in &kinds {
            // signals and truths are registered by their configuration type, controller
            // kinds by their file
            let key = if arrow {
                format!("({ty})")
            } else {
                format!("=> {},", f.file_stem().unwrap().to_string_lossy())
            };
            assert_eq!(
                lines.iter().filter(|l| l.contains(&key)).count(),
                1,
                "{ty} ({}) is not registered once in the `{list}!` list of {file}",
                f.display()
            );
        }
    }
}
