//! `--timings`: a run's [`Stats`] in, per-stage times out on stderr — the stages that
//! prepare the model once, then each view's.

use std::time::Instant;

use linework::camera::CameraOptions;
use linework::drawing::{Stats, Timings};

/// Milliseconds since `t`, to the microsecond.
pub fn elapsed_ms(t: Instant) -> f64 {
    (t.elapsed().as_secs_f64() * 1e6).round() / 1e3
}

/// [`print_timings`] for one view; for several, the shared stages once and a line per view.
pub fn print_view_timings(
    views: &[(String, CameraOptions)],
    results: &[(Stats, usize)],
    started: Instant,
) {
    if let [(stats, polylines)] = results {
        return print_timings(stats, *polylines, started);
    }
    let Some((first, _)) = results.first() else {
        return;
    };
    let t = &first.timings_ms;
    eprintln!(
        "linework: {} triangles, {} welded vertices, {} views",
        first.triangles,
        first.welded_vertices,
        results.len()
    );
    for (name, ms) in model_stages(t) {
        eprintln!("  {name:<14}{ms:>8.1} ms");
    }
    for ((name, _), (s, polylines)) in views.iter().zip(results) {
        let t = &s.timings_ms;
        eprintln!(
            "  {name:<14}{:>8.1} ms per view (classify → chain), write {:.1} ms: {} candidate edges, {} rays, {} pieces sharing a neighbour's ray, {} proven hidden, {} hidden by crossing a contour's face, {polylines} polylines",
            t.classify + t.visibility + t.chain,
            t.write,
            s.candidate_edges,
            s.rays,
            s.shared_rays,
            s.proven_hidden,
            s.entered_hidden
        );
        for line in detail_lines(s) {
            eprintln!("  {:<14}{line}", "");
        }
    }
    eprintln!("  {:<14}{:>8.1} ms", "total", elapsed_ms(started));
}

/// The smoothed surface a view was drawn from, in words; `None` without a feature size.
fn feature_line(s: &Stats) -> Option<String> {
    s.feature_size.map(|f| {
        format!(
            "feature size {:.4}: drawn from the mesh smoothed at σ = {:.4} ({} edges kept sharp), built in {:.1} ms; it moved the drawing by {:.2} px at most, {:.2} px at the 95th percentile; {} isolated specks left out",
            f.size, f.sigma, f.cut_edges, f.build_ms, f.moved_max_px, f.moved_p95_px, f.specks_dropped
        )
    })
}

/// A view's work, rays, occlusion buffer and smoothed surface, a line each (the last
/// two where it has them).
fn detail_lines(s: &Stats) -> impl Iterator<Item = String> {
    [
        Some(work_line(s)),
        Some(rays_line(s)),
        buffer_work(s),
        feature_line(s),
    ]
    .into_iter()
    .flatten()
}

/// The view's work before its rays, in words.
fn work_line(s: &Stats) -> String {
    format!(
        "work: {} edges classified, {} candidates split, {} pieces decided by a carried count ({} counts checked by a ray, {} disagreed)",
        s.edges_classified, s.candidates_split, s.counted_pieces, s.counts_checked, s.count_check_failed
    )
}

/// What the view's rays were cast for, in words.
fn rays_line(s: &Stats) -> String {
    let r = &s.rays_by;
    format!(
        "rays: {} for webs of counted groups, {} for groups in no web, {} checking counts, {} for groups of webs in doubt, {} for pieces of groups in doubt",
        r.webs, r.groups, r.checks, r.fallbacks, r.parts
    )
}

/// What the view's occlusion buffer cost, in words; `None` without a buffer.
fn buffer_work(s: &Stats) -> Option<String> {
    let w = &s.occlusion_buffer;
    (w.faces_rasterised > 0).then(|| {
        let raster = format!(
            "{} faces rasterised, {} cells written",
            w.faces_rasterised, w.cells_written
        );
        match w.nodes_tested {
            0 => format!("occlusion buffer: {raster}"),
            _ => format!(
                "occlusion buffer, front to back: {} BVH nodes tested, {} culled; {raster}; {} candidates culled",
                w.nodes_tested, w.nodes_culled, w.candidates_culled
            ),
        }
    })
}

/// The stages that prepare a model, done once however many views follow.
fn model_stages(t: &Timings) -> [(&'static str, f64); 5] {
    [
        ("load", t.load),
        ("weld", t.weld),
        ("adjacency", t.adjacency),
        ("bvh", t.bvh),
        ("intersections", t.intersections),
    ]
}

/// One view's counts and every stage's time.
fn print_timings(s: &Stats, polylines: usize, started: Instant) {
    let t = &s.timings_ms;
    eprintln!(
        "linework: {} triangles, {} welded vertices, {} candidate edges, {} rays, {} pieces sharing a neighbour's ray, {} proven hidden without a ray, {} hidden by crossing a contour's face, {} polylines",
        s.triangles, s.welded_vertices, s.candidate_edges, s.rays, s.shared_rays, s.proven_hidden, s.entered_hidden, polylines
    );
    for line in detail_lines(s) {
        eprintln!("  {line}");
    }
    if s.level_walks > 0 {
        eprintln!(
            "  hidden-line levels: {} hidden parts counted along their own ray",
            s.level_walks
        );
    }
    let view = [
        ("classify", t.classify),
        ("visibility", t.visibility),
        ("chain", t.chain),
        ("write", t.write),
    ];
    for (name, ms) in model_stages(t).into_iter().chain(view) {
        eprintln!("  {name:<14}{ms:>8.1} ms");
    }
    eprintln!(
        "  {:<14}{:>8.1} ms   (classify → chain)",
        "per view",
        t.classify + t.visibility + t.chain
    );
    eprintln!("  {:<14}{:>8.1} ms", "total", elapsed_ms(started));
}
