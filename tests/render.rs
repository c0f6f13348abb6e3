//! `render`: tone-fill pixels against the formula, lines against resvg's raster of the
//! SVG from `draw`, backgrounds, and the no-adapter error. Runs on whatever adapter the
//! machine has (lavapipe in CI).

use std::path::Path;
use std::process::Command;
use std::sync::OnceLock;

use glam::DVec3;
use linework::render::{Fill, Gpu, Image, RenderOptions, ToneOptions};
use linework::shapes::{uv_sphere, Part};
use linework::{CameraOptions, LineOptions, ViewPreset};

use crate::util::{asset, linework, model, pixels_differing, require, shared_mesh};

/// The machine's GPU adapter, or `None` (after [`require`]'s one-line notice) when it
/// has none: the render tests need one (lavapipe on machines without a GPU).
fn gpu(test: &str) -> Option<&'static Gpu> {
    static GPU: OnceLock<Option<Gpu>> = OnceLock::new();
    let gpu = GPU.get_or_init(|| Gpu::new().ok()).as_ref();
    require(test, gpu.is_some(), "a GPU adapter", LAVAPIPE).then(|| gpu.unwrap())
}

/// Mesa's software Vulkan driver and its loader.
const LAVAPIPE: &str = "mesa-vulkan-drivers libvulkan1";

fn render(gpu: &Gpu, parts: &[Part], camera: &CameraOptions, options: &RenderOptions) -> Image {
    let m = model(parts);
    let cam = m.camera(camera).unwrap();
    let d = m.draw_with(&cam, &LineOptions::default());
    gpu.render(&m, &cam, Some(&d), options).unwrap().0
}

fn square() -> Part {
    let mut p = Part::new("plane");
    let v: Vec<u32> = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
        .iter()
        .map(|&(x, y)| p.vertex(DVec3::new(x, y, 0.0)))
        .collect();
    p.quad(v[0], v[1], v[2], v[3]);
    p
}

const RED: [f32; 3] = [1.0, 0.0, 0.0];

#[test]
fn plane_facing_the_camera_is_the_mid_tone_everywhere() {
    let Some(gpu) = gpu("plane_facing_the_camera_is_the_mid_tone_everywhere") else {
        return;
    };
    let front = CameraOptions {
        view: ViewPreset::Front,
        size: (200, 160),
        ..Default::default()
    };
    let paper = ToneOptions::default();
    let custom = ToneOptions {
        cool: [0.1, 0.2, 0.5],
        warm: [0.5, 0.4, 0.0],
        alpha: 0.3,
        beta: 0.5,
        base: [0.8, 0.7, 0.6],
        ..paper
    };
    for tone in [paper, custom] {
        for msaa in [1, 4] {
            let img = render(
                gpu,
                &[square()],
                &front,
                &RenderOptions {
                    tone,
                    lines: false,
                    msaa,
                    background: Some(RED),
                    ..Default::default()
                },
            );
            let want = tone.gooch(0.0).map(|c| c * 255.0);
            if tone == paper {
                assert!(
                    want.iter().all(|&c| (c - 153.0).abs() < 0.01),
                    "#999999 by default: {want:?}"
                );
            }
            let mut fill = 0;
            for y in 2..img.height - 2 {
                for x in 2..img.width - 2 {
                    // Inner pixels: not touching the background (edge pixels blend with MSAA).
                    let near_bg = (-2i32..=2).any(|d| {
                        let px = img.pixel((x as i32 + d) as u32, y);
                        let py = img.pixel(x, (y as i32 + d) as u32);
                        px == [255, 0, 0, 255] || py == [255, 0, 0, 255]
                    });
                    if near_bg {
                        continue;
                    }
                    let p = img.pixel(x, y);
                    for c in 0..3 {
                        assert!(
                            (p[c] as f32 - want[c]).abs() <= 2.0,
                            "pixel {x},{y} = {p:?}, want {want:?}"
                        );
                    }
                    fill += 1;
                }
            }
            // The fitted square fills the image minus the margin: 128 × 128 pixels.
            assert!(fill > 120 * 120, "only {fill} fill pixels");
        }
    }
}

#[test]
fn sphere_ramps_from_warm_to_cool_across_the_light() {
    let Some(gpu) = gpu("sphere_ramps_from_warm_to_cool_across_the_light") else {
        return;
    };
    let sphere = uv_sphere("s", DVec3::ZERO, 1.0, 96, 48);
    let front = CameraOptions {
        view: ViewPreset::Front,
        size: (256, 256),
        ..Default::default()
    };
    let tone = ToneOptions::default();
    let (cool, warm) = tone.cool_warm();
    for smooth in [false, true] {
        let tone = ToneOptions {
            shading: if smooth {
                linework::render::Shading::Smooth
            } else {
                Default::default()
            },
            ..tone
        };
        let img = render(
            gpu,
            std::slice::from_ref(&sphere),
            &front,
            &RenderOptions {
                tone,
                lines: false,
                background: Some(RED),
                ..Default::default()
            },
        );
        let y = img.height / 2;
        let row: Vec<[u8; 4]> = (0..img.width)
            .map(|x| img.pixel(x, y))
            .filter(|p| *p != [255, 0, 0, 255])
            .collect();
        let inner = &row[3..row.len() - 3];
        // The light is the camera's right axis: left of the centre is cool, right warm, and
        // the red channel (0.2 cool … 1.0 warm) rises monotonically from left to right.
        for w in inner.windows(2) {
            assert!(
                w[1][0] as i32 >= w[0][0] as i32 - 2,
                "smooth={smooth}: not monotone: {:?} -> {:?}",
                w[0],
                w[1]
            );
        }
        let (left, right) = (inner[0], inner[inner.len() - 1]);
        assert!(
            (left[0] as f32 - cool[0] * 255.0).abs() < 0.08 * 255.0,
            "left {left:?} vs cool {cool:?}"
        );
        assert!(
            (right[0] as f32 - warm[0] * 255.0).abs() < 0.08 * 255.0,
            "right {right:?} vs warm {warm:?}"
        );
        // Blue stays 0.6 throughout with the default colours (cool and warm share it).
        assert!(
            inner.iter().all(|p| (p[2] as i32 - 153).abs() <= 2),
            "blue channel"
        );
    }
}

#[test]
fn fill_none_and_transparent_background() {
    let Some(gpu) = gpu("fill_none_and_transparent_background") else {
        return;
    };
    let m = model(&[uv_sphere("s", DVec3::ZERO, 1.0, 32, 16)]);
    let cam = m
        .camera(&CameraOptions {
            size: (128, 128),
            ..Default::default()
        })
        .unwrap();
    let d = m.draw_with(&cam, &LineOptions::default());
    let bg = [0x33, 0x66, 0x99];
    let options = RenderOptions {
        tone: ToneOptions {
            fill: Fill::None,
            ..Default::default()
        },
        background: Some(bg.map(|c| c as f32 / 255.0)),
        ..Default::default()
    };
    let img = gpu.render(&m, &cam, Some(&d), &options).unwrap().0;
    let mut line = 0;
    for p in img.rgba.chunks(4) {
        if p[..3] == bg {
            continue;
        }
        // Only black lines blended over the background: every channel darker, same hue.
        line += 1;
        let a = 1.0 - p[2] as f32 / bg[2] as f32;
        for c in 0..3 {
            assert!(
                (p[c] as f32 - bg[c] as f32 * (1.0 - a)).abs() <= 3.0,
                "{p:?} is not a line over the background"
            );
        }
    }
    assert!(line > 200, "the silhouette is drawn: {line} pixels");
    let transparent = RenderOptions {
        background: None,
        ..RenderOptions::default()
    };
    let img = gpu.render(&m, &cam, Some(&d), &transparent).unwrap().0;
    assert_eq!(img.pixel(0, 0)[3], 0, "alpha 0 outside the model");
    assert_eq!(img.pixel(64, 64)[3], 255, "opaque fill");
}

fn decode(path: &Path) -> resvg::tiny_skia::Pixmap {
    resvg::tiny_skia::Pixmap::decode_png(&std::fs::read(path).unwrap()).unwrap()
}

/// Dark pixels (lines), dilated by one pixel.
fn dark_mask(pixmap: &resvg::tiny_skia::Pixmap) -> Vec<bool> {
    let (w, h) = (pixmap.width() as i32, pixmap.height() as i32);
    let dark: Vec<bool> = pixmap
        .pixels()
        .iter()
        .map(|p| {
            let c = p.demultiply();
            (c.red() as u32 + c.green() as u32 + c.blue() as u32) < 3 * 160 && c.alpha() > 128
        })
        .collect();
    let mut out = vec![false; dark.len()];
    for y in 0..h {
        for x in 0..w {
            out[(y * w + x) as usize] = (-1..=1).any(|dy| {
                (-1..=1).any(|dx| {
                    let (u, v) = (x + dx, y + dy);
                    u >= 0 && v >= 0 && u < w && v < h && dark[(v * w + u) as usize]
                })
            });
        }
    }
    out
}

#[test]
fn render_lines_coincide_with_the_svg() {
    if gpu("render_lines_coincide_with_the_svg").is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    for (name, extra) in [
        ("stanford-bunny.obj", vec![]),
        ("ldraw-car.obj", vec![]),
        (
            "ldraw-part-3649-split.obj",
            vec!["--view", "front", "--hidden", "dashed"],
        ),
    ] {
        let mesh = shared_mesh(name);
        let (png, svg) = (dir.path().join("r.png"), dir.path().join("d.svg"));
        let mut args = vec![
            "render",
            mesh.to_str().unwrap(),
            "-o",
            png.to_str().unwrap(),
            "--fill",
            "none",
            "--size",
            "512x512",
        ];
        args.extend(&extra);
        let o = linework(&args);
        assert!(
            o.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let mut args = vec![
            "draw",
            mesh.to_str().unwrap(),
            "-o",
            svg.to_str().unwrap(),
            "--size",
            "512x512",
        ];
        args.extend(&extra);
        assert!(linework(&args).status.success());
        let tree = usvg::Tree::from_str(
            &std::fs::read_to_string(&svg).unwrap(),
            &usvg::Options::default(),
        )
        .unwrap();
        let mut reference = resvg::tiny_skia::Pixmap::new(512, 512).unwrap();
        reference.fill(resvg::tiny_skia::Color::WHITE);
        resvg::render(&tree, Default::default(), &mut reference.as_mut());
        let (a, b) = (dark_mask(&decode(&png)), dark_mask(&reference));
        let inter = a.iter().zip(&b).filter(|(x, y)| **x && **y).count();
        let union = a.iter().zip(&b).filter(|(x, y)| **x || **y).count();
        let iou = inter as f64 / union as f64;
        eprintln!("{name}: IoU {iou:.3} over {union} pixels");
        assert!(union > 1000, "{name}: lines drawn");
        assert!(iou >= 0.8, "{name}: IoU {iou:.3}");
    }
}

#[test]
fn underlay_tone_embeds_the_fill_under_the_lines() {
    if gpu("underlay_tone_embeds_the_fill_under_the_lines").is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("u.svg");
    let bracket = asset("bracket.obj");
    let o = linework(&[
        "draw",
        bracket.to_str().unwrap(),
        "--underlay",
        "tone",
        "--size",
        "300x300",
        "-o",
        svg.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains(r#"<g id="tone""#) && text.contains("data:image/png;base64,"));
    assert!(
        text.find(r#"<g id="tone""#) < text.find(r#"<g id="silhouette""#),
        "the tone lies beneath the lines"
    );
    let tree = usvg::Tree::from_str(&text, &usvg::Options::default()).unwrap();
    let mut pixmap = resvg::tiny_skia::Pixmap::new(300, 300).unwrap();
    resvg::render(&tree, Default::default(), &mut pixmap.as_mut());
    // The top face of the plate (normal +Y, perpendicular to the light) is the mid-tone.
    let mid = pixmap
        .pixels()
        .iter()
        .filter(|p| {
            let c = p.demultiply();
            c.alpha() == 255
                && [c.red(), c.green(), c.blue()]
                    .iter()
                    .all(|&v| (v as i32 - 153).abs() <= 2)
        })
        .count();
    assert!(mid > 2000, "{mid} mid-tone pixels");
}

/// Each kind takes its own colour: two boxes passing through each other, their
/// intersection red, their outlines blue, over no fill.
#[test]
fn each_kind_has_its_colour() {
    let Some(gpu) = gpu("each_kind_has_its_colour") else {
        return;
    };
    let parts = [
        linework::shapes::cuboid("a", DVec3::ZERO, DVec3::splat(2.0)),
        linework::shapes::cuboid("b", DVec3::new(1.0, 1.0, 1.0), DVec3::new(3.0, 2.5, 1.5)),
    ];
    let mut options = RenderOptions {
        tone: ToneOptions {
            fill: Fill::None,
            ..Default::default()
        },
        ..Default::default()
    };
    options.svg.colors[linework::LineKind::Intersection as usize] = [1.0, 0.0, 0.0];
    options.svg.colors[linework::LineKind::Silhouette as usize] = [0.0, 0.0, 1.0];
    let camera = CameraOptions {
        size: (400, 400),
        ..Default::default()
    };
    let img = render(gpu, &parts, &camera, &options);
    let count = |want: [u8; 3]| {
        img.rgba
            .chunks(4)
            .filter(|p| (0..3).all(|i| (p[i] as i32 - want[i] as i32).abs() < 40))
            .count()
    };
    let (red, blue, black) = (count([255, 0, 0]), count([0, 0, 255]), count([0, 0, 0]));
    // The visible intersection is 2 units long, the outline about 20: both show, in their
    // colours; the creases stay black.
    assert!(
        red > 40 && blue > 1000 && black > 200,
        "red {red}, blue {blue}, black {black}"
    );
    options.svg.colors[linework::LineKind::Intersection as usize] = [0.0; 3];
    let plain = render(gpu, &parts, &camera, &options);
    let red_plain = plain
        .rgba
        .chunks(4)
        .filter(|p| p[0] > 215 && p[1] < 40 && p[2] < 40)
        .count();
    assert_eq!(red_plain, 0);
}

#[test]
fn no_adapter_is_a_clear_error() {
    let cube = asset("cube-unwelded.obj");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.png");
    let o = Command::new(env!("CARGO_BIN_EXE_linework"))
        .args([
            "render",
            cube.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ])
        .env("WGPU_BACKEND", "vulkan")
        .env("VK_DRIVER_FILES", "/nonexistent/icd.json")
        .env("VK_ICD_FILENAMES", "/nonexistent/icd.json")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        err.contains("no GPU adapter") && err.contains("apt-get install mesa-vulkan-drivers"),
        "{err}"
    );
    assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
    assert!(!out.exists(), "no output file");
}

#[test]
fn render_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.png");
    let o = linework(&[
        "render",
        dir.path().join("none.obj").to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("cannot read"));
    assert!(!out.exists());
    let cube = asset("cube-unwelded.obj");
    for bad in [
        vec!["--msaa", "3"],
        vec!["--fill", "wireframe"],
        vec!["--cool", "#12345"],
        vec!["--background", "blue"],
        vec!["--light", "up"],
    ] {
        let mut args = vec![
            "render",
            cube.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ];
        args.extend(&bad);
        let o = linework(&args);
        assert!(
            o.status.code() == Some(2) || o.status.code() == Some(1),
            "{bad:?}: {:?}",
            o.status
        );
        assert!(
            !String::from_utf8_lossy(&o.stderr).contains("panicked"),
            "{bad:?}"
        );
        assert!(!out.exists(), "{bad:?}");
    }
    let o = linework(&[
        "render",
        cube.to_str().unwrap(),
        "-o",
        dir.path().join("no/dir/x.png").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
}

/// The OpenGL fallback draws the same image as Vulkan (both on Mesa's llvmpipe here).
#[test]
fn gl_fallback_matches_vulkan() {
    let dir = tempfile::tempdir().unwrap();
    let car = shared_mesh("ldraw-car.obj");
    let mut images = Vec::new();
    for backend in ["vulkan", "gl"] {
        let out = dir.path().join(format!("{backend}.png"));
        let o = Command::new(env!("CARGO_BIN_EXE_linework"))
            .args([
                "render",
                car.to_str().unwrap(),
                "-o",
                out.to_str().unwrap(),
                "--size",
                "256x256",
                "--timings",
            ])
            .env("WGPU_BACKEND", backend)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        let (what, package) = match backend {
            "gl" => (
                "an OpenGL (EGL) adapter",
                "libegl1 libegl-mesa0 libgl1-mesa-dri",
            ),
            _ => ("a Vulkan adapter", LAVAPIPE),
        };
        if !require(
            "gl_fallback_matches_vulkan",
            !err.contains("no GPU adapter"),
            what,
            package,
        ) {
            return;
        }
        assert!(o.status.success(), "{backend}: {err}");
        let expect = if backend == "gl" { "(Gl)" } else { "(Vulkan)" };
        assert!(err.contains(expect), "{backend} adapter: {err}");
        images.push(decode(&out));
    }
    let (a, b) = (&images[0], &images[1]);
    let close = a.pixels().len() - pixels_differing(a, b, 8);
    let share = close as f64 / a.pixels().len() as f64;
    assert!(share > 0.98, "only {:.1}% of pixels agree", share * 100.0);
}

/// `render` draws several views from one prepared model; each PNG matches the
/// single-view render.
#[test]
fn render_several_views_match_single_views() {
    if gpu("render_several_views_match_single_views").is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let bricks = asset("bricks.obj");
    let b = bricks.to_str().unwrap();
    let template = dir.path().join("r-{view}.png");
    let o = linework(&[
        "render",
        b,
        "--view",
        "front,top",
        "--size",
        "200x150",
        "-o",
        template.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for view in ["front", "top"] {
        let single = dir.path().join(format!("single-{view}.png"));
        let args = [
            "render",
            b,
            "--view",
            view,
            "--size",
            "200x150",
            "-o",
            single.to_str().unwrap(),
        ];
        assert!(linework(&args).status.success());
        let (a, b) = (
            decode(&dir.path().join(format!("r-{view}.png"))),
            decode(&single),
        );
        let far = pixels_differing(&a, &b, 2);
        assert_eq!(far, 0, "{view}: {far} pixels differ");
    }
    let o = linework(&["render", b, "--view", "front,top", "-o", "x.png"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn each_material_colours_its_faces_by_the_gooch_formula() {
    let Some(gpu) = gpu("each_material_colours_its_faces_by_the_gooch_formula") else {
        return;
    };
    let m = linework::Model::open(&asset("cube-colors.obj"), &Default::default()).unwrap();
    assert!(m.mesh.warnings.is_empty(), "{:?}", m.mesh.warnings);
    let cam = m
        .camera(&CameraOptions {
            size: (240, 240),
            ..Default::default()
        })
        .unwrap();
    let red = [0.8, 0.1, 0.1];
    let blue = [0.1, 0.3, 0.9];
    for (material_colors, front_kd, right_kd) in [(true, red, blue), (false, [1.0; 3], [1.0; 3])] {
        let tone = ToneOptions {
            material_colors,
            ..ToneOptions::default()
        };
        let options = RenderOptions {
            tone,
            lines: false,
            msaa: 1,
            ..Default::default()
        };
        let img = gpu.render(&m, &cam, None, &options).unwrap().0;
        // The centre of each visible face (front +Z, top +Y, right +X; red, red, blue).
        for (n, kd) in [
            (glam::Vec3::Z, front_kd),
            (glam::Vec3::Y, front_kd),
            (glam::Vec3::X, right_kd),
        ] {
            let (p, _) = cam.project(n * 1.0);
            let px = img.pixel(p.x as u32, p.y as u32);
            let (cool, warm) = tone.cool_warm_for(kd);
            let t = (1.0 + cam.right.dot(n)) * 0.5;
            for c in 0..3 {
                let want = (t * warm[c] + (1.0 - t) * cool[c]).clamp(0.0, 1.0) * 255.0;
                assert!(
                    (px[c] as f32 - want).abs() <= 2.0,
                    "face {n} with colours {material_colors}: {px:?}, want {want} in channel {c}"
                );
            }
        }
    }
}

/// The LDraw car rendered in its LDraw colours: at sample faces, each the surface seen at
/// its centroid's pixel and wide enough there (4 px from its sides), the pixel is the
/// Gooch tone of the brick's colour for that face's normal (turned toward the eye), within
/// 2/255 a channel; the samples (99 faces at 480 px) cover at least 4 of its colours.
#[test]
fn ldraw_bricks_are_toned_in_their_colours() {
    let Some(gpu) = gpu("ldraw_bricks_are_toned_in_their_colours") else {
        return;
    };
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/ldraw/car.mpd");
    let m = linework::Model::open(&path, &Default::default()).unwrap();
    let cam = m
        .camera(&CameraOptions {
            size: (480, 480),
            ..Default::default()
        })
        .unwrap();
    let tone = ToneOptions {
        material_colors: true,
        ..ToneOptions::default()
    };
    let options = RenderOptions {
        tone,
        lines: false,
        msaa: 1,
        ..Default::default()
    };
    let img = gpu.render(&m, &cam, None, &options).unwrap().0;
    let (mut sampled, mut colours) = (0, Vec::new());
    for (f, tri) in m.topology.triangles.iter().enumerate() {
        let corners = tri.map(|v| m.mesh.positions[v as usize]);
        let px = corners.map(|p| cam.project(p).0);
        // The inscribed circle's radius of the image triangle.
        let area = ((px[1] - px[0]).perp_dot(px[2] - px[0]) * 0.5).abs();
        let perimeter: f32 = (0..3).map(|k| px[k].distance(px[(k + 1) % 3])).sum();
        if area / (perimeter * 0.5) < 4.0 {
            continue;
        }
        let centroid = (corners[0] + corners[1] + corners[2]) / 3.0;
        if !m.is_visible(&cam, centroid, &[f as u32]) {
            continue;
        }
        let Some(kd) = m.mesh.material_colors[m.mesh.triangle_materials[f] as usize] else {
            continue;
        };
        let mut n = m.topology.normals[f];
        if !cam.is_front_facing(n, centroid) {
            n = -n;
        }
        let (cool, warm) = tone.cool_warm_for(kd);
        let t = (1.0 + cam.right.dot(n)) * 0.5;
        let c = (px[0] + px[1] + px[2]) / 3.0;
        let got = img.pixel(c.x as u32, c.y as u32);
        for k in 0..3 {
            let want = (t * warm[k] + (1.0 - t) * cool[k]).clamp(0.0, 1.0) * 255.0;
            assert!(
                (got[k] as f32 - want).abs() <= 2.0,
                "face {f} of {}: {got:?}, want {want} in channel {k}",
                m.mesh.objects[m.mesh.triangle_objects[f] as usize]
            );
        }
        sampled += 1;
        if !colours.contains(&kd.map(f32::to_bits)) {
            colours.push(kd.map(f32::to_bits));
        }
    }
    assert!(
        sampled >= 20 && colours.len() >= 4,
        "{sampled} faces, {} colours",
        colours.len()
    );
}

/// `steps --tone`: a fill beneath each SVG page's model, of the parts built by its step
/// only, so that it covers more of the page as the model grows (the pixels the fill
/// changes, against the same page without it: more at the car's last step than at its
/// first, and some at each); in a PDF an image beneath each page, with its alpha as a
/// soft mask.
#[test]
fn steps_tone_fills_the_parts_built_so_far() {
    if gpu("steps_tone_fills_the_parts_built_so_far").is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let car = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/ldraw/car.mpd");
    let car = car.to_str().unwrap();
    let raster = |name: &str| {
        let text = std::fs::read_to_string(dir.path().join(name)).unwrap();
        let tree = usvg::Tree::from_str(&text, &usvg::Options::default()).unwrap();
        let size = tree.size().to_int_size();
        let mut pixmap = resvg::tiny_skia::Pixmap::new(size.width(), size.height()).unwrap();
        resvg::render(&tree, Default::default(), &mut pixmap.as_mut());
        (text, pixmap)
    };
    for (tone, pattern) in [(true, "t-{n}.svg"), (false, "p-{n}.svg")] {
        let out = dir.path().join(pattern);
        let mut args = vec!["steps", car, "-o", out.to_str().unwrap(), "--no-cover"];
        if tone {
            args.push("--tone");
        }
        let o = linework(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let mut changed = Vec::new();
    for k in [1, 8] {
        let (text, with) = raster(&format!("t-{k}.svg"));
        assert!(text.find(r#"<g id="tone""#) < text.find(r#"<g id="built""#));
        let (_, without) = raster(&format!("p-{k}.svg"));
        changed.push(pixels_differing(&with, &without, 8));
    }
    assert!(
        changed[0] > 1000 && changed[1] > 2 * changed[0],
        "{changed:?}"
    );
    // The PDF: each page's tone an image with its alpha as a soft mask; rasterised, the
    // last step's page changes as the SVG's does.
    let (tone_pdf, plain_pdf) = (dir.path().join("t.pdf"), dir.path().join("p.pdf"));
    for (pdf, tone) in [(&tone_pdf, true), (&plain_pdf, false)] {
        let mut args = vec!["steps", car, "-o", pdf.to_str().unwrap()];
        if tone {
            args.push("--tone");
        }
        let o = linework(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let text = String::from_utf8_lossy(&std::fs::read(&tone_pdf).unwrap()).into_owned();
    assert_eq!(
        text.matches("/Subtype /Image").count(),
        2 * 9,
        "a cover and 8 steps"
    );
    assert_eq!(text.matches("/SMask").count(), 9);
    if !crate::util::require_program(
        "steps_tone_fills_the_parts_built_so_far",
        "pdftoppm",
        "poppler-utils",
    ) {
        return;
    }
    let page = |pdf: &std::path::Path, stem: &str| {
        let out = dir.path().join(stem);
        let o = std::process::Command::new("pdftoppm")
            .args(["-png", "-r", "48", "-f", "9", "-l", "9"])
            .arg(pdf)
            .arg(&out)
            .output()
            .unwrap();
        assert!(o.status.success());
        let name = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().path())
            .find(|p| {
                p.file_name().unwrap().to_string_lossy().starts_with(stem)
                    && p.extension().is_some_and(|e| e == "png")
            })
            .unwrap();
        crate::util::decode_png(&name)
    };
    let (with, without) = (page(&tone_pdf, "tone-page"), page(&plain_pdf, "plain-page"));
    assert!(pixels_differing(&with, &without, 8) > 1000);
}

/// Which pixels of a `w` × `h` image the projected triangles of `m` cover (at their
/// centres).
fn covered(m: &linework::Model, cam: &linework::Camera) -> Vec<bool> {
    let (w, h) = (cam.width as usize, cam.height as usize);
    let mut inside = vec![false; w * h];
    for t in &m.topology.triangles {
        let p = t.map(|v| cam.project(m.mesh.positions[v as usize]).0);
        let area = (p[1] - p[0]).perp_dot(p[2] - p[0]);
        if area.abs() < 1e-9 {
            continue;
        }
        let (lo, hi) = (p[0].min(p[1]).min(p[2]), p[0].max(p[1]).max(p[2]));
        for y in lo.y.max(0.0) as usize..(hi.y.ceil() as usize).min(h) {
            for x in lo.x.max(0.0) as usize..(hi.x.ceil() as usize).min(w) {
                let c = glam::Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
                let b = [0, 1, 2].map(|k| (p[(k + 1) % 3] - p[k]).perp_dot(c - p[k]) / area);
                inside[y * w + x] |= b.iter().all(|&b| b >= 0.0);
            }
        }
    }
    inside
}

#[test]
fn at_a_feature_size_the_fill_is_the_smoothed_surface() {
    let Some(gpu) = gpu("at_a_feature_size_the_fill_is_the_smoothed_surface") else {
        return;
    };
    let m = linework::Model::open(
        &shared_mesh("stanford-bunny.obj"),
        &linework::WeldOptions::default(),
    )
    .unwrap();
    let cam = m.camera(&CameraOptions::default()).unwrap();
    let lines = LineOptions {
        feature_size: linework::model::FeatureSize::Pixels(16.0),
        ..Default::default()
    };
    let surface = m.feature_surface(&cam, &lines).unwrap();
    let options = RenderOptions {
        background: None,
        lines: false,
        msaa: 1,
        ..RenderOptions::default()
    };
    // What `render --feature-size` fills: the smoothed surface, pixel for pixel where
    // its triangles cover the pixel centres, and visibly not the mesh as it is.
    let img = gpu.render(&surface.model, &cam, None, &options).unwrap().0;
    let alpha: Vec<bool> = img.rgba.chunks(4).map(|p| p[3] > 127).collect();
    let differ = |mask: &[bool]| alpha.iter().zip(mask).filter(|(a, b)| a != b).count();
    let (smoothed, as_is) = (
        differ(&covered(&surface.model, &cam)),
        differ(&covered(&m, &cam)),
    );
    eprintln!(
        "fill against the smoothed surface: {smoothed} pixels differ, against the mesh: {as_is}"
    );
    assert!(smoothed * 5 < as_is, "{smoothed} against {as_is}");
    assert!(m.feature_surface(&cam, &LineOptions::default()).is_none());
}
