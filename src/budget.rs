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
/// Compiling each mode's pipelines beyond the first (FIXED_BYTES holds one): lavapipe's LLVM
/// holds about 5 MiB more per mode, measured cold (an empty shader cache) with flat, Gouraud,
/// Phong, quadratic and adaptive against Phong alone (112 against 93 MiB peak).
pub const MODE_BYTES: u64 = 8 << 20;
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
    /// Shader compilation beyond the fixed part's one mode.
    pub pipelines: u64,
    pub geometry: u64,
    pub targets: u64,
    pub frames: u64,
    pub outputs: u64,
}

impl Need {
    pub fn total(&self) -> u64 {
        FIXED_BYTES
            .saturating_add(self.pipelines)
            .saturating_add(self.geometry)
            .saturating_add(self.targets)
            .saturating_add(self.frames)
            .saturating_add(self.outputs)
    }

    fn parts(&self) -> String {
        let named = [
            ("pipelines", self.pipelines),
            ("geometry", self.geometry),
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
            targets,
            frames,
            outputs: pixels.saturating_mul(self.output_texel),
        }
    }
}

/// What rendering `modes` modes of `pixels` over `geometry` bytes of geometry needs: the
/// pipelines beyond the first mode's, and `pixels`' needs.
pub fn render_need(pixels: &Pixels, geometry: u64, modes: usize) -> Need {
    Need {
        pipelines: (modes.max(1) as u64 - 1).saturating_mul(MODE_BYTES),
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

/// Room left under this process's cgroup memory limit (v2 `memory.max`, or v1
/// `memory.limit_in_bytes`), if it has one.
fn cgroup_room() -> Option<u64> {
    let read = |p: &str| std::fs::read_to_string(p).ok();
    let number = |t: Option<String>| t?.trim().parse::<u64>().ok();
    // v2: the process's own group, named in /proc/self/cgroup as "0::/path".
    let v2 = read("/proc/self/cgroup").and_then(|t| {
        let path = t.lines().find_map(|l| l.strip_prefix("0::"))?.to_owned();
        let dir = format!("/sys/fs/cgroup{}", path.trim_end_matches('/'));
        let max = number(read(&format!("{dir}/memory.max")))?; // "max" parses as None
        let used = number(read(&format!("{dir}/memory.current"))).unwrap_or(0);
        Some(max.saturating_sub(used))
    });
    let v1 = || {
        let max = number(read("/sys/fs/cgroup/memory/memory.limit_in_bytes"))?;
        let used = number(read("/sys/fs/cgroup/memory/memory.usage_in_bytes")).unwrap_or(0);
        // "Unlimited" is written as a number near 2^63.
        (max < 1 << 60).then(|| max.saturating_sub(used))
    };
    v2.or_else(v1)
}

/// Room under the address-space limit (`ulimit -v`), less what the process and the Vulkan
/// driver map besides the job (a small render needs 400 to 800 MiB of address space on
/// lavapipe, measured).
fn address_space_room() -> Option<u64> {
    const DRIVER_ADDRESS_SPACE: u64 = 768 << 20;
    let limits = std::fs::read_to_string("/proc/self/limits").ok()?;
    let line = limits
        .lines()
        .find(|l| l.starts_with("Max address space"))?;
    let soft: u64 = line["Max address space".len()..]
        .split_whitespace()
        .next()?
        .parse()
        .ok()?; // "unlimited" parses as None
    Some(soft.saturating_sub(DRIVER_ADDRESS_SPACE))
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
