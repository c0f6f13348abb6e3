//! Real meshes from `../shared/meshes`: welding, topology invariants, and visibility
//! checked against an independent brute-force ray caster.

use glam::DVec3;
use linework::{
    load_obj, CameraOptions, Contours, HiddenLines, KindSet, LineKind, LineOptions, Model,
    ViewPreset, WeldOptions,
};
use rayon::prelude::*;

use crate::util::*;

#[test]
fn teapot_patches_weld_to_their_real_openings() {
    let path = shared_mesh("newell-teapot-patches.obj");
    let mesh = load_obj(&path).unwrap();
    assert_eq!(mesh.objects.len(), 32);
    let unwelded = Model::new(
        &mesh,
        &WeldOptions {
            relative_tolerance: None,
        },
    )
    .unwrap();
    let welded = Model::new(&mesh, &WeldOptions::default()).unwrap();
    welded.topology.validate().unwrap();
    // Every patch border is open before welding; only the real openings (rim, spout
    // tip, and the degenerate poles' fans) remain after.
    assert!(
        unwelded.stats.boundary_edges > 1500,
        "{}",
        unwelded.stats.boundary_edges
    );
    assert_eq!(
        welded.stats.boundary_edges, 256,
        "the README's count at 1e-6"
    );
    assert!(welded.mesh.cross_object_welds > 400);
}

#[test]
fn topology_invariants_hold_on_real_meshes() {
    for (name, closed) in [
        ("fandisk.obj", true),
        ("stanford-bunny.obj", false),
        ("ldraw-part-3649-split.obj", false),
        ("ldraw-6965-tie-interceptor.obj", false),
        ("suzanne.obj", false),
        ("os-wingnut.obj", true),
    ] {
        let m = Model::open(&shared_mesh(name), &WeldOptions::default()).unwrap();
        m.topology
            .validate()
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let (components, closed_components) = m.topology.component_counts();
        assert!(components >= 1);
        if closed {
            assert_eq!(m.stats.boundary_edges, 0, "{name}");
            assert_eq!(closed_components, components, "{name}");
        }
    }
    // The split LDraw part welds to the same topology as the unsplit one.
    let split = Model::open(
        &shared_mesh("ldraw-part-3649-split.obj"),
        &WeldOptions::default(),
    )
    .unwrap();
    let whole = Model::open(&shared_mesh("ldraw-part-3649.obj"), &WeldOptions::default()).unwrap();
    assert_eq!(split.stats.boundary_edges, whole.stats.boundary_edges);
    assert_eq!(split.stats.edges, whole.stats.edges);
}

/// Möller–Trumbore in f64, written here independently of the library's BVH path.
/// `slack` widens (> 0) or narrows (< 0) the triangle by a barycentric margin.
pub(crate) fn ray_hits(
    o: DVec3,
    d: DVec3,
    a: DVec3,
    b: DVec3,
    c: DVec3,
    tmin: f64,
    slack: f64,
) -> bool {
    let (e1, e2) = (b - a, c - a);
    let p = d.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-18 {
        return false;
    }
    let inv = 1.0 / det;
    let s = o - a;
    let u = s.dot(p) * inv;
    if u < -slack || u > 1.0 + slack {
        return false;
    }
    let q = s.cross(e1);
    let v = d.dot(q) * inv;
    if v < -slack || u + v > 1.0 + slack {
        return false;
    }
    e2.dot(q) * inv > tmin
}

fn distance_to_segment(p: DVec3, a: DVec3, b: DVec3) -> f64 {
    let t = ((p - a).dot(b - a) / (b - a).length_squared().max(1e-300)).clamp(0.0, 1.0);
    p.distance(a.lerp(b, t))
}

/// The triangle of `tris` that `p` lies in (nearest to its plane among those it projects
/// into).
fn home_triangle(tris: &[[DVec3; 3]], p: DVec3) -> [DVec3; 3] {
    let mut best = (f64::INFINITY, tris[0]);
    for t in tris {
        let (e1, e2) = (t[1] - t[0], t[2] - t[0]);
        let n = e1.cross(e2);
        let nn = n.length_squared();
        if nn == 0.0 {
            continue;
        }
        let d = (p - t[0]).dot(n);
        let q = p - t[0] - n * (d / nn);
        // Barycentric coordinates of the projection.
        let v = q.cross(e2).dot(n) / nn;
        let w = e1.cross(q).dot(n) / nn;
        let slack = 1e-6;
        if v >= -slack && w >= -slack && v + w <= 1.0 + slack {
            let dist = d.abs() / nn.sqrt();
            if dist < best.0 {
                best = (dist, *t);
            }
        }
    }
    best.1
}

/// Samples the drawn lines and asks a brute-force ray caster over every triangle of the
/// file whether each sample is seen. Samples whose ray passes within a hair of a triangle
/// edge (the answer changes when triangles grow or shrink by the library's barycentric
/// slack) are ambiguous and skipped. Returns (agreeing, total, ambiguous).
///
/// `smooth`: the samples are on smooth contours, which lie on the surface only up to
/// the chord error; as the library defines it, the ray of a sample then ignores the
/// triangles touching the triangle the sample lies in (found here by a search of all
/// triangles) and every hit nearer than `SMOOTH_NEAR_EDGES` times its longest edge.
fn agreement(
    name: &str,
    camera: &CameraOptions,
    options: &LineOptions,
    smooth: bool,
    max_samples: usize,
) -> (usize, usize, usize) {
    let path = shared_mesh(name);
    let mesh = load_obj(&path).unwrap();
    let model = Model::new(&mesh, &WeldOptions::default()).unwrap();
    let d = model.draw(camera, options).unwrap();
    let tris: Vec<[DVec3; 3]> = mesh
        .triangles
        .iter()
        .map(|t| t.map(|i| mesh.positions[i as usize]))
        .collect();
    let near_edges = linework::lines::ids::SMOOTH_NEAR_EDGES as f64;
    agreement_with(&model, &d, &tris, smooth, near_edges, max_samples)
}

/// [`agreement`] for drawing `d` of `model` against the triangles `tris` (the file's
/// coordinates), the rays of smooth contour samples ignoring `near_edges` edge lengths.
pub(crate) fn agreement_with(
    model: &Model,
    d: &linework::Drawing,
    tris: &[[DVec3; 3]],
    smooth: bool,
    near_edges: f64,
    max_samples: usize,
) -> (usize, usize, usize) {
    let to_eye = (DVec3::from(d.camera.eye) - DVec3::from(d.camera.target)).normalize();
    // The same "on the surface" distance as the library, see RAY_OFFSET_REL.
    let tmin = linework::mesh::bvh::RAY_OFFSET_REL as f64 * model.mesh.diagonal;
    let scale = model.mesh.diagonal;
    let mut samples = Vec::new();
    for visible in [true, false] {
        for (a, b) in segments(d, visible) {
            // Away from the piece ends, where visibility is decided by the neighbours.
            samples.push((a.lerp(b, 0.5), visible));
        }
    }
    let stride = (samples.len() / max_samples).max(1);
    // Per sample: Some(agrees), or None when ambiguous.
    let verdicts: Vec<Option<bool>> = samples
        .par_iter()
        .step_by(stride)
        .map(|&(p, visible)| {
            // A sample on an edge of its triangle is on a mesh silhouette edge (one
            // sharper than the crease angle, drawn as in mesh mode).
            let home = smooth.then(|| home_triangle(tris, p)).filter(|t| {
                (0..3).all(|k| distance_to_segment(p, t[k], t[(k + 1) % 3]) > 1e-6 * scale)
            });
            let near = home.map_or(tmin, |t| {
                let longest = (0..3)
                    .map(|k| t[k].distance(t[(k + 1) % 3]))
                    .fold(0.0, f64::max);
                near_edges * longest
            });
            let touches_home = |t: &[DVec3; 3]| {
                home.is_some_and(|h| t.iter().any(|c| h.iter().any(|d| c.distance(*d) < 1e-12)))
            };
            let seen_with = |slack| {
                !tris.iter().any(|t| {
                    !touches_home(t) && ray_hits(p, to_eye, t[0], t[1], t[2], near.max(tmin), slack)
                })
            };
            let slack = linework::mesh::bvh::RAY_BARY_EPS as f64;
            let seen = seen_with(-slack);
            if seen != seen_with(slack) {
                return None;
            }
            if seen != visible {
                // Shown when the test fails (cargo captures it otherwise).
                eprintln!("  disagree at {p} drawn visible={visible}");
            }
            Some(seen == visible)
        })
        .collect();
    let ambiguous = verdicts.iter().filter(|v| v.is_none()).count();
    let total = verdicts.len() - ambiguous;
    let agree = verdicts.iter().filter(|v| **v == Some(true)).count();
    (agree, total, ambiguous)
}

#[test]
fn visibility_agrees_with_a_brute_force_ray_caster() {
    // Axis-aligned views of LEGO geometry are almost all exact grazing (ambiguous), so the
    // LDraw models are also seen from a generic direction.
    let generic = CameraOptions {
        eye: Some(DVec3::new(310.0, 450.0, 1000.0)),
        target: Some(DVec3::ZERO),
        ..Default::default()
    };
    let preset = |view| CameraOptions {
        view,
        ..Default::default()
    };
    for (name, view) in [
        ("ldraw-part-3649.obj", CameraOptions::default()),
        ("ldraw-6965-tie-interceptor.obj", CameraOptions::default()),
        ("ldraw-car.obj", generic.clone()),
        ("ldraw-30051-x-wing-mini.obj", generic),
        ("stanford-bunny.obj", CameraOptions::default()),
        ("rocker-arm.obj", preset(ViewPreset::Top)),
        // The views whose rays to the eye have −0 components (the negated forward of an
        // axis view), which obvhs' traversal once got wrong.
        ("rocker-arm.obj", preset(ViewPreset::Bottom)),
        ("stanford-bunny.obj", preset(ViewPreset::Back)),
        ("stanford-bunny.obj", preset(ViewPreset::Left)),
    ] {
        let cam = view;
        let (agree, total, ambiguous) = agreement(name, &cam, &with_hidden(), false, 1500);
        let rate = agree as f64 / total as f64;
        eprintln!(
            "{name} {:?}:",
            cam.eye.map(|e| e.to_array()).unwrap_or([0.0; 3])
        );
        eprintln!("   {agree}/{total} = {rate:.4} ({ambiguous} ambiguous skipped)");
        assert!(
            total > 200 && ambiguous * 10 < total,
            "{name}: {total} samples, {ambiguous} ambiguous"
        );
        // Measured: 99.8–100 %; the misses are faces of touching bricks within about one
        // ray offset of the line.
        assert!(
            rate >= 0.998,
            "{name}: only {agree} of {total} samples agree"
        );
    }
}

#[test]
fn smooth_contours_agree_with_a_brute_force_ray_caster() {
    let smooth = LineOptions {
        contours: Contours::Smooth,
        kinds: KindSet::NONE.with(LineKind::Silhouette),
        ..with_hidden()
    };
    // The dragon's 871k triangles make each brute-force sample 12× the bunny's work.
    for (name, view, samples) in [
        ("stanford-bunny.obj", CameraOptions::default(), 1500),
        (
            "stanford-bunny.obj",
            CameraOptions {
                view: ViewPreset::Front,
                ..Default::default()
            },
            1500,
        ),
        ("stanford-dragon.obj", CameraOptions::default(), 500),
    ] {
        let (agree, total, ambiguous) = agreement(name, &view, &smooth, true, samples);
        let rate = agree as f64 / total as f64;
        eprintln!(
            "{name} {:?}: {agree}/{total} = {rate:.4} ({ambiguous} ambiguous)",
            view.view
        );
        assert!(
            total > 200 && ambiguous * 10 < total,
            "{name}: {total} samples, {ambiguous} ambiguous"
        );
        // Measured: 99.8–99.9 %; the rest are rays that graze the surface at about the
        // ignored radius, where moving along the piece changes the answer.
        assert!(
            rate >= 0.995,
            "{name}: only {agree} of {total} samples agree"
        );
    }
}

#[test]
fn lines_are_long_and_maximal() {
    // (LDraw models have T-junctions, where chains meet without sharing a vertex.)
    for name in [
        "stanford-bunny.obj",
        "newell-teapot-patches.obj",
        "fandisk.obj",
    ] {
        let m = Model::open(&shared_mesh(name), &WeldOptions::default()).unwrap();
        let d = m.draw(&CameraOptions::default(), &with_hidden()).unwrap();
        // Maximal: no two open polylines of one kind and visibility end at the same point
        // unless more than two meet there (then the chain took the smallest turn).
        use std::collections::HashMap;
        let mut ends: HashMap<(linework::LineKind, bool, [i64; 3]), usize> = HashMap::new();
        let key = |p: [f64; 3]| p.map(|x| x.to_bits() as i64);
        for p in d.polylines.iter().filter(|p| !p.closed) {
            for e in [p.points3d[0], *p.points3d.last().unwrap()] {
                *ends.entry((p.kind, p.visible, key(e))).or_default() += 1;
            }
        }
        let mut inner: HashMap<(linework::LineKind, bool, [i64; 3]), usize> = HashMap::new();
        for p in &d.polylines {
            let n = p.points3d.len();
            let range = if p.closed {
                0..n
            } else {
                1..n.saturating_sub(1)
            };
            for &q in &p.points3d[range] {
                *inner.entry((p.kind, p.visible, key(q))).or_default() += 1;
            }
        }
        for (k, &n) in &ends {
            // Two ends meeting with nothing else through that point should have been joined.
            assert!(
                n != 2 || inner.contains_key(k),
                "{name}: two chains end at {k:?}"
            );
        }
        // Long: on average many segments per polyline, and the longest runs far.
        let segments: usize = d
            .polylines
            .iter()
            .map(|p| p.points.len() - 1 + p.closed as usize)
            .sum();
        let longest = d.polylines.iter().map(|p| p.points.len()).max().unwrap();
        eprintln!(
            "{name}: {} polylines, {segments} segments, longest {longest}",
            d.polylines.len()
        );
        assert!(
            longest > 50,
            "{name}: longest polyline has {longest} points"
        );
    }
}

#[test]
fn min_length_drops_only_the_specks() {
    let m = Model::open(&shared_mesh("stanford-dragon.obj"), &WeldOptions::default()).unwrap();
    let cam = CameraOptions::default();
    let all = m.draw(&cam, &linework::LineOptions::default()).unwrap();
    let clean = m
        .draw(
            &cam,
            &linework::LineOptions {
                min_length_px: 4.0,
                ..Default::default()
            },
        )
        .unwrap();
    let len = |p: &linework::Polyline| linework::drawing::image_length(&p.points, p.closed);
    assert!(clean.polylines.iter().all(|p| len(p) >= 4.0));
    let kept: Vec<_> = all.polylines.iter().filter(|p| len(p) >= 4.0).collect();
    assert_eq!(
        kept.len(),
        clean.polylines.len(),
        "exactly the short ones go"
    );
    assert!(
        clean.polylines.len() * 2 < all.polylines.len(),
        "{} of {} polylines are specks",
        all.polylines.len() - clean.polylines.len(),
        all.polylines.len()
    );
}

/// The views the equivalence tests below try ([`CameraOptions::views_around`]).
fn views_around(m: &Model) -> Vec<CameraOptions> {
    CameraOptions::views_around(m.mesh.center, m.mesh.diagonal)
}

/// The occlusion buffer only saves rays: with it and without it, rasterised front to
/// back (culling) or not, the same polylines, on assemblies seen from several views
/// (orthographic and perspective), hidden lines kept and left out.
#[test]
fn occlusion_buffer_changes_nothing() {
    use linework::Occlusion;
    for name in [
        "ldraw-car.obj",
        "ldraw-part-3649-split.obj",
        "ldraw-30051-x-wing-mini.obj",
        "fandisk.obj",
    ] {
        let m = Model::open(&shared_mesh(name), &WeldOptions::default()).unwrap();
        let (mut proven, mut culled, mut rays) = (0, 0, [0, 0]);
        for (k, view) in views_around(&m).iter().enumerate() {
            for hidden in [HiddenLines::Dashed, HiddenLines::Hide] {
                let draw = |occlusion, cull| {
                    let lines = linework::LineOptions {
                        hidden,
                        occlusion,
                        cull,
                        ..Default::default()
                    };
                    m.draw(view, &lines).unwrap()
                };
                let off = draw(Occlusion::Off, false);
                assert_eq!(off.stats.proven_hidden, 0);
                // On: a buffer of one cell per pixel; Auto: as coarse as its budget
                // needs (or none).
                for (mode, cull) in [
                    (Occlusion::On, false),
                    (Occlusion::On, true),
                    (Occlusion::Auto, false),
                    (Occlusion::Auto, true),
                ] {
                    let on = draw(mode, cull);
                    // (Auto without a buffer carries counts instead, whose doubtful
                    // webs may cost a ray more than they save; and a piece the buffer
                    // proves hidden may part two that shared a ray, so the rays are
                    // compared over all views.)
                    if mode == Occlusion::On {
                        rays[0] += on.stats.rays;
                        rays[1] += off.stats.rays;
                    }
                    proven += on.stats.proven_hidden;
                    culled += on.stats.occlusion_buffer.candidates_culled;
                    assert_same_polylines(
                        &on,
                        &off,
                        &format!("{name}, view {k}, {hidden:?}, {mode:?}, cull {cull}"),
                    );
                }
            }
        }
        eprintln!(
            "{name}: {proven} edges and pieces proven hidden, {culled} culled, over all views"
        );
        assert!(proven > 100, "{name}: the buffer proves something");
        assert!(
            rays[0] <= rays[1],
            "{name}: {rays:?} rays with and without the buffer"
        );
        // (The fandisk is one part: no leaf of it lies wholly behind another.)
        if name.starts_with("ldraw") {
            assert!(culled > 100, "{name}: the walk culls something");
        }
    }
}

/// A view drawn alone (its intersection walk skipping what its occlusion buffer proves
/// hidden) draws what any view of a model with all its intersection lines draws: the
/// same polylines, point for point, on assemblies seen from around and from inside,
/// with mesh and smooth contours; and the walk does skip lines.
#[test]
fn a_view_drawn_alone_draws_what_every_view_draws() {
    let mut skipped = 0;
    for name in [
        "ldraw-car.obj",
        "ldraw-part-3649-split.obj",
        "ldraw-30051-x-wing-mini.obj",
        "ldraw-6965-tie-interceptor.obj",
        "newell-teapot-patches.obj",
    ] {
        skipped += drawn_alone_as_with_all_lines(name, &[Contours::Mesh, Contours::Smooth], None);
    }
    assert!(skipped > 1000, "the walks skip {skipped} lines");
}

/// [`a_view_drawn_alone_draws_what_every_view_draws`] on the AT-ST, where the walk
/// skips most of the model's 385k intersection lines: from the default and a
/// perspective view.
#[test]
fn the_at_st_drawn_alone_draws_what_every_view_draws() {
    let skipped =
        drawn_alone_as_with_all_lines("ldraw-10174-at-st.obj", &[Contours::Mesh], Some(&[0, 3]));
    assert!(skipped > 200_000, "the walks skip {skipped} lines");
}

/// Draws the views of [`views_around`] (those listed in `only`, where given) and one
/// from inside the model with each of `contours`, alone and with all intersection
/// lines, and checks that they agree; returns how many intersection lines the views
/// drawn alone did not find.
fn drawn_alone_as_with_all_lines(
    name: &str,
    contours: &[Contours],
    only: Option<&[usize]>,
) -> usize {
    let path = shared_mesh(name);
    let all = Model::open(&path, &WeldOptions::default()).unwrap();
    let alone = Model::open(&path, &WeldOptions::default()).unwrap();
    let (center, diagonal) = (all.mesh.center, all.mesh.diagonal);
    let mut views = views_around(&all);
    // From inside the model, looking out past its middle.
    views.push(CameraOptions {
        eye: Some(center + DVec3::new(0.05, 0.1, 0.02) * diagonal),
        target: Some(center + DVec3::new(-0.3, -0.1, -0.2) * diagonal),
        perspective_fov_deg: Some(70.0),
        ..Default::default()
    });
    let mut skipped = 0;
    for (k, view) in views.iter().enumerate() {
        if only.is_some_and(|only| !only.contains(&k)) {
            continue;
        }
        for &contours in contours {
            let lines = LineOptions {
                contours,
                ..Default::default()
            };
            let cam = all.camera(view).unwrap();
            let want = all.draw_with(&cam, &lines);
            let got = alone.draw_single_view(&cam, &lines);
            assert!(got.stats.candidate_edges <= want.stats.candidate_edges);
            skipped += want.stats.candidate_edges - got.stats.candidate_edges;
            assert_same_polylines(&got, &want, &format!("{name}, view {k}, {contours:?}"));
        }
    }
    eprintln!("{name}: {skipped} intersection lines left unfound over the views");
    skipped
}

/// Pieces that share a ray where they meet at a clean vertex draw what one ray per
/// piece draws, up to the few pieces whose own ray is numerically doubtful (a ray that
/// slips through a crack between two triangles, a surface within the rays' offset):
/// per view (those of [`views_around`]), the seen and the hidden length of every kind
/// agree within 0.2 %, while the rays drop by a quarter or more.
#[test]
fn shared_rays_change_next_to_nothing() {
    let (mut rays, mut shared_rays, mut shared) = (0, 0, 0);
    for name in [
        "stanford-bunny.obj",
        "fandisk.obj",
        "rocker-arm.obj",
        "spot.obj",
        "ldraw-car.obj",
        "ldraw-part-3649-split.obj",
        "ldraw-30051-x-wing-mini.obj",
    ] {
        let m = Model::open(&shared_mesh(name), &WeldOptions::default()).unwrap();
        for (k, view) in views_around(&m).iter().enumerate() {
            let draw = |shared_rays| {
                let lines = linework::LineOptions {
                    hidden: HiddenLines::Dashed,
                    shared_rays,
                    ..Default::default()
                };
                m.draw(view, &lines).unwrap()
            };
            let (on, off) = (draw(true), draw(false));
            assert_eq!(off.stats.shared_rays, 0);
            // (Per view, sharing may cost a few rays more: a group whose shared ray is
            // in doubt casts it and then one per piece. The split 3649 from the top: 6.)
            assert!(on.stats.rays <= off.stats.rays + 16, "{name}, view {k}");
            rays += off.stats.rays;
            shared_rays += on.stats.rays;
            shared += on.stats.shared_rays;
            for visible in [true, false] {
                let total = off.length(None, visible).max(1.0);
                for kind in LineKind::ALL {
                    let (a, b) = (
                        on.length(Some(kind), visible),
                        off.length(Some(kind), visible),
                    );
                    assert!(
                        (a - b).abs() <= 2e-3 * total,
                        "{name}, view {k}, {kind:?} seen {visible}: {a} px shared, {b} px one ray each"
                    );
                }
            }
        }
    }
    eprintln!(
        "rays: {rays} one per piece, {shared_rays} shared ({shared} pieces took a neighbour's)"
    );
    assert!(shared_rays * 4 < rays * 3, "{shared_rays} of {rays}");
}

/// Every shortcut (a ray shared at a vertex, a count carried across crossings and
/// vertices, a crossing into a covering face, the occlusion buffer) gives each piece
/// the answer of its own ray wherever that ray's count is clear-cut (not grazing a face,
/// not through a mesh edge, nothing within a few ray offsets of the piece): on scans,
/// CAD parts and LEGO, from the five views of [`views_around`]. And the counts carry
/// far: where no buffer is built (the scans, the rocker arm, the wingnut), half the rays
/// or fewer than with vertex sharing alone (2.5–10× fewer).
#[test]
fn shortcuts_agree_with_their_own_rays() {
    for name in [
        "stanford-bunny.obj",
        // (Where a cusp's silhouettes run within a thousandth of a pixel of an edge, a
        // crossing next to a contour's end once carried a wrong count.)
        "stanford-dragon.obj",
        "fandisk.obj",
        "rocker-arm.obj",
        "os-wingnut.obj",
        "spot.obj",
        "ldraw-car.obj",
        "ldraw-part-3649-split.obj",
    ] {
        let m = Model::open(&shared_mesh(name), &WeldOptions::default()).unwrap();
        let (mut counted, mut plain) = (0, 0);
        for (k, view) in views_around(&m).iter().enumerate() {
            let lines = linework::LineOptions {
                hidden: HiddenLines::Dashed,
                check_shortcuts: true,
                ..Default::default()
            };
            let d = m.draw(view, &lines).unwrap();
            assert_eq!(d.stats.shortcut_disagreements, 0, "{name}, view {k}");
            assert_eq!(d.stats.count_check_failed, 0, "{name}, view {k}");
            counted += d.stats.rays;
            let lines = linework::LineOptions {
                occlusion: linework::Occlusion::Off,
                ..lines
            };
            let p = m.draw(view, &lines).unwrap();
            plain += p.stats.rays;
            work_counts_add_up(&d.stats, &p.stats, &format!("{name}, view {k}"));
        }
        eprintln!("{name}: {counted} rays with counts, {plain} with shared rays alone");
        // The scans' views read only the blocks of edges a contour may pass through,
        // and count more pieces than they cast rays; the car's buffer hides most of its
        // candidates whole, before any is split.
        let d = m
            .draw(&CameraOptions::default(), &Default::default())
            .unwrap();
        if name.starts_with("stanford") {
            assert!(d.stats.edges_classified < d.stats.edges, "{name}");
            assert!(d.stats.counted_pieces > d.stats.rays, "{name}");
            // One counted group in 32 checked by its own ray, none wrong.
            assert!(d.stats.counts_checked > 0, "{name}");
            assert_eq!(d.stats.count_check_failed, 0, "{name}");
        }
        if name == "ldraw-car.obj" {
            let s = &d.stats;
            assert!(s.candidates_split * 2 < s.candidate_edges, "{name}");
        }
        // (Fandisk and the LEGO models have the buffer on some or all views.)
        if !name.starts_with("ldraw") && name != "fandisk.obj" {
            assert!(counted * 2 <= plain, "{name}: {counted} of {plain}");
        }
    }
}

/// The work counters of a view drawn with every shortcut (`d`) and with the buffer and
/// the counts off (`plain`) say what happened: the counts carry only without a buffer,
/// and each piece they decide saves at most the one ray its group would have cast; a
/// view reads at most every edge, and splits at most every candidate.
fn work_counts_add_up(d: &linework::Stats, plain: &linework::Stats, what: &str) {
    assert_eq!(
        plain.counted_pieces, 0,
        "{what}: counts with Occlusion::Off"
    );
    if d.occlusion_buffer.faces_rasterised > 0 {
        assert_eq!(d.counted_pieces, 0, "{what}: counts with a buffer");
    } else {
        assert!(
            plain.rays.saturating_sub(d.rays) <= d.counted_pieces,
            "{what}: {} rays saved by {} counted pieces",
            plain.rays.saturating_sub(d.rays),
            d.counted_pieces
        );
    }
    for (s, counts) in [
        (d, d.occlusion_buffer.faces_rasterised == 0),
        (plain, false),
    ] {
        assert!(s.edges_classified <= s.edges, "{what}");
        assert!(s.candidates_split <= s.candidate_edges, "{what}");
        // What the rays were cast for adds up to them; webs, their checks and their
        // fallbacks only where counts are carried (no buffer, and not Occlusion::Off).
        let r = &s.rays_by;
        assert_eq!(r.total(), s.rays, "{what}: {r:?}");
        assert_eq!(r.checks, s.counts_checked, "{what}: {r:?}");
        if !counts {
            assert_eq!((r.webs, r.checks, r.fallbacks), (0, 0, 0), "{what}: {r:?}");
        }
    }
}

/// One `Model` drawn from several threads at once gives what it gives one view at a
/// time (the piercing cache fills concurrently).
#[test]
fn model_draws_from_many_threads() {
    let m = Model::open(&shared_mesh("ldraw-car.obj"), &WeldOptions::default()).unwrap();
    let views: Vec<CameraOptions> = CameraOptions::default().turntable(8);
    let lines = linework::LineOptions {
        hidden: HiddenLines::Dashed,
        ..Default::default()
    };
    let parallel: Vec<_> = std::thread::scope(|s| {
        let handles: Vec<_> = views
            .iter()
            .map(|v| s.spawn(|| m.draw(v, &lines).unwrap()))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    let fresh = Model::open(&shared_mesh("ldraw-car.obj"), &WeldOptions::default()).unwrap();
    for (v, p) in views.iter().zip(&parallel) {
        let one = fresh.draw(v, &lines).unwrap();
        assert_eq!(one.polylines, p.polylines);
    }
}

/// The old way of loading: tobj, each object's vertices its own.
fn load_with_tobj(path: &std::path::Path) -> linework::Mesh {
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
    };
    let (models, materials) = tobj::load_obj(path, &options).unwrap();
    let materials: Vec<String> = materials
        .map(|m| m.into_iter().map(|m| m.name).collect())
        .unwrap_or_default();
    let mut mesh = linework::Mesh {
        materials,
        ..Default::default()
    };
    for (object, model) in models.iter().enumerate() {
        let m = &model.mesh;
        let base = mesh.positions.len() as u32;
        for p in m.positions.chunks_exact(3) {
            mesh.positions.push(DVec3::new(p[0], p[1], p[2]));
        }
        mesh.objects.push(model.name.clone());
        let material = match m.material_id {
            Some(id) if id < mesh.materials.len() => id as u32,
            _ => linework::load::NO_MATERIAL,
        };
        for t in m.indices.chunks_exact(3) {
            mesh.push_triangle(
                [base + t[0], base + t[1], base + t[2]],
                object as u32,
                material,
            );
        }
    }
    mesh
}

/// The parallel loader reads every mesh exactly as tobj does: the same vertices (in the
/// same order), triangles, objects, materials and dropped triangles.
#[test]
fn loader_matches_tobj() {
    let mut paths: Vec<std::path::PathBuf> = std::fs::read_dir(shared_mesh(""))
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "obj"))
        .collect();
    for a in ["bricks.obj", "bracket.obj", "cube-unwelded.obj"] {
        paths.push(asset(a));
    }
    paths.sort();
    assert!(paths.len() > 15);
    for path in &paths {
        let name = path.display();
        let ours = load_obj(path).unwrap();
        let theirs = load_with_tobj(path);
        assert_eq!(ours.objects, theirs.objects, "{name}: objects");
        assert_eq!(ours.materials, theirs.materials, "{name}: materials");
        assert_eq!(ours.positions, theirs.positions, "{name}: positions");
        assert_eq!(ours.triangles, theirs.triangles, "{name}: triangles");
        assert_eq!(ours.triangle_objects, theirs.triangle_objects, "{name}");
        assert_eq!(ours.triangle_materials, theirs.triangle_materials, "{name}");
        assert_eq!(
            ours.degenerate_triangles, theirs.degenerate_triangles,
            "{name}"
        );
    }
}

#[test]
fn teapot_patches_have_borders_only_when_asked() {
    let m = Model::open(
        &shared_mesh("newell-teapot-patches.obj"),
        &WeldOptions::default(),
    )
    .unwrap();
    let asked = linework::LineOptions {
        kinds: linework::KindSet::default().with(linework::LineKind::Border),
        ..with_hidden()
    };
    let d = m.draw(&CameraOptions::default(), &asked).unwrap();
    let borders = d
        .polylines
        .iter()
        .filter(|p| p.kind == linework::LineKind::Border)
        .count();
    // 32 patches: their seams where the surface runs on smoothly are borders.
    assert!(borders >= 10, "{borders} border polylines");
    let d = m.draw(&CameraOptions::default(), &with_hidden()).unwrap();
    assert!(d
        .polylines
        .iter()
        .all(|p| p.kind != linework::LineKind::Border));
}

#[test]
fn crossing_into_a_contours_face_decides_pieces_without_rays() {
    // The brute-force tests above check the answers; this one that the shortcut is
    // taken: on the bunny about one piece in seven is decided so, on the car one in two.
    for name in ["stanford-bunny.obj", "ldraw-car.obj"] {
        let m = Model::open(&shared_mesh(name), &WeldOptions::default()).unwrap();
        let d = m.draw(&CameraOptions::default(), &with_hidden()).unwrap();
        let s = &d.stats;
        assert!(
            s.entered_hidden * 20 > s.rays,
            "{name}: {} pieces entered hidden, {} rays",
            s.entered_hidden,
            s.rays
        );
    }
}

/// Blocks of faces and edges decided by their cones of normals classify every view as
/// each face and edge tested on its own does: orthographic and perspective views from
/// all around, near and far, the eye inside the model's box too. And they decide most
/// of a smooth mesh: two fifths of the bunny's edges in its iso view (the rest lie near
/// its silhouette, or on patches whose normals spread too far).
#[test]
fn facing_blocks_classify_as_each_edge_does() {
    use linework::classify::{classify, FacingBlocks};
    for name in [
        "stanford-bunny.obj",
        "fandisk.obj",
        "newell-teapot-patches.obj",
        "ldraw-car.obj",
        "rocker-arm.obj",
    ] {
        let m = Model::open(&shared_mesh(name), &WeldOptions::default()).unwrap();
        let topo = &m.topology;
        let blocks = FacingBlocks::new(topo, &m.mesh.positions);
        let mut views = views_around(&m);
        // Eyes on a spiral around the centre, from inside the box to far away.
        for k in 0..40 {
            let a = k as f64 * 2.4;
            let z = 1.0 - 2.0 * (k as f64 + 0.5) / 40.0;
            let r = (1.0 - z * z).sqrt();
            let dist = [0.3, 0.8, 2.0, 10.0][k % 4] * m.mesh.diagonal;
            let dir = DVec3::new(r * a.cos(), z, r * a.sin());
            views.push(CameraOptions {
                eye: Some(m.mesh.center + dir * dist),
                perspective_fov_deg: (k % 3 != 0).then_some(60.0),
                ..Default::default()
            });
        }
        let crease = LineOptions::default().crease_angle_deg;
        let mut decided = 0;
        for (k, view) in views.iter().enumerate() {
            let cam = m.camera(view).unwrap();
            let eye_outside = m.eye_outside(&cam);
            let run = |b| {
                classify(
                    topo,
                    &m.mesh.positions,
                    &cam,
                    crease,
                    KindSet::default(),
                    &eye_outside,
                    &m.mesh.triangle_objects,
                    false,
                    b,
                )
            };
            let (each, by_blocks) = (run(None), run(Some(&blocks)));
            assert_eq!(each.front, by_blocks.front, "{name}, view {k}");
            assert_eq!(each.contours, by_blocks.contours, "{name}, view {k}");
            let ids = |c: &linework::classify::Classification| -> Vec<(u32, LineKind, bool)> {
                c.candidates
                    .iter()
                    .map(|c| (c.edge, c.kind, c.self_hidden))
                    .collect()
            };
            assert_eq!(ids(&each), ids(&by_blocks), "{name}, view {k}");
            if k == 0 {
                decided = blocks.decided(&cam, crease).1;
            }
        }
        eprintln!(
            "{name}: {decided} of {} edges decided by blocks in the iso view",
            topo.edges.len()
        );
        if name == "stanford-bunny.obj" {
            assert!(decided * 5 > topo.edges.len() * 2, "{name}: {decided}");
        }
    }
}
