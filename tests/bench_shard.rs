//! `bench --shard I/N` and `bench --merge`: three shards of the quick sweep, merged, give the
//! one-process `bench --quick` outputs (every error column of the CSV and the tables equal,
//! the heat maps byte for byte, the same figures), every row names its machine, and a merge
//! refuses shards of another machine or sweep, a missing shard and a repeated one. Every run
//! is under the validation layer.

mod common;

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bench(cwd: &Path, args: &[&str]) -> Output {
    Command::new(common::bench_binary())
        .args(args)
        .current_dir(cwd)
        .env("VKSHADE_VALIDATE", "1")
        .env("VKSHADE_CACHE_DIR", common::cache_dir())
        .output()
        .expect("run the bench binary")
}

/// A Markdown table's rows without its timing cells (`timed`, counting from 1).
fn untimed_cells(table: &str, timed: std::ops::RangeInclusive<usize>) -> Vec<Vec<String>> {
    table
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| geometry"))
        .map(|l| {
            l.split('|')
                .enumerate()
                .filter(|(i, _)| !timed.contains(i))
                .map(|(_, c)| c.trim().to_string())
                .collect()
        })
        .collect()
}

fn files(dir: &Path) -> BTreeSet<String> {
    std::fs::read_dir(dir)
        .expect("list folder")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect()
}

#[test]
fn three_shards_merged_reproduce_the_one_process_quick_sweep() {
    let temp = common::temp_folder("bench-shard");
    let dir = temp.path();
    common::assert_ok(&bench(dir, &["--quick", "--out", "whole"]));
    let shards: Vec<String> = (0..3).map(|i| format!("s{i}")).collect();
    for (i, out) in shards.iter().enumerate() {
        let stdout = common::assert_ok(&bench(
            dir,
            &["--quick", "--shard", &format!("{i}/3"), "--out", out],
        ));
        assert!(stdout.contains(&format!("wrote shard {i}/3")), "{stdout}");
    }
    let mut merge = vec!["--merge"];
    merge.extend(shards.iter().map(String::as_str));
    merge.extend(["--out", "merged"]);
    common::assert_ok(&bench(dir, &merge));

    // The CSV: the same rows in the same order, every error column equal.
    let rows = common::bench_csv::assert_same_errors(
        &dir.join("whole/results.csv"),
        &dir.join("merged/results.csv"),
    );
    assert!(rows > 40, "the quick sweep has {rows} rows");

    // The tables, less their timings; the heat maps; the same set of files.
    // results.md: frame ms, × floor, first frame; antialias.md: frame ms, + downsample, × time.
    for (table, timed) in [("results.md", 6..=8), ("antialias.md", 5..=7)] {
        let read = |d: &str| std::fs::read_to_string(dir.join(d).join(table)).expect("table");
        let (w, m) = (read("whole"), read("merged"));
        let rows = untimed_cells(&w, timed.clone());
        assert!(rows.len() >= 10, "{table} has {} rows", rows.len());
        assert_eq!(rows, untimed_cells(&m, timed), "{table}");
    }
    let mut expected = files(&dir.join("whole"));
    expected.remove("shard.toml");
    assert_eq!(files(&dir.join("merged")), expected);
    let heat: Vec<&String> = expected.iter().filter(|f| f.starts_with("heat-")).collect();
    assert_eq!(heat.len(), 5, "a heat map per mode: {expected:?}");
    for name in expected
        .iter()
        .filter(|f| f.ends_with(".png") && !f.contains("-vs-"))
    {
        let read = |d: &str| std::fs::read(dir.join(d).join(name)).expect("image");
        assert!(read("whole") == read("merged"), "{name} differs");
    }
}

/// A copy of a shard's folder with its record edited.
fn edited(dir: &Path, from: &str, to: &str, edit: impl Fn(String) -> String) -> PathBuf {
    let target = dir.join(to);
    std::fs::create_dir_all(&target).expect("create folder");
    for name in files(&dir.join(from)) {
        std::fs::copy(dir.join(from).join(&name), target.join(&name)).expect("copy");
    }
    let record = target.join("shard.toml");
    let text = std::fs::read_to_string(&record).expect("read record");
    let changed = edit(text.clone());
    assert_ne!(changed, text, "the edit changed nothing");
    std::fs::write(&record, changed).expect("write record");
    target
}

#[test]
fn a_merge_refuses_other_machines_sweeps_and_missing_or_repeated_shards() {
    let temp = common::temp_folder("bench-merge");
    let dir = temp.path();
    let small = [
        "--segments",
        "8,16",
        "--no-torus",
        "--lights",
        "1",
        "--size",
        "48x48",
        "--frames",
        "1",
        "--no-aa",
    ];
    for i in 0..2 {
        let mut args = small.to_vec();
        let shard = format!("{i}/2");
        let out = format!("s{i}");
        args.extend(["--shard", &shard, "--out", &out]);
        common::assert_ok(&bench(dir, &args));
    }
    common::assert_ok(&bench(dir, &["--merge", "s0", "s1", "--out", "ok"]));
    let refused = |args: &[&str], needles: &[&str]| {
        let o = bench(dir, args);
        let err = String::from_utf8_lossy(&o.stderr).into_owned();
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        for n in needles {
            assert!(err.contains(n), "{args:?}: {n:?} missing from: {err}");
        }
        assert!(!err.contains("panicked"), "{err}");
        assert!(
            !dir.join("out-refused").exists(),
            "a refused merge wrote outputs"
        );
    };
    // Shard 0 beside an edited copy of shard 1.
    let refused_beside = |second: &Path, needles: &[&str]| {
        let second = second.to_str().expect("a UTF-8 path");
        refused(&["--merge", "s0", second, "--out", "out-refused"], needles);
    };
    let other_cpu = edited(dir, "s1", "cpu", |t| {
        t.replace("\ncpu = \"", "\ncpu = \"Another CPU, ")
    });
    refused_beside(&other_cpu, &["s0", "Another CPU", "one kind of machine"]);
    let other_build = edited(dir, "s1", "build", |t| {
        t.replace("build = \"debug\"", "build = \"other\"")
            .replace("build = \"release\"", "build = \"other\"")
    });
    refused_beside(&other_build, &["other build", "one kind of machine"]);
    let other_sweep = edited(dir, "s1", "sweep", |t| {
        t.replace("adaptive_tolerance = 1.0", "adaptive_tolerance = 2.0")
    });
    refused_beside(&other_sweep, &["different sweeps"]);
    refused(&["--merge", "s0", "--out", "out-refused"], &["1/2 missing"]);
    refused(
        &["--merge", "s0", "s0", "s1", "--out", "out-refused"],
        &["both hold shard 0/2"],
    );
    refused(
        &["--merge", "s0", "nowhere", "--out", "out-refused"],
        &["nowhere/shard.toml", "bench --shard I/N"],
    );
    // A usage error, before anything runs: a merge takes its sweep from the records.
    let o = bench(dir, &["--merge", "s0", "s1", "--quick"]);
    assert_eq!(o.status.code(), Some(2));
    let o = bench(dir, &["--shard", "2/2"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("below the count"));
}

/// A FIFO where a merge reads a shard's record is refused by name, not waited on for ever
/// (the run is bounded by `timeout`, whose exit 124 would mean it hung).
#[test]
fn a_merge_refuses_a_fifo_for_a_record() {
    let temp = common::temp_folder("bench-merge-fifo");
    let shard = temp.path().join("s0");
    std::fs::create_dir_all(&shard).unwrap();
    let made = Command::new("mkfifo")
        .arg(shard.join("shard.toml"))
        .status();
    assert!(made.expect("mkfifo").success());
    let o = Command::new("timeout")
        .arg("60")
        .arg(common::bench_binary())
        .args(["--merge", "s0", "--out", "merged"])
        .current_dir(temp.path())
        .output()
        .expect("run the bench binary under timeout");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("FIFO") && stderr.contains("shard.toml"),
        "{stderr}"
    );
    assert!(!temp.path().join("merged").exists(), "{stderr}");
}
