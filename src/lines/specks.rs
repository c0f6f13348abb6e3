//! Isolated specks: the tiny closed loops a view at a feature size may leave out.
//!
//! In: a view's chained polylines and a size in pixels. Out: the polylines without the
//! *isolated specks*: closed visible loops whose image is smaller than the size (the
//! diagonal of their bounding box) and near which no other drawn polyline ends. Such a
//! loop is a component on its own, and it hid nothing: a line the loop's contour hid
//! would be cut where it passes behind the loop, so one of its drawn pieces would end
//! in the loop's box, and so would a line that joins the loop. Visibility is decided
//! against the surface, not the lines, so every other line stays as exact as before,
//! which a 2D length filter (`--min-length`) does not promise: it cuts off the lines a
//! speck hid at an edge that is no longer drawn.

use glam::Vec2;

use crate::drawing::Polyline;

/// A loop's box is widened by this (pixels) before other lines' ends are tested
/// against it.
const MARGIN_PX: f32 = 1.0;

/// Leaves out of `polylines` the isolated specks smaller than `size_px` (see the module
/// doc); returns how many.
pub fn drop_isolated_specks(polylines: &mut Vec<Polyline>, size_px: f32) -> usize {
    let specks: Vec<(usize, (Vec2, Vec2))> = (0..polylines.len())
        .filter(|&i| is_small_loop(&polylines[i], size_px))
        .map(|i| (i, bounds(&polylines[i])))
        .collect();
    if specks.is_empty() {
        return 0;
    }
    // Every end of an open polyline (closed ones have none).
    let ends: Vec<Vec2> = polylines
        .iter()
        .filter(|p| !p.closed)
        .flat_map(|p| [p.points.first(), p.points.last()])
        .flatten()
        .map(|&q| Vec2::from(q))
        .collect();
    let mut isolated = vec![false; polylines.len()];
    for (i, (lo, hi)) in specks {
        isolated[i] = !ends.iter().any(|q| q.cmpge(lo).all() && q.cmple(hi).all());
    }
    let before = polylines.len();
    let mut i = 0;
    polylines.retain(|_| {
        i += 1;
        !isolated[i - 1]
    });
    before - polylines.len()
}

/// A closed visible polyline whose box has a diagonal under `size_px`.
fn is_small_loop(p: &Polyline, size_px: f32) -> bool {
    if !(p.visible && p.closed) {
        return false;
    }
    let (lo, hi) = bounds(p);
    lo.distance(hi) - 2.0 * MARGIN_PX * std::f32::consts::SQRT_2 < size_px
}

/// The image box of a polyline, widened by [`MARGIN_PX`].
fn bounds(p: &Polyline) -> (Vec2, Vec2) {
    let points = p.points.iter().map(|&q| Vec2::from(q));
    let (lo, hi) = points.fold((Vec2::INFINITY, Vec2::NEG_INFINITY), |(lo, hi), q| {
        (lo.min(q), hi.max(q))
    });
    (lo - MARGIN_PX, hi + MARGIN_PX)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::drawing::LineKind;

    fn line(points: &[[f32; 2]], closed: bool) -> Polyline {
        Polyline {
            kind: LineKind::Silhouette,
            visible: true,
            qi: None,
            closed,
            points: points.to_vec(),
            points3d: vec![[0.0; 3]; points.len()],
            object: None,
        }
    }

    #[test]
    fn a_lone_small_loop_goes_and_one_that_cut_a_line_stays() {
        let small = |x: f32| line(&[[x, 0.0], [x + 1.0, 0.0], [x + 1.0, 1.0]], true);
        let big = line(&[[50.0, 0.0], [60.0, 0.0], [60.0, 10.0]], true);
        // A line that ends at the second small loop: the loop hid the rest of it.
        let cut = line(&[[30.0, 30.0], [20.5, 0.5]], false);
        let mut lines = vec![small(0.0), small(20.0), big, cut];
        assert_eq!(drop_isolated_specks(&mut lines, 3.0), 1);
        assert_eq!(lines.len(), 3);
        assert_eq!(
            lines[0].points[0],
            [20.0, 0.0],
            "the loop that cut a line stays"
        );
        // A larger size takes nothing more: the big loop is 14 px across.
        assert_eq!(drop_isolated_specks(&mut lines, 10.0), 0);
    }
}
