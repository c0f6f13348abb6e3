//! The raster of the occlusion buffer: writes a triangle into the cells it covers
//! whole, each taking the least of its value and the triangle's largest depth there.
//! In: one triangle's corners in cell coordinates with their view depth; out: the
//! cells of a buffer lowered where the triangle covers them.

use std::ops::Range;

use glam::Vec2;

use crate::util::round::{ceil_i32, floor_i32, index};

/// Corners closer than this to a triangle's edge (in cells) do not count as inside it.
const INSIDE_MARGIN: f32 = 1e-3;

/// Scratch space for rasterising triangles into a buffer, or into a strip of its rows.
pub(super) struct Raster {
    nx: usize,
    /// The rows of cells written (the buffer's, or a strip's): cell row `r` lies at
    /// `(r − rows.start) · nx` in the slice written.
    rows: Range<usize>,
    perspective: bool,
    /// Cells written so far: per triangle, the cells of its rows' spans, which hold
    /// every cell it covers whole and, at their ends, a few it does not (written
    /// unchanged).
    pub(super) cells_written: u64,
    /// Per corner of the current and the previous row: the depth there, or infinity
    /// where the corner is outside the triangle.
    corners: [Vec<f32>; 2],
}

impl Raster {
    /// Scratch space for the cell rows `rows` of a buffer `nx` cells wide.
    pub(super) fn new(nx: usize, rows: Range<usize>, perspective: bool) -> Raster {
        Raster {
            nx,
            rows,
            perspective,
            cells_written: 0,
            corners: [Vec::new(), Vec::new()],
        }
    }

    /// Writes one triangle (cell coordinates and depth per vertex) into `depth`, the
    /// cells of the raster's rows. Returns the cells it may have lowered, columns
    /// `x0..x1` of rows `y0..y1`, as `[x0, y0, x1, y1]`, where there are any.
    pub(super) fn triangle(&mut self, v: [[f32; 3]; 3], depth: &mut [f32]) -> Option<[usize; 4]> {
        let [a, mut b, mut c] = v.map(|p| (Vec2::new(p[0], p[1]), p[2]));
        if !(a.0.is_finite() && b.0.is_finite() && c.0.is_finite()) {
            return None;
        }
        let (lo, hi) = (a.0.min(b.0).min(c.0), a.0.max(b.0).max(c.0));
        // Corner indices inside the bounding box, clamped to the buffer.
        let x0 = ceil_i32(lo.x).max(0);
        let y0 = ceil_i32(lo.y).max(self.rows.start as i32);
        let x1 = floor_i32(hi.x).min(self.nx as i32);
        let y1 = floor_i32(hi.y).min(self.rows.end as i32);
        // A whole cell needs two corner columns and two corner rows.
        if !(x1 > x0 && y1 > y0) {
            return None;
        }
        let mut area = (b.0 - a.0).perp_dot(c.0 - a.0);
        if area < 0.0 {
            std::mem::swap(&mut b, &mut c);
            area = -area;
        }
        if area.is_nan() || area <= 0.0 {
            return None;
        }
        let (x0, y0, x1, y1) = (x0 as usize, y0 as usize, x1 as usize, y1 as usize);
        // Edge functions e(p) = (q − p0) ⟂ (p − p0), ≥ margin × |edge| inside.
        let edges = [(b.0, c.0), (c.0, a.0), (a.0, b.0)];
        let limits = edges.map(|(p, q)| INSIDE_MARGIN * (q - p).length());
        // Interpolated per vertex: depth (orthographic) or 1/depth (perspective).
        let val = |d: f32| if self.perspective { 1.0 / d } else { d };
        let (va, vb, vc) = (val(a.1), val(b.1), val(c.1));
        let inv_area = 1.0 / area;
        let ncols = x1 - x0 + 1;
        // (Rows padded to whole lanes of four corners. Only the corners of a row's span
        // are written and read, so what lies beyond is never cleared.)
        for r in &mut self.corners {
            if r.len() < ncols.next_multiple_of(4) {
                r.resize(ncols.next_multiple_of(4), f32::INFINITY);
            }
        }
        // Edge functions change by a constant per corner along a row.
        let step = edges.map(|(p0, q0)| -(q0 - p0).y);
        let mut spans = [(0, 0); 2];
        for (k, y) in (y0..=y1).enumerate() {
            let cur = k % 2;
            let start = Vec2::new(x0 as f32, y as f32);
            let e0 = edges.map(|(p0, q0)| (q0 - p0).perp_dot(start - p0));
            let (first, end) = inside_span(e0, step, limits, ncols);
            spans[cur] = (first, end);
            if first < end {
                // Whole lanes from the one the span starts in.
                let lanes = first / 4 * 4..end.next_multiple_of(4);
                let row = &mut self.corners[cur][lanes.clone()];
                // (Two calls, so that each is compiled for its projection.)
                let values = |row: &mut [f32], perspective| {
                    let v = [va, vb, vc];
                    corner_values(row, lanes.start, e0, step, limits, v, inv_area, perspective)
                };
                if self.perspective {
                    values(row, true);
                } else {
                    values(row, false);
                }
            }
            if k == 0 {
                continue;
            }
            // The cells with all four corners in both rows' spans (a corner outside
            // them is outside the triangle: its cell takes no value).
            let (lo, hi) = (
                spans[0].0.max(spans[1].0),
                spans[0].1.min(spans[1].1).saturating_sub(1),
            );
            if lo >= hi {
                continue;
            }
            let (prev, now) = (&self.corners[1 - cur], &self.corners[cur]);
            let m = hi - lo;
            let cells = &mut depth[(y - 1 - self.rows.start) * self.nx + x0 + lo..][..m];
            self.cells_written += m as u64;
            // (Four slices of one length, so that the loop compiles to vector code.)
            let (p0, p1, n0, n1) = (
                &prev[lo..hi],
                &prev[lo + 1..=hi],
                &now[lo..hi],
                &now[lo + 1..=hi],
            );
            for i in 0..m {
                let most = p0[i].max(p1[i]).max(n0[i]).max(n1[i]);
                cells[i] = cells[i].min(most);
            }
        }
        Some([x0, y0, x1, y1])
    }
}

/// The corners `first..end` of a row of `ncols` whose edge functions start at `e0` and
/// change by `step` per corner that may be inside the triangle (every edge function at
/// least its limit); those outside the span certainly are not. Each edge function that
/// changes by at least 1 per corner bounds the span on one side, two corners beyond
/// where it reaches its limit: the rounding of the edge functions (a few ulps of values
/// up to the squared buffer side) moves that by far less than a corner. An edge more
/// nearly along the row bounds nothing.
#[inline]
fn inside_span(e0: [f32; 3], step: [f32; 3], limits: [f32; 3], ncols: usize) -> (usize, usize) {
    let (mut lo, mut hi) = (0.0f32, ncols as f32);
    for j in 0..3 {
        if step[j].abs() >= 1.0 {
            let at = (limits[j] - e0[j]) / step[j];
            if step[j] > 0.0 {
                lo = lo.max(at - 2.0);
            } else {
                hi = hi.min(at + 3.0);
            }
        }
    }
    // (Saturating conversions: a span wholly before the row ends at 0.)
    let first = index(lo).min(ncols);
    let end = index(hi).min(ncols);
    (first, end.max(first))
}

/// The depths at the corners of a row whose edge functions start at `e0` and change by
/// `step` per corner, where all three reach their `limits` (inside the triangle), and
/// infinity where one does not: a cell with a corner outside then takes no value. The
/// edge functions from the row's start with one rounding, not accumulated: the inside
/// test must stay within its margin across a thousand corners. `v`: the values at the
/// triangle's corners (depth, or 1/depth in `perspective`). Four corners at a time:
/// `row` holds a whole number of fours, the row's corners from `first` on.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn corner_values(
    row: &mut [f32],
    first: usize,
    e0: [f32; 3],
    step: [f32; 3],
    limits: [f32; 3],
    v: [f32; 3],
    inv_area: f32,
    perspective: bool,
) {
    use glam::{BVec4A, Vec4};
    let lane = Vec4::new(0.0, 1.0, 2.0, 3.0);
    let (e0v, stepv, limv) = (
        e0.map(Vec4::splat),
        step.map(Vec4::splat),
        limits.map(Vec4::splat),
    );
    let vv = v.map(Vec4::splat);
    let mut at = first;
    // (`row` is whole lanes: the last corners as a lane of four too.)
    debug_assert!(row.len().is_multiple_of(4));
    for out in row.chunks_exact_mut(4) {
        let i = Vec4::splat(at as f32) + lane;
        let e = [0, 1, 2].map(|j| e0v[j] + stepv[j] * i);
        let inside: BVec4A = e[0].cmpge(limv[0]) & e[1].cmpge(limv[1]) & e[2].cmpge(limv[2]);
        let w = (e[0] * vv[0] + e[1] * vv[1] + e[2] * vv[2]) * inv_area;
        let d = if perspective { Vec4::ONE / w } else { w };
        Vec4::select(inside, d, Vec4::INFINITY).write_to_slice(out);
        at += 4;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Four corners at a time give what one at a time gives, bit for bit: rows of every
    /// length up to 13 (whole lanes and the rest), corners in and out of the triangle,
    /// depth and 1/depth.
    #[test]
    fn corners_four_at_a_time_are_corners_one_at_a_time() {
        let mut lcg = crate::util::test_rng::Lcg(3);
        let mut next = |scale: f32| (lcg.f32() - 0.5) * scale;
        for trial in 0..400 {
            let e0 = [next(40.0), next(40.0), next(40.0)];
            let step = [next(8.0), next(8.0), next(8.0)];
            let limits = [next(0.01).abs(); 3];
            let v = [next(10.0) + 20.0, next(10.0) + 20.0, next(10.0) + 20.0];
            let inv_area = 1.0 / (next(30.0).abs() + 1.0);
            let perspective = trial % 2 == 0;
            let len = 4 * (trial % 5);
            let mut row = vec![f32::NAN; len];
            corner_values(&mut row, 0, e0, step, limits, v, inv_area, perspective);
            for (i, &got) in row.iter().enumerate() {
                let i = i as f32;
                let e = [0, 1, 2].map(|j| e0[j] + step[j] * i);
                let want = if e.iter().zip(&limits).all(|(e, l)| e >= l) {
                    let w = (e[0] * v[0] + e[1] * v[1] + e[2] * v[2]) * inv_area;
                    if perspective {
                        1.0 / w
                    } else {
                        w
                    }
                } else {
                    f32::INFINITY
                };
                assert_eq!(got.to_bits(), want.to_bits(), "trial {trial}, corner {i}");
            }
        }
    }

    /// [`Raster::triangle`], one corner and one cell at a time over the whole bounding
    /// box, each corner's edge functions as [`corner_values`] rounds them.
    fn raster_reference(
        nx: usize,
        ny: usize,
        perspective: bool,
        v: [[f32; 3]; 3],
        depth: &mut [f32],
    ) {
        let [a, mut b, mut c] = v.map(|p| (Vec2::new(p[0], p[1]), p[2]));
        let (lo, hi) = (a.0.min(b.0).min(c.0), a.0.max(b.0).max(c.0));
        let (x0, y0) = (lo.x.ceil().max(0.0) as usize, lo.y.ceil().max(0.0) as usize);
        let (x1, y1) = (
            (hi.x.floor() as i64).min(nx as i64),
            (hi.y.floor() as i64).min(ny as i64),
        );
        if x1 <= x0 as i64 || y1 <= y0 as i64 {
            return;
        }
        let (x1, y1) = (x1 as usize, y1 as usize);
        if (b.0 - a.0).perp_dot(c.0 - a.0) < 0.0 {
            std::mem::swap(&mut b, &mut c);
        }
        let area = (b.0 - a.0).perp_dot(c.0 - a.0);
        let edges = [(b.0, c.0), (c.0, a.0), (a.0, b.0)];
        let limits = edges.map(|(p, q)| INSIDE_MARGIN * (q - p).length());
        let val = |d: f32| if perspective { 1.0 / d } else { d };
        let vv = [val(a.1), val(b.1), val(c.1)];
        let step = edges.map(|(p0, q0)| -(q0 - p0).y);
        let corner = |i: usize, y: usize| {
            let start = Vec2::new(x0 as f32, y as f32);
            let e = edges.map(|(p0, q0)| (q0 - p0).perp_dot(start - p0));
            let e = [0, 1, 2].map(|j| e[j] + step[j] * (i - x0) as f32);
            if (0..3).all(|j| e[j] >= limits[j]) {
                let w = (e[0] * vv[0] + e[1] * vv[1] + e[2] * vv[2]) * (1.0 / area);
                if perspective {
                    1.0 / w
                } else {
                    w
                }
            } else {
                f32::INFINITY
            }
        };
        for y in y0 + 1..=y1 {
            for x in x0..x1 {
                let most = corner(x, y - 1)
                    .max(corner(x + 1, y - 1))
                    .max(corner(x, y))
                    .max(corner(x + 1, y));
                let d = &mut depth[(y - 1) * nx + x];
                *d = d.min(most);
            }
        }
    }

    /// The raster writes what rasterising every corner of every triangle's bounding box
    /// writes, bit for bit: random triangles of every shape (thin ones, ones with an
    /// edge nearly along the rows, ones reaching past the buffer), in one buffer, with
    /// depth and with 1/depth.
    #[test]
    fn row_spans_raster_what_whole_rows_raster() {
        let mut lcg = crate::util::test_rng::Lcg(17);
        let mut next = |scale: f32| lcg.f32() * scale;
        let (nx, ny) = (61, 47);
        for perspective in [false, true] {
            let mut raster = Raster::new(nx, 0..ny, perspective);
            let (mut got, mut want) = (vec![f32::INFINITY; nx * ny], vec![f32::INFINITY; nx * ny]);
            for t in 0..3000 {
                let centre = [next(80.0) - 10.0, next(66.0) - 10.0];
                let size = [2.0, 10.0, 60.0][t % 3];
                let mut v = [0; 3].map(|_| {
                    [
                        centre[0] + (next(2.0) - 1.0) * size,
                        centre[1] + (next(2.0) - 1.0) * size,
                        next(10.0) + 1.0,
                    ]
                });
                if t % 5 == 0 {
                    // An edge almost along the rows.
                    v[1][1] = v[0][1] + (next(2.0) - 1.0) * 0.05;
                }
                raster.triangle(v, &mut got);
                raster_reference(nx, ny, perspective, v, &mut want);
            }
            let written = want.iter().filter(|d| d.is_finite()).count();
            assert!(written > nx * ny / 2, "{written} cells written");
            for (k, (g, w)) in got.iter().zip(&want).enumerate() {
                assert_eq!(
                    g.to_bits(),
                    w.to_bits(),
                    "cell {k} ({}, {})",
                    k % nx,
                    k / nx
                );
            }
        }
    }
}
