//! The library's layers (ARCHITECTURE.md, "Layers"): every `crate::` path in a module's code
//! names its own layer or one below, every module is placed in a layer, and the modules import
//! each other without a cycle. Test modules (`#[cfg(test)]` to the end of a file) and
//! comments are not read: a test may use what is above it.

mod common;

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Bottom to top. A module is a file or folder directly under src/ (src/bin/ is the binaries,
/// above them all).
const LAYERS: &[(&str, &[&str])] = &[
    (
        "plain types",
        &[
            "escape",
            "error",
            "values",
            "material",
            "light",
            "depth_cue",
            "encoding",
            "text",
            "size",
            "color_target",
            "frame",
            "pass",
            "blocks",
            "interface",
            "shading",
            "antialias",
        ],
    ),
    ("files and budgets", &["input", "budget", "output"]),
    ("meshes", &["mesh", "gltf"]),
    ("scene", &["scene"]),
    ("eye space", &["eye"]),
    ("plan", &["features", "plan", "shaders"]),
    ("gpu", &["gpu"]),
    ("truth and measures", &["reference", "metrics", "adaptive"]),
    ("jobs", &["prepare", "batch"]),
    // The flags `render` and `bench` share (feature `cli`).
    ("binaries' flags", &["cli"]),
];

/// The crate modules `text` names (`crate::x`), outside comments and test modules.
fn imports(text: &str) -> BTreeSet<String> {
    let mut names = BTreeSet::new();
    for line in text.lines() {
        if line.trim_start().starts_with("#[cfg(test)]") {
            break;
        }
        let code = line.split("//").next().unwrap_or("");
        for (i, _) in code.match_indices("crate::") {
            let name: String = code[i + 7..]
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            if !name.is_empty() {
                names.insert(name);
            }
        }
    }
    names
}

/// Each module of src/ and the modules its files import.
fn graph(src: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let mut stack = vec![src.to_path_buf()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            let relative = path.strip_prefix(src).unwrap();
            if relative.starts_with("bin") {
                continue;
            }
            if path.is_dir() {
                stack.push(path);
                continue;
            }
            if path.extension().is_none_or(|e| e != "rs") {
                continue;
            }
            let first = relative.components().next().unwrap().as_os_str();
            let module = Path::new(first)
                .file_stem()
                .unwrap()
                .to_string_lossy()
                .into_owned();
            if module == "lib" {
                continue;
            }
            let text = std::fs::read_to_string(&path).unwrap();
            let found: Vec<String> = imports(&text)
                .into_iter()
                .filter(|m| *m != module)
                .collect();
            graph.entry(module).or_default().extend(found);
        }
    }
    graph
}

#[test]
fn imports_point_down_and_close_no_cycle() {
    let src = common::manifest_dir().join("src");
    let graph = graph(&src);
    let layer_of = |m: &str| LAYERS.iter().position(|(_, ms)| ms.contains(&m));
    let mut problems = Vec::new();
    for (module, deps) in &graph {
        let Some(own) = layer_of(module) else {
            problems.push(format!(
                "src/{module} is in no layer: add it to LAYERS here and to ARCHITECTURE.md"
            ));
            continue;
        };
        for dep in deps {
            match layer_of(dep) {
                Some(l) if l > own => problems.push(format!(
                    "{module} ({}) imports {dep}, a higher layer ({})",
                    LAYERS[own].0, LAYERS[l].0
                )),
                _ => {}
            }
        }
    }
    // A cycle, if any: depth-first, each module's imports in turn.
    fn visit<'a>(
        m: &'a str,
        graph: &'a BTreeMap<String, BTreeSet<String>>,
        path: &mut Vec<&'a str>,
        done: &mut BTreeSet<&'a str>,
        cycles: &mut Vec<String>,
    ) {
        if let Some(i) = path.iter().position(|&p| p == m) {
            cycles.push(format!("{} -> {m}", path[i..].join(" -> ")));
            return;
        }
        if !done.insert(m) {
            return;
        }
        path.push(m);
        for dep in graph.get(m).into_iter().flatten() {
            visit(dep, graph, path, done, cycles);
        }
        path.pop();
    }
    let mut done = BTreeSet::new();
    let mut cycles = Vec::new();
    for m in graph.keys() {
        visit(m, &graph, &mut Vec::new(), &mut done, &mut cycles);
    }
    problems.extend(cycles.into_iter().map(|c| format!("cycle: {c}")));
    assert!(problems.is_empty(), "{}", problems.join("\n"));
    // The table is the tree's: no stale names.
    for (_, modules) in LAYERS {
        for m in *modules {
            assert!(graph.contains_key(*m), "LAYERS names {m}, which src/ lacks");
        }
    }
}

#[test]
fn the_reader_sees_through_comments_and_tests() {
    let text = "use crate::a::B;\n// crate::b\nfn f() { crate::c::g(); } // crate::d\n\
                #[cfg(test)]\nmod tests { use crate::e; }\n";
    let found: Vec<String> = imports(text).into_iter().collect();
    assert_eq!(found, ["a", "c"]);
}
