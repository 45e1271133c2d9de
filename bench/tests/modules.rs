//! The harness's modules use one another without cycles: each file's `crate::` paths, read from
//! its source, give the edges between the top-level modules of bench/src, and the graph they
//! make has no cycle. Only `cli` knows the command line's flags; nothing uses `cli`.
//! (The renderer's tests build the `bench` binary together with this test: `tests/common`'s
//! `bench_binary`.)

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Every .rs file under `dir`.
fn sources(dir: &Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    for entry in std::fs::read_dir(dir).expect("list bench/src") {
        let path = entry.expect("entry").path();
        if path.is_dir() {
            files.extend(sources(&path));
        } else if path.extension().is_some_and(|e| e == "rs") {
            files.push(path);
        }
    }
    files
}

/// The top-level modules a source names through `crate::`: `crate::a::b`, `crate::{a, b::c}`
/// (comments left out).
fn named_modules(text: &str) -> BTreeSet<String> {
    let code: String = text
        .lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .collect::<Vec<_>>()
        .join("\n");
    let ident = |s: &str| -> String {
        s.chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect()
    };
    let mut found = BTreeSet::new();
    for (at, _) in code.match_indices("crate::") {
        let rest = &code[at + "crate::".len()..];
        if let Some(group) = rest.strip_prefix('{') {
            // The first segment of each item at the group's own depth.
            let (mut depth, mut start) = (1, true);
            for (i, c) in group.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' => {
                        depth -= 1;
                        if depth == 0 {
                            break;
                        }
                    }
                    ',' if depth == 1 => start = true,
                    c if start && !c.is_whitespace() => {
                        found.insert(ident(&group[i..]));
                        start = false;
                    }
                    _ => {}
                }
            }
        } else {
            found.insert(ident(rest));
        }
    }
    found.remove("");
    found
}

/// The module a file belongs to: `plot/chart.rs` is `plot`'s.
fn module_of(src: &Path, file: &Path) -> String {
    let relative = file.strip_prefix(src).expect("under bench/src");
    let first = relative.components().next().expect("a file name");
    let name = first.as_os_str().to_string_lossy();
    name.strip_suffix(".rs").unwrap_or(&name).to_string()
}

#[test]
fn the_modules_form_no_cycle_and_only_cli_knows_the_flags() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut edges: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for file in sources(&src) {
        let module = module_of(&src, &file);
        if module == "lib" || module == "main" {
            continue;
        }
        let text = std::fs::read_to_string(&file).expect("read a source");
        let mut uses = named_modules(&text);
        uses.remove(&module);
        edges.entry(module).or_default().extend(uses);
    }
    assert!(edges.len() >= 15, "modules found: {edges:?}");
    for (module, uses) in &edges {
        assert!(
            !uses.contains("cli"),
            "{module} uses cli: the flags are handed in as plain options"
        );
        for used in uses {
            assert!(
                edges.contains_key(used),
                "{module} uses crate::{used}, no module"
            );
        }
    }
    // Depth-first search; a module met again while on the path closes a cycle.
    fn visit(
        m: &str,
        edges: &BTreeMap<String, BTreeSet<String>>,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) {
        if done.contains(m) {
            return;
        }
        if let Some(i) = path.iter().position(|p| p == m) {
            panic!("a cycle of modules: {} -> {m}", path[i..].join(" -> "));
        }
        path.push(m.to_string());
        for next in &edges[m] {
            visit(next, edges, path, done);
        }
        path.pop();
        done.insert(m.to_string());
    }
    let mut done = BTreeSet::new();
    for m in edges.keys() {
        visit(m, &edges, &mut Vec::new(), &mut done);
    }
}

#[test]
fn grouped_and_nested_paths_are_read() {
    let text = "use crate::{case::{self, Case}, sweep};\n// crate::report\nlet x = crate::plot::Plot::new();";
    let found: Vec<String> = named_modules(text).into_iter().collect();
    assert_eq!(found, ["case", "plot", "sweep"]);
}
