//! Where a measurement ran: the Vulkan device and driver, the CPU, the build. Every result
//! names its machine, and a merge compares times only from one kind of machine and build.

use vkshade::gpu::Context;

/// Where a share ran: a merged report compares times across its cases, so they must all come
/// from one kind of machine and build.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Machine {
    /// The Vulkan device.
    pub device: String,
    /// Its driver and the driver's version.
    pub driver: String,
    pub cpu: String,
    /// `release` or `debug`: a debug bench's times are not a release bench's.
    pub build: String,
    pub vkshade: String,
}

impl Machine {
    /// The machine `ctx` runs on, and this build.
    pub fn of(ctx: &Context) -> Machine {
        Machine {
            device: ctx.device_name().to_string(),
            driver: driver_line(ctx),
            cpu: cpu_model(),
            build: build().into(),
            vkshade: env!("CARGO_PKG_VERSION").into(),
        }
    }

    pub fn line(&self) -> String {
        format!(
            "{} ({}); {}; {} build of vkshade {}",
            self.device, self.driver, self.cpu, self.build, self.vkshade
        )
    }
}

/// The device's driver and its version, as the reports print them.
pub fn driver_line(ctx: &Context) -> String {
    let (driver, info) = ctx.driver_info();
    format!("{driver}, {info}")
}

/// `release` or `debug`.
pub fn build() -> &'static str {
    if cfg!(debug_assertions) {
        "debug"
    } else {
        "release"
    }
}

/// The CPU's model name, from /proc/cpuinfo.
pub fn cpu_model() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into())
}
