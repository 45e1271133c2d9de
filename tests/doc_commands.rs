//! Every shell command the documents show runs here, in a fresh copy of the tree (`common::
//! fresh_copy`: what a clone has, in an empty temporary folder with nothing beside it),
//! and exits as the document says. The commands come from the documents themselves (fenced
//! `sh`/`bash`/`console` blocks, and inline code that starts with one of the project's programs),
//! parsed with pulldown-cmark; each must have a row in `EXAMPLES` saying how it is checked, and
//! each row must still be in a document, so a new example without a test, or a test for an
//! example that is gone, fails here.
//!
//! Every run has `VKSHADE_VALIDATE=1`, so a validation message fails it; `render` and `bench`
//! on its `PATH` are the binaries built from the copy by the copy's own `scripts/run.sh`.

mod common;

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

use pulldown_cmark::{CodeBlockKind, Event, Parser, Tag, TagEnd};

/// The documents whose commands are checked.
const DOCUMENTS: &[&str] = &[
    "README.md",
    "BENCHMARKS.md",
    "STABILITY.md",
    "ARCHITECTURE.md",
    "assets/models/README.md",
];

/// The programs an inline code span must start with to count as a command.
const PROGRAMS: &[&str] = &[
    "scripts/run.sh",
    "render",
    "bench",
    "cargo",
    "parallel",
    "sbatch",
    "scripts/slurm-local.sh",
    "kubectl",
    "sha256sum",
    "cd",
];

/// How one documented command is checked.
enum How {
    /// Run as written (bash, in the copy); it must exit with this code.
    AsWritten(i32),
    /// Run this command line instead, with this exit code, for the reason given: a synopsis with
    /// placeholders gets real values, a long measurement gets its documented `--quick` size.
    Instead(&'static str, i32, &'static str),
    /// Not run by this test: where it is proven instead.
    Elsewhere(&'static str),
}

/// A command as a document shows it, how it is checked, and the files (in the copy) it must
/// leave behind.
struct Example {
    shown: &'static str,
    how: How,
    writes: &'static [&'static str],
}

const fn run(shown: &'static str, writes: &'static [&'static str]) -> Example {
    Example {
        shown,
        how: How::AsWritten(0),
        writes,
    }
}

const fn instead(
    shown: &'static str,
    command: &'static str,
    why: &'static str,
    writes: &'static [&'static str],
) -> Example {
    Example {
        shown,
        how: How::Instead(command, 0, why),
        writes,
    }
}

const fn elsewhere(shown: &'static str, proof: &'static str) -> Example {
    Example {
        shown,
        how: How::Elsewhere(proof),
        writes: &[],
    }
}

/// The full sweep's flags shrunk to one geometry of each kind (the meshes included) at a tiny
/// size: the same code path as the documented run, which takes hours on lavapipe.
macro_rules! small_sweep {
    () => {
        "--segments 8 --torus 8 --lights 1 --size 48x48 --frames 1 --no-aa"
    };
}

/// The README's Slurm job script, as shown: `assets/batch/render.sbatch`, which
/// tests/slurm.rs holds the README to and submits.
const SLURM_SCRIPT: &str = "#!/bin/bash
#SBATCH --job-name=vkshade
#SBATCH --array=0-7
#SBATCH --cpus-per-task=2
#SBATCH --output=render-%A_%a.log
# `sbatch render.sbatch` in the folder holding jobs.toml: task I of 8 renders the images k
# with k mod 8 = I and skips those already whole. The 8 in --shard is the array's size, not
# $SLURM_ARRAY_TASK_COUNT, so `sbatch --array=5 render.sbatch` reruns task 5 alone.
export LP_NUM_THREADS=$SLURM_CPUS_PER_TASK   # lavapipe's render threads: the task's cores
render --batch jobs.toml --shard $SLURM_ARRAY_TASK_ID/8";

/// The README's Slurm script for the benchmark's shards: `assets/batch/bench.sbatch`.
const BENCH_SCRIPT: &str = "#!/bin/bash
#SBATCH --job-name=vkshade-bench
#SBATCH --array=0-3
#SBATCH --exclusive
#SBATCH --output=bench-%A_%a.log
# `sbatch bench.sbatch [sweep flags]`, e.g. `sbatch bench.sbatch --quick`: task I of 4 runs
# share I of the sweep into shard-I/; then `bench --merge shard-0 shard-1 shard-2 shard-3`.
# --exclusive: one bench per node, since two would time each other's load; a merge refuses
# shards of different machines, so submit to a partition of identical nodes.
bench --shard $SLURM_ARRAY_TASK_ID/4 --out shard-$SLURM_ARRAY_TASK_ID \"$@\"";

/// In the order they run: `scripts/run.sh render` first, as a new user would, which builds the
/// `render` binary; `scripts/run.sh bench` builds `bench`. Later rows find both on `PATH`.
const EXAMPLES: &[Example] = &[
    run("scripts/run.sh render", &["out/default.png"]),
    run(
        "scripts/run.sh render assets/scenes/teapot.toml --mode all",
        &[
            "out/teapot-flat.png",
            "out/teapot-gouraud.png",
            "out/teapot-phong.png",
            "out/teapot-quadratic.png",
            "out/teapot-sheet.png",
        ],
    ),
    run(
        "scripts/run.sh gallery",
        &[
            "assets/gallery/images/cornell.png",
            "assets/gallery/images/fandisk.png",
            "assets/gallery/images/modes-sheet.png",
        ],
    ),
    run("cargo run --release --bin render -- --help", &[]),
    run("cargo build --release", &[]),
    run(
        "render assets/scenes/teapot.toml --mode all",
        &["out/teapot-sheet.png"],
    ),
    run(
        "render --mode all",
        &["out/default-flat.png", "out/default-sheet.png"],
    ),
    instead(
        "render -o OUT.png",
        "render -o out/named.png",
        "a synopsis: OUT.png gets a name",
        &["out/named.png"],
    ),
    run("render -o x.exr", &["x.exr"]),
    run(
        "render assets/models/khronos/Box/Box.gltf -o out/box.png",
        &["out/box.png"],
    ),
    run(
        "render assets/scenes/khronos-box.toml --mode all",
        &["out/khronos-box-sheet.png"],
    ),
    instead(
        "render model.glb",
        "render assets/models/khronos/Box/Box.gltf",
        "a placeholder: model.glb gets the Khronos Box",
        &["out/Box.png"],
    ),
    instead(
        "render --explain SCENE",
        "render --explain assets/scenes/teapot.toml | grep -q '^lights:'",
        "a synopsis: SCENE gets the teapot",
        &[],
    ),
    instead(
        "render --batch JOBS.toml",
        "render --batch assets/batch/example.toml",
        "a synopsis: JOBS.toml gets the shipped example",
        &["out/batch/turntable-0035.png", "out/batch/fly-0023.png"],
    ),
    elsewhere(
        "render --batch",
        "the option named in a sentence; `render --batch JOBS.toml` runs it",
    ),
    run(
        "scripts/run.sh bench --quick",
        &["bench-out/results.csv", "bench-out/results.md"],
    ),
    elsewhere(
        "bench --quick",
        "`scripts/run.sh bench --quick` runs this binary with this flag (and .ci/run, in debug)",
    ),
    instead(
        "scripts/run.sh bench",
        concat!("scripts/run.sh bench ", small_sweep!()),
        "the full sweep takes hours: its flags at the smallest size, meshes included",
        &["bench-out/results.csv"],
    ),
    instead(
        "scripts/run.sh bench --report",
        concat!("scripts/run.sh bench --report ", small_sweep!()),
        "the full sweep takes hours: the report from the small sweep",
        &["BENCHMARKS.md"],
    ),
    elsewhere(
        "bench --report",
        "`scripts/run.sh bench --report` runs this binary with these flags",
    ),
    run("bench --shard 0/3 --out s0 --quick", &["s0/shard.toml"]),
    instead(
        "bench --merge s0 s1 s2 --out merged",
        "bench --shard 1/3 --out s1 --quick && bench --shard 2/3 --out s2 --quick && bench --merge s0 s1 s2 --out merged",
        "the README's `...`: shards 1/3 and 2/3 first, as the comment says",
        &["merged/results.csv", "merged/results.md", "merged/heat-sphere-32-phong.png"],
    ),
    elsewhere("bench --shard I/N", "the flag named in a sentence; `bench --shard 0/3 --out s0 --quick` runs it"),
    elsewhere("bench --merge", "the flag named in a sentence; `bench --merge s0 s1 s2 --out merged` runs it"),
    elsewhere("render --explain", "the flag named in a sentence; `render --explain SCENE` runs it"),
    elsewhere("render --batch --shard", "the flags named in a sentence; tests/batch.rs and tests/slurm.rs run them"),
    elsewhere(
        "bench --shard I/N --out DIR",
        "the synopsis of `bench --shard 0/3 --out s0 --quick`, which runs above",
    ),
    elsewhere(
        "bench --merge DIR... --out OUT",
        "the synopsis of `bench --merge s0 s1 s2 --out merged`, which runs above",
    ),
    run("scripts/run.sh bench --stability", &["STABILITY.md"]),
    elsewhere(
        "bench --stability",
        "`scripts/run.sh bench --stability` runs this binary with this flag",
    ),
    instead(
        "scripts/run.sh bench --scene assets/scenes/teapot.toml --frames 20",
        "scripts/run.sh bench --scene assets/scenes/teapot.toml --frames 2 | grep -q '\"frame_readback_ms_median\":'",
        "two frames take the same path, and the JSON line has the peer's fields",
        &[],
    ),
    instead(
        "scripts/run.sh bench --batch-cost --report",
        "scripts/run.sh bench --batch-cost --report --images 2",
        "16 images a round by default: 2 take the same path",
        &["assets/bench/batch.md"],
    ),
    elsewhere(
        "bench --batch-cost",
        "`scripts/run.sh bench --batch-cost --report` runs it",
    ),
    elsewhere(
        "bench --batch-cost --report",
        "`scripts/run.sh bench --batch-cost --report` runs this binary with these flags",
    ),
    instead(
        "scripts/run.sh bench --specialization --report",
        "scripts/run.sh bench --specialization --report --quick",
        "about two minutes at 1920x1080: --quick is its documented small size",
        &["assets/bench/specialization.md", "bench-out/specialization.md"],
    ),
    elsewhere(
        "bench --specialization",
        "`scripts/run.sh bench --specialization --report` runs it",
    ),
    elsewhere(
        "bench --specialization --report",
        "`scripts/run.sh bench --specialization --report` runs this binary with these flags",
    ),
    instead(
        "scripts/run.sh bench --adaptive --report",
        "scripts/run.sh bench --adaptive --report --segments 8 --lights 1 --size 48x27 --frames 1 --no-meshes",
        "about half an hour at 1920x1080: the same code path on one small sphere",
        &["assets/bench/adaptive.md", "bench-out/adaptive.md"],
    ),
    elsewhere(
        "bench --adaptive",
        "`scripts/run.sh bench --adaptive --report` runs this binary with this flag",
    ),
    elsewhere(
        "bench --adaptive --report",
        "`scripts/run.sh bench --adaptive --report` runs this binary with these flags",
    ),
    instead(
        "bench --segments 32,256 --lights 1,8 --size 1920x1080 --no-meshes --frames 5",
        "bench --segments 32,256 --lights 1,8 --size 48x27 --no-meshes --frames 1 --no-torus --no-aa",
        "an A/B run of minutes at 1920x1080: the same flags, small",
        &["bench-out/results.csv"],
    ),
    instead(
        "bench --segments 64 --lights 1,8 --size 1920x1080 --frames 7",
        "bench --segments 64 --lights 1,8 --size 48x27 --frames 1 --no-torus --no-aa",
        "an A/B run of minutes at 1920x1080: the same flags, small, the meshes included",
        &["bench-out/results.csv"],
    ),
    run(
        "cd assets/models && sed -n '/^[0-9a-f]\\{64\\} /p' README.md | sha256sum -c",
        &[],
    ),
    elsewhere("sha256sum -c", "the tail of the checksum command above"),
    elsewhere(SLURM_SCRIPT, "tests/slurm.rs submits it, unchanged, to a real single-node Slurm"),
    elsewhere(BENCH_SCRIPT, "tests/slurm.rs submits it, unchanged, to a real single-node Slurm"),
    elsewhere("sbatch bench.sbatch --quick", "tests/slurm.rs submits it to a real single-node Slurm"),
    elsewhere("bench --merge shard-0 shard-1 shard-2 shard-3", "tests/slurm.rs runs it after the array"),
    elsewhere("sbatch render.sbatch", "tests/slurm.rs submits it to a real single-node Slurm"),
    elsewhere("sbatch --array=5 render.sbatch", "tests/slurm.rs resubmits a cancelled task so (task 3)"),
    elsewhere("sbatch --array=3 render.sbatch", "tests/slurm.rs runs it after cancelling task 3"),
    elsewhere("scripts/slurm-local.sh start DIR", "tests/slurm.rs starts its Slurm with it"),
    elsewhere("scripts/slurm-local.sh stop DIR", "the same script's stop; tests/slurm.rs stops the daemons by the PIDs it writes"),
    elsewhere("render --batch jobs.toml --shard $JOB_COMPLETION_INDEX/N", "the manifest's command, N = 8: tests/kubernetes.rs runs it once per index"),
    elsewhere("kubectl apply -f render-job.yaml", "needs a Kubernetes cluster; tests/kubernetes.rs checks the manifest and runs its command per index; the README says it is untested"),
    elsewhere(
        "parallel render --batch jobs.toml --shard {}/4 ::: 0 1 2 3",
        "tests/batch.rs runs it and compares it with a single-process batch",
    ),
    elsewhere(
        "scripts/run.sh python",
        "`scripts/run.sh test` runs the same steps first, in .ci/run's fresh clone; tests/python.rs uses what it builds",
    ),
    elsewhere(
        "target/python-venv/bin/python -c \"import vkshade; print(vkshade.render('assets/scenes/default.toml').shape)\"",
        "tests/python.rs runs it as shown (its target/ the build folder) and expects (600, 800, 4)",
    ),
    elsewhere(
        "cargo clippy -p vkshade --lib --no-default-features",
        ".ci/run runs it in every CI run (the library without the binaries' dependencies)",
    ),
    elsewhere(
        "scripts/run.sh test",
        ".ci/run runs it in a fresh clone with nothing beside it (checked below)",
    ),
    elsewhere(
        "cargo test",
        "the suite `scripts/run.sh test` runs, which .ci/run runs in a fresh clone",
    ),
];

/// A command line as shown: a `$ ` prompt and a trailing `# comment` taken off.
fn command_of(line: &str) -> Option<String> {
    let line = line.trim();
    let line = line.strip_prefix("$ ").unwrap_or(line);
    if line.is_empty() || line.starts_with('#') {
        return None;
    }
    let line = match line.find(" #") {
        Some(i) => &line[..i],
        None => line,
    };
    Some(line.trim().to_string())
}

/// The commands one Markdown document shows: each line of a shell code block (a block that is
/// a script, starting with `#!`, counts as one command, its text), and each inline code span
/// that starts with one of `PROGRAMS` and has an argument.
fn commands_in(markdown: &str) -> Vec<String> {
    let mut found = Vec::new();
    let mut block: Option<String> = None;
    for event in Parser::new(markdown) {
        match event {
            Event::Start(Tag::CodeBlock(CodeBlockKind::Fenced(info))) => {
                let shell = matches!(info.as_ref(), "sh" | "bash" | "console" | "shell");
                block = shell.then(String::new);
            }
            Event::Text(text) if block.is_some() => block.as_mut().unwrap().push_str(&text),
            Event::End(TagEnd::CodeBlock) => {
                if let Some(text) = block.take() {
                    if text.starts_with("#!") {
                        found.push(text.trim_end().to_string());
                    } else {
                        found.extend(text.lines().filter_map(command_of));
                    }
                }
            }
            Event::Code(span) => {
                let mut words = span.split_whitespace();
                let first = words.next().unwrap_or("");
                if PROGRAMS.contains(&first) && words.next().is_some() {
                    found.push(span.trim().to_string());
                }
            }
            _ => {}
        }
    }
    found
}

fn documented_commands() -> BTreeSet<String> {
    let root = common::manifest_dir();
    DOCUMENTS
        .iter()
        .flat_map(|doc| {
            let text = std::fs::read_to_string(root.join(doc))
                .unwrap_or_else(|e| panic!("{doc}: {e} (it is part of the repository)"));
            commands_in(&text)
        })
        .collect()
}

/// Every command the documents show has a row, and every row is still shown somewhere.
#[test]
fn every_documented_command_has_a_check() {
    let documented = documented_commands();
    let rows: BTreeSet<String> = EXAMPLES.iter().map(|e| e.shown.to_string()).collect();
    let missing: Vec<_> = documented.difference(&rows).collect();
    let stale: Vec<_> = rows.difference(&documented).collect();
    assert!(
        missing.is_empty() && stale.is_empty(),
        "commands in {DOCUMENTS:?} without a row in tests/doc_commands.rs EXAMPLES:\n{}\n\
         rows whose command no document shows any more:\n{}",
        missing
            .iter()
            .map(|c| format!("  {c:?}"))
            .collect::<Vec<_>>()
            .join("\n"),
        stale
            .iter()
            .map(|c| format!("  {c:?}"))
            .collect::<Vec<_>>()
            .join("\n"),
    );
}

#[test]
fn the_extractor_finds_blocks_spans_and_scripts() {
    let doc = "Run `render assets/x.toml --mode all` or `render`.\n\n\
               ```sh\n$ scripts/run.sh render   # renders\n# a comment\n\nbench --quick\n```\n\n\
               ```bash\n#!/bin/bash\nrender --batch j.toml\n```\n\n```toml\nrender = 1\n```\n";
    assert_eq!(
        commands_in(doc),
        [
            "render assets/x.toml --mode all",
            "scripts/run.sh render",
            "bench --quick",
            "#!/bin/bash\nrender --batch j.toml",
        ]
    );
}

/// The folder `scripts/run.sh` builds into for the copy: the outer build's own target folder,
/// so the copy's release build reuses the release dependencies `.ci/run`'s
/// `scripts/run.sh render` compiled (a folder of its own compiled them all a second time,
/// about 3 minutes of a fresh CI run); only the copy's own crates compile again, under the
/// copy's path. Cargo takes the folder's lock only while it builds, not while tests run.
fn copy_target_dir() -> PathBuf {
    let render = Path::new(env!("CARGO_BIN_EXE_render"));
    // target/<profile>/render -> target/
    render.parent().unwrap().parent().unwrap().to_path_buf()
}

fn shell(copy: &Path, target: &Path, command: &str) -> std::process::Output {
    let path = format!(
        "{}:{}",
        target.join("release").display(),
        std::env::var("PATH").unwrap_or_default()
    );
    Command::new("bash")
        .args(["-c", command])
        .current_dir(copy)
        .env("PATH", path)
        .env("CARGO_TARGET_DIR", target)
        .env("VKSHADE_VALIDATE", "1")
        .env("VKSHADE_CACHE_DIR", common::cache_dir())
        .output()
        .expect("run bash")
}

/// Runs every row that runs here, in order, in one fresh copy.
#[test]
fn documented_commands_run_in_a_fresh_copy() {
    let (_temp, copy) = common::fresh_copy();
    assert!(
        !copy.parent().unwrap().join("shared").exists(),
        "the copy has a `shared` folder beside it"
    );
    let target = copy_target_dir();
    for example in EXAMPLES {
        let (command, code) = match &example.how {
            How::AsWritten(code) => (example.shown, *code),
            How::Instead(command, code, why) => {
                eprintln!("`{}`: run as below ({why})", example.shown);
                (*command, *code)
            }
            How::Elsewhere(proof) => {
                eprintln!("`{}`: not run here: {proof}", example.shown);
                continue;
            }
        };
        eprintln!("$ {command}");
        let started = std::time::Instant::now();
        // Files the tree already has (BENCHMARKS.md, say) must be written again, not just exist;
        // the slack covers the file system's coarser clock.
        let written_after = std::time::SystemTime::now() - std::time::Duration::from_millis(50);
        let output = shell(&copy, &target, command);
        eprintln!(
            "  exit {:?} in {:.1} s",
            output.status.code(),
            started.elapsed().as_secs_f64()
        );
        assert_eq!(
            output.status.code(),
            Some(code),
            "`{command}` (shown as `{}`) exited {:?}, the document says {code}\nstdout:\n{}\nstderr:\n{}",
            example.shown,
            output.status,
            String::from_utf8_lossy(&output.stdout),
            String::from_utf8_lossy(&output.stderr)
        );
        for file in example.writes {
            let meta = std::fs::metadata(copy.join(file));
            let fresh =
                meta.is_ok_and(|m| m.len() > 0 && m.modified().is_ok_and(|t| t >= written_after));
            assert!(fresh, "`{command}` did not write {file}");
        }
    }
}

/// `scripts/run.sh test` and `cargo test` are this suite, so they cannot run inside it: CI runs
/// the quick start's two commands in a fresh clone instead. Holds `.ci/run` to that.
#[test]
fn ci_runs_the_quick_start_in_a_fresh_clone() {
    let ci = std::fs::read_to_string(common::manifest_dir().join(".ci/run")).expect(".ci/run");
    let lines: Vec<&str> = ci.lines().map(str::trim).collect();
    let at = |line: &str| {
        lines
            .iter()
            .position(|l| *l == line || l.starts_with(&format!("{line} ")))
            .unwrap_or_else(|| panic!(".ci/run has no `{line}` line"))
    };
    let clone = at("git clone");
    let cd = at("cd \"$fresh/vkshade\"");
    assert!(
        ci.contains("mktemp -d"),
        ".ci/run clones into a new temporary folder"
    );
    assert!(clone < cd && cd < at("scripts/run.sh render") && cd < at("scripts/run.sh test"));
}

/// The README describes every shading mode of the mode table (a `- **name**:` bullet under
/// "Shading modes"), and no other.
#[test]
fn the_readme_describes_every_mode_of_the_table() {
    let readme = std::fs::read_to_string(common::manifest_dir().join("README.md")).unwrap();
    let section = readme
        .split("\n## Shading modes\n")
        .nth(1)
        .and_then(|rest| rest.split("\n## ").next())
        .expect("README.md has a Shading modes section");
    let described: Vec<&str> = section
        .lines()
        .filter_map(|l| l.strip_prefix("- **")?.split("**").next())
        .collect();
    let table: Vec<&str> = vkshade::shading::MODES.iter().map(|m| m.name).collect();
    assert_eq!(described, table);
}
