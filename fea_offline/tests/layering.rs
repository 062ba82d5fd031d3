//! The layering of ARCHITECTURE.md, checked on the sources: which workspace crate may depend on
//! which, which of `fe_tire`'s layers may use which, and no cycle between the top-level modules of
//! any library crate. A module's dependencies are the `crate::<module>` paths in its code (comments
//! and its `#[cfg(test)]` part left out), with names re-exported at the crate root resolved to the
//! module that defines them.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The Rust files below `dir`, recursively, sorted.
fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap_or_else(|e| panic!("{}: {e}", d.display())) {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// A file's code without comments and without its test part (from the first `#[cfg(test)]` on;
/// none of a file of tests, `#![cfg(test)]`).
fn code(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    // a file of tests (`#![cfg(test)]`, a `mod tests;` of its module) is test code throughout
    if text.contains("#![cfg(test)]") {
        return String::new();
    }
    let text = text.split("#[cfg(test)]").next().unwrap_or("");
    text.lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The identifiers that follow `prefix` in `code` (`crate::tire::x` → `tire`).
fn idents_after<'a>(code: &'a str, prefix: &str) -> Vec<&'a str> {
    code.match_indices(prefix)
        .map(|(i, _)| {
            let rest = &code[i + prefix.len()..];
            let end = rest
                .find(|c: char| !(c.is_alphanumeric() || c == '_'))
                .unwrap_or(rest.len());
            &rest[..end]
        })
        .filter(|s| !s.is_empty())
        .collect()
}

/// Top-level module of each source file of a crate (`src/tire/desc.rs` → `tire`), the crate
/// root's files (`lib.rs`, `main.rs`) left out.
fn modules(src: &Path) -> BTreeMap<String, Vec<PathBuf>> {
    let mut m: BTreeMap<String, Vec<PathBuf>> = BTreeMap::new();
    for f in rust_files(src) {
        let rel = f.strip_prefix(src).unwrap();
        let first = rel
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_string_lossy()
            .to_string();
        let name = first.trim_end_matches(".rs").to_string();
        if name != "lib" && name != "main" {
            m.entry(name).or_default().push(f);
        }
    }
    m
}

/// Names the crate root re-exports from its modules (`pub use simulation::{Simulation, …}`).
fn root_reexports(src: &Path) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    let Ok(lib) = std::fs::read_to_string(src.join("lib.rs")) else {
        return out;
    };
    for stmt in lib.split(';') {
        let Some(rest) = stmt.trim().strip_prefix("pub use ") else {
            continue;
        };
        let Some((module, items)) = rest.split_once("::") else {
            continue;
        };
        for item in items.trim_matches(|c| c == '{' || c == '}').split(',') {
            let name = item.split(" as ").last().unwrap().trim();
            if !name.is_empty() {
                out.insert(name.to_string(), module.trim().to_string());
            }
        }
    }
    out
}

/// Module → the crate's other top-level modules it uses.
fn module_graph(src: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let mods = modules(src);
    let reexports = root_reexports(src);
    let mut g = BTreeMap::new();
    for (m, files) in &mods {
        let mut deps = BTreeSet::new();
        for f in files {
            for id in idents_after(&code(f), "crate::") {
                let target = reexports.get(id).map(String::as_str).unwrap_or(id);
                if target != m && mods.contains_key(target) {
                    deps.insert(target.to_string());
                }
            }
        }
        g.insert(m.clone(), deps);
    }
    g
}

/// A cycle of the graph, if there is one.
fn find_cycle(g: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        n: &str,
        g: &BTreeMap<String, BTreeSet<String>>,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) -> Option<Vec<String>> {
        if let Some(i) = path.iter().position(|p| p == n) {
            let mut c = path[i..].to_vec();
            c.push(n.to_string());
            return Some(c);
        }
        if done.contains(n) {
            return None;
        }
        path.push(n.to_string());
        for d in g.get(n).into_iter().flatten() {
            if let Some(c) = visit(d, g, path, done) {
                return Some(c);
            }
        }
        path.pop();
        done.insert(n.to_string());
        None
    }
    let mut done = BTreeSet::new();
    g.keys().find_map(|n| visit(n, g, &mut Vec::new(), &mut done))
}

/// The workspace crates a crate's manifest depends on (normal dependencies).
fn workspace_deps(manifest: &Path, members: &BTreeSet<String>) -> BTreeSet<String> {
    let text = std::fs::read_to_string(manifest).unwrap();
    let doc: toml::Table = toml::from_str(&text).unwrap();
    let mut out = BTreeSet::new();
    if let Some(deps) = doc.get("dependencies").and_then(|d| d.as_table()) {
        for (name, spec) in deps {
            let pkg = spec.get("package").and_then(|p| p.as_str()).unwrap_or(name);
            if members.contains(pkg) {
                out.insert(pkg.to_string());
            }
        }
    }
    out
}

/// The workspace's members: package name → manifest.
fn members() -> BTreeMap<String, PathBuf> {
    let doc: toml::Table = toml::from_str(&std::fs::read_to_string(root().join("Cargo.toml")).unwrap()).unwrap();
    let mut out = BTreeMap::new();
    for m in doc["workspace"]["members"].as_array().unwrap() {
        let manifest = root().join(m.as_str().unwrap()).join("Cargo.toml");
        let pkg: toml::Table = toml::from_str(&std::fs::read_to_string(&manifest).unwrap()).unwrap();
        out.insert(pkg["package"]["name"].as_str().unwrap().to_string(), manifest);
    }
    out
}

#[test]
fn crates_depend_only_downward() {
    let members = members();
    let names: BTreeSet<String> = members.keys().cloned().collect();
    let mut graph = BTreeMap::new();
    for (name, manifest) in &members {
        graph.insert(name.clone(), workspace_deps(manifest, &names));
    }
    // the model and the engine are the bottom: they depend on no other crate of the workspace
    for bottom in ["ring_model", "fe_engine"] {
        assert!(graph[bottom].is_empty(), "{bottom} depends on {:?}", graph[bottom]);
    }
    // the engine knows nothing of tires, the model nothing of FE; only the application uses the tire
    assert!(!graph["fe_tire"].contains("fea_offline"));
    for (name, deps) in &graph {
        if name != "fea_offline" {
            assert!(!deps.contains("fea_offline"), "{name} depends on the application");
        }
        if name != "fe_tire" && name != "fea_offline" {
            assert!(
                !deps.contains("fe_engine") && !deps.contains("fe_tire"),
                "{name} depends on the FE side: {deps:?}"
            );
        }
    }
    assert_eq!(find_cycle(&graph), None);
}

/// Each crate uses only the crates ARCHITECTURE.md's layering allows it, and every member is
/// in that table (a new crate must be placed in it).
#[test]
fn crates_use_only_what_the_architecture_allows() {
    let allowed: BTreeMap<&str, &[&str]> = [
        ("ring_model", &[][..]),
        ("fe_engine", &[]),
        ("outfiles", &[]),
        ("fmi2_shell", &[]),
        ("fmi3_shell", &["fmi2_shell"]),
        ("ringsim", &["ring_model", "outfiles"]),
        ("ringtire", &["ring_model"]),
        ("ring_fmu", &["ring_model", "fmi2_shell", "fmi3_shell"]),
        ("tire_set_fmu", &["ring_model", "fmi2_shell", "fmi3_shell"]),
        ("passthrough_fmu", &["fmi2_shell"]),
        ("fe_tire", &["fe_engine", "ring_model", "outfiles"]),
        ("fea_offline", &["fe_engine", "fe_tire", "ring_model", "outfiles"]),
    ]
    .into_iter()
    .collect();
    let members = members();
    let names: BTreeSet<String> = members.keys().cloned().collect();
    for (name, manifest) in &members {
        let may = allowed
            .get(name.as_str())
            .unwrap_or_else(|| panic!("crate {name} is not in the layering table"));
        for d in workspace_deps(manifest, &names) {
            assert!(
                may.contains(&d.as_str()),
                "{name} depends on {d}, which the layering does not allow"
            );
        }
    }
}

#[test]
fn fe_tire_layers_use_only_the_layers_below() {
    let g = module_graph(&root().join("fe_tire/src"));
    let allowed: [(&str, &[&str]); 4] = [
        ("vtest", &[]),
        ("tire", &["vtest"]),
        ("soil", &["vtest"]),
        ("on_soil", &["vtest", "tire", "soil"]),
    ];
    assert_eq!(
        g.keys().map(String::as_str).collect::<Vec<_>>(),
        ["on_soil", "soil", "tire", "vtest"]
    );
    for (layer, below) in allowed {
        for d in &g[layer] {
            assert!(
                below.contains(&d.as_str()),
                "fe_tire::{layer} uses fe_tire::{d}, a layer not below it"
            );
        }
    }
}

#[test]
fn no_library_has_a_module_cycle() {
    for krate in ["ring_model", "fe_engine", "fe_tire", "fea_offline"] {
        let g = module_graph(&root().join(krate).join("src"));
        assert!(g.len() > 1, "{krate}: no modules found");
        assert_eq!(find_cycle(&g), None, "{krate}: module cycle");
    }
}

#[test]
fn the_cycle_finder_finds_a_cycle() {
    let g: BTreeMap<String, BTreeSet<String>> = [("a", vec!["b"]), ("b", vec!["c"]), ("c", vec!["a"]), ("d", vec![])]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v.into_iter().map(String::from).collect()))
        .collect();
    assert_eq!(
        find_cycle(&g),
        Some(vec!["a".into(), "b".into(), "c".into(), "a".into()])
    );
}

/// The binaries hold no unit tests: the test suite (`run_tests.sh`) builds the libraries' and the
/// integration tests' harnesses, not the binaries' (`--bins` would compile every binary a second
/// time to run nothing). A binary's test belongs in its crate's library or in `tests/`.
#[test]
fn binaries_hold_no_unit_tests() {
    let (mut found, mut scanned) = (Vec::new(), 0);
    for manifest in members().values() {
        let src = manifest.parent().unwrap().join("src");
        let mut files: Vec<PathBuf> = Vec::new();
        if src.join("main.rs").exists() {
            if src.join("lib.rs").exists() {
                files.push(src.join("main.rs"));
            } else {
                files.extend(rust_files(&src));
            }
        }
        if src.join("bin").is_dir() {
            files.extend(rust_files(&src.join("bin")));
        }
        for f in files {
            scanned += 1;
            let text = std::fs::read_to_string(&f).unwrap();
            if text.contains("#[test]") || text.contains("#[cfg(test)]") {
                found.push(f.display().to_string());
            }
        }
    }
    // ringsim's modules, fea_offline's main and the FMU crates' bins at least
    assert!(scanned > 10, "only {scanned} binary sources found");
    assert!(
        found.is_empty(),
        "unit tests in binaries (move them to the library or tests/): {found:?}"
    );
}
