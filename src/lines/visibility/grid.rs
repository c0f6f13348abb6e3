//! The image-space half of the splitting: where two projected segments meet, and a
//! uniform grid that finds the contours near an edge without trying all pairs.
//!
//! In: the view's projected contour segments. Out: [`Contours`], the segments with their
//! grid and packed boxes.

use glam::{Vec2, Vec4};
use rayon::prelude::*;

use super::pass::Pass;
use super::segments::{project_contour, Segment};
use crate::util::csr::Csr;
use crate::util::round::floor_i32;

/// Where a→b meets segment c→d: a proper crossing, an end of c→d touching a→b
/// (T-junction), or the ends of an overlap when the two are collinear. Yields the fraction
/// along a→b and the fraction along c→d.
pub(super) fn crossings(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> impl Iterator<Item = (f32, f32)> {
    let r = b - a;
    let s = d - c;
    let denom = r.perp_dot(s);
    let qp = c - a;
    let rr = r.length_squared();
    let scale = rr.sqrt() * s.length();
    let mut out = [(f32::NAN, f32::NAN); 2];
    if rr > 0.0 && denom.abs() > 1e-7 * scale {
        let t = qp.perp_dot(s) / denom;
        let u = qp.perp_dot(r) / denom;
        if (0.0..=1.0).contains(&u) && t > 0.0 && t < 1.0 {
            out[0] = (t, u);
        }
    } else if rr > 0.0 && qp.perp_dot(r).abs() <= 1e-6 * rr {
        // Collinear: split where the other segment's ends fall on this one.
        for (k, e) in [c, d].into_iter().enumerate() {
            let t = (e - a).dot(r) / rr;
            if t > 0.0 && t < 1.0 {
                out[k] = (t, k as f32);
            }
        }
    }
    out.into_iter().filter(|t| !t.0.is_nan())
}

/// A uniform grid over projected segments: per cell, the segments passing through it.
pub(super) struct Grid {
    origin: Vec2,
    inv_cell: f32,
    nx: i32,
    ny: i32,
    cells: Csr,
}

impl Grid {
    pub(super) fn new(segments: &[Segment]) -> Grid {
        let (mut lo, mut hi) = (Vec2::splat(f32::INFINITY), Vec2::splat(f32::NEG_INFINITY));
        for s in segments {
            lo = lo.min(s.a.min(s.b));
            hi = hi.max(s.a.max(s.b));
        }
        if segments.is_empty() {
            lo = Vec2::ZERO;
            hi = Vec2::ONE;
        }
        // Cell ≈ median segment length, with at most ~4 cells per segment overall.
        let mut lengths: Vec<f32> = segments.iter().map(|s| (s.b - s.a).length()).collect();
        let median = if lengths.is_empty() {
            1.0
        } else {
            let m = lengths.len() / 2;
            *lengths.select_nth_unstable_by(m, f32::total_cmp).1
        };
        let extent = (hi - lo).max(Vec2::splat(1e-3));
        let max_cells = (segments.len() as f32 * 4.0).max(16.0);
        let min_cell = (extent.x * extent.y / max_cells).sqrt();
        let cell = median.max(min_cell).max(1e-3);
        let nx = ((extent.x / cell).ceil() as i32).clamp(1, 1 << 14);
        let ny = ((extent.y / cell).ceil() as i32).clamp(1, 1 << 14);
        let mut grid = Grid {
            origin: lo,
            inv_cell: 1.0 / cell,
            nx,
            ny,
            cells: Csr::default(),
        };
        // The cells each segment passes, found on both cores (in segment order), then
        // sorted into rows.
        let entries: Vec<(u32, u32)> = segments
            .par_iter()
            .enumerate()
            .fold(Vec::new, |mut out, (id, s)| {
                grid.visit(s.a, s.b, |c| out.push((c as u32, id as u32)));
                out
            })
            .reduce(Vec::new, |mut a, b| {
                a.extend(b);
                a
            });
        grid.cells = Csr::build((nx * ny) as usize, |emit| {
            for &(c, id) in &entries {
                emit(c as usize, id);
            }
        });
        grid
    }

    pub(super) fn cell(&self, c: usize) -> &[u32] {
        self.cells.row(c)
    }

    /// Calls `f` for every cell the segment a→b passes through (a conservative
    /// supercover: column by column, the rows the segment spans there, padded a little).
    pub(super) fn visit(&self, a: Vec2, b: Vec2, f: impl FnMut(usize)) {
        self.visit_padded(a, b, 0.0, f)
    }

    /// [`Grid::visit`], with every cell within `pad` (image units) of the segment too.
    pub(super) fn visit_padded(&self, a: Vec2, b: Vec2, pad: f32, mut f: impl FnMut(usize)) {
        let pa = (a - self.origin) * self.inv_cell;
        let pb = (b - self.origin) * self.inv_cell;
        if !(pa.is_finite() && pb.is_finite()) {
            return;
        }
        let (p, q) = if pa.x <= pb.x { (pa, pb) } else { (pb, pa) };
        let pad = 1e-3 + pad * self.inv_cell;
        let clampx = |x: f32| floor_i32(x).clamp(0, self.nx - 1);
        let clampy = |y: f32| floor_i32(y).clamp(0, self.ny - 1);
        let (cx0, cx1) = (clampx(p.x - pad), clampx(q.x + pad));
        let dx = q.x - p.x;
        for cx in cx0..=cx1 {
            let (y0, y1) = if dx <= 1e-6 {
                (p.y, q.y)
            } else {
                let xa = (cx as f32).max(p.x);
                let xb = ((cx + 1) as f32).min(q.x);
                let ya = p.y + (q.y - p.y) * ((xa - p.x) / dx);
                let yb = p.y + (q.y - p.y) * ((xb - p.x) / dx);
                (ya, yb)
            };
            let (ylo, yhi) = (y0.min(y1), y0.max(y1));
            for cy in clampy(ylo - pad)..=clampy(yhi + pad) {
                f((cy * self.nx + cx) as usize);
            }
        }
    }
}

/// The view's contour segments, with the grid and the packed boxes that find those
/// near an edge.
pub(super) struct Contours {
    pub segments: Vec<Segment>,
    pub grid: Grid,
    /// Each segment's image box, packed for the test that drops most of a cell's
    /// segments: (max x, max y, −min x, −min y), against an edge's (min x, min y, −max x,
    /// −max y); any lane less means the boxes are apart.
    pub boxes: Vec<Vec4>,
}

impl Contours {
    /// The projected contours of `pass`, but those its occlusion buffer proves hidden.
    pub fn new(pass: &Pass) -> Contours {
        let segments: Vec<Segment> = pass
            .cls
            .contours
            .par_iter()
            .filter_map(|&e| project_contour(pass, e))
            .collect();
        let grid = Grid::new(&segments);
        let boxes: Vec<Vec4> = segments
            .par_iter()
            .map(|s| {
                let (lo, hi) = (s.a.min(s.b), s.a.max(s.b));
                Vec4::new(hi.x, hi.y, -lo.x, -lo.y)
            })
            .collect();
        Contours {
            segments,
            grid,
            boxes,
        }
    }
}
