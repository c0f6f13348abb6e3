//! Isolated specks: the tiny closed loops a view at a feature size may leave out.
//!
//! In: a view's chained polylines and a size in pixels. Out: the polylines without the
//! *isolated specks*: groups of small visible polylines, at least one of them a closed
//! loop, whose image together is smaller than the size (the diagonal of their bounding
//! box) and near which no other visible polyline ends. A group is the loop with the small
//! pieces whose boxes touch its own (a scan's fold leaves a loop of contour crossed by a
//! dot of intersection line). Such a group is a component on its own, and it hid
//! nothing: a line the group's contour hid would be cut where it passes behind it, so
//! one of its drawn pieces would end in the group's box, and so would a line that joins
//! it. Visibility is decided against the surface, not the lines, so every other line
//! stays as exact as before, which a 2D length filter (`--min-length`) does not promise:
//! it cuts off the lines a speck hid at an edge that is no longer drawn.

use glam::Vec2;

use crate::drawing::Polyline;
use crate::util::union_find::{find, union};

/// A polyline's box is widened by this (pixels) before boxes are joined and other
/// lines' ends are tested against them.
const MARGIN_PX: f32 = 1.0;

/// Leaves out of `polylines` the isolated specks smaller than `size_px` (see the module
/// doc); returns how many specks (groups) went.
pub fn drop_isolated_specks(polylines: &mut Vec<Polyline>, size_px: f32) -> usize {
    let small: Vec<usize> = (0..polylines.len())
        .filter(|&i| polylines[i].visible && is_small(bounds(&polylines[i]), size_px))
        .collect();
    if !small.iter().any(|&i| polylines[i].closed) {
        return 0;
    }
    let boxes: Vec<(Vec2, Vec2)> = small.iter().map(|&i| bounds(&polylines[i])).collect();
    let groups = touching_groups(&boxes);
    // Per polyline: its group, if it is small.
    let mut group_of = vec![usize::MAX; polylines.len()];
    for (g, members) in groups.iter().enumerate() {
        for &m in members {
            group_of[small[m]] = g;
        }
    }
    // Every end of an open visible polyline (closed ones have none), with its
    // polyline's group. (A line the group hid ends in its box where it is seen; hidden
    // ends are left out, so that drawing hidden lines changes no visible one.)
    let ends: Vec<(Vec2, usize)> = polylines
        .iter()
        .zip(&group_of)
        .filter(|(p, _)| p.visible && !p.closed)
        .flat_map(|(p, &g)| {
            [p.points.first(), p.points.last()].map(|q| q.map(|&q| (Vec2::from(q), g)))
        })
        .flatten()
        .collect();
    let mut isolated = vec![false; polylines.len()];
    let mut specks = 0;
    for (g, members) in groups.iter().enumerate() {
        let (lo, hi) = members
            .iter()
            .fold((Vec2::INFINITY, Vec2::NEG_INFINITY), |(lo, hi), &m| {
                (lo.min(boxes[m].0), hi.max(boxes[m].1))
            });
        let has_loop = members.iter().any(|&m| polylines[small[m]].closed);
        let ends_inside = || {
            ends.iter()
                .any(|&(q, of)| of != g && q.cmpge(lo).all() && q.cmple(hi).all())
        };
        if has_loop && is_small((lo, hi), size_px) && !ends_inside() {
            for &m in members {
                isolated[small[m]] = true;
            }
            specks += 1;
        }
    }
    let mut i = 0;
    polylines.retain(|_| {
        i += 1;
        !isolated[i - 1]
    });
    specks
}

/// Whether a widened box (see [`bounds`]) is smaller than `size_px` across.
fn is_small((lo, hi): (Vec2, Vec2), size_px: f32) -> bool {
    lo.distance(hi) - 2.0 * MARGIN_PX * std::f32::consts::SQRT_2 < size_px
}

/// The groups of `boxes` joined where two overlap, as lists of their indices (a sweep
/// along x, so boxes far apart are never compared).
fn touching_groups(boxes: &[(Vec2, Vec2)]) -> Vec<Vec<usize>> {
    let mut order: Vec<usize> = (0..boxes.len()).collect();
    order.sort_by(|&a, &b| boxes[a].0.x.total_cmp(&boxes[b].0.x));
    let mut parent: Vec<u32> = (0..boxes.len() as u32).collect();
    for (k, &a) in order.iter().enumerate() {
        for &b in order[k + 1..]
            .iter()
            .take_while(|&&b| boxes[b].0.x <= boxes[a].1.x)
        {
            let overlap = boxes[a].0.cmple(boxes[b].1).all() && boxes[b].0.cmple(boxes[a].1).all();
            if overlap {
                union(&mut parent, a as u32, b as u32);
            }
        }
    }
    let mut groups: Vec<Vec<usize>> = vec![Vec::new(); boxes.len()];
    for i in 0..boxes.len() {
        let root = find(&mut parent, i as u32) as usize;
        groups[root].push(i);
    }
    groups.retain(|g| !g.is_empty());
    groups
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

    #[test]
    fn a_loop_crossed_by_a_dot_goes_with_it_unless_a_longer_line_ends_there() {
        let small = |x: f32| line(&[[x, 0.0], [x + 1.0, 0.0], [x + 1.0, 1.0]], true);
        let dot = |x: f32| line(&[[x + 0.5, 0.2], [x + 0.6, 0.3]], false);
        // At 20 the dot is a piece of a longer line, whose other piece ends by the loop.
        let rest = line(&[[20.7, 0.4], [40.0, 20.0]], false);
        let mut lines = vec![small(0.0), dot(0.0), small(20.0), dot(20.0), rest];
        assert_eq!(
            drop_isolated_specks(&mut lines, 3.0),
            1,
            "one speck, two polylines"
        );
        assert_eq!(lines.len(), 3);
        assert!(lines.iter().all(|p| p.points[0][0] >= 20.0));
        // Two loops side by side make a group as wide as both: too wide for 3 px.
        let mut lines = vec![small(0.0), small(2.5)];
        assert_eq!(drop_isolated_specks(&mut lines, 3.0), 0);
        assert_eq!(drop_isolated_specks(&mut lines, 4.0), 1);
        assert!(lines.is_empty());
    }

    /// A hidden line that ends by a loop keeps nothing: the specks of a drawing with
    /// hidden lines are those of the drawing without.
    #[test]
    fn hidden_ends_keep_no_speck() {
        let small = line(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]], true);
        let hidden = |visible| Polyline {
            visible,
            ..line(&[[0.5, 0.5], [30.0, 30.0]], false)
        };
        let mut lines = vec![small.clone(), hidden(false)];
        assert_eq!(drop_isolated_specks(&mut lines, 3.0), 1);
        assert_eq!(lines.len(), 1);
        assert!(!lines[0].visible);
        // Seen, the same line ends where the loop hid the rest of it.
        let mut lines = vec![small, hidden(true)];
        assert_eq!(drop_isolated_specks(&mut lines, 3.0), 0);
    }
}
