//! The README's Kubernetes indexed Job (`assets/batch/render-job.yaml`), checked without a
//! cluster: it parses, it is an indexed Job whose size matches its `--shard` count, it names
//! an image, its pods never restart in place, it runs in the shared volume, and its command,
//! run as each pod would run it (`sh -c` with `JOB_COMPLETION_INDEX` set), renders a batch
//! exactly once.

mod common;

use std::process::Command;

use yaml_rust2::{Yaml, YamlLoader};

fn manifest_text() -> String {
    std::fs::read_to_string(common::manifest_dir().join("assets/batch/render-job.yaml"))
        .expect("read assets/batch/render-job.yaml")
}

fn manifest() -> Yaml {
    let mut docs = YamlLoader::load_from_str(&manifest_text()).expect("the manifest is YAML");
    assert_eq!(docs.len(), 1, "one document");
    docs.remove(0)
}

#[track_caller]
fn str_at<'a>(y: &'a Yaml, what: &str) -> &'a str {
    y.as_str()
        .unwrap_or_else(|| panic!("{what} is not a string: {y:?}"))
}

#[track_caller]
fn int_at(y: &Yaml, what: &str) -> i64 {
    y.as_i64()
        .unwrap_or_else(|| panic!("{what} is not an integer: {y:?}"))
}

/// The one container's `sh -c` script and the shard count it names.
fn container_script(job: &Yaml) -> (String, i64) {
    let containers = job["spec"]["template"]["spec"]["containers"]
        .as_vec()
        .expect("spec.template.spec.containers is a list");
    assert_eq!(containers.len(), 1, "one container");
    let command = containers[0]["command"]
        .as_vec()
        .expect("the container has a command list");
    let words: Vec<&str> = command
        .iter()
        .map(|w| str_at(w, "a command word"))
        .collect();
    assert_eq!(&words[..2], ["sh", "-c"], "the command is `sh -c SCRIPT`");
    let script = words[2];
    let count = script
        .strip_prefix("render --batch jobs.toml --shard $JOB_COMPLETION_INDEX/")
        .unwrap_or_else(|| panic!("the script is not the README's render command: {script}"))
        .parse()
        .expect("the shard count is an integer");
    (script.to_string(), count)
}

#[test]
fn readme_shows_the_manifest_and_it_is_an_indexed_job_of_its_shard_count() {
    let readme =
        std::fs::read_to_string(common::manifest_dir().join("README.md")).expect("read README");
    assert!(
        readme.contains(&format!("```yaml\n{}```", manifest_text())),
        "README.md must show assets/batch/render-job.yaml verbatim in a yaml block"
    );
    assert!(
        readme.contains("never run\nagainst a cluster")
            || readme.contains("never run against a cluster"),
        "README.md must say the manifest is untested against a cluster"
    );

    let job = manifest();
    assert_eq!(str_at(&job["apiVersion"], "apiVersion"), "batch/v1");
    assert_eq!(str_at(&job["kind"], "kind"), "Job");
    let spec = &job["spec"];
    assert_eq!(str_at(&spec["completionMode"], "completionMode"), "Indexed");
    let (_, shards) = container_script(&job);
    assert_eq!(int_at(&spec["completions"], "completions"), shards);
    assert!(
        (1..=shards).contains(&int_at(&spec["parallelism"], "parallelism")),
        "parallelism between 1 and the shard count"
    );
    let pod = &spec["template"]["spec"];
    // A pod restarted in place would keep its index anyway, but Never makes each retry a new
    // pod that backoffLimit counts.
    assert_eq!(str_at(&pod["restartPolicy"], "restartPolicy"), "Never");
    let container = &pod["containers"][0];
    let image = str_at(&container["image"], "image");
    assert!(
        image.contains('/') && image.contains(':') && !image.contains(' '),
        "image names a registry and a tag: {image}"
    );
    // The command runs where jobs.toml is: the shared volume's mount.
    let working = str_at(&container["workingDir"], "workingDir");
    let mounts = container["volumeMounts"].as_vec().expect("volumeMounts");
    let mount = mounts
        .iter()
        .find(|m| m["mountPath"].as_str() == Some(working))
        .unwrap_or_else(|| panic!("no volume is mounted at the working folder {working}"));
    let volume_name = str_at(&mount["name"], "the mount's name");
    let volumes = pod["volumes"].as_vec().expect("volumes");
    let volume = volumes
        .iter()
        .find(|v| v["name"].as_str() == Some(volume_name))
        .unwrap_or_else(|| panic!("no volume named {volume_name}"));
    assert!(
        volume["persistentVolumeClaim"]["claimName"]
            .as_str()
            .is_some(),
        "the work volume is a persistent volume claim (shared by every pod)"
    );
    // lavapipe's threads are the cores the pod asks for.
    let env = container["env"].as_vec().expect("env");
    let threads = env
        .iter()
        .find(|e| e["name"].as_str() == Some("LP_NUM_THREADS"))
        .map(|e| str_at(&e["value"], "LP_NUM_THREADS"))
        .expect("LP_NUM_THREADS is set");
    assert_eq!(
        threads,
        str_at(
            &container["resources"]["requests"]["cpu"],
            "the cpu request"
        )
    );
}

/// Each pod's command, as Kubernetes runs it: `sh -c SCRIPT` in the working folder with
/// JOB_COMPLETION_INDEX set to the pod's index. Together the pods render every image once.
#[test]
fn the_manifests_command_renders_each_image_once_over_its_indices() {
    let (script, shards) = container_script(&manifest());
    let dir = common::temp_folder("kubernetes");
    let work = dir.path();
    std::fs::write(
        work.join("scene.toml"),
        "[image]\nwidth = 48\nheight = 36\n[camera]\neye = [0.0, 1.0, 4.0]\ntarget = [0.0, 0.0, 0.0]\n\
         [[objects]]\nshape = { kind = \"sphere\", segments = 16 }\n\
         [[lights]]\nkind = \"point\"\nposition = [2.0, 3.0, 4.0]\n",
    )
    .expect("write scene");
    let images = 2 * shards as usize + 3;
    std::fs::write(
        work.join("jobs.toml"),
        format!(
            "scene = \"scene.toml\"\noutput_dir = \"out\"\n[[jobs]]\noutput = \"spin.png\"\n\
             frames = {images}\norbit = {{}}\n"
        ),
    )
    .expect("write jobs");
    let path = common::path_with_binaries();
    let mut rendered = Vec::new();
    for index in 0..shards {
        let o = Command::new("sh")
            .args(["-c", &script])
            .current_dir(work)
            .env("JOB_COMPLETION_INDEX", index.to_string())
            .env("PATH", &path)
            .env("VKSHADE_VALIDATE", "1")
            .env("VKSHADE_CACHE_DIR", common::cache_dir())
            .output()
            .expect("run the pod's command");
        let stdout = common::assert_ok(&o);
        rendered.extend(
            stdout
                .lines()
                .filter(|l| l.starts_with("image "))
                .filter_map(|l| l.rsplit_once("-> ").map(|(_, p)| p.to_string())),
        );
    }
    rendered.sort();
    let expected: Vec<String> = (0..images)
        .map(|k| format!("out/spin-{k:04}.png"))
        .collect();
    assert_eq!(
        rendered, expected,
        "each image exactly once over the indices"
    );
}
