//! Files from strangers: a model reads only the files beside it (glTF buffers, OBJ
//! `mtllib`), unless the user trusts it, and a triangle budget refuses a model before its
//! big allocations.

use std::path::{Path, PathBuf};

use linework::mesh::load::{load_mesh_with, LoadOptions};

use crate::util::{asset, linework};

/// The tetrahedron seed (a glTF with its buffer as a data URI): its JSON, and the
/// buffer's bytes.
fn tetrahedron() -> (String, Vec<u8>) {
    let seed = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/seeds/tetrahedron.gltf");
    let json = std::fs::read_to_string(seed).unwrap();
    let at = json.find("data:application/octet-stream;base64,").unwrap();
    let b64_start = at + "data:application/octet-stream;base64,".len();
    let b64_end = b64_start + json[b64_start..].find('"').unwrap();
    let bytes = base64_decode(&json[b64_start..b64_end]);
    assert_eq!(bytes.len(), 72);
    (json, bytes)
}

fn base64_decode(s: &str) -> Vec<u8> {
    const ABC: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = Vec::new();
    let (mut acc, mut bits) = (0u32, 0);
    for c in s.bytes().filter(|&c| c != b'=') {
        acc = acc << 6 | ABC.iter().position(|&a| a == c).unwrap() as u32;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
        }
    }
    out
}

/// A folder `models/` holding `m.gltf` whose buffer is `uri`, beside a folder `outside/`
/// holding the buffer as `secret.bin`; also `models/tetra.bin`, `models/sub/tetra.bin`,
/// `models/a b.bin` and a link `models/link.bin` to the outside file.
struct Setup {
    _dir: tempfile::TempDir,
    models: PathBuf,
    secret: PathBuf,
    json: String,
}

impl Setup {
    fn new() -> Setup {
        let (json, bytes) = tetrahedron();
        let dir = tempfile::tempdir().unwrap();
        let (models, outside) = (dir.path().join("models"), dir.path().join("outside"));
        std::fs::create_dir_all(models.join("sub")).unwrap();
        std::fs::create_dir_all(&outside).unwrap();
        let secret = outside.join("secret.bin");
        for f in [
            secret.clone(),
            models.join("tetra.bin"),
            models.join("sub/tetra.bin"),
            models.join("a b.bin"),
        ] {
            std::fs::write(f, &bytes).unwrap();
        }
        std::os::unix::fs::symlink(&secret, models.join("link.bin")).unwrap();
        Setup {
            _dir: dir,
            models,
            secret,
            json,
        }
    }

    /// `models/NAME` referring to its buffer as `uri`.
    fn model(&self, name: &str, uri: &str) -> PathBuf {
        let at = self.json.find("data:").unwrap();
        let end = at + self.json[at..].find('"').unwrap();
        let json = format!("{}{uri}{}", &self.json[..at], &self.json[end..]);
        let path = self.models.join(name);
        std::fs::write(&path, json).unwrap();
        path
    }
}

fn load(path: &Path, allow_outside_refs: bool) -> linework::Result<linework::Mesh> {
    let options = LoadOptions {
        allow_outside_refs,
        ..Default::default()
    };
    load_mesh_with(path, &options, &Default::default())
}

#[test]
fn gltf_buffers_outside_the_model_folder_are_refused() {
    let s = Setup::new();
    let secret = s.secret.display().to_string();
    let cases = [
        (secret.clone(), "is an absolute path"),
        ("../outside/secret.bin".to_owned(), "climbs out"),
        ("../../../../../../../etc/passwd".to_owned(), "climbs out"),
        ("sub/../../outside/secret.bin".to_owned(), "climbs out"),
        ("%2e%2e/outside/secret.bin".to_owned(), "climbs out"),
        (format!("file://{secret}"), "file: URL"),
        ("http://example.com/secret.bin".to_owned(), "is a URL"),
        ("link.bin".to_owned(), "symbolic link"),
    ];
    for (k, (uri, why)) in cases.iter().enumerate() {
        let path = s.model(&format!("m{k}.gltf"), uri);
        let e = load(&path, false).expect_err(uri).to_string();
        assert!(
            e.starts_with(&path.display().to_string()) && e.contains(uri) && e.contains(why),
            "{uri}: {e}"
        );
        assert!(!e.contains('\n'), "{e}");
        // Trusted, the same file is read (but for a URL: linework fetches nothing).
        if uri.contains("etc/passwd") {
            continue;
        }
        match load(&path, true) {
            Ok(mesh) => assert_eq!(mesh.triangles.len(), 4, "{uri}"),
            Err(e) => assert!(
                uri.starts_with("http:") && e.to_string().contains("is a URL"),
                "{uri}: {e}"
            ),
        }
    }
}

#[test]
fn gltf_buffers_beside_the_model_are_read() {
    let s = Setup::new();
    for (k, uri) in [
        "tetra.bin",
        "./tetra.bin",
        "sub/tetra.bin",
        "sub/../tetra.bin",
        "a%20b.bin",
    ]
    .into_iter()
    .enumerate()
    {
        let path = s.model(&format!("ok{k}.gltf"), uri);
        let mesh = load(&path, false).unwrap_or_else(|e| panic!("{uri}: {e}"));
        assert_eq!(mesh.triangles.len(), 4, "{uri}");
    }
}

#[test]
fn the_cli_refuses_an_outside_buffer_in_one_line_and_writes_nothing() {
    let s = Setup::new();
    let path = s.model("m.gltf", &s.secret.display().to_string());
    let out = s.models.join("out.svg");
    let (p, o) = (path.to_str().unwrap(), out.to_str().unwrap());
    let r = linework(&["draw", p, "-o", o]);
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(!r.status.success());
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains(p) && err.contains("secret.bin") && err.contains("--allow-outside-refs"));
    assert!(!out.exists());
    let r = linework(&["draw", p, "-o", o, "--allow-outside-refs"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert!(std::fs::read_to_string(&out).unwrap().contains("<path"));
    // Every command that loads a model takes the switch and the budget.
    for command in ["sheet", "render", "view", "inspect"] {
        let help = String::from_utf8(linework(&[command, "--help"]).stdout).unwrap();
        assert!(
            help.contains("--allow-outside-refs") && help.contains("--max-triangles"),
            "{command}"
        );
    }
}

#[test]
fn an_outside_material_library_is_a_warning_and_its_materials_are_left_out() {
    let dir = tempfile::tempdir().unwrap();
    let models = dir.path().join("a/b");
    std::fs::create_dir_all(&models).unwrap();
    let mtl = "newmtl red\nKd 1 0 0\n";
    std::fs::write(dir.path().join("x.mtl"), mtl).unwrap();
    std::fs::write(models.join("inside.mtl"), mtl).unwrap();
    let obj = |lib: &str| format!("mtllib {lib}\nusemtl red\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    let outside = models.join("outside.obj");
    std::fs::write(&outside, obj("../../x.mtl")).unwrap();
    let mesh = load(&outside, false).unwrap();
    assert!(mesh.materials.is_empty());
    assert_eq!(mesh.warnings.len(), 1, "{:?}", mesh.warnings);
    let w = &mesh.warnings[0];
    assert!(
        w.contains("outside.obj") && w.contains("../../x.mtl") && w.contains("climbs out"),
        "{w}"
    );
    assert_eq!(load(&outside, true).unwrap().materials, ["red"]);
    let inside = models.join("inside.obj");
    std::fs::write(&inside, obj("inside.mtl")).unwrap();
    let mesh = load(&inside, false).unwrap();
    assert_eq!(
        (mesh.materials.as_slice(), mesh.warnings.len()),
        (&["red".to_owned()][..], 0)
    );
}

/// `load_mesh_with` of `path` under a budget of `max` triangles.
fn budget(path: &Path, max: u64) -> linework::Result<linework::Mesh> {
    let options = LoadOptions {
        max_triangles: Some(max),
        ..Default::default()
    };
    load_mesh_with(path, &options, &Default::default())
}

#[test]
fn a_model_over_the_triangle_budget_is_refused() {
    // OBJ: the cube's 12 triangles (six quads), counted after the first pass.
    let cube = asset("cube-unwelded.obj");
    assert_eq!(budget(&cube, 12).unwrap().triangles.len(), 12);
    let e = budget(&cube, 11).unwrap_err().to_string();
    assert!(
        e.contains("cube-unwelded.obj") && e.contains("12 triangles") && e.contains("11"),
        "{e}"
    );

    let dir = tempfile::tempdir().unwrap();
    // A binary STL whose header claims four billion facets: refused from the header.
    let stl = dir.path().join("huge.stl");
    let mut bytes = vec![0u8; 80];
    bytes.extend(4_000_000_000u32.to_le_bytes());
    bytes.extend([0u8; 50]);
    std::fs::write(&stl, &bytes).unwrap();
    let e = budget(&stl, 1000).unwrap_err().to_string();
    assert!(e.contains("4000000000 triangles"), "{e}");
    // A PLY header of a million faces: at least a million triangles.
    let ply = dir.path().join("faces.ply");
    let header = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
                  property float z\nelement face 1000000\nproperty list uchar int vertex_indices\n\
                  end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    std::fs::write(&ply, header).unwrap();
    let e = budget(&ply, 1000).unwrap_err().to_string();
    assert!(e.contains("at least 1000000 triangles"), "{e}");
    // glTF: the primitive's accessors, before it is read.
    let s = Setup::new();
    let gltf = s.model("t.gltf", "tetra.bin");
    assert!(budget(&gltf, 4).is_ok());
    let e = budget(&gltf, 3).unwrap_err().to_string();
    assert!(e.contains("at least 4 triangles"), "{e}");

    // The CLI: one line, and no output.
    let out = dir.path().join("cube.svg");
    let r = linework(&[
        "draw",
        cube.to_str().unwrap(),
        "--max-triangles",
        "11",
        "-o",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(
        !r.status.success()
            && err.trim_end().lines().count() == 1
            && err.contains("--max-triangles"),
        "{err}"
    );
    assert!(!out.exists());
}

#[test]
fn the_fuzz_seeds_with_outside_buffers_are_refused_before_any_read() {
    // The seeds the fuzzer mutates: buffers at absolute paths, `..`, encoded `..`,
    // `file:` and `http:` URLs. From a folder of their own, as the fuzz target parses
    // them, every one is refused by the rule, not by a failed read.
    let seeds = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/seeds");
    let dir = tempfile::tempdir().unwrap();
    let mut n = 0;
    for e in std::fs::read_dir(seeds).unwrap() {
        let seed = e.unwrap().path();
        let name = seed.file_name().unwrap().to_str().unwrap().to_owned();
        if !name.starts_with("ref-") {
            continue;
        }
        let bytes = std::fs::read(&seed).unwrap();
        let e = linework::mesh::load::parse_mesh(&dir.path().join("fuzz"), &bytes)
            .expect_err(&name)
            .to_string();
        assert!(e.contains("refused ("), "{name}: {e}");
        n += 1;
    }
    assert_eq!(n, 5);
}
