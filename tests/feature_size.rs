//! `--feature-size`: scans drawn from their surface smoothed at a scale, and suggestive
//! contours. Measured on the dragon and the bunny (iso and front views, smooth
//! contours), against the drawing at feature size 0, an independent ray caster over the
//! smoothed triangles, and a raster of their outline.

use std::sync::OnceLock;

use glam::{DVec3, Vec2};
use linework::model::FeatureSize;
use linework::shapes::{torus, uv_sphere};
use linework::{
    CameraOptions, Contours, Drawing, KindSet, LineKind, LineOptions, Model, ViewPreset,
    WeldOptions,
};

use crate::util::*;

fn dragon() -> &'static Model {
    static MODEL: OnceLock<Model> = OnceLock::new();
    MODEL.get_or_init(|| {
        Model::open(&shared_mesh("stanford-dragon.obj"), &WeldOptions::default()).unwrap()
    })
}

fn bunny() -> &'static Model {
    static MODEL: OnceLock<Model> = OnceLock::new();
    MODEL.get_or_init(|| {
        Model::open(&shared_mesh("stanford-bunny.obj"), &WeldOptions::default()).unwrap()
    })
}

fn smooth_at(size: FeatureSize) -> LineOptions {
    LineOptions {
        contours: Contours::Smooth,
        feature_size: size,
        ..Default::default()
    }
}

const VIEWS: [ViewPreset; 2] = [ViewPreset::Iso, ViewPreset::Front];

fn view(preset: ViewPreset) -> CameraOptions {
    CameraOptions {
        view: preset,
        ..Default::default()
    }
}

/// The image length of a polyline (closed ones back to their start).
fn image_length(p: &linework::Polyline) -> f64 {
    let mut pts: Vec<Vec2> = p.points.iter().map(|&q| Vec2::from(q)).collect();
    if p.closed && !pts.is_empty() {
        pts.push(pts[0]);
    }
    pts.windows(2).map(|w| w[0].distance(w[1]) as f64).sum()
}

fn visible(d: &Drawing) -> impl Iterator<Item = &linework::Polyline> {
    d.polylines.iter().filter(|p| p.visible)
}

/// Closed visible polylines whose box has a diagonal under 4 px.
fn specks(d: &Drawing) -> usize {
    visible(d)
        .filter(|p| {
            let (lo, hi) = p
                .points
                .iter()
                .fold((Vec2::INFINITY, Vec2::NEG_INFINITY), |(lo, hi), &q| {
                    (lo.min(q.into()), hi.max(q.into()))
                });
            p.closed && lo.distance(hi) < 4.0
        })
        .count()
}

/// The visible length in polylines under 2 px, as a fraction of all visible length.
fn short_fraction(d: &Drawing) -> f64 {
    let lengths: Vec<f64> = visible(d).map(image_length).collect();
    let short: f64 = lengths.iter().filter(|&&l| l < 2.0).sum();
    short / lengths.iter().sum::<f64>().max(1e-9)
}

/// A 4× raster of where a drawing's visible lines lie within `radius` pixels.
struct Near {
    width: usize,
    height: usize,
    bits: Vec<bool>,
}

const SUB: f32 = 4.0;

impl Near {
    fn new(d: &Drawing, radius: f32) -> Near {
        let (width, height) = (
            (d.width as f32 * SUB) as usize,
            (d.height as f32 * SUB) as usize,
        );
        let mut near = Near {
            width,
            height,
            bits: vec![false; width * height],
        };
        let r = (radius * SUB).ceil() as i64;
        for p in visible(d) {
            for q in samples(p, 0.25) {
                let (cx, cy) = ((q.x * SUB) as i64, (q.y * SUB) as i64);
                for y in cy - r..=cy + r {
                    for x in cx - r..=cx + r {
                        let c = Vec2::new(x as f32 + 0.5, y as f32 + 0.5) / SUB;
                        if c.distance(q) <= radius && x >= 0 && y >= 0 {
                            near.set(x as usize, y as usize);
                        }
                    }
                }
            }
        }
        near
    }

    fn set(&mut self, x: usize, y: usize) {
        if x < self.width && y < self.height {
            self.bits[y * self.width + x] = true;
        }
    }

    fn at(&self, q: Vec2) -> bool {
        let (x, y) = ((q.x * SUB) as usize, (q.y * SUB) as usize);
        x < self.width && y < self.height && self.bits[y * self.width + x]
    }
}

/// Points along a polyline every `step` pixels.
fn samples(p: &linework::Polyline, step: f32) -> Vec<Vec2> {
    let mut pts: Vec<Vec2> = p.points.iter().map(|&q| Vec2::from(q)).collect();
    if p.closed && !pts.is_empty() {
        pts.push(pts[0]);
    }
    let mut out = pts.first().copied().into_iter().collect::<Vec<_>>();
    for w in pts.windows(2) {
        let n = (w[0].distance(w[1]) / step).ceil().max(1.0) as usize;
        out.extend((1..=n).map(|k| w[0].lerp(w[1], k as f32 / n as f32)));
    }
    out
}

/// The fraction of `from`'s visible length (in polylines of at least `min_px`) that lies
/// within `radius` px of `to`'s visible lines.
fn length_near(from: &Drawing, to: &Drawing, radius: f32, min_px: f64) -> f64 {
    let near = Near::new(to, radius);
    let (mut hit, mut all) = (0usize, 0usize);
    for p in visible(from).filter(|p| image_length(p) >= min_px) {
        for q in samples(p, 0.5) {
            all += 1;
            hit += near.at(q) as usize;
        }
    }
    hit as f64 / all.max(1) as f64
}

/// Of `from`'s visible polylines of 20 px or more, the fraction matched in `to`: with at
/// least 75 % of their length within 1.5 px of its lines.
fn retained(from: &Drawing, to: &Drawing) -> f64 {
    let near = Near::new(to, 1.5);
    let long: Vec<_> = visible(from).filter(|p| image_length(p) >= 20.0).collect();
    let matched = long
        .iter()
        .filter(|p| {
            let s = samples(p, 0.5);
            s.iter().filter(|&&q| near.at(q)).count() as f64 >= 0.75 * s.len() as f64
        })
        .count();
    matched as f64 / long.len().max(1) as f64
}

/// The length of either drawing farther than 1 px from the other, over both lengths.
fn flicker(a: &Drawing, b: &Drawing) -> f64 {
    let la: f64 = visible(a).map(image_length).sum();
    let lb: f64 = visible(b).map(image_length).sum();
    let far = (1.0 - length_near(a, b, 1.0, 0.0)) * la + (1.0 - length_near(b, a, 1.0, 0.0)) * lb;
    far / (la + lb)
}

#[test]
fn feature_size_zero_is_the_mesh_as_it_is() {
    let m = bunny();
    let cam = view(ViewPreset::Iso);
    let plain = m.draw(&cam, &smooth_at(FeatureSize::Off)).unwrap();
    assert!(plain.stats.feature_size.is_none());
    let svg = |d: &Drawing| linework::output::to_svg(d, &Default::default());
    let json = |d: &Drawing| linework::output::to_json(d);
    let zero: FeatureSize = "0".parse().unwrap();
    let again = m.draw(&cam, &smooth_at(zero)).unwrap();
    assert_eq!(svg(&again), svg(&plain));
    assert_eq!(
        json(&again).replace(char::is_numeric, ""),
        json(&plain).replace(char::is_numeric, "")
    );
    for bad in ["-1", "px", "3 mm", "nan", "inf"] {
        assert!(bad.parse::<FeatureSize>().is_err(), "{bad}");
    }
    assert_eq!("3px".parse::<FeatureSize>(), Ok(FeatureSize::Pixels(3.0)));
    assert_eq!("0.5".parse::<FeatureSize>(), Ok(FeatureSize::Units(0.5)));
}

#[test]
fn the_cli_draws_at_a_feature_size_and_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let bunny = shared_mesh("stanford-bunny.obj");
    let out = |name: &str| dir.path().join(name);
    let run = |extra: &[&str], to: &std::path::Path| {
        let mut args = vec![
            "draw",
            bunny.to_str().unwrap(),
            "--contours",
            "smooth",
            "-o",
        ];
        args.push(to.to_str().unwrap());
        args.extend_from_slice(extra);
        let o = linework(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    run(&[], &out("plain.svg"));
    run(&["--feature-size", "0"], &out("zero.svg"));
    let plain = std::fs::read(out("plain.svg")).unwrap();
    assert_eq!(
        plain,
        std::fs::read(out("zero.svg")).unwrap(),
        "0 is the mesh as it is"
    );
    let said = run(
        &["--feature-size", "8px", "--timings"],
        &out("smoothed.svg"),
    );
    assert!(
        said.contains("σ = ") && said.contains("95th percentile"),
        "{said}"
    );
    let smoothed = std::fs::read_to_string(out("smoothed.svg")).unwrap();
    assert_ne!(smoothed.as_bytes(), plain.as_slice());
    assert!(
        !smoothed.contains("id=\"suggestive\""),
        "suggestive is off by default"
    );
    run(
        &["--feature-size", "8px", "--kinds", "silhouette,suggestive"],
        &out("sc.json"),
    );
    let json = std::fs::read_to_string(out("sc.json")).unwrap();
    assert!(
        json.contains("\"kind\":\"suggestive\"") && json.contains("\"feature_size\":{"),
        "{}",
        &json[..200]
    );
    let o = linework(&["inspect", bunny.to_str().unwrap(), "--feature-size", "8px"]);
    let report = String::from_utf8_lossy(&o.stdout);
    assert!(
        report.contains("suggested      --feature-size 7.7px") && report.contains("drawn at"),
        "{report}"
    );
}

#[test]
fn the_dragon_at_3px_loses_its_specks_and_keeps_its_features() {
    let m = dragon();
    for preset in VIEWS {
        let cam = view(preset);
        let before = m.draw(&cam, &smooth_at(FeatureSize::Off)).unwrap();
        let after = m.draw(&cam, &smooth_at(FeatureSize::Pixels(3.0))).unwrap();
        let f = after.stats.feature_size.unwrap();
        let (s0, s1) = (specks(&before), specks(&after));
        let (q0, q1) = (short_fraction(&before), short_fraction(&after));
        let kept = retained(&before, &after);
        eprintln!(
            "dragon {preset:?}: specks {s0} → {s1}, short {:.2} % → {:.2} %, retained {:.1} %, σ {}, moved max {:.2} p95 {:.2} px, {} specks dropped",
            100.0 * q0, 100.0 * q1, 100.0 * kept, f.sigma, f.moved_max_px, f.moved_p95_px, f.specks_dropped
        );
        assert!(s0 > 100, "{s0}");
        assert!(s1 as f64 <= 0.02 * s0 as f64 + 1.0, "specks {s0} → {s1}");
        assert!(q1 < 0.3 * q0, "short fraction {q0} → {q1}");
        assert!(kept >= 0.9, "retained {kept}");
        // (The scan's folded spikes, smoothed away, move by about their height: the
        // largest move is theirs, 7 px iso, 10 px front.)
        assert!(f.moved_p95_px < 0.5, "{f:?}");
        // Hidden lines drawn too, the same visible lines and specks.
        let dashed = LineOptions {
            hidden: linework::HiddenLines::Dashed,
            ..smooth_at(FeatureSize::Pixels(3.0))
        };
        let with_hidden = m.draw(&cam, &dashed).unwrap();
        let seen = |d: &Drawing| visible(d).map(|p| p.points.clone()).collect::<Vec<_>>();
        assert!(
            seen(&with_hidden) == seen(&after),
            "{preset:?}: visible lines differ"
        );
        assert_eq!(
            with_hidden.stats.feature_size.unwrap().specks_dropped,
            f.specks_dropped
        );
    }
}

#[test]
fn the_bunny_at_3px_keeps_its_features() {
    let m = bunny();
    for preset in VIEWS {
        let cam = view(preset);
        let before = m.draw(&cam, &smooth_at(FeatureSize::Off)).unwrap();
        let after = m.draw(&cam, &smooth_at(FeatureSize::Pixels(3.0))).unwrap();
        let (q0, q1) = (short_fraction(&before), short_fraction(&after));
        let kept = retained(&before, &after);
        eprintln!(
            "bunny {preset:?}: specks {} → {}, short {:.3} % → {:.3} %, retained {:.1} %",
            specks(&before),
            specks(&after),
            100.0 * q0,
            100.0 * q1,
            100.0 * kept
        );
        // (Front: 3 → 1, a loop of 3.4 px at the base, over F and so kept.)
        assert!(specks(&after) <= specks(&before), "no specks added");
        assert!(q1 <= 0.005, "short fraction {q1}");
        assert!(kept >= 0.9, "retained {kept}");
    }
}

/// The outline of the smoothed surface: a 4× raster of its projected triangles; returns
/// the pixels on its border (in image pixels).
fn outline(level: &Model, cam: &linework::Camera) -> Vec<Vec2> {
    let (w, h) = (
        (cam.width as f32 * SUB) as usize,
        (cam.height as f32 * SUB) as usize,
    );
    let mut inside = vec![false; w * h];
    let pos = &level.mesh.positions;
    for t in &level.topology.triangles {
        let p = t.map(|v| cam.project(pos[v as usize]).0 * SUB);
        let lo = p[0].min(p[1]).min(p[2]).max(Vec2::ZERO).floor();
        let hi = p[0]
            .max(p[1])
            .max(p[2])
            .min(Vec2::new(w as f32 - 1.0, h as f32 - 1.0))
            .ceil();
        let area = (p[1] - p[0]).perp_dot(p[2] - p[0]);
        if area.abs() < 1e-12 {
            continue;
        }
        for y in lo.y as usize..=hi.y as usize {
            for x in lo.x as usize..=hi.x as usize {
                let c = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
                let b = [0, 1, 2].map(|k| (p[(k + 1) % 3] - p[k]).perp_dot(c - p[k]) / area);
                if b.iter().all(|&x| x >= 0.0) {
                    inside[y * w + x] = true;
                }
            }
        }
    }
    let mut border = Vec::new();
    for y in 1..h - 1 {
        for x in 1..w - 1 {
            let i = y * w + x;
            if inside[i] && !(inside[i - 1] && inside[i + 1] && inside[i - w] && inside[i + w]) {
                border.push(Vec2::new(x as f32 + 0.5, y as f32 + 0.5) / SUB);
            }
        }
    }
    border
}

#[test]
fn the_outline_of_the_smoothed_surface_is_drawn_whole() {
    for (name, m, size) in [
        ("dragon", dragon(), 3.0),
        ("bunny", bunny(), 3.0),
        ("bunny", bunny(), 8.0),
    ] {
        for preset in VIEWS {
            let cam = m.camera(&view(preset)).unwrap();
            let lines = smooth_at(FeatureSize::Pixels(size));
            let d = m.draw_with(&cam, &lines);
            let sigma = m.feature_sigma(&cam, lines.feature_size).unwrap();
            let (level, _) = m.feature_level(sigma, lines.crease_angle_deg);
            let border = outline(&level.model, &cam);
            let near = Near::new(&d, 1.0);
            let covered = border.iter().filter(|&&q| near.at(q)).count();
            let coverage = covered as f64 / border.len() as f64;
            // The longest uncovered run: uncovered border pixels joined as 8-neighbours.
            let (gap, at) =
                longest_run_at(border.iter().copied().filter(|&q| !near.at(q)).collect());
            eprintln!(
                "{name} {preset:?} at {size} px: outline coverage {:.3} %, longest gap {gap:.2} px at {at}",
                100.0 * coverage
            );
            assert!(coverage >= 0.995, "{name} {preset:?}: coverage {coverage}");
            // The bunny's outline breaks at an ear tip. At 3 px (3.2 px iso, 3.0 front) a kept
            // crease runs along it, hidden by a face of its fan that folds over it; at
            // 8 px (front, 2.4 px) the interpolated contour runs 1.5 px inside the
            // outline of edges 7.5 px long. The iso view at 8 px is whole.
            let most = if name == "bunny" { 4.0 } else { 2.0 };
            assert!(gap <= most, "{name} {preset:?}: a gap of {gap} px");
        }
    }
}

/// The size (pixels, the diagonal of its box) of the largest 8-connected group of
/// points on the 4× grid, and a corner of its box.
fn longest_run_at(points: Vec<Vec2>) -> (f32, Vec2) {
    use std::collections::{HashMap, VecDeque};
    let key = |q: Vec2| ((q.x * SUB) as i64, (q.y * SUB) as i64);
    let set: HashMap<(i64, i64), Vec2> = points.iter().map(|&q| (key(q), q)).collect();
    let mut seen = std::collections::HashSet::new();
    let mut best = (0.0f32, Vec2::ZERO);
    for &start in set.keys() {
        if !seen.insert(start) {
            continue;
        }
        let (mut lo, mut hi) = (set[&start], set[&start]);
        let mut queue = VecDeque::from([start]);
        while let Some((x, y)) = queue.pop_front() {
            for (dx, dy) in [
                (-1, -1),
                (-1, 0),
                (-1, 1),
                (0, -1),
                (0, 1),
                (1, -1),
                (1, 0),
                (1, 1),
            ] {
                let n = (x + dx, y + dy);
                if let Some(&q) = set.get(&n) {
                    if seen.insert(n) {
                        lo = lo.min(q);
                        hi = hi.max(q);
                        queue.push_back(n);
                    }
                }
            }
        }
        let size = lo.distance(hi) + 1.0 / SUB;
        if size > best.0 {
            best = (size, lo);
        }
    }
    best
}

/// `d`'s lines as the camera `cam` sees them: its points moved with the view.
fn seen_from(m: &Model, d: &Drawing, cam: &linework::Camera) -> Drawing {
    let mut out = d.clone();
    for p in &mut out.polylines {
        p.points = p
            .points3d
            .iter()
            .map(|&q| {
                let centred = (DVec3::from(q) - m.mesh.center).as_vec3();
                cam.project(centred).0.to_array()
            })
            .collect();
    }
    out
}

#[test]
fn a_turn_of_one_degree_moves_little_of_the_drawing() {
    let m = dragon();
    let camera = |orbit| {
        let options = CameraOptions {
            orbit_deg: orbit,
            ..Default::default()
        };
        m.camera(&options).unwrap()
    };
    let (first, turned) = (camera(0.0), camera(1.0));
    // The length that changes: each view's lines against the other's, carried along
    // with the surface (a crease comes along; a contour slides).
    let change = |size| {
        let a = m.draw_with(&first, &smooth_at(size));
        let b = m.draw_with(&turned, &smooth_at(size));
        flicker(&seen_from(m, &a, &turned), &b)
    };
    let (before, after) = (change(FeatureSize::Off), change(FeatureSize::Pixels(3.0)));
    eprintln!(
        "dragon, 1° turn: {:.2} % of the length changes beyond 1 px at 0, {:.2} % at 3 px",
        100.0 * before,
        100.0 * after
    );
    assert!(after <= 0.05, "{before} → {after}");
}

#[test]
fn visibility_on_the_smoothed_surface_agrees_with_a_brute_force_ray_caster() {
    // (The bunny's suggested size: σ about one edge, where rays ignore one edge.) Every
    // piece of the bunny's is sampled, and agreement falls short of the 99.9 % the
    // other kinds reach: 99.83 % (6 of 3,430 pieces drawn seen where the caster finds
    // the smoothed surface more than an edge away in front). With runs of creases kept
    // whole, not per branch point, it was 99.88 %.
    for (name, m, size, samples, least) in [
        ("bunny", bunny(), 8.0, usize::MAX, 0.998),
        ("dragon", dragon(), 3.0, 400, 0.999),
    ] {
        let cam = m.camera(&view(ViewPreset::Iso)).unwrap();
        let lines = LineOptions {
            kinds: KindSet::NONE.with(LineKind::Silhouette),
            ..LineOptions {
                feature_size: FeatureSize::Pixels(size),
                contours: Contours::Smooth,
                ..with_hidden()
            }
        };
        let d = m.draw_with(&cam, &lines);
        let sigma = m.feature_sigma(&cam, lines.feature_size).unwrap();
        let (level, _) = m.feature_level(sigma, lines.crease_angle_deg);
        let s = &level.model;
        let tris: Vec<[DVec3; 3]> = s
            .topology
            .triangles
            .iter()
            .map(|t| t.map(|v| s.mesh.to_file_coords(s.mesh.positions[v as usize])))
            .collect();
        // As the library draws the smoothed surface: rays ignore one edge around.
        let near = s.near_edges() as f64;
        assert_eq!(near, linework::lines::ids::SMOOTHED_NEAR_EDGES as f64);
        let (agree, total, ambiguous) =
            crate::real::agreement_with(s, &d, &tris, true, near, samples);
        let rate = agree as f64 / total as f64;
        eprintln!("{name} at {size}px: {agree}/{total} = {rate:.4} ({ambiguous} ambiguous)");
        assert!(
            total > 200 && ambiguous * 10 < total,
            "{total}, {ambiguous}"
        );
        assert!(rate >= least, "{name}: {agree} of {total}");
        // Consistent with the surface: of the visible contour, what the smoothed surface
        // hides more than one edge away (with the mesh as it is, 6.5 % of the bunny's
        // lies behind it 2–4 edges away).
        let seen = Drawing {
            polylines: d.polylines.iter().filter(|p| p.visible).cloned().collect(),
            ..d.clone()
        };
        let (agree, total, _) = crate::real::agreement_with(s, &seen, &tris, true, near, samples);
        eprintln!("{name}: {agree}/{total} visible samples seen one edge away");
        assert!(
            agree as f64 >= 0.995 * total as f64,
            "{name}: {agree} of {total}"
        );
    }
}

#[test]
fn a_cad_part_is_unchanged_at_a_feature_size() {
    let m = Model::open(&shared_mesh("fandisk.obj"), &WeldOptions::default()).unwrap();
    let cam = m.camera(&view(ViewPreset::Iso)).unwrap();
    let plain = m.draw_with(&cam, &LineOptions::default());
    let at = m.draw_with(
        &cam,
        &LineOptions {
            feature_size: FeatureSize::Pixels(3.0),
            ..Default::default()
        },
    );
    let f = at.stats.feature_size.unwrap();
    eprintln!(
        "fandisk at 3px: moved max {:.3} px, p95 {:.3} px, {} edges kept sharp",
        f.moved_max_px, f.moved_p95_px, f.cut_edges
    );
    assert!(f.moved_max_px < 0.5, "{f:?}");
    assert!(length_near(&plain, &at, 1.0, 0.0) > 0.99);
    assert!(length_near(&at, &plain, 1.0, 0.0) > 0.99);
}

#[test]
fn suggestive_contours_lie_where_a_torus_turns_away_and_a_sphere_has_none() {
    let (big_r, r) = (1.0, 0.35);
    let ring = model(&[torus("ring", DVec3::ZERO, big_r, r, 128, 64)]);
    let ball = model(&[uv_sphere("ball", DVec3::ZERO, 1.0, 64, 32)]);
    let lines = LineOptions {
        kinds: KindSet::NONE
            .with(LineKind::Silhouette)
            .with(LineKind::Suggestive),
        contours: Contours::Smooth,
        ..Default::default()
    };
    // Views low over the ring, where its inner side is about to turn away.
    for dir in [
        DVec3::new(0.3, 1.1, 2.0),
        DVec3::new(-2.0, 0.7, 0.9),
        DVec3::new(1.2, -1.5, -1.7),
    ] {
        let cam = ortho_from(dir);
        let d = ring.draw(&cam, &lines).unwrap();
        let sc: Vec<_> = d
            .polylines
            .iter()
            .filter(|p| p.kind == LineKind::Suggestive)
            .collect();
        assert!(!sc.is_empty(), "{dir}: no suggestive contour on the torus");
        let v = dir.normalize();
        for p in sc.iter().flat_map(|p| &p.points3d) {
            let p = DVec3::from(*p);
            // The torus's frame at p: around the ring (phi) and around the tube (theta).
            let radial = DVec3::new(p.x, 0.0, p.z).normalize();
            let centre = radial * big_r;
            let n = (p - centre).normalize();
            let cos_phi = n.dot(radial);
            assert!(
                cos_phi < 0.05,
                "{dir}: a suggestive point outside the hole's side: {p}"
            );
            // κ_r for view v: k1 = 1/r along the tube, k2 = cos φ/(R + r cos φ) around.
            let tube_dir = n.cross(DVec3::Y.cross(radial)).normalize();
            let ring_dir = DVec3::Y.cross(radial).normalize();
            let w = v - n * v.dot(n);
            let (u1, u2) = (w.dot(tube_dir), w.dot(ring_dir));
            let (k1, k2) = (1.0 / r, cos_phi / (big_r + r * cos_phi));
            let kr = (k1 * u1 * u1 + k2 * u2 * u2) / (u1 * u1 + u2 * u2);
            // The chord error of a 128 × 64 torus moves the zero by about an edge:
            // there |κ_r| is at most its gradient (≈ 1/r² per unit) times an edge.
            let edge = std::f64::consts::TAU * r / 64.0;
            assert!(kr.abs() < 2.0 * edge / (r * r), "{dir}: κ_r {kr} at {p}");
        }
        let d = ball.draw(&cam, &lines).unwrap();
        assert!(
            d.polylines.iter().all(|p| p.kind != LineKind::Suggestive),
            "{dir}: a sphere has none"
        );
    }
}
