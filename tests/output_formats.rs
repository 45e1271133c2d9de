//! Image files: colour encodings (linear, sRGB), 8- and 16-bit PNG and float OpenEXR and PFM
//! read back to what was written, and the `render` options that choose them.

mod common;

use std::path::{Path, PathBuf};
use std::process::Output;

use vkshade::encoding::Encoding;
use vkshade::frame::Frame;
use vkshade::output::{self, ImageFormat};

fn frame(width: u32, height: u32, f: impl Fn(u32, u32) -> [f32; 3]) -> Frame {
    Frame {
        width,
        height,
        pixels: (0..height)
            .flat_map(|y| (0..width).map(move |x| (x, y)))
            .map(|(x, y)| {
                let [r, g, b] = f(x, y);
                [r, g, b, 1.0]
            })
            .collect(),
        timings: Default::default(),
    }
}

/// A fresh, empty folder for one test, under the system temp dir.
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vkshade-formats-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create temp dir");
    dir
}

#[test]
fn half_is_128_linear_and_188_srgb() {
    let f = frame(4, 1, |x, _| [[0.5, 0.0, 1.0, 2.0][x as usize]; 3]);
    let linear = output::to_rgb8_encoded(&f, Encoding::Linear);
    let srgb = output::to_rgb8_encoded(&f, Encoding::Srgb);
    let row = |img: &image::RgbImage| (0..4).map(|x| img.get_pixel(x, 0)[0]).collect::<Vec<_>>();
    assert_eq!(row(&linear), [128, 0, 255, 255]);
    assert_eq!(row(&srgb), [188, 0, 255, 255]);
    assert_eq!(
        output::to_rgb8(&f),
        linear,
        "to_rgb8 is the linear encoding"
    );
}

#[test]
fn srgb_round_trips_every_8_bit_code() {
    for code in 0..=255u8 {
        let linear = Encoding::Srgb.decode(f32::from(code) / 255.0);
        let back = output::to_u8(Encoding::Srgb.encode(linear));
        assert_eq!(back, code, "code {code} -> {linear} -> {back}");
    }
}

/// Values a float format must keep bit for bit: beyond [0, 1], negative, tiny, huge.
fn awkward() -> Frame {
    let values = [
        0.0,
        0.5,
        1.0 / 3.0,
        0.123_456_79,
        2.5,
        -3.25,
        1e-30,
        3e30,
        f32::MIN_POSITIVE,
    ];
    frame(3, 2, |x, y| {
        let i = (y * 3 + x) as usize;
        [values[i], values[(i + 1) % 9], values[(i + 4) % 9]]
    })
}

#[test]
fn pfm_reads_back_bit_for_bit() {
    let f = awkward();
    let dir = temp_dir("pfm");
    let path = dir.join("a.pfm");
    output::write_frame(&path, &f, ImageFormat::Pfm, Encoding::Srgb).expect("write");
    let back = output::decode_pfm(&std::fs::read(&path).unwrap()).expect("decode");
    assert_eq!((back.width, back.height), (3, 2));
    for (p, q) in f.pixels.iter().zip(&back.pixels) {
        for c in 0..3 {
            assert_eq!(p[c].to_bits(), q[c].to_bits(), "{p:?} vs {q:?}");
        }
    }
    // The header, and the bottom row first.
    let bytes = std::fs::read(&path).unwrap();
    assert!(bytes.starts_with(b"PF\n3 2\n-1.0\n"));
    let first = f32::from_le_bytes(bytes[12..16].try_into().unwrap());
    assert_eq!(first, f.pixel(0, 1)[0]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn exr_reads_back_bit_for_bit_with_alpha() {
    let mut f = awkward();
    for (i, p) in f.pixels.iter_mut().enumerate() {
        p[3] = [1.0, 0.0, 0.25, 0.75, 1.0, 0.5][i];
    }
    let dir = temp_dir("exr");
    let path = dir.join("a.exr");
    output::write_frame(&path, &f, ImageFormat::Exr, Encoding::Srgb).expect("write");
    let back = image::open(&path).expect("decode").into_rgba32f();
    assert_eq!(back.dimensions(), (3, 2));
    for (x, y, q) in back.enumerate_pixels() {
        let p = f.pixel(x, y);
        for c in 0..4 {
            assert_eq!(p[c].to_bits(), q[c].to_bits(), "({x}, {y}): {p:?} vs {q:?}");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn pfm_decoder_reads_big_endian_and_refuses_garbage() {
    let mut bytes = b"PF\n1 1\n1.0\n".to_vec();
    for v in [0.25f32, 2.0, -1.0] {
        bytes.extend_from_slice(&v.to_be_bytes());
    }
    let f = output::decode_pfm(&bytes).expect("big-endian");
    assert_eq!(f.pixels, vec![[0.25, 2.0, -1.0, 1.0]]);
    assert!(output::decode_pfm(b"P6\n1 1\n255\nabc").is_err());
    assert!(output::decode_pfm(b"PF\n2 2\n-1.0\n\0\0\0\0").is_err());
    assert!(output::decode_pfm(b"PF\n").is_err());
}

#[test]
fn png16_reads_back_within_half_a_step() {
    let f = frame(64, 3, |x, y| {
        let v = x as f32 / 63.0;
        [v, (v * 0.37 + y as f32 * 0.1).min(1.0), 1.0 - v * v]
    });
    let dir = temp_dir("png16");
    for encoding in [Encoding::Linear, Encoding::Srgb] {
        let path = dir.join(format!("{}.png", encoding.name()));
        output::write_frame(&path, &f, ImageFormat::Png16, encoding).expect("write");
        let img = image::open(&path).expect("decode");
        let img = img.as_rgb16().expect("a 16-bit RGB PNG");
        for (x, y, p) in img.enumerate_pixels() {
            for c in 0..3 {
                let want = encoding.encode(f.pixel(x, y)[c]) * 65535.0;
                let got = f32::from(p[c]);
                assert!(
                    (got - want).abs() <= 0.5 + 1e-3,
                    "{encoding:?} ({x}, {y}) channel {c}: {got} vs {want}"
                );
            }
        }
    }
    // 8-bit, through a file, is the encoded value rounded.
    let path = dir.join("eight.png");
    output::write_frame(&path, &f, ImageFormat::Png8, Encoding::Srgb).expect("write");
    let img = image::open(&path).expect("decode").to_rgb8();
    assert_eq!(img, output::to_rgb8_encoded(&f, Encoding::Srgb));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn format_follows_the_extension() {
    let format = |p: &str, png16| ImageFormat::for_path(Path::new(p), png16);
    assert_eq!(format("a.pfm", false).unwrap(), ImageFormat::Pfm);
    assert_eq!(format("a.exr", false).unwrap(), ImageFormat::Exr);
    assert!(format("a.exr", true).is_err());
    assert_eq!(format("a.PFM", false).unwrap(), ImageFormat::Pfm);
    assert_eq!(format("a.png", false).unwrap(), ImageFormat::Png8);
    assert_eq!(format("a", false).unwrap(), ImageFormat::Png8);
    assert_eq!(format("a.png", true).unwrap(), ImageFormat::Png16);
    let err = format("a.pfm", true).unwrap_err().to_string();
    assert!(
        err.contains("a.pfm") && err.contains("drop --png16"),
        "{err}"
    );
}

#[test]
fn every_writer_refuses_a_name_that_asks_for_another_format() {
    let dir = temp_dir("names");
    let f = awkward();
    let png = output::to_rgb8(&f);
    for name in ["a.exr", "a.PFM"] {
        let err = output::write_png(&dir.join(name), &png)
            .unwrap_err()
            .to_string();
        assert!(err.contains(name) && err.contains("name it .png"), "{err}");
    }
    for (name, format) in [
        ("a.pfm", ImageFormat::Png8),
        ("a.exr", ImageFormat::Pfm),
        ("a.png", ImageFormat::Exr),
        ("a", ImageFormat::Pfm),
    ] {
        let err = output::write_frame(&dir.join(name), &f, format, Encoding::Linear)
            .expect_err(name)
            .to_string();
        assert!(err.contains("the name asks for"), "{name}: {err}");
    }
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        0,
        "a refused write left a file"
    );
    // 8- and 16-bit PNG both go under any PNG name.
    output::write_frame(&dir.join("b.png"), &f, ImageFormat::Png16, Encoding::Linear).unwrap();
    output::write_frame(&dir.join("b"), &f, ImageFormat::Png8, Encoding::Linear).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn scene_encoding_field() {
    let text =
        |image: &str| format!("[image]\n{image}\n[camera]\neye = [0, 0, 5]\ntarget = [0, 0, 0]\n");
    let parse = |t: &str| vkshade::scene::parse(t, Path::new("enc.toml"), Path::new("."));
    assert_eq!(parse(&text("")).unwrap().encoding, Encoding::Linear);
    assert_eq!(
        parse(&text("encoding = \"srgb\"")).unwrap().encoding,
        Encoding::Srgb
    );
    let err = parse(&text("encoding = \"gamma\""))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("enc.toml: line 2") && err.contains("linear") && err.contains("srgb"),
        "{err}"
    );
}

/// Run `render` with `args` in `cwd`.
fn render(cwd: &Path, args: &[&str]) -> Output {
    common::run_render(cwd, args)
}

#[track_caller]
fn assert_ok(o: &Output) {
    common::assert_ok(o);
}

use common::assert_fails;

const SMALL: [&str; 5] = ["--width", "40", "--height", "30", "--validate"];

fn with_small<'a>(args: &[&'a str]) -> Vec<&'a str> {
    args.iter().copied().chain(SMALL).collect()
}

#[test]
fn render_writes_float_16_bit_and_encoded_images_of_one_frame() {
    let dir = temp_dir("cli");
    let run = |args: &[&str]| assert_ok(&render(&dir, &with_small(args)));
    run(&["-o", "f.pfm"]);
    run(&["-o", "f.exr"]);
    run(&["-o", "8.png"]);
    run(&["-o", "16.png", "--png16"]);
    run(&["-o", "s.png", "--encoding", "srgb"]);
    let float = output::decode_pfm(&std::fs::read(dir.join("f.pfm")).unwrap()).expect("pfm");
    assert_eq!((float.width, float.height), (40, 30));
    // The EXR holds the same values, and the coverage.
    let exr = image::open(dir.join("f.exr")).unwrap().into_rgba32f();
    for (x, y, q) in exr.enumerate_pixels() {
        assert_eq!(&q.0[..3], &float.pixel(x, y)[..3]);
        assert!(q[3] == 0.0 || q[3] == 1.0, "alpha {}", q[3]);
    }
    assert!(exr.pixels().any(|q| q[3] == 1.0) && exr.pixels().any(|q| q[3] == 0.0));
    // Each file is the float frame encoded its way, within one step: the PNGs come from the
    // narrow color targets (8-bit unorm, and 16-bit for sRGB and --png16).
    let steps = |a: &[u16], b: &[u16]| {
        assert_eq!(a.len(), b.len());
        a.iter()
            .zip(b)
            .map(|(x, y)| x.abs_diff(*y))
            .max()
            .unwrap_or(0)
    };
    let widen = |v: &[u8]| v.iter().map(|&x| u16::from(x)).collect::<Vec<_>>();
    let eight = image::open(dir.join("8.png")).unwrap().to_rgb8();
    assert!(steps(&widen(&eight), &widen(&output::to_rgb8(&float))) <= 1);
    let srgb = image::open(dir.join("s.png")).unwrap().to_rgb8();
    let srgb_float = output::to_rgb8_encoded(&float, Encoding::Srgb);
    assert!(steps(&widen(&srgb), &widen(&srgb_float)) <= 1);
    let sixteen = image::open(dir.join("16.png")).unwrap();
    let sixteen = sixteen.as_rgb16().expect("16-bit RGB");
    assert!(steps(sixteen, &output::to_rgb16(&float, Encoding::Linear)) <= 1);
    // The model's values, unquantised: most covered pixels lie between two 8-bit steps.
    let between = |v: f32| ((v * 255.0) - (v * 255.0).round()).abs() > 0.01;
    let covered: Vec<_> = float.pixels.iter().filter(|p| p[1] > 0.02).collect();
    let off_grid = covered.iter().filter(|p| between(p[1])).count();
    assert!(
        off_grid * 2 > covered.len(),
        "{off_grid} of {}",
        covered.len()
    );

    // Several modes: each in the asked-for format, the sheet an 8-bit PNG.
    run(&["--mode", "flat,phong", "-o", "m.pfm"]);
    for name in ["m-flat.pfm", "m-phong.pfm"] {
        let f = output::decode_pfm(&std::fs::read(dir.join(name)).unwrap()).expect(name);
        assert_eq!((f.width, f.height), (40, 30));
    }
    let sheet = image::open(dir.join("m-sheet.png")).unwrap();
    assert!(sheet.as_rgb8().is_some());
    assert!(!dir.join("m.pfm").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn render_anti_aliasing_options() {
    let dir = temp_dir("cli-aa");
    let o = render(
        &dir,
        &with_small(&["--supersample", "2", "--filter", "tent", "-o", "ss.png"]),
    );
    assert_ok(&o);
    assert!(String::from_utf8_lossy(&o.stdout).contains("anti-aliasing ss2-tent"));
    assert_eq!(
        image::open(dir.join("ss.png"))
            .unwrap()
            .to_rgb8()
            .dimensions(),
        (40, 30)
    );
    let o = render(&dir, &with_small(&["--msaa", "4", "-o", "ms.png"]));
    if o.status.success() {
        assert_eq!(
            image::open(dir.join("ms.png"))
                .unwrap()
                .to_rgb8()
                .dimensions(),
            (40, 30)
        );
    } else {
        // A device without 4× multisampling says what it offers.
        assert!(assert_fails(&o).contains("offers"));
    }
    // --png16 with a float name is a usage error (exit 2).
    let o = render(&dir, &with_small(&["--png16", "-o", "x.pfm"]));
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("drop --png16"), "{err}");
    // Bad flag values are usage errors (exit 2) that name the flag and the range.
    for (args, says) in [
        (
            vec!["--msaa", "3"],
            "'3' for '--msaa <MSAA>': 3 is not a sample count",
        ),
        (
            vec!["--supersample", "9"],
            "'9' for '--supersample <K>': 9 is out of range",
        ),
    ] {
        let o = render(&dir, &with_small(&args));
        let err = String::from_utf8_lossy(&o.stderr).into_owned();
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
    // A value clap cannot parse is a usage error, exit 2.
    let o = render(&dir, &["--filter", "gauss", "-o", "x.png"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("use box or tent"));
    assert!(!dir.join("x.png").exists() && !dir.join("x.pfm").exists());
    let _ = std::fs::remove_dir_all(&dir);
}
