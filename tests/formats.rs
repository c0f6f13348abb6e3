//! STL and PLY input: the same drawing as the OBJ they were written from, and content
//! that does not match its name is a clear error.

use std::path::Path;

use linework::output::to_svg;
use linework::{CameraOptions, LineOptions, Model, WeldOptions};

use crate::util::*;

fn svg_of(path: &Path) -> String {
    let m = Model::open(path, &WeldOptions::default()).unwrap();
    let d = m
        .draw(&CameraOptions::default(), &LineOptions::default())
        .unwrap();
    to_svg(&d, &Default::default())
}

/// The triangles of an OBJ file as STL triangles (f32 corners, as STL stores them).
fn stl_triangles(obj: &Path) -> Vec<stl_io::Triangle> {
    let mesh = linework::load_obj(obj).unwrap();
    mesh.triangles
        .iter()
        .map(|t| {
            let v = t.map(|i| {
                let p = mesh.positions[i as usize];
                stl_io::Vector::new([p.x as f32, p.y as f32, p.z as f32])
            });
            stl_io::Triangle {
                normal: stl_io::Vector::new([0.0, 0.0, 0.0]),
                vertices: v,
            }
        })
        .collect()
}

#[test]
fn binary_and_ascii_stl_of_the_bunny_draw_like_its_obj() {
    let obj = shared_mesh("stanford-bunny.obj");
    let dir = tempfile::tempdir().unwrap();
    let tris = stl_triangles(&obj);
    let binary = dir.path().join("bunny.stl");
    let mut f = std::fs::File::create(&binary).unwrap();
    stl_io::write_stl(&mut f, tris.iter()).unwrap();
    drop(f);
    let mut ascii = String::from("solid bunny\n");
    for t in &tris {
        ascii += "facet normal 0 0 0\nouter loop\n";
        for v in &t.vertices {
            ascii += &format!("vertex {} {} {}\n", v[0], v[1], v[2]);
        }
        ascii += "endloop\nendfacet\n";
    }
    ascii += "endsolid bunny\n";
    let ascii_path = dir.path().join("bunny-ascii.stl");
    std::fs::write(&ascii_path, ascii).unwrap();

    // The same triangles as an OBJ soup (every corner its own vertex, as in STL), with
    // the coordinates STL holds (f32, printed so that they read back exactly).
    let mut soup = String::new();
    for t in &tris {
        for v in &t.vertices {
            // The f32 widened to f64, printed to read back as that f64.
            soup += &format!("v {} {} {}\n", v[0] as f64, v[1] as f64, v[2] as f64);
        }
    }
    for k in 0..tris.len() {
        soup += &format!("f {} {} {}\n", 3 * k + 1, 3 * k + 2, 3 * k + 3);
    }
    let soup_path = dir.path().join("bunny-soup.obj");
    std::fs::write(&soup_path, soup).unwrap();

    let from_obj = svg_of(&soup_path);
    // The title names the file; everything else is the same drawing, path for path.
    let body = |svg: &str| svg.split("</title>").nth(1).unwrap().to_owned();
    assert!(from_obj.matches("<path").count() > 200);
    let (b_svg, a_svg) = (svg_of(&binary), svg_of(&ascii_path));
    assert!(body(&b_svg) == body(&from_obj), "binary STL");
    assert!(body(&a_svg) == body(&from_obj), "ASCII STL");
    let m = Model::open(&binary, &WeldOptions::default()).unwrap();
    let o = Model::open(&obj, &WeldOptions::default()).unwrap();
    assert_eq!(m.stats.welded_vertices, o.stats.welded_vertices);
    assert_eq!(m.stats.triangles, o.stats.triangles);
}

/// A unit cube with quad faces, as PLY.
fn cube_ply_header(format: &str) -> String {
    format!(
        "ply\nformat {format} 1.0\ncomment a unit cube\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\nelement face 6\nproperty list uchar int vertex_indices\nend_header\n"
    )
}

const CUBE_V: [[f32; 3]; 8] = [
    [0.0, 0.0, 0.0],
    [1.0, 0.0, 0.0],
    [1.0, 1.0, 0.0],
    [0.0, 1.0, 0.0],
    [0.0, 0.0, 1.0],
    [1.0, 0.0, 1.0],
    [1.0, 1.0, 1.0],
    [0.0, 1.0, 1.0],
];
const CUBE_F: [[i32; 4]; 6] = [
    [0, 3, 2, 1],
    [4, 5, 6, 7],
    [0, 1, 5, 4],
    [1, 2, 6, 5],
    [2, 3, 7, 6],
    [3, 0, 4, 7],
];

#[test]
fn ascii_and_binary_ply_cubes_draw_like_the_obj_cube() {
    let dir = tempfile::tempdir().unwrap();
    let mut ascii = cube_ply_header("ascii");
    for v in CUBE_V {
        ascii += &format!("{} {} {}\n", v[0], v[1], v[2]);
    }
    for f in CUBE_F {
        ascii += &format!("4 {} {} {} {}\n", f[0], f[1], f[2], f[3]);
    }
    let a = dir.path().join("cube.ply");
    std::fs::write(&a, ascii).unwrap();
    let mut binary = cube_ply_header("binary_little_endian").into_bytes();
    for v in CUBE_V {
        for x in v {
            binary.extend_from_slice(&x.to_le_bytes());
        }
    }
    for f in CUBE_F {
        binary.push(4);
        for i in f {
            binary.extend_from_slice(&i.to_le_bytes());
        }
    }
    let b = dir.path().join("cube-binary.ply");
    std::fs::write(&b, binary).unwrap();
    let mut obj = String::new();
    for v in CUBE_V {
        obj += &format!("v {} {} {}\n", v[0], v[1], v[2]);
    }
    for f in CUBE_F {
        obj += &format!("f {} {} {} {}\n", f[0] + 1, f[1] + 1, f[2] + 1, f[3] + 1);
    }
    let o = dir.path().join("cube.obj");
    std::fs::write(&o, obj).unwrap();
    let body = |svg: String| svg.split("</title>").nth(1).unwrap().to_owned();
    let reference = body(svg_of(&o));
    assert!(body(svg_of(&a)) == reference, "ASCII PLY");
    assert!(body(svg_of(&b)) == reference, "binary PLY");
    let m = Model::open(&b, &WeldOptions::default()).unwrap();
    assert_eq!((m.stats.welded_vertices, m.stats.triangles), (8, 12));
}

#[test]
fn content_that_does_not_match_the_name_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // A binary STL (one triangle) named .obj, a PLY named .stl, OBJ text named .ply.
    let mut stl = vec![0u8; 80];
    stl.extend_from_slice(&1u32.to_le_bytes());
    stl.extend_from_slice(&[0u8; 12]);
    for v in [[0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] {
        for x in v {
            stl.extend_from_slice(&x.to_le_bytes());
        }
    }
    stl.extend_from_slice(&[0, 0]);
    let cases: [(&str, Vec<u8>, &str); 4] = [
        ("part.obj", stl.clone(), "looks like an STL"),
        (
            "part.stl",
            cube_ply_header("ascii").into_bytes(),
            "looks like a PLY",
        ),
        (
            "part.ply",
            b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".to_vec(),
            "not a valid PLY",
        ),
        ("broken.stl", stl[..100].to_vec(), "not a valid STL"),
    ];
    for (name, bytes, says) in cases {
        let path = d.join(name);
        std::fs::write(&path, &bytes).unwrap();
        let out = d.join("out.svg");
        let o = linework(&["draw", path.to_str().unwrap(), "-o", out.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{name}: {err}");
        assert_eq!(err.lines().count(), 1, "{name}: {err}");
        assert!(err.contains(name) && err.contains(says), "{name}: {err}");
        assert!(!out.exists());
    }
    // The right name for the same bytes draws.
    let good = d.join("triangle.stl");
    std::fs::write(&good, &stl).unwrap();
    let o = linework(&["draw", good.to_str().unwrap(), "-o", "-"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}
