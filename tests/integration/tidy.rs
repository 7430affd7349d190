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

/// The `src/` folders of the facade and of every workspace member.
fn source_dirs() -> Vec<PathBuf> {
    let mut dirs = vec![root().join("src")];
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
    for d in ["src", "crates", "tests", "benches", "examples"] {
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
    for dir in source_dirs()
        .into_iter()
        .chain(["examples", "benches"].iter().map(|d| root().join(d)))
    {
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
