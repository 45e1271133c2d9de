//! The README's Slurm job arrays, run unchanged on a real single-node Slurm
//! (`scripts/slurm-local.sh`). `render.sbatch`: the union of the array's shards is byte for
//! byte the batch one process renders; a task cancelled halfway leaves no partial file, and
//! resubmitting it alone completes the set; rerunning the whole array renders nothing.
//! `bench.sbatch`: its shards of the quick sweep merge into the one-process sweep's errors.
//! Every task runs under the validation layer (VKSHADE_VALIDATE=1) and must end COMPLETED with
//! exit code 0.

mod common;

use std::collections::BTreeMap;
use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;
use std::time::{Duration, Instant, SystemTime};

/// One Slurm at a time: the two tests' clusters would share the node's CPUs.
static SERIAL: Mutex<()> = Mutex::new(());

/// The array's size, as the README's script has it (`--array=0-7`, `--shard .../8`).
const TASKS: usize = 8;
/// Frames of the turntable: 16 per task, each a few tens of milliseconds, so a task runs long
/// enough to be cancelled between its first image and its last.
const FRAMES: usize = 128;
const TASK_TO_CANCEL: usize = 3;

/// Supersampled, so that each image takes a while (the filter runs on the CPU).
const SCENE: &str = "[image]\nwidth = 640\nheight = 480\nsupersample = 4\n\
    [camera]\neye = [0.0, 1.0, 4.0]\ntarget = [0.0, 0.0, 0.0]\n\
    [[objects]]\nshape = { kind = \"sphere\", segments = 48 }\n\
    [[lights]]\nkind = \"point\"\nposition = [2.0, 3.0, 4.0]\n";

fn jobs() -> String {
    format!(
        "scene = \"scene.toml\"\noutput_dir = \"out\"\n\n\
         [[jobs]]\noutput = \"spin.png\"\nframes = {FRAMES}\norbit = {{}}\n"
    )
}

fn image(k: usize) -> String {
    format!("spin-{k:04}.png")
}

/// A single-node Slurm of its own, started by the README's script; dropping it cancels what
/// is left of its jobs and stops its daemons by their PIDs, however the test ends.
struct Slurm {
    dir: PathBuf,
}

impl Slurm {
    fn start(dir: &Path) -> Slurm {
        for program in ["munged", "slurmctld", "slurmd", "sbatch"] {
            let found = Command::new("sh")
                .args(["-c", &format!("command -v {program}")])
                .output()
                .expect("run sh");
            assert!(
                found.status.success(),
                "{program} is missing: apt install --no-install-recommends slurmctld slurmd \
                 slurm-client munge (scripts/run.sh installs them)"
            );
        }
        let slurm = Slurm { dir: dir.into() };
        let o = Command::new(common::manifest_dir().join("scripts/slurm-local.sh"))
            .arg("start")
            .arg(dir)
            .env("SLURM_PORT", free_port_pair().to_string())
            .output()
            .expect("run scripts/slurm-local.sh");
        common::assert_ok(&o);
        slurm
    }

    fn command(&self, program: &str) -> Command {
        let mut c = Command::new(program);
        c.env("SLURM_CONF", self.dir.join("slurm.conf"));
        c
    }

    fn run(&self, program: &str, args: &[&str]) -> String {
        let o = self.command(program).args(args).output().expect(program);
        common::assert_ok(&o)
    }

    /// `sbatch --parsable [options] SCRIPT [script_args]` in `work`, with the binaries on PATH
    /// (the one parameter the README's scripts take from their surroundings); returns the job
    /// id.
    fn submit(&self, work: &Path, script: &str, options: &[&str], script_args: &[&str]) -> String {
        let path = common::path_with_binaries();
        let o = self
            .command("sbatch")
            .arg("--parsable")
            .args(options)
            .arg(script)
            .args(script_args)
            .current_dir(work)
            .env("PATH", path)
            .env("VKSHADE_VALIDATE", "1")
            .env("VKSHADE_CACHE_DIR", common::cache_dir())
            .output()
            .expect("run sbatch");
        let id = common::assert_ok(&o);
        id.trim().split(';').next().unwrap_or_default().to_string()
    }

    /// Whether any task of the job is still pending or running.
    fn active(&self, job: &str) -> bool {
        !self
            .run("squeue", &["-h", "-j", job, "-o", "%i"])
            .trim()
            .is_empty()
    }

    fn wait(&self, job: &str) {
        let start = Instant::now();
        while self.active(job) {
            assert!(
                start.elapsed() < Duration::from_secs(600),
                "job {job} still running after 10 minutes:\n{}",
                self.run("squeue", &[])
            );
            std::thread::sleep(Duration::from_millis(200));
        }
    }

    /// Each array task's state and exit code (`COMPLETED 0:0`), by task index.
    fn states(&self, job: &str) -> BTreeMap<usize, String> {
        let text = self.run("scontrol", &["-o", "show", "job", job]);
        let field = |line: &str, key: &str| {
            line.split_whitespace()
                .find_map(|f| f.strip_prefix(key))
                .map(str::to_string)
        };
        text.lines()
            .filter_map(|line| {
                let task = field(line, "ArrayTaskId=")?.parse().ok()?;
                let state = field(line, "JobState=")?;
                let exit = field(line, "ExitCode=")?;
                Some((task, format!("{state} {exit}")))
            })
            .collect()
    }
}

impl Drop for Slurm {
    /// Cancels what is left, then the script's own stop: each daemon killed by its PID file.
    fn drop(&mut self) {
        let _ = self
            .command("scancel")
            .args(["--full", "--user=root"])
            .output();
        let _ = Command::new(common::manifest_dir().join("scripts/slurm-local.sh"))
            .arg("stop")
            .arg(&self.dir)
            .output();
    }
}

/// A port P with P and P + 1 free (slurmctld's and slurmd's).
fn free_port_pair() -> u16 {
    for _ in 0..100 {
        let first = TcpListener::bind("127.0.0.1:0").expect("bind a port");
        let port = first.local_addr().expect("address").port();
        if port < u16::MAX && TcpListener::bind(("127.0.0.1", port + 1)).is_ok() {
            return port;
        }
    }
    panic!("no two consecutive free ports");
}

/// A folder with the scene, the jobs file and the README's script.
fn work_folder(dir: &Path, script: &str) -> PathBuf {
    std::fs::create_dir_all(dir).expect("create folder");
    std::fs::write(dir.join("scene.toml"), SCENE).expect("write scene");
    std::fs::write(dir.join("jobs.toml"), jobs()).expect("write jobs");
    std::fs::write(dir.join("render.sbatch"), script).expect("write script");
    dir.into()
}

/// The outputs' bytes, by name; panics on a temporary file (a partial write left behind).
fn outputs(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let Ok(entries) = std::fs::read_dir(dir.join("out")) else {
        return BTreeMap::new();
    };
    entries
        .map(|e| {
            let e = e.expect("list outputs");
            let name = e.file_name().to_string_lossy().into_owned();
            assert!(
                !name.starts_with('.') && !name.ends_with(".tmp"),
                "a partial file was left behind: {name}"
            );
            (name, std::fs::read(e.path()).expect("read output"))
        })
        .collect()
}

fn mtimes(dir: &Path) -> BTreeMap<String, SystemTime> {
    std::fs::read_dir(dir.join("out"))
        .expect("list outputs")
        .map(|e| {
            let e = e.expect("entry");
            let time = e.metadata().and_then(|m| m.modified()).expect("mtime");
            (e.file_name().to_string_lossy().into_owned(), time)
        })
        .collect()
}

/// A task's log, as the scripts name it: `PREFIX-JOB_TASK.log`.
fn log_of(work: &Path, prefix: &str, job: &str, task: usize) -> String {
    std::fs::read_to_string(work.join(format!("{prefix}-{job}_{task}.log")))
        .unwrap_or_else(|e| panic!("task {task}'s log: {e}"))
}

#[track_caller]
fn assert_completed(slurm: &Slurm, work: &Path, prefix: &str, job: &str, tasks: &[usize]) {
    let states = slurm.states(job);
    for &task in tasks {
        assert_eq!(
            states.get(&task).map(String::as_str),
            Some("COMPLETED 0:0"),
            "task {task} of job {job}: {states:?}\n{}",
            log_of(work, prefix, job, task)
        );
    }
}

#[test]
fn readme_slurm_array_renders_a_batch_once_and_survives_a_cancelled_task() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let script = readme_script("render.sbatch");
    assert!(script.contains("--array=0-7") && script.contains("--shard $SLURM_ARRAY_TASK_ID/8"));

    let temp = common::temp_folder("slurm");
    let slurm = Slurm::start(&temp.path().join("slurm"));
    let work = work_folder(&temp.path().join("work"), &script);

    // What one process renders: the reference for the array's union.
    let single = work_folder(&temp.path().join("single"), &script);
    common::assert_ok(&common::run_render(&single, &["--batch", "jobs.toml"]));
    let expected = outputs(&single);
    assert_eq!(expected.len(), FRAMES);

    // 1. The array, with one task cancelled once it has written its first image.
    let job = slurm.submit(&work, "render.sbatch", &[], &[]);
    let mine: Vec<String> = (TASK_TO_CANCEL..FRAMES).step_by(TASKS).map(image).collect();
    let start = Instant::now();
    while !mine.iter().any(|n| work.join("out").join(n).exists()) {
        assert!(
            slurm.active(&job),
            "the array ended before task {TASK_TO_CANCEL} wrote an image"
        );
        assert!(
            start.elapsed() < Duration::from_secs(600),
            "task {TASK_TO_CANCEL} never wrote an image"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    slurm.run("scancel", &[&format!("{job}_{TASK_TO_CANCEL}")]);
    slurm.wait(&job);
    let others: Vec<usize> = (0..TASKS).filter(|&t| t != TASK_TO_CANCEL).collect();
    assert_completed(&slurm, &work, "render", &job, &others);
    let states = slurm.states(&job);
    assert!(
        states[&TASK_TO_CANCEL].starts_with("CANCELLED"),
        "task {TASK_TO_CANCEL}: {states:?}"
    );
    let partial = outputs(&work);
    let missing = mine.iter().filter(|n| !partial.contains_key(*n)).count();
    assert!(
        missing > 0,
        "task {TASK_TO_CANCEL} finished before it was cancelled: make its images slower"
    );
    assert_eq!(partial.len(), FRAMES - missing);
    for (name, bytes) in &partial {
        assert!(
            expected[name] == *bytes,
            "{name} differs from one process's"
        );
    }

    // 2. The cancelled task alone, resubmitted as the README says: the set is complete.
    let again = slurm.submit(
        &work,
        "render.sbatch",
        &[&format!("--array={TASK_TO_CANCEL}")],
        &[],
    );
    slurm.wait(&again);
    assert_completed(&slurm, &work, "render", &again, &[TASK_TO_CANCEL]);
    assert!(
        log_of(&work, "render", &again, TASK_TO_CANCEL).contains(&format!("{missing} rendered")),
        "{}",
        log_of(&work, "render", &again, TASK_TO_CANCEL)
    );
    let union = outputs(&work);
    assert!(
        union == expected,
        "the array's union differs from one process's batch"
    );

    // 3. The whole array again: nothing to do, nothing written.
    let before = mtimes(&work);
    let rerun = slurm.submit(&work, "render.sbatch", &[], &[]);
    slurm.wait(&rerun);
    let all: Vec<usize> = (0..TASKS).collect();
    assert_completed(&slurm, &work, "render", &rerun, &all);
    for task in all {
        let log = log_of(&work, "render", &rerun, task);
        assert!(
            log.contains(" 0 rendered, 16 skipped; 0 Vulkan context(s)"),
            "task {task} did work on a rerun:\n{log}"
        );
    }
    assert_eq!(mtimes(&work), before, "a rerun rewrote outputs");
    assert!(outputs(&work) == expected);
}

/// A script of `assets/batch/`, which README.md must show verbatim in a bash block.
fn readme_script(name: &str) -> String {
    let root = common::manifest_dir();
    let script = std::fs::read_to_string(root.join("assets/batch").join(name))
        .unwrap_or_else(|e| panic!("read assets/batch/{name}: {e}"));
    let readme = std::fs::read_to_string(root.join("README.md")).expect("read README.md");
    assert!(
        readme.contains(&format!("```bash\n{script}```")),
        "README.md must show assets/batch/{name} verbatim in a bash block"
    );
    script
}

#[test]
fn readme_bench_array_merges_into_the_one_process_quick_sweep() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let script = readme_script("bench.sbatch");
    assert!(script.contains("--array=0-3") && script.contains("--shard $SLURM_ARRAY_TASK_ID/4"));
    let temp = common::temp_folder("slurm-bench");
    let slurm = Slurm::start(&temp.path().join("slurm"));
    let work = temp.path().join("work");
    std::fs::create_dir_all(&work).expect("create folder");
    std::fs::write(work.join("bench.sbatch"), &script).expect("write script");

    let bench = |args: &[&str]| {
        let o = Command::new(common::bench_binary())
            .args(args)
            .current_dir(&work)
            .env("VKSHADE_VALIDATE", "1")
            .output()
            .expect("run bench");
        common::assert_ok(&o)
    };
    bench(&["--quick", "--out", "whole"]);
    let job = slurm.submit(&work, "bench.sbatch", &[], &["--quick"]);
    slurm.wait(&job);
    assert_completed(&slurm, &work, "bench", &job, &[0, 1, 2, 3]);
    bench(&[
        "--merge", "shard-0", "shard-1", "shard-2", "shard-3", "--out", "merged",
    ]);
    let rows = common::bench_csv::assert_same_errors(
        &work.join("whole/results.csv"),
        &work.join("merged/results.csv"),
    );
    assert!(rows > 40, "the quick sweep has {rows} rows");
}
