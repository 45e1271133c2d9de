//! `render`: a scene file to PNG images, one per shading mode asked for.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{bail, Context as _, Result};
use clap::{CommandFactory, Parser};

use vkshade::antialias::{self, Filter};
use vkshade::budget::{self, Budget};
use vkshade::cli::RendererArgs;
use vkshade::encoding::Encoding;
use vkshade::eye::EyeScene;
use vkshade::frame::{AnyFrame, Frame};
use vkshade::gpu::Context;
use vkshade::input;
use vkshade::mesh::MeshCache;
use vkshade::output;
use vkshade::plan::{ColorTarget, Program, RenderOptions};
use vkshade::prepare::Prepared;
use vkshade::scene::{self, Scene};
use vkshade::shading::ShadingMode;
use vkshade::values::MAX_IMAGE_SIDE;

macro_rules! say {
    ($($arg:tt)*) => { say(format_args!($($arg)*))? };
}

const DEFAULT_SCENE: &str = include_str!("../../assets/scenes/default.toml");

#[derive(Parser)]
#[command(
    version,
    about = "Render a scene with the classic local illumination model on Vulkan",
    after_help = "Examples:\n  \
        render                                  the built-in default scene -> out/default.png\n  \
        render scene.toml -o lit.png            one image in the scene's shading mode\n  \
        render scene.toml --mode all            every lit mode, plus a side-by-side sheet\n  \
        render scene.toml --mode phong,quadratic  two modes and their sheet\n  \
        render scene.toml --validate            under the Vulkan validation layer\n  \
        render scene.toml --msaa 4              4 samples per pixel (smoother silhouettes)\n  \
        render scene.toml -o lit.exr            the float image, unclamped and unquantised\n  \
        render scene.toml --png16 --encoding srgb  a 16-bit PNG, sRGB-encoded\n  \
        render scene.toml --explain             what the scene needs and what the pipelines leave out\n  \
        render --batch jobs.toml --shard 0/4    the first of four shares of a jobs file\n\n\
        Exit codes: 0 success (also when standard output is a pipe closed early), 1 bad input\n  \
        or rendering failure, 2 bad command line; interrupted by SIGINT or SIGTERM, it ends by\n  \
        that signal (a shell shows 130 or 143). See the README's table."
)]
struct Args {
    /// Scene file (TOML), or a glTF file (.gltf, .glb) as the whole scene. Without it, the built-in default scene (assets/scenes/default.toml).
    scene: Option<PathBuf>,
    /// Output image: .exr or .pfm writes the float image (unclamped, unquantised, linear),
    /// anything else an 8-bit PNG. With several modes, the mode name is added before the extension.
    /// A regular file or a new name (a link is written through to its file; a FIFO, a device
    /// such as /dev/null or a folder is refused). Default: out/<scene name>.png
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Shading mode (its help lists the mode table's names: `parse_args`).
    #[arg(long, value_parser = parse_modes)]
    mode: Option<Modes>,
    /// Override the image width in pixels (its help names the range: `parse_args`).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=i64::from(MAX_IMAGE_SIDE)))]
    width: Option<u32>,
    /// Override the image height in pixels (its help names the range: `parse_args`).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=i64::from(MAX_IMAGE_SIDE)))]
    height: Option<u32>,
    // --validate, --no-depth-prepass, --adaptive-tolerance, --no-cache and --device, as
    // `bench` takes them too.
    #[command(flatten)]
    renderer: RendererArgs,
    /// Print what the scene needs (its Features), what the pipelines leave out and each mode's
    /// passes, then stop.
    #[arg(long)]
    explain: bool,
    /// Use the generic pipelines (every feature on, a runtime light loop) instead of ones
    /// specialised for the scene: for comparison.
    #[arg(long)]
    generic: bool,
    /// With the adaptive mode: also write its promotion map, a PNG of the image's brightness
    /// with each triangle shaded per fragment in orange and each shaded per vertex in blue.
    #[arg(long, value_name = "MAP.png")]
    promotion_map: Option<PathBuf>,
    /// Render every image of a jobs file (TOML, see README) in this one process, skipping
    /// outputs that are already whole images (an empty or truncated one is rendered again).
    /// Each output's format follows its name, as with -o. Image options (anti-aliasing, encoding) come from each
    /// job's scene file, not from the command line.
    #[arg(long, value_name = "JOBS", conflicts_with_all = ["scene", "output", "mode", "width", "height", "explain", "msaa", "supersample", "filter", "encoding", "png16", "adaptive_tolerance", "promotion_map"])]
    batch: Option<PathBuf>,
    /// With --batch: render only shard I of N (images k with k mod N = I), e.g. 0/4.
    #[arg(long, value_name = "I/N", requires = "batch")]
    shard: Option<vkshade::batch::Shard>,
    /// Multisampling: samples per pixel (1 off; the device offers a subset, lavapipe 1 and 4).
    /// Overrides the scene's image.msaa.
    #[arg(long, value_parser = parse_msaa)]
    msaa: Option<u32>,
    /// Supersampling: render K× wider and higher and filter down (1 off, up to 8). Overrides
    /// the scene's image.supersample.
    #[arg(long, value_name = "K", value_parser = parse_supersample)]
    supersample: Option<u32>,
    /// The supersampling filter: box or tent. Overrides the scene's image.filter.
    #[arg(long, value_parser = parse_filter)]
    filter: Option<Filter>,
    /// How model values become PNG pixel values: linear (the value is the display value) or
    /// srgb (the value is linear light, sRGB-encoded). Overrides the scene's image.encoding.
    #[arg(long, value_parser = parse_encoding)]
    encoding: Option<Encoding>,
    /// Write 16-bit PNGs instead of 8-bit ones.
    #[arg(long)]
    png16: bool,
    /// Refuse a job whose estimated memory (geometry, render targets, frames, outputs) is
    /// above SIZE, e.g. 8G or 512M. Default: 90% of the memory available at start.
    #[arg(long, value_name = "SIZE", value_parser = vkshade::size::parse)]
    max_memory: Option<u64>,
}

fn parse_msaa(text: &str) -> std::result::Result<u32, String> {
    let n: i64 = text.parse().map_err(|e| format!("{text:?}: {e}"))?;
    antialias::check_msaa(n)
}

fn parse_supersample(text: &str) -> std::result::Result<u32, String> {
    let k: i64 = text.parse().map_err(|e| format!("{text:?}: {e}"))?;
    antialias::check_supersample(k)
}

fn parse_filter(text: &str) -> std::result::Result<Filter, String> {
    Filter::from_name(text).ok_or_else(|| format!("{text:?} is not a filter: use box or tent"))
}

fn parse_encoding(text: &str) -> std::result::Result<Encoding, String> {
    Encoding::from_name(text)
        .ok_or_else(|| format!("{text:?} is not an encoding: use linear or srgb"))
}

/// Exit status of a run whose standard output was closed by its reader (`render | head`):
/// quiet success, as a Unix tool that stops when nobody reads on.
const STDOUT_CLOSED: ExitCode = ExitCode::SUCCESS;

/// The command line, with the help texts that list modes read off the mode table.
fn parse_args() -> std::result::Result<Args, clap::Error> {
    use clap::{CommandFactory, FromArgMatches};
    let names = |modes: Vec<&str>, joint| vkshade::shading::join_names(&modes, joint);
    let all: Vec<&str> = ShadingMode::ALL.iter().map(|m| m.name()).collect();
    let with_prepass: Vec<&str> = vkshade::shading::MODES
        .iter()
        .filter(|m| m.has_prepass())
        .map(|m| m.name)
        .collect();
    let side = |which: &str| {
        format!("Override the image {which} in pixels (1 to {MAX_IMAGE_SIDE}; the device may allow less)")
    };
    let command = Args::command()
        .mut_arg("width", |a| a.help(side("width")))
        .mut_arg("height", |a| a.help(side("height")))
        .mut_arg("mode", |a| {
            a.help(format!(
                "Shading mode: {} (default: the scene's); a comma-separated list (e.g. \
                 phong,quadratic) or all (every lit mode) renders each and a side-by-side sheet",
                names(all, "or")
            ))
        })
        .mut_arg("no_depth_prepass", |a| {
            a.help(format!(
                "Shade the {} modes without the depth pre-pass (hidden surfaces are then \
                 shaded too)",
                names(with_prepass, "and")
            ))
        });
    Args::from_arg_matches_mut(&mut command.try_get_matches()?)
}

fn main() -> ExitCode {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
    let args = match parse_args() {
        Ok(args) => args,
        // --help and --version go to standard output, which may be closed or full.
        Err(e) if !e.use_stderr() => {
            return match write!(std::io::stdout(), "{}", e.render().ansi()) {
                Ok(()) => ExitCode::SUCCESS,
                Err(w) if w.kind() == std::io::ErrorKind::BrokenPipe => STDOUT_CLOSED,
                Err(w) => {
                    let _ = writeln!(
                        std::io::stderr(),
                        "error: cannot write to standard output: {w}"
                    );
                    ExitCode::FAILURE
                }
            };
        }
        Err(e) => e.exit(),
    };
    // A float name with --png16 is a contradiction on the command line itself.
    if let (true, Some(o)) = (args.png16, &args.output) {
        let ext = o
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        if matches!(ext.as_deref(), Some("exr" | "pfm")) {
            Args::command()
                .error(
                    clap::error::ErrorKind::ArgumentConflict,
                    format!(
                        "--png16 writes 16-bit PNGs, and {} names a float file: drop --png16, \
                         or name a .png",
                        input::shown(o)
                    ),
                )
                .exit();
        }
    }
    // clap's `requires` does not fire when a scene is given too, so check it here.
    if args.shard.is_some() && args.batch.is_none() {
        Args::command()
            .error(
                clap::error::ErrorKind::MissingRequiredArgument,
                "--shard I/N needs --batch JOBS: it picks a share of a jobs file's images",
            )
            .exit();
    }
    if let Err(e) = clean_up_on_signals() {
        eprintln!("error: cannot handle signals: {e}");
        return ExitCode::FAILURE;
    }
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if closed_pipe(&e) => STDOUT_CLOSED,
        Err(e) => {
            // The chain, skipping causes a message already quotes (our errors embed their
            // io::Error source, which `{:#}` would print a second time).
            let mut message = e.to_string();
            for cause in e.chain().skip(1).map(|c| c.to_string()) {
                if !message.contains(&cause) {
                    message = format!("{message}: {cause}");
                }
            }
            // Whatever the message quotes, no control character reaches the terminal (line
            // breaks between the validation layer's messages stay).
            let message: String = message
                .chars()
                .map(|c| match c {
                    '\n' => c.to_string(),
                    c if c.is_control() => c.escape_default().to_string(),
                    c => c.to_string(),
                })
                .collect();
            // Nothing more can be done if standard error is closed too.
            let _ = writeln!(std::io::stderr(), "error: {message}");
            ExitCode::FAILURE
        }
    }
}

/// Whether `e` is standard output's reader having gone away.
fn closed_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

/// One line of progress on standard output; a failure to write it (a closed pipe, a full
/// device) ends the run instead of panicking as `println!` does.
fn say(line: std::fmt::Arguments) -> Result<()> {
    let mut out = std::io::stdout().lock();
    out.write_fmt(line)
        .and_then(|()| out.write_all(b"\n"))
        .context("cannot write to standard output")
}

/// On SIGINT or SIGTERM, remove the temporary files of writes in flight (a set being renamed
/// finishes, or is put back, first), then end by that signal after all: a shell reports 130 or
/// 143, and a script that ran `render` sees it was interrupted (the convention for SIGINT).
fn clean_up_on_signals() -> std::io::Result<()> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM])?;
    std::thread::spawn(move || {
        if let Some(signal) = signals.forever().next() {
            output::abandon_writes();
            // The default action again, raised: the process ends here.
            let _ = signal_hook::low_level::emulate_default_handler(signal);
            std::process::exit(128 + signal);
        }
    });
    Ok(())
}

fn ms(since: Instant) -> f64 {
    since.elapsed().as_secs_f64() * 1e3
}

fn run(args: &Args) -> Result<()> {
    if let Some(jobs) = &args.batch {
        return run_batch(args, jobs);
    }
    // The Vulkan context starts on its own thread while the scene loads (it takes 25 to 60 ms,
    // about what loading a mid-sized OBJ takes); --explain opens no device.
    let early_context = (!args.explain).then(|| EarlyContext::start(args));
    let t = Instant::now();
    let budget = args
        .max_memory
        .map_or_else(Budget::from_machine, Budget::new);
    let (mut scene, name) = match &args.scene {
        Some(path) => {
            let name = path.file_stem().unwrap_or("render".as_ref()).to_os_string();
            let cache = MeshCache::from_env_unless(args.renderer.no_cache);
            (scene::load_cached(path, budget, cache)?, name)
        }
        None => {
            let here = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes");
            (
                scene::parse_within(
                    DEFAULT_SCENE,
                    Path::new("assets/scenes/default.toml"),
                    &here,
                    budget,
                )?,
                "default".into(),
            )
        }
    };
    apply_overrides(&mut scene, args);
    let modes = match &args.mode {
        None => vec![scene.mode],
        Some(Modes(list)) => list.clone(),
    };
    let base = output_base(args, &name)?;
    // Fail before any work if the output cannot be written there.
    let folder = match base.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if !folder.is_dir() {
        bail!(
            "{}: output folder {} does not exist: create it first",
            input::shown(&base),
            input::shown(folder)
        );
    }
    let format = output::ImageFormat::for_path(&base, args.png16)?;
    let outputs: Vec<PathBuf> = match modes.as_slice() {
        [_] => vec![base.clone()],
        _ => modes
            .iter()
            .map(|m| with_suffix(&base, m.name(), format.extension()))
            .collect(),
    };
    // The sheet is for looking at: always an 8-bit PNG.
    let sheet = (modes.len() > 1).then(|| with_suffix(&base, "sheet", "png"));
    if args.promotion_map.is_some() && !modes.iter().any(|m| m.sorts()) {
        bail!(
            "--promotion-map shows how the adaptive mode shaded each triangle, and this run \
             renders {}: add it (--mode adaptive, or a list with adaptive)",
            modes
                .iter()
                .map(|m| m.name())
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    // Refuse a name that is not a file (a FIFO, /dev/null) before any work.
    for path in outputs.iter().chain(&sheet).chain(&args.promotion_map) {
        output::resolve(path)?;
    }
    say!(
        "scene     {:>9.1} ms  {} objects, {} triangles, {} lights, {}×{}",
        ms(t),
        scene.objects.len(),
        scene.triangle_count(),
        scene.lights.len(),
        scene.width,
        scene.height
    );

    let t = Instant::now();
    let eye = EyeScene::new(&scene);
    say!("eye space {:>9.1} ms", ms(t));
    let aa = scene.antialias;
    if aa != Default::default() || scene.encoding != Encoding::Linear {
        say!(
            "image                   anti-aliasing {}, encoding {}",
            aa.label(),
            scene.encoding.name()
        );
    }
    // Decided once: what the renderer will build, and what --explain says it builds.
    let programs: Vec<Program> = modes.iter().map(|&m| m.into()).collect();
    let prepared = Prepared::from_eye(
        eye,
        &programs,
        &RenderOptions {
            generic: args.generic,
            depth_prepass: args.renderer.depth_prepass(),
            target: format.color_target(scene.encoding, &scene.antialias),
        },
    );
    // The whole job against the budget, before the device is opened.
    let images = modes.len() as u64;
    let pixels = budget::Pixels {
        width: scene.width,
        height: scene.height,
        supersample: scene.antialias.supersample,
        msaa: scene.antialias.msaa,
        texel: prepared.plan.target.bytes_per_pixel(),
        images,
        output_texel: budget::output_texel(format.converted_bytes(), images),
    };
    let plan = &prepared.plan;
    let (vertices, triangles) = (scene.vertex_count() as u64, scene.triangle_count() as u64);
    let need = budget::render_need(
        &pixels,
        scene.geometry_bytes(),
        plan.pipeline_count(),
        plan.pass_buffer_bytes(vertices, triangles),
    );
    let what = match &args.scene {
        Some(path) => format!("{} in {} mode(s)", input::shown(path), modes.len()),
        None => format!("the default scene in {} mode(s)", modes.len()),
    };
    budget.check(
        &what,
        &need,
        "lower image.width/height (--width/--height), image.supersample, image.msaa or the \
         number of modes",
    )?;
    if args.explain {
        say!(
            "{}",
            prepared.plan.features.explain().trim_end_matches('\n')
        );
        say!(
            "{}",
            prepared.plan.features.explain_light_loops(args.generic)
        );
        say!("{}", prepared.plan.explain_passes().trim_end_matches('\n'));
        say!(
            "{}",
            explain_target(prepared.plan.target, format, &scene, args.generic)
        );
        return Ok(());
    }

    let t = Instant::now();
    let (ctx, made_ms) = early_context
        .expect("a context is started unless --explain")
        .wait()?;
    say!(
        "vulkan    {:>9.1} ms  {}{}, made in {made_ms:.1} ms beside the scene",
        ms(t),
        ctx.device_name(),
        if ctx.is_validating() {
            ", validation on"
        } else {
            ""
        }
    );

    let t = Instant::now();
    // A device refusal names the scene it refuses.
    let scene_name = match &args.scene {
        Some(path) => input::shown(path),
        None => "the default scene".into(),
    };
    let mut renderer = prepared
        .renderer(&ctx)
        .with_context(|| scene_name.clone())?;
    say!(
        "upload    {:>9.1} ms  buffers and {} pipeline(s), {} color target",
        ms(t),
        modes.len(),
        renderer.color_target().name()
    );

    let png8 = format == output::ImageFormat::Png8;
    let encoding = scene.encoding;
    // Each frame is encoded on a thread of its own while the next mode renders; the files are
    // written only after the validation check below.
    let mut sort = None;
    let encoded = std::thread::scope(|scope| -> Result<Vec<_>> {
        let mut encoders = Vec::new();
        for (&mode, path) in modes.iter().zip(&outputs) {
            let t = Instant::now();
            let frame = renderer.render_for_file(mode.into(), png8)?;
            if mode.sorts() && args.promotion_map.is_some() {
                sort = Some(vkshade::adaptive::sort(&renderer.triangle_values()?));
            }
            let timings = frame.timings();
            say!(
                "{:<9} {:>9.1} ms  gpu {}, submit→fence {:.1} ms, readback {:.1} ms",
                mode.name(),
                ms(t),
                timings
                    .gpu_draw_ms
                    .map_or("n/a".into(), |g| format!("{g:.1} ms")),
                timings.submit_to_fence_ms,
                timings.readback_ms,
            );
            encoders.push(scope.spawn(move || {
                let t = Instant::now();
                let bytes = output::encode_any(path, &frame, format, encoding);
                (frame, bytes, ms(t))
            }));
        }
        encoders
            .into_iter()
            .map(|e| {
                e.join()
                    .map_err(|_| anyhow::anyhow!("encoding an image panicked"))
            })
            .collect()
    })?;
    drop(renderer);
    // Check validation before writing, so a run that fails leaves no images behind.
    ctx.validation_report().ensure_clean(&scene_name)?;

    // Every file of the run, or none: a failure leaves the old ones as they were.
    let mut files = Vec::new();
    let mut frames = Vec::new();
    for ((frame, bytes, encode_ms), path) in encoded.into_iter().zip(&outputs) {
        files.push((format.extension(), path.clone(), bytes?, encode_ms));
        frames.push(frame);
    }
    if let (Some(path), Some(sort)) = (&args.promotion_map, &sort) {
        let t = Instant::now();
        let i = modes.iter().position(|m| m.sorts());
        let frame = frames[i.expect("checked above")].to_frame();
        // Which triangle each pixel shows: the f64 reference's rays, at the pixel centers.
        let reference = vkshade::reference::Reference::new(&prepared.eye);
        let promoted = vkshade::adaptive::promoted_pixels(
            &reference,
            sort,
            prepared.eye.width,
            prepared.eye.height,
        );
        let image = vkshade::adaptive::promotion_map(&frame, &promoted);
        files.push((
            "map",
            path.clone(),
            output::encode_png_for(path, &image)?,
            ms(t),
        ));
    }
    if let Some(path) = sheet {
        let t = Instant::now();
        let floats: Vec<Frame> = frames.iter().map(AnyFrame::to_frame).collect();
        let labelled: Vec<_> = modes.iter().map(|m| m.name()).zip(&floats).collect();
        let image = output::sheet_encoded(&labelled, scene.encoding);
        files.push((
            "sheet",
            path.clone(),
            output::encode_png_for(&path, &image)?,
            ms(t),
        ));
    }
    let t = Instant::now();
    let set: Vec<(&Path, &[u8])> = files.iter().map(|f| (f.1.as_path(), &f.2[..])).collect();
    output::write_set(&set)?;
    let write_ms = ms(t);
    for (what, path, _, encode_ms) in &files {
        say!("{what:<9} {encode_ms:>9.1} ms  -> {}", input::shown(path));
    }
    say!(
        "written   {write_ms:>9.1} ms  {} file(s), renamed into place together",
        files.len()
    );
    if let Some(peak) = budget::peak_resident_bytes() {
        say!(
            "memory                  peak {}, estimate {}, {}",
            vkshade::size::format(peak),
            vkshade::size::format(need.total()),
            budget.describe()
        );
    }
    Ok(())
}

/// A Vulkan context being made on a thread of its own. Dropped unwaited (an error before the
/// device was needed), it still waits for the thread, so the process never exits while a
/// driver is part-way through its setup.
struct EarlyContext(Option<std::thread::JoinHandle<(vkshade::Result<Context>, f64)>>);

impl EarlyContext {
    fn start(args: &Args) -> EarlyContext {
        let options = args.renderer.context_options();
        EarlyContext(Some(std::thread::spawn(move || {
            let t = Instant::now();
            (Context::new(&options), ms(t))
        })))
    }

    /// The context, and how long it took to make.
    fn wait(mut self) -> Result<(Context, f64)> {
        let thread = self.0.take().expect("waited once");
        let (ctx, made_ms) = thread
            .join()
            .map_err(|_| anyhow::anyhow!("the thread making the Vulkan context panicked"))?;
        Ok((ctx?, made_ms))
    }
}

impl Drop for EarlyContext {
    fn drop(&mut self) {
        if let Some(thread) = self.0.take() {
            let _ = thread.join();
        }
    }
}

fn run_batch(args: &Args, jobs: &Path) -> Result<()> {
    let t = Instant::now();
    let mut batch = vkshade::batch::load(jobs)?;
    let options = vkshade::batch::Options {
        context: args.renderer.context_options(),
        render: RenderOptions {
            generic: args.generic,
            depth_prepass: args.renderer.depth_prepass(),
            ..RenderOptions::default()
        },
        shard: args.shard,
        budget: args.max_memory.map(Budget::new),
    };
    let s = vkshade::batch::run(&mut batch, &options, &mut |line| {
        writeln!(std::io::stdout(), "{line}")
    })?;
    say!(
        "batch     {:>9.1} ms  {} images in shard {}: {} rendered, {} skipped; {} Vulkan context(s), {} renderer(s)",
        ms(t),
        s.images,
        args.shard.unwrap_or(vkshade::batch::Shard::ALL),
        s.rendered,
        s.skipped,
        s.contexts,
        s.renderers
    );
    Ok(())
}

/// The color target line of `--explain`: what the output needs, and what that leaves out.
fn explain_target(
    target: ColorTarget,
    format: output::ImageFormat,
    scene: &Scene,
    generic: bool,
) -> String {
    use output::ImageFormat::{Exr, Pfm, Png16, Png8};
    let output = match (format, scene.encoding) {
        (Exr | Pfm, _) => "a float file",
        (Png8, Encoding::Linear) => "an 8-bit linear PNG",
        (Png8, Encoding::Srgb) => "an 8-bit sRGB PNG (16 bits before encoding)",
        (Png16, _) => "a 16-bit PNG",
    };
    let note = if target != ColorTarget::Float {
        "; the float target is left out, and the PNG is within one step of what it gives"
    } else if generic {
        " (--generic keeps every feature on)"
    } else if scene.antialias != Default::default() {
        " (anti-aliasing averages the samples before they are clamped)"
    } else {
        ""
    };
    format!("color target: {}, for {output}{note}", target.name())
}

/// The modes `--mode` asks for, in order, without repeats.
#[derive(Debug, Clone)]
struct Modes(Vec<ShadingMode>);

fn parse_modes(text: &str) -> std::result::Result<Modes, String> {
    if text == "all" {
        return Ok(Modes(ShadingMode::LIT.to_vec()));
    }
    let mut modes = Vec::new();
    for name in text.split(',') {
        let mode = ShadingMode::from_name(name.trim()).ok_or_else(|| {
            format!(
                "{name:?} is not a mode: use {}, a comma-separated list of them, or all",
                ShadingMode::names()
            )
        })?;
        if !modes.contains(&mode) {
            modes.push(mode);
        }
    }
    Ok(Modes(modes))
}

fn apply_overrides(scene: &mut Scene, args: &Args) {
    // The flags' values were checked when parsed (a bad one is a usage error, exit 2).
    if let Some(n) = args.msaa {
        scene.antialias.msaa = n;
    }
    if let Some(k) = args.supersample {
        scene.antialias.supersample = k;
    }
    if let Some(f) = args.filter {
        scene.antialias.filter = f;
    }
    if let Some(e) = args.encoding {
        scene.encoding = e;
    }
    if let Some(w) = args.width {
        scene.width = w;
    }
    if let Some(h) = args.height {
        scene.height = h;
    }
    if let Some(t) = args.renderer.adaptive_tolerance {
        scene.adaptive_tolerance = t;
    }
}

/// Where the image goes; with several modes each name gets "-<mode>" before the extension.
fn output_base(args: &Args, name: &std::ffi::OsStr) -> Result<PathBuf> {
    match &args.output {
        Some(p) => Ok(p.clone()),
        None => {
            std::fs::create_dir_all("out")
                .context("cannot create the default output folder out/")?;
            // The scene's own name bytes, so a name that is not UTF-8 keeps them.
            let mut file = name.to_os_string();
            file.push(".png");
            Ok(PathBuf::from("out").join(file))
        }
    }
}

fn with_suffix(path: &Path, suffix: &str, extension: &str) -> PathBuf {
    // Built from the name's own bytes, so a name that is not UTF-8 keeps them.
    let mut name = path.file_stem().unwrap_or_default().to_os_string();
    name.push(format!("-{suffix}.{extension}"));
    path.with_file_name(name)
}
