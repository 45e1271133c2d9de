//! Compiles every shader stage in glsl/ to SPIR-V in OUT_DIR with shaderc (glslang).
//! `#include "x.glsl"` resolves against glsl/; a GLSL error fails the build with glslang's
//! file:line message. A stage that tests one of `VARIANTS`' defines (itself or through an
//! include) gets a variant compiled with it: screen-linear, two-sided, generic, looped.
//! `#include "interface.glsl"` is generated from src/interface.rs and src/blocks.rs, the one
//! place where the binding numbers, light-kind codes, specialization constants and the uniform
//! and push-constant blocks are written.

use std::path::{Path, PathBuf};

#[allow(dead_code)]
#[path = "src/blocks.rs"]
mod blocks;
#[allow(dead_code)] // the renderer uses the rest of it
#[path = "src/interface.rs"]
mod interface;
#[allow(dead_code)]
#[path = "src/pass.rs"]
mod pass;

/// The defines a stage may be compiled with, and the suffix of the variant each makes:
/// noperspective interpolation (interpolation.glsl), the varyings of two-sided lighting
/// (Gouraud's back colors, which cost a one-sided frame 3 to 7 % on lavapipe), and a runtime
/// light loop for the generic path only (criterion.glsl: GPU-assisted validation's
/// instrumentation of it is refused by lavapipe, so the specialised variant goes without), and
/// light loops kept as loops for scenes with more than `UNROLLED_LIGHTS` of a kind
/// (lighting.glsl).
const VARIANTS: [(&str, &str); 4] = [
    ("SCREEN_LINEAR", "-screen-linear"),
    ("TWO_SIDED_VARYINGS", "-two-sided"),
    ("GENERIC_LIGHT_LOOP", "-generic"),
    ("LOOPED_LIGHTS", "-looped"),
];

/// `source` with the files it includes from glsl/ (recursively) appended, to find the defines
/// it tests; the generated interface.glsl tests none.
fn with_includes(glsl: &Path, source: &str) -> String {
    let mut text = source.to_string();
    for line in source.lines() {
        let Some(name) = line.trim().strip_prefix("#include \"") else {
            continue;
        };
        let name = name.trim_end_matches('"');
        if let Ok(included) = std::fs::read_to_string(glsl.join(name)) {
            text.push_str(&with_includes(glsl, &included));
        }
    }
    text
}

fn main() {
    let glsl = Path::new("glsl");
    println!("cargo:rerun-if-changed=glsl");
    println!("cargo:rerun-if-changed=src/interface.rs");
    println!("cargo:rerun-if-changed=src/pass.rs");
    println!("cargo:rerun-if-changed=src/blocks.rs");
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    let header = interface::glsl_header();
    // Written out too, for a person reading the shaders.
    std::fs::write(out.join("interface.glsl"), &header).expect("cannot write interface.glsl");
    let compiler = shaderc::Compiler::new().expect("shaderc compiler could not be created");

    let mut failures = Vec::new();
    let mut compiled = Vec::new(); // output names, for the SPIR-V table src/shaders.rs includes
    let mut entries: Vec<_> = std::fs::read_dir(glsl)
        .expect("glsl/ folder is missing")
        .map(|e| e.expect("unreadable entry in glsl/").path())
        .collect();
    entries.sort();
    for path in entries {
        println!("cargo:rerun-if-changed={}", path.display());
        let kind = match path.extension().and_then(|e| e.to_str()) {
            Some("vert") => shaderc::ShaderKind::Vertex,
            Some("frag") => shaderc::ShaderKind::Fragment,
            Some("comp") => shaderc::ShaderKind::Compute,
            _ => continue, // includes and other files are compiled as part of a stage
        };
        let source = std::fs::read_to_string(&path).expect("unreadable shader");
        let file_name = path.file_name().unwrap().to_string_lossy().into_owned();
        // A qualifier cannot be a specialization constant, nor can a varying or a loop over
        // a runtime count that must not exist in the specialised code: a stage whose source,
        // with its includes, tests one of these defines is compiled once more with it defined,
        // for each (gouraud.vert -> gouraud.vert.spv, gouraud-screen-linear.vert.spv,
        // gouraud-two-sided.vert.spv, gouraud-screen-linear-two-sided.vert.spv).
        let expanded = with_includes(glsl, &source);
        let (stem, ext) = file_name.split_once('.').expect("a stage has an extension");
        let mut variants = vec![(stem.to_string(), Vec::new())];
        for (define, suffix) in VARIANTS {
            if expanded.contains(&format!("#ifdef {define}")) {
                let more: Vec<_> = variants
                    .iter()
                    .map(|(name, defines)| {
                        let mut defines = defines.clone();
                        defines.push(define);
                        (format!("{name}{suffix}"), defines)
                    })
                    .collect();
                variants.extend(more);
            }
        }
        for (output, defines) in variants {
            let output = format!("{output}.{ext}");
            let mut options = shaderc::CompileOptions::new().expect("shaderc options");
            options.set_target_env(
                shaderc::TargetEnv::Vulkan,
                shaderc::EnvVersion::Vulkan1_2 as u32,
            );
            options.set_optimization_level(shaderc::OptimizationLevel::Performance);
            options.set_warnings_as_errors();
            for name in &defines {
                options.add_macro_definition(name, None);
            }
            options.set_include_callback(|name, _kind, _from, _depth| {
                if name == "interface.glsl" {
                    return Ok(shaderc::ResolvedInclude {
                        resolved_name: "interface.glsl (generated from src/interface.rs, src/blocks.rs)".into(),
                        content: header.clone(),
                    });
                }
                let file = glsl.join(name);
                let content = std::fs::read_to_string(&file)
                    .map_err(|e| format!("{}: {e}", file.display()))?;
                Ok(shaderc::ResolvedInclude {
                    resolved_name: file.display().to_string(),
                    content,
                })
            });
            let name = path.display().to_string();
            match compiler.compile_into_spirv(&source, kind, &name, "main", Some(&options)) {
                Ok(artifact) => {
                    let file = out.join(format!("{output}.spv"));
                    std::fs::write(&file, artifact.as_binary_u8()).expect("cannot write SPIR-V");
                    compiled.push(output.clone());
                }
                Err(e) if defines.is_empty() => failures.push(e.to_string()),
                Err(e) => failures.push(format!("{e}(with {} defined)", defines.join(", "))),
            }
        }
    }
    // `SPIRV`: every compiled stage by file name ("phong-screen-linear.frag"), so the Rust side
    // finds a mode's stages from the mode table's shader names instead of a list of its own.
    let mut table = String::from("pub static SPIRV: &[(&str, &[u8])] = &[\n");
    for name in &compiled {
        let file = out.join(format!("{name}.spv"));
        table.push_str(&format!(
            "    ({name:?}, include_bytes!({:?})),\n",
            file.display().to_string()
        ));
    }
    table.push_str("];\n");
    std::fs::write(out.join("spirv.rs"), table).expect("cannot write spirv.rs");
    if !failures.is_empty() {
        // glslang's messages already read "file:line: error: ...": print them as they are.
        for f in &failures {
            eprintln!("{f}");
        }
        std::process::exit(1);
    }
}
