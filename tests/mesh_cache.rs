//! The mesh cache (`src/mesh/cache.rs`): a hit gives exactly what a parse gives, warnings
//! included; a truncated or corrupted entry is found and rebuilt; concurrent writers leave one
//! whole entry; `render --no-cache` and VKSHADE_NO_CACHE write nothing, and a hit renders the
//! same image; a changed OBJ, MTL or normal option misses. Every cache here lives in a temp
//! folder, never the user's.

use std::path::{Path, PathBuf};
use std::process::Command;

use vkshade::mesh::{self, Cached, LoadedObj, MeshCache, NormalOptions, Weighting};

mod common;

/// A fresh, empty folder for one test.
fn temp_dir(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("vkshade-mesh-cache-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create temp dir");
    dir
}

const MTL: &str = "newmtl shiny\nKd 0.9 0.2 0.1\nKs 0.5 0.5 0.5\nNs 40\n";

/// A 200 × 200 grid (about 2.5 MiB, over the cache's threshold) in two parts: one with an MTL
/// material, one naming a material no library has (a warning), normals generated.
fn write_grid(dir: &Path) -> PathBuf {
    let n = 200;
    let mut text = String::from("mtllib grid.mtl\n");
    for j in 0..n {
        for i in 0..n {
            let (x, z) = (i as f32 / n as f32, j as f32 / n as f32);
            let y = 0.1 * (7.0 * x).sin() * (5.0 * z).cos();
            text.push_str(&format!("v {x} {y} {z}\n"));
        }
    }
    for j in 0..n - 1 {
        if j == 0 {
            text.push_str("o top\nusemtl shiny\n");
        } else if j == n / 2 {
            text.push_str("o bottom\nusemtl nowhere\n");
        }
        for i in 0..n - 1 {
            let v = |i: usize, j: usize| j * n + i + 1;
            text.push_str(&format!(
                "f {} {} {} {}\n",
                v(i, j),
                v(i, j + 1),
                v(i + 1, j + 1),
                v(i + 1, j)
            ));
        }
    }
    assert!(text.len() as u64 > mesh::CACHED_FROM_BYTES);
    std::fs::write(dir.join("grid.mtl"), MTL).unwrap();
    let path = dir.join("grid.obj");
    std::fs::write(&path, text).unwrap();
    path
}

fn load(path: &Path, normals: &NormalOptions, cache: &MeshCache) -> (LoadedObj, Cached) {
    let folder = path.parent().unwrap();
    mesh::load_obj_cached(path, normals, folder, cache).unwrap_or_else(|e| panic!("{e}"))
}

/// What a parse without the cache gives.
fn parsed(path: &Path, normals: &NormalOptions) -> LoadedObj {
    mesh::load_obj_in(path, normals, path.parent().unwrap()).unwrap_or_else(|e| panic!("{e}"))
}

/// The files in the cache folder: (entries, temporary files).
fn cache_files(cache: &Path) -> (Vec<PathBuf>, Vec<PathBuf>) {
    let Ok(read) = std::fs::read_dir(cache) else {
        return (Vec::new(), Vec::new());
    };
    let files: Vec<PathBuf> = read.map(|e| e.unwrap().path()).collect();
    files
        .into_iter()
        .partition(|p| p.extension().is_some_and(|e| e == "mesh"))
}

#[test]
fn a_hit_gives_what_a_parse_gives_warnings_included() {
    let dir = temp_dir("hit");
    let obj = write_grid(&dir);
    let cache = MeshCache::In(dir.join("cache"));
    let normals = NormalOptions::default();
    let expected = parsed(&obj, &normals);
    assert_eq!(expected.parts.len(), 2);
    assert!(
        expected.warnings.iter().any(|w| w.contains("nowhere")),
        "{:?}",
        expected.warnings
    );

    let (first, state) = load(&obj, &normals, &cache);
    assert_eq!(state, Cached::Miss { written: true });
    assert_eq!(first, expected);
    let (entries, temporary) = cache_files(&dir.join("cache"));
    assert_eq!(
        (entries.len(), temporary.len()),
        (1, 0),
        "{entries:?} {temporary:?}"
    );

    let (second, state) = load(&obj, &normals, &cache);
    assert_eq!(state, Cached::Hit);
    assert_eq!(second, expected);
    assert_eq!(second.warnings, expected.warnings);

    // A small file is parsed every time and leaves no entry.
    let small = dir.join("small.obj");
    std::fs::write(&small, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let (_, state) = load(&small, &normals, &cache);
    assert_eq!(state, Cached::Small);
    assert_eq!(cache_files(&dir.join("cache")).0.len(), 1);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_corrupt_entry_is_found_and_rebuilt() {
    let dir = temp_dir("corrupt");
    let obj = write_grid(&dir);
    let cache = MeshCache::In(dir.join("cache"));
    let normals = NormalOptions::default();
    let expected = parsed(&obj, &normals);
    load(&obj, &normals, &cache);
    let entry = cache_files(&dir.join("cache")).0.remove(0);
    let whole = std::fs::read(&entry).unwrap();
    let flip = |at: usize| {
        let mut b = whole.clone();
        b[at] ^= 0x10;
        b
    };
    // 52 header bytes, then the head (libraries, warnings, part names and materials, about
    // 400 bytes): byte 1000 is inside the first part's vertices, where a flipped low bit is
    // still a valid float.
    let mut vertex = whole.clone();
    vertex[1000] ^= 0x01;
    let corruptions: [(&str, Vec<u8>); 8] = [
        ("a bit flipped in a vertex", vertex),
        ("empty", Vec::new()),
        ("truncated in the header", whole[..20].to_vec()),
        (
            "truncated in the payload",
            whole[..whole.len() / 2].to_vec(),
        ),
        ("a byte flipped in the magic", flip(0)),
        ("a byte flipped in the key", flip(14)),
        ("a byte flipped in the payload", flip(whole.len() / 2)),
        ("a byte flipped at the end", flip(whole.len() - 1)),
    ];
    for (what, bytes) in corruptions {
        std::fs::write(&entry, &bytes).unwrap();
        let (loaded, state) = load(&obj, &normals, &cache);
        assert!(matches!(state, Cached::Rebuilt(_)), "{what}: {state:?}");
        assert_eq!(loaded, expected, "{what}");
        // Rewritten whole: the next load is a hit.
        assert_eq!(std::fs::read(&entry).unwrap(), whole, "{what}");
        assert_eq!(load(&obj, &normals, &cache).1, Cached::Hit, "{what}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// An entry that is not one of vkshade's: a well-formed header (the key its name says) over a
/// head whose part claims 2^26 vertices, about 1.5 GiB of arrays the file does not hold; and a
/// FIFO where the entry should be (opening it would wait for a writer). Each is a miss that is
/// rebuilt, without the allocation and without waiting.
#[test]
fn a_foreign_entry_or_a_fifo_is_rebuilt_without_allocating_or_waiting() {
    let dir = temp_dir("foreign");
    let obj = write_grid(&dir);
    let cache = MeshCache::In(dir.join("cache"));
    let normals = NormalOptions::default();
    let expected = parsed(&obj, &normals);
    load(&obj, &normals, &cache);
    let entry = cache_files(&dir.join("cache")).0.remove(0);
    let whole = std::fs::read(&entry).unwrap();
    let varint = |mut v: u64, out: &mut Vec<u8>| loop {
        let byte = (v & 0x7f) as u8;
        v >>= 7;
        if v == 0 {
            out.push(byte);
            break;
        }
        out.push(byte | 0x80);
    };
    // No libraries, no warnings, one part "a" without a material, 2^26 vertices, 0 indices.
    let mut head = vec![0, 0, 1, 1, b'a', 0];
    varint(1 << 26, &mut head);
    varint(0, &mut head);
    let mut payload = (head.len() as u64).to_le_bytes().to_vec();
    payload.extend(&head);
    payload.extend([0; 4096]);
    // The header as written (magic, format, key), with this payload's length and no checksum.
    let mut foreign = whole[..28].to_vec();
    foreign.extend((payload.len() as u64).to_le_bytes());
    foreign.extend([0; 16]);
    foreign.extend(&payload);
    std::fs::write(&entry, &foreign).unwrap();
    let (loaded, state) = load(&obj, &normals, &cache);
    assert!(
        matches!(&state, Cached::Rebuilt(why) if why.contains("arrays")),
        "{state:?}"
    );
    assert_eq!(loaded, expected);
    assert_eq!(std::fs::read(&entry).unwrap(), whole);

    std::fs::remove_file(&entry).unwrap();
    let made = Command::new("mkfifo").arg(&entry).status().unwrap();
    assert!(made.success());
    let (loaded, state) = load(&obj, &normals, &cache);
    assert_eq!(state, Cached::Rebuilt("not a regular file".into()));
    assert_eq!(loaded, expected);
    assert_eq!(
        std::fs::read(&entry).unwrap(),
        whole,
        "the FIFO is replaced"
    );
    assert_eq!(load(&obj, &normals, &cache).1, Cached::Hit);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn concurrent_writers_leave_one_whole_entry() {
    let dir = temp_dir("concurrent");
    let obj = write_grid(&dir);
    let folder = dir.join("cache");
    let cache = MeshCache::In(folder.clone());
    let normals = NormalOptions::default();
    let expected = parsed(&obj, &normals);
    // Loads started 0 to 200 ms apart, from an empty cache: the first ones parse and write
    // together, later ones read while those writes land. Three rounds.
    let loads = 8;
    for round in 0..3 {
        let _ = std::fs::remove_dir_all(&folder);
        std::thread::scope(|s| {
            let handles: Vec<_> = (0..loads)
                .map(|k| {
                    let (obj, normals, cache) = (&obj, &normals, &cache);
                    s.spawn(move || {
                        std::thread::sleep(std::time::Duration::from_millis(25 * k));
                        load(obj, normals, cache)
                    })
                })
                .collect();
            for h in handles {
                let (loaded, state) = h.join().unwrap();
                assert_eq!(loaded, expected, "round {round}");
                // Each wrote its entry or read a whole one: none saw a partial entry.
                assert!(
                    matches!(state, Cached::Miss { written: true } | Cached::Hit),
                    "round {round}: {state:?}"
                );
            }
        });
        let (entries, temporary) = cache_files(&folder);
        assert_eq!(
            (entries.len(), temporary.len()),
            (1, 0),
            "{entries:?} {temporary:?}"
        );
        let (loaded, state) = load(&obj, &normals, &cache);
        assert_eq!((loaded, state), (expected.clone(), Cached::Hit));
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_changed_file_library_or_option_misses() {
    let dir = temp_dir("changed");
    let obj = write_grid(&dir);
    let cache = MeshCache::In(dir.join("cache"));
    let normals = NormalOptions::default();
    load(&obj, &normals, &cache);
    assert_eq!(load(&obj, &normals, &cache).1, Cached::Hit);

    // Other normal options: another entry; the first still hits.
    let area = NormalOptions {
        weighting: Weighting::Area,
        ..normals
    };
    let (loaded, state) = load(&obj, &area, &cache);
    assert_eq!(state, Cached::Miss { written: true });
    assert_eq!(loaded, parsed(&obj, &area));
    assert_eq!(load(&obj, &normals, &cache).1, Cached::Hit);

    // The MTL's Kd changed: the entry is stale, not corrupt.
    std::fs::write(dir.join("grid.mtl"), MTL.replace("0.9 0.2", "0.3 0.2")).unwrap();
    let (loaded, state) = load(&obj, &normals, &cache);
    assert_eq!(state, Cached::Miss { written: true });
    assert_eq!(loaded, parsed(&obj, &normals));
    assert_eq!(loaded.parts[0].material.unwrap().kd.x, 0.3f32 as f64);

    // One coordinate of the OBJ changed, its size the same.
    let text = std::fs::read_to_string(&obj).unwrap();
    std::fs::write(&obj, text.replacen("v 0 0 0", "v 0 1 0", 1)).unwrap();
    let (loaded, state) = load(&obj, &normals, &cache);
    assert_eq!(state, Cached::Miss { written: true });
    assert_eq!(loaded.parts[0].mesh.positions[0], [0.0, 1.0, 0.0]);
    assert_eq!(loaded, parsed(&obj, &normals));
    let _ = std::fs::remove_dir_all(&dir);
}

/// `render` on the grid's scene in `dir`, its cache in `cache`, with `env` and `args` added.
fn render(dir: &Path, cache: &Path, env: &[(&str, &str)], args: &[&str]) -> Vec<u8> {
    let out = dir.join("grid.png");
    let _ = std::fs::remove_file(&out);
    let mut command = Command::new(env!("CARGO_BIN_EXE_render"));
    command
        .current_dir(dir)
        .args([
            "grid.toml",
            "-o",
            "grid.png",
            "--width",
            "96",
            "--height",
            "64",
        ])
        .args(args)
        .env_remove("VKSHADE_VALIDATE")
        .env_remove("VKSHADE_NO_CACHE")
        .env("VKSHADE_CACHE_DIR", cache);
    for (k, v) in env {
        command.env(k, v);
    }
    common::assert_ok(&command.output().expect("run render"));
    std::fs::read(out).unwrap()
}

/// The README's rule for the folder, without VKSHADE_CACHE_DIR: `$XDG_CACHE_HOME/vkshade`
/// when XDG_CACHE_HOME is absolute, else `$HOME/.cache/vkshade`.
#[test]
fn the_cache_folder_follows_xdg_then_home() {
    let dir = temp_dir("folder");
    write_grid(&dir);
    std::fs::write(
        dir.join("grid.toml"),
        "[camera]\neye = [0.5, 1.2, 1.6]\ntarget = [0.5, 0.0, 0.5]\n\
         [[objects]]\nmesh = \"grid.obj\"\n[[lights]]\nkind = \"point\"\nposition = [1, 3, 2]\n",
    )
    .unwrap();
    let path = |p: &str| dir.join(p).to_str().unwrap().to_owned();
    let cases = [
        (Some(path("xdg")), "home", "xdg/vkshade"),
        (
            Some("relative/cache".to_owned()),
            "home",
            "home/.cache/vkshade",
        ),
        (None, "home2", "home2/.cache/vkshade"),
    ];
    for (xdg, home, expected) in cases {
        let mut command = Command::new(env!("CARGO_BIN_EXE_render"));
        command
            .current_dir(&dir)
            .args([
                "grid.toml",
                "-o",
                "grid.png",
                "--width",
                "32",
                "--height",
                "24",
            ])
            .env_remove("VKSHADE_VALIDATE")
            .env_remove("VKSHADE_NO_CACHE")
            .env_remove("VKSHADE_CACHE_DIR")
            .env_remove("XDG_CACHE_HOME")
            .env("HOME", path(home));
        if let Some(xdg) = &xdg {
            command.env("XDG_CACHE_HOME", xdg);
        }
        common::assert_ok(&command.output().expect("run render"));
        assert_eq!(
            cache_files(&dir.join(expected)).0.len(),
            1,
            "XDG_CACHE_HOME={xdg:?}, HOME={home}: no entry in {expected}"
        );
    }
    assert!(!dir.join("relative").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn no_cache_writes_nothing_and_a_hit_renders_the_same_image() {
    let dir = temp_dir("cli");
    write_grid(&dir);
    std::fs::write(
        dir.join("grid.toml"),
        "[camera]\neye = [0.5, 1.2, 1.6]\ntarget = [0.5, 0.0, 0.5]\n\
         [[objects]]\nmesh = \"grid.obj\"\n[[lights]]\nkind = \"point\"\nposition = [1, 3, 2]\n",
    )
    .unwrap();
    let cache = dir.join("cache");
    let parsed = render(&dir, &cache, &[], &["--no-cache"]);
    assert!(!cache.exists(), "--no-cache made {}", cache.display());
    render(&dir, &cache, &[("VKSHADE_NO_CACHE", "1")], &[]);
    assert!(
        !cache.exists(),
        "VKSHADE_NO_CACHE=1 made {}",
        cache.display()
    );

    let missed = render(&dir, &cache, &[], &[]);
    assert_eq!(cache_files(&cache).0.len(), 1);
    let hit = render(&dir, &cache, &[], &[]);
    assert!(parsed == missed && missed == hit, "the images differ");
    let _ = std::fs::remove_dir_all(&dir);
}
