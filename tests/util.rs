//! Helpers shared by the integration tests.

use std::path::PathBuf;

use glam::DVec3;
use linework::shapes::{to_mesh, Part};
use linework::{CameraOptions, Drawing, LineKind, LineOptions, Model, Polyline, WeldOptions};

/// Runs the `linework` binary with `args`.
pub fn linework(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_linework"))
        .args(args)
        .output()
        .expect("the linework binary runs")
}

/// `assets/NAME` of this repository.
pub fn asset(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("assets")
        .join(name)
}

/// `../shared/meshes/NAME`.
pub fn shared_mesh(name: &str) -> PathBuf {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/meshes")
        .join(name);
    assert!(
        p.exists(),
        "{} is missing: the tests need ../shared/meshes",
        p.display()
    );
    p
}

pub fn model(parts: &[Part]) -> Model {
    Model::new(&to_mesh(parts), &WeldOptions::default()).unwrap()
}

pub fn ortho_from(dir: DVec3) -> CameraOptions {
    CameraOptions {
        eye: Some(dir * 10.0),
        target: Some(DVec3::ZERO),
        ..CameraOptions::default()
    }
}

pub fn with_hidden() -> LineOptions {
    LineOptions {
        hidden: linework::HiddenLines::Dashed,
        ..LineOptions::default()
    }
}

/// 3D length of a polyline (in file coordinates), closing segment included.
pub fn length3d(p: &Polyline) -> f64 {
    let pts: Vec<DVec3> = p.points3d.iter().map(|&a| DVec3::from(a)).collect();
    let mut l: f64 = pts.windows(2).map(|w| w[0].distance(w[1])).sum();
    if p.closed {
        l += pts[0].distance(*pts.last().unwrap());
    }
    l
}

/// Total 3D length of the polylines of a kind (or all kinds) and visibility.
pub fn total3d(d: &Drawing, kind: Option<LineKind>, visible: bool) -> f64 {
    d.polylines
        .iter()
        .filter(|p| p.visible == visible && kind.is_none_or(|k| p.kind == k))
        .map(length3d)
        .sum()
}

/// 3D segments of all polylines with the given visibility, as (a, b) pairs.
pub fn segments(d: &Drawing, visible: bool) -> Vec<(DVec3, DVec3)> {
    let mut out = Vec::new();
    for p in d.polylines.iter().filter(|p| p.visible == visible) {
        let pts: Vec<DVec3> = p.points3d.iter().map(|&a| DVec3::from(a)).collect();
        for w in pts.windows(2) {
            out.push((w[0], w[1]));
        }
        if p.closed {
            out.push((*pts.last().unwrap(), pts[0]));
        }
    }
    out
}

/// That `got` and `want` hold the same polylines, point for point, in the same order.
pub fn assert_same_polylines(got: &Drawing, want: &Drawing, what: &str) {
    assert_eq!(got.polylines.len(), want.polylines.len(), "{what}");
    for (a, b) in got.polylines.iter().zip(&want.polylines) {
        assert_eq!(a, b, "{what}");
    }
}

pub fn assert_close(a: f64, b: f64, tol: f64, what: &str) {
    assert!((a - b).abs() <= tol, "{what}: {a} != {b} (tolerance {tol})");
}

/// Whether something a test needs from outside cargo is there. When it is missing and
/// `CI` is unset (a newcomer's fresh machine), prints one line saying what `test` skipped
/// and which Debian package brings it, and returns `false`: the test then passes without
/// checking anything. With `CI` set (`.ci/run` installs everything first), a missing
/// requirement fails the test.
pub fn require(test: &str, present: bool, what: &str, package: &str) -> bool {
    if present {
        return true;
    }
    let line = format!(
        "skipped {test}: needs {what} (Debian: apt-get install {package}; see README, Tests)"
    );
    if std::env::var_os("CI").is_some_and(|v| !v.is_empty()) {
        panic!("CI is set but {what} is missing: {line}");
    }
    // Straight to the stderr handle: libtest captures `eprintln!` of passing tests, and
    // this line is meant to be seen.
    use std::io::Write;
    let _ = writeln!(std::io::stderr(), "{line}");
    false
}

/// Whether `program` is an executable file on `PATH`.
pub fn on_path(program: &str) -> bool {
    use std::os::unix::fs::PermissionsExt;
    std::env::var_os("PATH").is_some_and(|paths| {
        std::env::split_paths(&paths).any(|dir| {
            std::fs::metadata(dir.join(program))
                .is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
        })
    })
}

/// [`require`] for a program on `PATH`.
pub fn require_program(test: &str, program: &str, package: &str) -> bool {
    require(test, on_path(program), &format!("`{program}`"), package)
}

/// A PNG file as a pixmap.
pub fn decode_png(path: &std::path::Path) -> resvg::tiny_skia::Pixmap {
    resvg::tiny_skia::Pixmap::decode_png(&std::fs::read(path).unwrap()).unwrap()
}

/// Pixels of two images of one size whose colour channels differ by more than
/// `tolerance` (0–255).
pub fn pixels_differing(
    a: &resvg::tiny_skia::Pixmap,
    b: &resvg::tiny_skia::Pixmap,
    tolerance: i32,
) -> usize {
    assert_eq!((a.width(), a.height()), (b.width(), b.height()));
    a.pixels()
        .iter()
        .zip(b.pixels())
        .filter(|(p, q)| {
            let (p, q) = (p.demultiply(), q.demultiply());
            [
                (p.red(), q.red()),
                (p.green(), q.green()),
                (p.blue(), q.blue()),
            ]
            .iter()
            .any(|(x, y)| (*x as i32 - *y as i32).abs() > tolerance)
        })
        .count()
}
