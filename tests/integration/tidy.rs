//! Repository rules that a reviewer would otherwise check by hand (rust-analyzer's tidy test).

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let p = entry.path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// The `src/` folders of the facade, of every workspace member and of the Python bindings (a
/// workspace of their own).
fn source_dirs() -> Vec<PathBuf> {
    let mut dirs = vec![root().join("src"), root().join("bindings/python/src")];
    dirs.extend(
        members()
            .into_iter()
            .map(|(dir, _)| root().join(dir).join("src")),
    );
    dirs
}

/// `(folder, package name)` of every workspace member, from the root manifest.
fn members() -> Vec<(String, String)> {
    let manifest = std::fs::read_to_string(root().join("Cargo.toml")).unwrap();
    let start = manifest.find("members = [").expect("a members list");
    let list = &manifest[start..start + manifest[start..].find(']').unwrap()];
    list.split('"')
        .skip(1)
        .step_by(2)
        .map(|dir| {
            let m = std::fs::read_to_string(root().join(dir).join("Cargo.toml")).unwrap();
            let name = m
                .lines()
                .find_map(|l| l.strip_prefix("name = \""))
                .and_then(|l| l.strip_suffix('"'))
                .unwrap_or_else(|| panic!("{dir}/Cargo.toml has no package name"))
                .to_owned();
            (dir.to_owned(), name)
        })
        .collect()
}

#[test]
fn every_source_file_starts_with_module_docs() {
    let mut files = Vec::new();
    for d in source_dirs() {
        rust_files(&d, &mut files);
    }
    assert!(files.len() > 10, "found only {} files", files.len());
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        let first = text.lines().find(|l| !l.trim().is_empty()).unwrap_or("");
        assert!(
            first.starts_with("//!") || first.starts_with("#![doc = include_str!"),
            "{} must start with `//!` module docs",
            f.display()
        );
    }
}

#[test]
fn no_debugging_leftovers() {
    // Spelled in pieces so that this file does not match itself.
    let banned = [["db", "g!("].concat(), ["to", "do!("].concat()];
    let mut files = Vec::new();
    for d in [
        "src",
        "crates",
        "tests",
        "benches",
        "examples",
        "bindings/python/src",
        "bindings/python/examples",
    ] {
        rust_files(&root().join(d), &mut files);
    }
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        for b in &banned {
            assert!(!text.contains(b.as_str()), "{} contains `{b}`", f.display());
        }
    }
}

#[test]
fn architecture_names_every_member() {
    let arch = std::fs::read_to_string(root().join("ARCHITECTURE.md")).unwrap();
    let members = members();
    assert_eq!(members.len(), 7, "the design has seven library crates");
    for (_, name) in members {
        assert!(
            arch.contains(&format!("`{name}`")),
            "ARCHITECTURE.md does not describe `{name}`"
        );
    }
}

/// Markdown files of the repository (build outputs, the fuzz corpus and run folders left out).
fn markdown_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let p = entry.path();
        let name = entry.file_name();
        let skip = ["target", "corpus", "artifacts", "runs", ".git"];
        if p.is_dir() {
            if !skip.iter().any(|s| name == *s) {
                markdown_files(&p, out);
            }
        } else if p.extension().is_some_and(|e| e == "md") {
            out.push(p);
        }
    }
}

/// The repository's docs stand on their own: no document, no item doc of library or example
/// code and no config comment points outside it (the facts it needs are in `docs/reference/`).
/// Tests and CI may read the shared test data; their sources are not checked.
#[test]
fn no_doc_links_outside_the_repository() {
    let mut files = Vec::new();
    markdown_files(&root(), &mut files);
    for dir in source_dirs().into_iter().chain(
        ["examples", "benches", "bindings/python/examples"]
            .iter()
            .map(|d| root().join(d)),
    ) {
        rust_files(&dir, &mut files);
    }
    if let Ok(entries) = std::fs::read_dir(root().join("configs")) {
        files.extend(entries.flatten().map(|e| e.path()));
    }
    let mut bad = Vec::new();
    for f in &files {
        let Ok(text) = std::fs::read_to_string(f) else {
            continue;
        };
        for (k, line) in text.lines().enumerate() {
            let outside = line.contains("../shared")
                || line
                    .match_indices("reference/")
                    .any(|(i, _)| !line[..i].ends_with("docs/"));
            if outside {
                bad.push(format!("{}:{}: {}", f.display(), k + 1, line.trim()));
            }
        }
    }
    assert!(
        bad.is_empty(),
        "links outside the repository:\n{}",
        bad.join("\n")
    );
    // Every docs/reference file that the code cites exists.
    for name in ["soundspaces.md", "av_wan_and_afso.md", "burn.md"] {
        assert!(root().join("docs/reference").join(name).is_file(), "{name}");
    }
}

/// The top-level modules of the module tree in `dir` (a folder module is one), each with the
/// files it is made of; the tree's own root file (`lib.rs` or `mod.rs`) left out.
fn modules_in(dir: &Path) -> Vec<(String, Vec<PathBuf>)> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap().flatten() {
        let p = entry.path();
        let name = p.file_stem().unwrap().to_string_lossy().into_owned();
        if p.is_dir() {
            let mut files = Vec::new();
            rust_files(&p, &mut files);
            out.push((name, files));
        } else if !["mod", "lib", "main"].contains(&name.as_str())
            && p.extension().is_some_and(|e| e == "rs")
        {
            out.push((name, vec![p]));
        }
    }
    out.sort();
    out
}

/// The top-level modules of the facade's `src/train/`.
fn train_modules() -> Vec<(String, Vec<PathBuf>)> {
    modules_in(&root().join("src/train"))
}

#[test]
fn no_file_of_the_training_module_is_over_400_lines() {
    let modules = train_modules();
    assert!(modules.len() > 5, "{modules:?}");
    for (_, files) in modules {
        for f in files {
            let n = std::fs::read_to_string(&f).unwrap().lines().count();
            assert!(n <= 400, "{} has {n} lines (at most 400)", f.display());
        }
    }
}

/// The first path segments that `text` (a file of module `own`) imports through `prefixes`
/// (`crate::train::`, or `super::` in a top-level file): a module or an item re-exported by the
/// tree's root file. `use p::{a, b}` names several.
fn imports_through(text: &str, own: &str, prefixes: &[&str]) -> Vec<String> {
    let mut out = Vec::new();
    for prefix in prefixes {
        for (i, _) in text.match_indices(prefix) {
            // A longer path that merely ends in the prefix (`x::crate::`) is not one.
            let before = text[..i].chars().next_back();
            if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':') {
                continue;
            }
            let rest = &text[i + prefix.len()..];
            let names: Vec<&str> = if let Some(list) = rest.strip_prefix('{') {
                list[..list.find('}').unwrap_or(0)]
                    .split(',')
                    .map(|n| n.trim().split("::").next().unwrap_or(""))
                    .collect()
            } else {
                vec![
                    rest.split(|c: char| !(c.is_alphanumeric() || c == '_'))
                        .next()
                        .unwrap_or(""),
                ]
            };
            for n in names {
                if !n.is_empty() && n != own && !out.iter().any(|o| o == n) {
                    out.push(n.to_owned());
                }
            }
        }
    }
    out
}

/// The modules of `src/train/` that `text` names: `super::m` in a top-level file,
/// `crate::train::m` anywhere (the names before re-exports are resolved).
fn train_imports(text: &str, own: &str, top_level: bool) -> Vec<String> {
    let prefixes: &[&str] = if top_level {
        &["super::", "crate::train::"]
    } else {
        &["crate::train::"]
    };
    imports_through(text, own, prefixes)
}

/// `item → module` for every `pub use m::…` / `pub(crate) use m::…` of a tree's root file.
fn reexports(root_file: &Path) -> Vec<(String, String)> {
    let text = std::fs::read_to_string(root_file).unwrap_or_default();
    let mut out = Vec::new();
    let mut rest = text.as_str();
    while let Some(i) = rest.find("use ") {
        let before = &rest[..i];
        let line_start = before.rfind('\n').map_or(0, |k| k + 1);
        let public = before[line_start..].trim_start().starts_with("pub");
        let stmt_end = rest[i..].find(';').map_or(rest.len(), |k| i + k);
        let stmt = &rest[i + 4..stmt_end];
        rest = &rest[stmt_end.min(rest.len())..];
        if !public {
            continue;
        }
        let Some((module, items)) = stmt.split_once("::") else {
            continue;
        };
        let module = module.trim().trim_start_matches("self::");
        let items = items.trim().trim_start_matches('{').trim_end_matches('}');
        for item in items.split(',') {
            let item = item.trim();
            // `a::b::C` re-exports C; `X as Y` re-exports Y.
            let name = item.rsplit(" as ").next().unwrap_or(item);
            let name = name.rsplit("::").next().unwrap_or(name).trim();
            if !name.is_empty() && name != "*" {
                out.push((name.to_owned(), module.to_owned()));
            }
        }
    }
    out
}

/// A circle in the import graph of the tree at `dir` (root file `root_file`, imports through
/// `prefix` anywhere and `super::` in top-level files), counting an import of a re-exported
/// item as one of the module that holds it; the module names and the edges too.
fn module_cycle(
    dir: &Path,
    root_file: &str,
    prefix: &str,
) -> (Option<Vec<String>>, Vec<String>, Vec<Vec<usize>>) {
    let modules = modules_in(dir);
    let names: Vec<String> = modules.iter().map(|(n, _)| n.clone()).collect();
    let reexported = reexports(&dir.join(root_file));
    let edges: Vec<Vec<usize>> = modules
        .iter()
        .map(|(own, files)| {
            let mut to = Vec::new();
            for f in files {
                // Code only: a doc link (`[crate::video]`) is not an import.
                let text: String = std::fs::read_to_string(f)
                    .unwrap()
                    .lines()
                    .filter(|l| !l.trim_start().starts_with("//"))
                    .collect::<Vec<_>>()
                    .join("\n");
                // `super::` of a top-level file, or of a folder module's `mod.rs`, is the root.
                let top_level = f.parent() == Some(dir)
                    || (f.file_name().is_some_and(|n| n == "mod.rs")
                        && f.parent().and_then(Path::parent) == Some(dir));
                let prefixes: Vec<&str> = if top_level {
                    vec!["super::", prefix]
                } else {
                    vec![prefix]
                };
                for m in imports_through(&text, own, &prefixes) {
                    let module = if names.contains(&m) {
                        Some(m)
                    } else {
                        reexported
                            .iter()
                            .find(|(item, _)| *item == m)
                            .map(|(_, module)| module.clone())
                    };
                    if let Some(k) = module.and_then(|m| names.iter().position(|n| *n == m))
                        && names[k] != *own
                        && !to.contains(&k)
                    {
                        to.push(k);
                    }
                }
            }
            to
        })
        .collect();
    // Depth-first search; a module met again while it is open closes a cycle.
    fn visit(
        v: usize,
        edges: &[Vec<usize>],
        state: &mut [u8],
        path: &mut Vec<usize>,
    ) -> Option<Vec<usize>> {
        state[v] = 1;
        path.push(v);
        for &w in &edges[v] {
            if state[w] == 1 {
                let start = path.iter().position(|&p| p == w).unwrap_or(0);
                let mut cycle = path[start..].to_vec();
                cycle.push(w);
                return Some(cycle);
            }
            if state[w] == 0
                && let Some(c) = visit(w, edges, state, path)
            {
                return Some(c);
            }
        }
        path.pop();
        state[v] = 2;
        None
    }
    let mut state = vec![0_u8; modules.len()];
    for v in 0..modules.len() {
        if state[v] == 0
            && let Some(cycle) = visit(v, &edges, &mut state, &mut Vec::new())
        {
            let cycle = cycle.iter().map(|&k| names[k].clone()).collect();
            return (Some(cycle), names, edges);
        }
    }
    (None, names, edges)
}

#[test]
fn the_training_modules_import_each_other_without_a_cycle() {
    let (cycle, names, edges) = module_cycle(&root().join("src/train"), "mod.rs", "crate::train::");
    if let Some(c) = cycle {
        panic!("src/train imports in a circle: {}", c.join(" → "));
    }
    // The test sees the imports it is meant to see, re-exports included (`trace` names
    // `Devices`, re-exported from `device`, only as `super::device::Devices`).
    let k = |n: &str| names.iter().position(|m| *m == n).unwrap();
    assert!(edges[k("trainer")].contains(&k("envs")), "{edges:?}");
    assert!(edges[k("envs")].contains(&k("agents")), "{edges:?}");
    assert!(edges[k("trace")].contains(&k("evaluate")), "{edges:?}");
}

/// Every crate of the workspace (and the facade's `src/train/` and `src/experiment/`, the
/// Python bindings): its top-level modules import each other without a circle, counting the
/// imports of items its root file re-exports.
#[test]
fn no_crate_imports_its_modules_in_a_circle() {
    let mut trees = vec![
        (root().join("src"), "lib.rs", "crate::"),
        (root().join("src/train"), "mod.rs", "crate::train::"),
        (
            root().join("src/experiment"),
            "mod.rs",
            "crate::experiment::",
        ),
        (root().join("bindings/python/src"), "lib.rs", "crate::"),
    ];
    for (dir, _) in members() {
        trees.push((root().join(dir).join("src"), "lib.rs", "crate::"));
    }
    for (dir, root_file, prefix) in trees {
        if let (Some(c), _, _) = module_cycle(&dir, root_file, prefix) {
            panic!("{} imports in a circle: {}", dir.display(), c.join(" → "));
        }
    }
}

#[test]
fn reexports_resolve_to_their_modules() {
    let dir = std::env::temp_dir().join(format!("avn-tidy-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let lib = dir.join("lib.rs");
    std::fs::write(
        &lib,
        "mod a;\npub use a::{X, y::Z as W};\npub(crate) use b::V;\nuse c::Hidden;\n",
    )
    .unwrap();
    let r = reexports(&lib);
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(
        r,
        [("X", "a"), ("W", "a"), ("V", "b")]
            .map(|(i, m)| (i.to_owned(), m.to_owned()))
            .to_vec()
    );
}

#[test]
fn the_import_scan_finds_lists_and_paths() {
    let text = "use super::{a::X, b};\nuse super::c::Y;\nlet z = crate::train::d::f();";
    assert_eq!(train_imports(text, "own", true), ["a", "b", "c", "d"]);
    assert_eq!(train_imports(text, "own", false), ["d"]);
}
