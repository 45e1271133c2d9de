//! The memory a render job needs, estimated before anything large is allocated, against a
//! budget: `--max-memory`, or by default most of the memory the machine has available. A job
//! over budget is refused with the figure, the limit and what to lower, instead of being killed
//! by the kernel part-way through.
//!
//! The estimate is an upper bound calibrated on lavapipe, where device memory is host memory
//! (tests/memory_budget.rs checks it against the peak resident size of real runs): a fixed
//! part (process, Vulkan driver, shader compilation), the geometry in all its copies (mesh,
//! eye space, upload, device buffers), the render targets, the frames read back, and the
//! encoded outputs.

use std::path::Path;

use crate::error::{Error, Result};
use crate::size;

/// The process, the Vulkan driver and shader compilation (about 90 MiB measured).
pub const FIXED_BYTES: u64 = 128 << 20;
/// Per triangle and per vertex, over every copy of the geometry and the allocator's blocks
/// (70–135 bytes per triangle of a closed mesh, whose vertices are half its triangles,
/// measured from 1 M to 17 M triangles).
pub const TRIANGLE_BYTES: u64 = 64;
pub const VERTEX_BYTES: u64 = 112;
/// What parsing an OBJ file holds at once, per byte of the file (2.7 measured on a 127 MB
/// file with normals and texture coordinates).
pub const OBJ_PARSE_BYTES_PER_BYTE: u64 = 3;
/// Compiling each pipeline beyond the first (FIXED_BYTES holds one): lavapipe's LLVM holds
/// about 2.7 MiB more per pipeline, measured cold (an empty shader cache) with the nine
/// pipelines of flat, Gouraud, Phong, quadratic and adaptive against Phong's two (its draw and
/// the depth pre-pass): 112 against 93 MiB peak.
pub const PIPELINE_BYTES: u64 = 4 << 20;
/// A float RGBA frame as read back, per pixel.
const FRAME_TEXEL: u64 = 16;

/// How many bytes a job may use, and where that figure came from (for the message).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Budget {
    pub bytes: u64,
    pub origin: Origin,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Origin {
    /// Given on the command line (`--max-memory`).
    Flag,
    /// 90% of the memory available to the process at start (machine, cgroup, `ulimit -v`).
    Available,
    /// The machine does not say: no limit.
    Unknown,
}

impl Budget {
    pub fn new(bytes: u64) -> Self {
        Budget {
            bytes,
            origin: Origin::Flag,
        }
    }

    /// 90% of the memory this process can have now: the least of the machine's available
    /// memory (MemAvailable), its cgroup's room (a Slurm or container memory limit) and its
    /// address-space limit (`ulimit -v`); no limit where none is known.
    pub fn from_machine() -> Self {
        let known = [available_memory(), cgroup_room(), address_space_room()];
        match known.into_iter().flatten().min() {
            Some(bytes) => Budget {
                bytes: bytes / 10 * 9,
                origin: Origin::Available,
            },
            None => Budget {
                bytes: u64::MAX,
                origin: Origin::Unknown,
            },
        }
    }

    /// Refuse `need` if it does not fit; `what` names the job, `fix` what to lower.
    pub fn check(&self, what: &str, need: &Need, fix: &str) -> Result<()> {
        let total = need.total();
        if total <= self.bytes {
            return Ok(());
        }
        Err(Error::Budget {
            need: total,
            budget: self.bytes,
            message: format!(
                "{what} needs about {} of memory ({}), over {}: {fix}, or raise --max-memory",
                size::format(total),
                need.parts(),
                self.describe()
            ),
        })
    }

    /// "the memory budget of 21.3 GiB (90% of available memory)".
    pub fn describe(&self) -> String {
        let origin = match self.origin {
            Origin::Flag => "--max-memory",
            Origin::Available => "90% of the memory available to this process",
            Origin::Unknown => "no limit",
        };
        format!(
            "the memory budget of {} ({origin})",
            size::format(self.bytes)
        )
    }
}

/// What a job needs, by part, in bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Need {
    /// Shader compilation beyond the fixed part's one pipeline.
    pub pipelines: u64,
    pub geometry: u64,
    /// The buffers the passes write (per-triangle values, triangle lists), beyond the mesh's.
    pub pass_buffers: u64,
    pub targets: u64,
    pub frames: u64,
    pub outputs: u64,
}

impl Need {
    pub fn total(&self) -> u64 {
        FIXED_BYTES
            .saturating_add(self.pipelines)
            .saturating_add(self.geometry)
            .saturating_add(self.pass_buffers)
            .saturating_add(self.targets)
            .saturating_add(self.frames)
            .saturating_add(self.outputs)
    }

    fn parts(&self) -> String {
        let named = [
            ("pipelines", self.pipelines),
            ("geometry", self.geometry),
            ("pass buffers", self.pass_buffers),
            ("render targets", self.targets),
            ("frames", self.frames),
            ("encoded outputs", self.outputs),
        ];
        let parts: Vec<String> = named
            .iter()
            .filter(|(_, b)| *b > 0)
            .map(|(n, b)| format!("{n} {}", size::format(*b)))
            .collect();
        parts.join(", ")
    }
}

/// Memory for `triangles` and `vertices` of geometry, in all its copies.
pub fn geometry_bytes(vertices: u64, triangles: u64) -> u64 {
    vertices
        .saturating_mul(VERTEX_BYTES)
        .saturating_add(triangles.saturating_mul(TRIANGLE_BYTES))
}

/// What rendering and writing `images` images of `width`×`height` needs, besides geometry:
/// targets at `supersample`² times the size with `msaa` samples of `texel` bytes (plus 4 for
/// depth), every frame kept until written, and `output_texel` bytes per pixel to encode one.
#[derive(Debug, Clone, Copy)]
pub struct Pixels {
    pub width: u32,
    pub height: u32,
    pub supersample: u32,
    pub msaa: u32,
    pub texel: u64,
    pub images: u64,
    pub output_texel: u64,
}

impl Pixels {
    pub fn need(&self, geometry: u64) -> Need {
        let pixels = u64::from(self.width) * u64::from(self.height);
        let k = u64::from(self.supersample.max(1));
        let target = pixels.saturating_mul(k * k);
        let msaa = u64::from(self.msaa.max(1));
        let resolve = if msaa > 1 { self.texel } else { 0 };
        // Color and depth attachments, the resolve target and the readback buffer.
        let targets = target.saturating_mul(msaa * (self.texel + 4) + resolve + self.texel);
        // Each image's frame, and while one is filtered down, its full-size frame too.
        let big = if k > 1 { target * FRAME_TEXEL } else { 0 };
        let frames = (pixels * FRAME_TEXEL)
            .saturating_mul(self.images)
            .saturating_add(big);
        Need {
            pipelines: 0,
            geometry,
            pass_buffers: 0,
            targets,
            frames,
            outputs: pixels.saturating_mul(self.output_texel),
        }
    }
}

/// What rendering `pixels` over `geometry` bytes of geometry needs with `pipelines` pipelines
/// (`RenderPlan::pipeline_count`) whose passes write `pass_buffers` bytes of buffers
/// (`RenderPlan::pass_buffer_bytes`): the pipelines beyond the first, and `pixels`' needs.
pub fn render_need(pixels: &Pixels, geometry: u64, pipelines: usize, pass_buffers: u64) -> Need {
    Need {
        pipelines: (pipelines.max(1) as u64 - 1).saturating_mul(PIPELINE_BYTES),
        pass_buffers,
        ..pixels.need(geometry)
    }
}

/// Bytes per pixel of writing `images` outputs that each convert the image to `converted`
/// bytes per pixel (`ImageFormat::converted_bytes`): every file's encoded bytes are kept
/// until the set is renamed into place (at most the converted image's size), plus one
/// converted image at a time; with several images, their side-by-side sheet (8-bit) too.
pub fn output_texel(converted: u64, images: u64) -> u64 {
    let sheet = if images > 1 { 6 * images } else { 0 };
    converted * (images + 1) + sheet
}

/// The memory available to start new work (Linux: MemAvailable in /proc/meminfo).
pub fn available_memory() -> Option<u64> {
    meminfo_field(
        &std::fs::read_to_string("/proc/meminfo").ok()?,
        "MemAvailable:",
    )
}

/// Room left under this process's cgroup memory limits, if it has any: the least, over its own
/// group and every group above it, of the limit less the usage (cgroup v2 `memory.max` and
/// `memory.current`, else v1 `memory.limit_in_bytes` and `memory.usage_in_bytes`). A limit
/// set above the process's own group counts too: Slurm sets a job's on the job's group, and
/// its tasks run in groups below it.
fn cgroup_room() -> Option<u64> {
    let own = std::fs::read_to_string("/proc/self/cgroup").ok()?;
    let v2 = cgroup_path(&own, None).and_then(|path| {
        group_room(
            Path::new("/sys/fs/cgroup"),
            path,
            ["memory.max", "memory.current"],
        )
    });
    v2.or_else(|| {
        group_room(
            Path::new("/sys/fs/cgroup/memory"),
            cgroup_path(&own, Some("memory")).unwrap_or("/"),
            ["memory.limit_in_bytes", "memory.usage_in_bytes"],
        )
    })
}

/// The process's group in the text of `/proc/self/cgroup`: the v2 line ("0::/path") where
/// `controller` is None, else the v1 line whose controllers include it ("4:memory:/path").
fn cgroup_path<'a>(text: &'a str, controller: Option<&str>) -> Option<&'a str> {
    text.lines().find_map(|line| {
        let mut fields = line.splitn(3, ':');
        let (id, controllers, path) = (fields.next()?, fields.next()?, fields.next()?);
        let wanted = match controller {
            None => id == "0" && controllers.is_empty(),
            Some(c) => controllers.split(',').any(|x| x == c),
        };
        wanted.then_some(path)
    })
}

/// The least `limit` less `usage` (file names) over the group at `path` under `root` and each
/// group above it up to `root`; None where none has a limit. A group that is not there is
/// skipped: in a container `root` is often the container's own group, however deep the path
/// the kernel gives. Unlimited is "max" (v2) or a number near 2^63 (v1).
fn group_room(root: &Path, path: &str, [limit, usage]: [&str; 2]) -> Option<u64> {
    let number = |dir: &Path, name: &str| -> Option<u64> {
        std::fs::read_to_string(dir.join(name))
            .ok()?
            .trim()
            .parse()
            .ok()
    };
    let mut dir = root.join(path.trim_start_matches('/'));
    let mut least: Option<u64> = None;
    while dir.starts_with(root) {
        if let Some(max) = number(&dir, limit).filter(|&max| max < 1 << 60) {
            let room = max.saturating_sub(number(&dir, usage).unwrap_or(0));
            least = Some(least.map_or(room, |l| l.min(room)));
        }
        if !dir.pop() {
            break;
        }
    }
    least
}

/// Room under the address-space limit (`ulimit -v`), less what the process and the Vulkan
/// driver map besides the job (a small render needs 400 to 800 MiB of address space on
/// lavapipe, measured).
fn address_space_room() -> Option<u64> {
    const DRIVER_ADDRESS_SPACE: u64 = 768 << 20;
    let limits = std::fs::read_to_string("/proc/self/limits").ok()?;
    Some(soft_limit(&limits, "Max address space")?.saturating_sub(DRIVER_ADDRESS_SPACE))
}

/// The soft limit on the line of /proc/self/limits that starts with `name`; None for
/// "unlimited".
fn soft_limit(text: &str, name: &str) -> Option<u64> {
    let line = text.lines().find(|l| l.starts_with(name))?;
    line[name.len()..].split_whitespace().next()?.parse().ok()
}

/// This process's peak resident size so far (Linux: VmHWM in /proc/self/status).
pub fn peak_resident_bytes() -> Option<u64> {
    meminfo_field(
        &std::fs::read_to_string("/proc/self/status").ok()?,
        "VmHWM:",
    )
}

/// The "NAME:  1234 kB" line's value in bytes.
fn meminfo_field(text: &str, name: &str) -> Option<u64> {
    let line = text.lines().find(|l| l.starts_with(name))?;
    let kb: u64 = line[name.len()..]
        .trim()
        .trim_end_matches("kB")
        .trim()
        .parse()
        .ok()?;
    Some(kb * 1024)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn meminfo_lines_are_read() {
        let text = "MemTotal:       24000000 kB\nMemAvailable:   20000000 kB\n";
        assert_eq!(
            meminfo_field(text, "MemAvailable:"),
            Some(20_000_000 * 1024)
        );
        assert_eq!(meminfo_field(text, "VmHWM:"), None);
        assert!(available_memory().is_some_and(|b| b > 0));
        assert!(peak_resident_bytes().is_some_and(|b| b > 0));
    }

    #[test]
    fn cgroup_lines_name_the_process_group() {
        // cgroup v2 alone, and v1 beside a v2 line (a hybrid host).
        let v2 = "0::/system.slice/slurmstepd.scope/job_7/step_0/user/task_0\n";
        assert_eq!(
            cgroup_path(v2, None),
            Some("/system.slice/slurmstepd.scope/job_7/step_0/user/task_0")
        );
        assert_eq!(cgroup_path(v2, Some("memory")), None);
        let hybrid = "5:devices:/\n4:memory:/batch/42\n2:cpu,cpuacct:/batch/42\n0::/\n";
        assert_eq!(cgroup_path(hybrid, Some("memory")), Some("/batch/42"));
        assert_eq!(cgroup_path(hybrid, Some("cpu")), Some("/batch/42"));
        assert_eq!(cgroup_path(hybrid, None), Some("/"));
    }

    #[test]
    fn the_least_room_over_the_group_and_its_parents_counts() {
        let root = std::env::temp_dir().join(format!("vkshade-cgroup-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let write = |dir: &str, name: &str, text: &str| {
            let dir = root.join(dir);
            std::fs::create_dir_all(&dir).unwrap();
            std::fs::write(dir.join(name), text).unwrap();
        };
        let files = ["memory.max", "memory.current"];
        // Slurm: the job's group holds the limit, the task's says "max".
        write("job_7", "memory.max", "4294967296\n");
        write("job_7", "memory.current", "1073741824\n");
        write("job_7/step_0/task_0", "memory.max", "max\n");
        write("job_7/step_0/task_0", "memory.current", "536870912\n");
        assert_eq!(
            group_room(&root, "/job_7/step_0/task_0", files),
            Some(3 << 30)
        );
        // A tighter limit below wins; one without its usage file counts whole.
        write("job_7/step_0", "memory.max", "2147483648\n");
        assert_eq!(
            group_room(&root, "/job_7/step_0/task_0", files),
            Some(2 << 30)
        );
        // No limit anywhere, a group that is not there, v1's "unlimited".
        assert_eq!(group_room(&root, "/elsewhere", files), None);
        write("v1", "memory.limit_in_bytes", "9223372036854771712\n");
        let v1 = ["memory.limit_in_bytes", "memory.usage_in_bytes"];
        assert_eq!(group_room(&root, "/v1", v1), None);
        // The root's own limit (a container's group mounted as the root) counts too.
        write("", "memory.max", "1048576\n");
        assert_eq!(group_room(&root, "/", files), Some(1 << 20));
        assert_eq!(group_room(&root, "/no/such/group", files), Some(1 << 20));
        let _ = std::fs::remove_dir_all(&root);
    }

    #[test]
    fn address_space_limits_are_read() {
        let text = "Limit                     Soft Limit           Hard Limit           Units     \n\
                    Max stack size            8388608              unlimited            bytes     \n\
                    Max address space         3072000000           unlimited            bytes     \n";
        assert_eq!(soft_limit(text, "Max address space"), Some(3_072_000_000));
        assert_eq!(soft_limit(text, "Max stack size"), Some(8_388_608));
        let unlimited =
            "Max address space         unlimited            unlimited            bytes\n";
        assert_eq!(soft_limit(unlimited, "Max address space"), None);
        assert_eq!(soft_limit("", "Max address space"), None);
    }

    #[test]
    fn an_over_budget_job_names_the_figure_the_limit_and_the_fix() {
        let need = Pixels {
            width: 1000,
            height: 1000,
            supersample: 2,
            msaa: 4,
            texel: 16,
            images: 4,
            output_texel: 6,
        }
        .need(geometry_bytes(1000, 2000));
        let e = Budget::new(100 << 20)
            .check("scene.toml", &need, "lower image.width/height")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("scene.toml needs about"), "{e}");
        assert!(e.contains("render targets") && e.contains("frames"), "{e}");
        assert!(e.contains("100.0 MiB (--max-memory)"), "{e}");
        assert!(
            e.contains("lower image.width/height, or raise --max-memory"),
            "{e}"
        );
        assert!(Budget::new(u64::MAX).check("x", &need, "").is_ok());
    }
}
