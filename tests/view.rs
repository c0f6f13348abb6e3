//! `view`: scripted runs under Xvfb (`xvfb-run`) against `render` with the same flags and
//! size, and its errors. Needs Xvfb and a GPU adapter (lavapipe in CI).

use std::path::Path;
use std::process::{Command, Output};

use crate::util::{asset, decode_png, pixels_differing, require, require_program, shared_mesh};

/// `linework view ARGS` under a virtual display.
fn view(args: &[&str]) -> Output {
    Command::new("xvfb-run")
        .arg("-a")
        .arg(env!("CARGO_BIN_EXE_linework"))
        .arg("view")
        .args(args)
        .output()
        .unwrap()
}

/// `linework view ARGS --script FILE` under a virtual display, FILE holding `script`
/// (written into `dir`); fails the test unless it succeeds.
fn view_script(dir: &Path, script: &str, args: &[&str]) -> Output {
    let file = dir.join("script.txt");
    std::fs::write(&file, script).unwrap();
    let o = view(&[args, &["--script", s(&file)]].concat());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

fn render(args: &[&str]) {
    let o = crate::util::linework(&[&["render"], args].concat());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

fn can_run(test: &str) -> bool {
    if !require_program(test, "xvfb-run", "xvfb xauth") {
        return false;
    }
    let gpu = linework::render::Gpu::new().is_ok();
    require(test, gpu, "a GPU adapter", "mesa-vulkan-drivers libvulkan1")
}

/// Pixels whose channels differ by more than 2 between two PNGs of one size.
fn differing(a: &Path, b: &Path) -> usize {
    pixels_differing(&decode_png(a), &decode_png(b), 2)
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The starting picture, each fill key, the tone's arrow keys and a 360 px drag, each
/// against `render` with the flags they stand for.
#[test]
fn scripted_views_match_render() {
    if !can_run("scripted_views_match_render") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let bricks = asset("bricks.obj");
    let b = s(&bricks);
    let size = ["--size", "300x200", "--view", "front"];
    // --screenshot alone: wait, screenshot, quit.
    let start = d.join("start.png");
    let o = view(&[&[b, "--screenshot", s(&start)], &size[..]].concat());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // The panel and the key overlay are drawn on the window only: the screenshots stay
    // the frame.
    let mut script = String::from("key P\nkey F1\n");
    let shots = [
        ("F", "diffuse"),
        ("U", "normals"),
        ("I", "depth"),
        ("N", "none"),
        ("G", "gooch"),
    ];
    for (key, name) in shots {
        script += &format!(
            "key {key}\nwait\nscreenshot {}\n",
            s(&d.join(format!("{name}.png")))
        );
    }
    script += &format!(
        "key ArrowRight\nkey ArrowRight\nkey ArrowUp\nwait\nscreenshot {}\n",
        s(&d.join("tone.png"))
    );
    script += &format!(
        "key ArrowLeft\nkey ArrowLeft\nkey ArrowDown\ndrag 360 0\nwait\nscreenshot {}\nquit\n",
        s(&d.join("left.png"))
    );
    view_script(d, &script, &[&[b], &size[..]].concat());

    let reference = |name: &str, extra: &[&str]| {
        let out = d.join(format!("render-{name}.png"));
        render(&[&[b, "-o", s(&out)], &size[..], extra].concat());
        out
    };
    let cases: Vec<(&str, Vec<&str>)> = vec![
        ("start", vec![]),
        ("diffuse", vec!["--fill", "diffuse"]),
        ("normals", vec!["--fill", "normals"]),
        ("depth", vec!["--fill", "depth"]),
        ("none", vec!["--fill", "none"]),
        ("gooch", vec![]),
        ("tone", vec!["--alpha", "0.3", "--beta", "0.65"]),
    ];
    for (name, extra) in &cases {
        let r = reference(name, extra);
        let n = differing(&d.join(format!("{name}.png")), &r);
        assert_eq!(n, 0, "{name}: {n} pixels differ from render {extra:?}");
    }
    // The drag: from the front view, 360 px to the right is the left view.
    let out = d.join("render-left.png");
    render(&[b, "-o", s(&out), "--size", "300x200", "--view", "left"]);
    let n = differing(&d.join("left.png"), &out);
    assert_eq!(
        n, 0,
        "drag 360 0: {n} pixels differ from render --view left"
    );
    // The pictures are not all alike (each key did something).
    assert!(differing(&d.join("normals.png"), &d.join("gooch.png")) > 1000);
    assert!(differing(&d.join("tone.png"), &d.join("gooch.png")) > 1000);
}

/// `]` five times is `--crease-angle 45`, on a mesh where 40° and 45° draw differently.
#[test]
fn crease_keys_match_render_crease_angle() {
    if !can_run("crease_keys_match_render_crease_angle") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // 394 creases at 40°, 223 at 45°.
    let arm = shared_mesh("rocker-arm.obj");
    let c = s(&arm);
    let size = ["--size", "320x240", "--fill", "none"];
    let shot = d.join("crease.png");
    let script = format!(
        "key ]\nkey ]\nkey ]\nkey ]\nkey ]\nwait\nscreenshot {}\nquit\n",
        s(&shot)
    );
    view_script(d, &script, &[&[c], &size[..]].concat());
    let (r40, r45) = (d.join("40.png"), d.join("45.png"));
    render(&[&[c, "-o", s(&r40), "--crease-angle", "40"], &size[..]].concat());
    render(&[&[c, "-o", s(&r45), "--crease-angle", "45"], &size[..]].concat());
    assert!(differing(&r40, &r45) > 20, "the mesh tells 40° from 45°");
    let n = differing(&shot, &r45);
    assert_eq!(n, 0, "{n} pixels differ from render --crease-angle 45");
}

/// `C` is `--contours smooth`.
#[test]
fn contour_key_matches_render_contours_smooth() {
    if !can_run("contour_key_matches_render_contours_smooth") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let bunny = shared_mesh("stanford-bunny.obj");
    let c = s(&bunny);
    let size = ["--size", "320x240", "--fill", "none"];
    let shot = d.join("smooth.png");
    let script = format!("key C\nwait\nscreenshot {}\nquit\n", s(&shot));
    view_script(d, &script, &[&[c], &size[..]].concat());
    let (mesh, smooth) = (d.join("mesh.png"), d.join("render-smooth.png"));
    render(&[&[c, "-o", s(&mesh)], &size[..]].concat());
    render(&[&[c, "-o", s(&smooth), "--contours", "smooth"], &size[..]].concat());
    assert!(
        differing(&mesh, &smooth) > 20,
        "smooth contours draw differently"
    );
    let n = differing(&shot, &smooth);
    assert_eq!(n, 0, "{n} pixels differ from render --contours smooth");
}

/// No display, a bad script line, a bad mesh: one line each, exit 1, no panic.
#[test]
fn view_errors_are_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let cube = asset("cube-unwelded.obj");
    let o = Command::new(env!("CARGO_BIN_EXE_linework"))
        .args(["view", s(&cube)])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("no display") && err.contains("xvfb-run"),
        "{err}"
    );
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");

    let script = dir.path().join("bad.txt");
    std::fs::write(&script, "key G\nwait\ntwirl 3\n").unwrap();
    let o = crate::util::linework(&["view", s(&cube), "--script", s(&script)]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("bad.txt:3: unknown command `twirl`"), "{err}");
    assert!(!err.contains("panicked"), "{err}");

    if can_run("view_errors_are_one_line") {
        let o = view(&[
            s(&dir.path().join("none.obj")),
            "--screenshot",
            s(&dir.path().join("x.png")),
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{err}");
        assert!(
            err.contains("none.obj") && err.contains("cannot read"),
            "{err}"
        );
        assert!(!dir.path().join("x.png").exists());
    }
}

/// `export` (Ctrl+S) writes STEM-N.svg and STEM-N.png and prints the `draw` and `render`
/// command lines that write the same files, after turning, zooming, panning and changing
/// line and tone options.
#[test]
fn export_prints_commands_that_reproduce_its_files() {
    if !can_run("export_prints_commands_that_reproduce_its_files") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let (out, again) = (dir.path().join("out"), dir.path().join("again"));
    std::fs::create_dir_all(&out).unwrap();
    std::fs::create_dir_all(&again).unwrap();
    let bricks = asset("bricks.obj");
    let o = view_script(
        dir.path(),
        &format!(
            "drag 50 -20\nwheel 2\npan 10 5\nkey ]\nkey D\nkey ArrowRight\nkey U\nexport {}\nexport {}\n\
             key Tab\nkey W\nkey W\ndrag 30 0\nexport {}\nquit\n",
            s(&out),
            s(&out),
            s(&out)
        ),
        &[s(&bricks), "--size", "320x240"],
    );
    let stdout = String::from_utf8_lossy(&o.stdout);
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), 6, "three exports, two commands each: {stdout}");
    // The second export takes the next number.
    assert!(out.join("bricks-2.svg").exists() && out.join("bricks-2.png").exists());
    // The first export, and the third, made in FPS mode (Tab: perspective, walked, looked).
    assert!(lines[4].contains("--perspective"), "{}", lines[4]);
    for (line, file) in [
        (lines[0], "bricks-1.svg"),
        (lines[1], "bricks-1.png"),
        (lines[4], "bricks-3.svg"),
        (lines[5], "bricks-3.png"),
    ] {
        let mut words: Vec<String> = line.split_whitespace().map(str::to_owned).collect();
        assert_eq!(words[0], "linework");
        let o_at = words.iter().position(|w| w == "-o").unwrap();
        assert_eq!(words[o_at + 1], s(&out.join(file)));
        words[o_at + 1] = s(&again.join(file)).to_owned();
        let args: Vec<&str> = words[1..].iter().map(String::as_str).collect();
        let r = crate::util::linework(&args);
        assert!(
            r.status.success(),
            "{line}: {}",
            String::from_utf8_lossy(&r.stderr)
        );
        if file.ends_with(".svg") {
            assert!(
                std::fs::read(out.join(file)).unwrap() == std::fs::read(again.join(file)).unwrap(),
                "{line}: the SVG differs from the export"
            );
        } else {
            assert_eq!(differing(&out.join(file), &again.join(file)), 0, "{line}");
        }
    }
    assert!(lines[0].contains("--hidden dashed") && lines[0].contains("--crease-angle 41"));
    assert!(lines[1].contains("--fill normals") && lines[1].contains("--zoom"));
}

/// A double click makes the surface point under the cursor the target: it moves to the
/// image centre at the same scale (what was around it before is around the centre now).
#[test]
fn double_click_centres_the_point_under_the_cursor() {
    if !can_run("double_click_centres_the_point_under_the_cursor") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let bricks = asset("bricks.obj");
    let (before, after) = (d.join("before.png"), d.join("after.png"));
    let script = format!(
        "wait\nscreenshot {}\ndoubleclick 100 120\nwait\nscreenshot {}\nquit\n",
        s(&before),
        s(&after)
    );
    view_script(
        d,
        &script,
        &[s(&bricks), "--view", "front", "--size", "300x200"],
    );
    let (a, b) = (decode_png(&before), decode_png(&after));
    let at = |p: &resvg::tiny_skia::Pixmap, x: u32, y: u32| {
        let c = p.pixel(x, y).unwrap().demultiply();
        [c.red() as i32, c.green() as i32, c.blue() as i32]
    };
    let (mut same, mut total) = (0, 0);
    for dy in 0..40 {
        for dx in 0..40 {
            let (p, q) = (at(&a, 80 + dx, 100 + dy), at(&b, 130 + dx, 80 + dy));
            total += 1;
            if p.iter().zip(&q).all(|(x, y)| (x - y).abs() <= 8) {
                same += 1;
            }
        }
    }
    assert!(
        same * 100 >= total * 97,
        "{same} of {total} pixels moved with the point"
    );
    assert!(differing(&before, &after) > 1000, "the view did change");
}
