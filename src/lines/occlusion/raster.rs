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
        self.convex(v, depth)
    }

    /// Writes one planar convex polygon of 3 to 12 corners (in order, cell coordinates
    /// and depth) into `depth`, as [`Raster::triangle`] does: a cell takes a value where
    /// all four of its corners lie inside the polygon, the largest of the depths at them
    /// of the plane through three of its corners (of a quadrilateral, the three that
    /// make the largest triangle; of a larger polygon, the largest triangle of corners a
    /// third of the way round from each other). More corners write nothing.
    pub(super) fn polygon(&mut self, v: &[[f32; 3]], depth: &mut [f32]) -> Option<[usize; 4]> {
        fn fixed<const N: usize>(v: &[[f32; 3]]) -> [[f32; 3]; N] {
            std::array::from_fn(|k| v[k])
        }
        match v.len() {
            3 => self.convex::<3>(fixed(v), depth),
            4 => self.convex::<4>(fixed(v), depth),
            5 => self.convex::<5>(fixed(v), depth),
            6 => self.convex::<6>(fixed(v), depth),
            7 => self.convex::<7>(fixed(v), depth),
            8 => self.convex::<8>(fixed(v), depth),
            9 => self.convex::<9>(fixed(v), depth),
            10 => self.convex::<10>(fixed(v), depth),
            11 => self.convex::<11>(fixed(v), depth),
            12 => self.convex::<12>(fixed(v), depth),
            _ => None,
        }
    }

    /// A convex polygon of `N` corners: see [`Raster::polygon`]. Row by row of cell corners, the depths at the corners inside
    /// it; each cell between two rows takes the largest of its four corners' depths.
    #[inline(always)]
    fn convex<const N: usize>(
        &mut self,
        v: [[f32; 3]; N],
        depth: &mut [f32],
    ) -> Option<[usize; 4]> {
        let poly = Polygon::new(v, self.nx, &self.rows, self.perspective)?;
        let ncols = poly.x1 - poly.x0 + 1;
        // (Rows padded to whole lanes of four corners. Only the corners of a row's span
        // are written and read, so what lies beyond is never cleared.)
        for r in &mut self.corners {
            if r.len() < ncols.next_multiple_of(4) {
                r.resize(ncols.next_multiple_of(4), f32::INFINITY);
            }
        }
        let mut spans = [(0, 0); 2];
        for (k, y) in (poly.y0..=poly.y1).enumerate() {
            let cur = k % 2;
            spans[cur] = self.corner_row(&poly, y, ncols, cur);
            if k > 0 {
                self.lower_cells(depth, poly.x0, y - 1, spans, cur);
            }
        }
        Some([poly.x0, poly.y0, poly.x1, poly.y1])
    }

    /// The depths at the corners of row `y` inside `poly`, into corner row `cur`;
    /// returns the span of corners that may be inside.
    #[inline(always)]
    fn corner_row<const N: usize>(
        &mut self,
        poly: &Polygon<N>,
        y: usize,
        ncols: usize,
        cur: usize,
    ) -> (usize, usize) {
        let start = Vec2::new(poly.x0 as f32, y as f32);
        let at_start = |(p0, q0): (Vec2, Vec2)| (q0 - p0).perp_dot(start - p0);
        let e0 = poly.sides.map(at_start);
        let (first, end) = inside_span(e0, poly.step, poly.limits, ncols);
        if first < end {
            // Whole lanes from the one the span starts in.
            let lanes = first / 4 * 4..end.next_multiple_of(4);
            let row = &mut self.corners[cur][lanes.clone()];
            let inside = Edges {
                e0,
                step: poly.step,
                limits: poly.limits,
            };
            let plane = (N != 3).then(|| Edges {
                e0: poly.plane.map(at_start),
                step: poly.plane_step,
                limits: [0.0; 3],
            });
            // (Two calls, so that each is compiled for its projection.)
            let values = |row: &mut [f32], perspective| {
                let (v, inv) = (poly.values, poly.inv_area);
                corner_values(
                    row,
                    lanes.start,
                    &inside,
                    plane.as_ref(),
                    v,
                    inv,
                    perspective,
                )
            };
            if self.perspective {
                values(row, true);
            } else {
                values(row, false);
            }
        }
        (first, end)
    }

    /// Lowers the cells of cell row `row` (from column `x0`) that have all four
    /// corners in both corner rows' `spans` (a corner outside them is outside the
    /// polygon: its cell takes no value) to the largest of their corners' depths.
    #[inline(always)]
    fn lower_cells(
        &mut self,
        depth: &mut [f32],
        x0: usize,
        row: usize,
        spans: [(usize, usize); 2],
        cur: usize,
    ) {
        let (lo, hi) = (
            spans[0].0.max(spans[1].0),
            spans[0].1.min(spans[1].1).saturating_sub(1),
        );
        if lo >= hi {
            return;
        }
        let (prev, now) = (&self.corners[1 - cur], &self.corners[cur]);
        let m = hi - lo;
        let cells = &mut depth[(row - self.rows.start) * self.nx + x0 + lo..][..m];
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
}

/// A convex polygon set up for the raster: the corners of the cells it may cover, its
/// sides' edge functions and its depth plane's.
struct Polygon<const N: usize> {
    /// Corner columns `x0..=x1` and rows `y0..=y1` inside its bounding box.
    x0: usize,
    y0: usize,
    x1: usize,
    y1: usize,
    /// Its sides, counter-clockwise, each edge function e(p) = (q − p0) ⟂ (p − p0) at
    /// least its limit (margin × |side|) inside, changing by `step` per corner along a
    /// row.
    sides: [(Vec2, Vec2); N],
    limits: [f32; N],
    step: [f32; N],
    /// The depth triangle's sides, opposite each of its corners (for a triangle, its
    /// sides), and their change per corner.
    plane: [(Vec2, Vec2); 3],
    plane_step: [f32; 3],
    /// The interpolated values at the depth triangle's corners (depth, or 1/depth in
    /// perspective), and 1 / its doubled area.
    values: [f32; 3],
    inv_area: f32,
}

impl<const N: usize> Polygon<N> {
    /// `v` (cell coordinates and depth per corner) set up for a raster of `nx` columns
    /// and the cell rows `rows`; `None` where it covers no whole cell there.
    #[inline(always)]
    fn new(
        v: [[f32; 3]; N],
        nx: usize,
        rows: &Range<usize>,
        perspective: bool,
    ) -> Option<Polygon<N>> {
        let mut pts = v.map(|p| (Vec2::new(p[0], p[1]), p[2]));
        if !pts.iter().all(|p| p.0.is_finite()) {
            return None;
        }
        let mut tri = [0, 1, 2];
        if N == 4 {
            // The depth from the largest of the four triangles of three corners: the
            // fourth corner's barycentric coordinates in it are then within [−1, 1], so
            // that the plane's roundings grow little beyond the triangle.
            let area = |k: usize| {
                let (a, b, c) = (pts[k].0, pts[(k + 1) % N].0, pts[(k + 2) % N].0);
                (b - a).perp_dot(c - a).abs()
            };
            let best = (1..N).fold(0, |m, k| if area(k) > area(m) { k } else { m });
            pts.rotate_left(best);
        } else if N > 4 {
            // Counter-clockwise, and the depth from the largest of the triangles of
            // corners a third of the way round from each other.
            let twice: f32 = (0..N).map(|k| pts[k].0.perp_dot(pts[(k + 1) % N].0)).sum();
            if twice < 0.0 {
                pts.reverse();
            }
            let at = |i: usize| [i, (i + N / 3) % N, (i + 2 * N / 3) % N];
            let area = |[i, j, k]: [usize; 3]| (pts[j].0 - pts[i].0).perp_dot(pts[k].0 - pts[i].0);
            tri = (1..N)
                .map(at)
                .fold(at(0), |m, t| if area(t) > area(m) { t } else { m });
        }
        let (lo, hi) = pts[1..].iter().fold((pts[0].0, pts[0].0), |(lo, hi), p| {
            (lo.min(p.0), hi.max(p.0))
        });
        // Corner indices inside the bounding box, clamped to the buffer.
        let x0 = ceil_i32(lo.x).max(0);
        let y0 = ceil_i32(lo.y).max(rows.start as i32);
        let x1 = floor_i32(hi.x).min(nx as i32);
        let y1 = floor_i32(hi.y).min(rows.end as i32);
        // A whole cell needs two corner columns and two corner rows.
        if !(x1 > x0 && y1 > y0) {
            return None;
        }
        // Counter-clockwise: the depth triangle's corners b and c swapped, and the
        // polygon's order reversed, where its first three run the other way (a larger
        // polygon is counter-clockwise already).
        let (a, mut b, mut c) = (pts[tri[0]], pts[tri[1]], pts[tri[2]]);
        let mut area = (b.0 - a.0).perp_dot(c.0 - a.0);
        if area < 0.0 && N <= 4 {
            std::mem::swap(&mut b, &mut c);
            area = -area;
            pts[1..].reverse();
        }
        if area.is_nan() || area <= 0.0 {
            return None;
        }
        let plane = [(b.0, c.0), (c.0, a.0), (a.0, b.0)];
        let sides: [(Vec2, Vec2); N] = if N == 3 {
            std::array::from_fn(|k| plane[k])
        } else {
            std::array::from_fn(|k| (pts[k].0, pts[(k + 1) % N].0))
        };
        // Interpolated per vertex: depth (orthographic) or 1/depth (perspective).
        let val = |d: f32| if perspective { 1.0 / d } else { d };
        Some(Polygon {
            x0: x0 as usize,
            y0: y0 as usize,
            x1: x1 as usize,
            y1: y1 as usize,
            sides,
            limits: sides.map(|(p, q)| INSIDE_MARGIN * (q - p).length()),
            step: sides.map(|(p0, q0)| -(q0 - p0).y),
            plane,
            plane_step: plane.map(|(p0, q0)| -(q0 - p0).y),
            values: [val(a.1), val(b.1), val(c.1)],
            inv_area: 1.0 / area,
        })
    }
}

/// `N` edge functions along a row of corners: their values at its first corner, their
/// change per corner, and the least value inside.
struct Edges<const N: usize> {
    e0: [f32; N],
    step: [f32; N],
    limits: [f32; N],
}

/// The corners `first..end` of a row of `ncols` whose edge functions start at `e0` and
/// change by `step` per corner that may be inside the triangle (every edge function at
/// least its limit); those outside the span certainly are not. Each edge function that
/// changes by at least 1 per corner bounds the span on one side, two corners beyond
/// where it reaches its limit: the rounding of the edge functions (a few ulps of values
/// up to the squared buffer side) moves that by far less than a corner. An edge more
/// nearly along the row bounds nothing.
#[inline]
fn inside_span<const N: usize>(
    e0: [f32; N],
    step: [f32; N],
    limits: [f32; N],
    ncols: usize,
) -> (usize, usize) {
    let (mut lo, mut hi) = (0.0f32, ncols as f32);
    for j in 0..N {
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

/// The depths at the corners of a row where all the polygon's `inside` edge functions
/// reach their limits, and infinity where one does not: a cell with a corner outside then
/// takes no value. The depth is interpolated with the edge functions of the depth
/// triangle, `plane` (`None`: a triangle, whose own edges they are), from `v`, the
/// values at the triangle's corners (depth, or 1/depth in `perspective`). The edge
/// functions from the row's start with one rounding, not accumulated: the inside test
/// must stay within its margin across a thousand corners. Four corners at a time: `row`
/// holds a whole number of fours, the row's corners from `first` on.
#[inline(always)]
fn corner_values<const N: usize>(
    row: &mut [f32],
    first: usize,
    inside: &Edges<N>,
    plane: Option<&Edges<3>>,
    v: [f32; 3],
    inv_area: f32,
    perspective: bool,
) {
    use glam::{BVec4A, Vec4};
    let lane = Vec4::new(0.0, 1.0, 2.0, 3.0);
    let splat = |e: &Edges<N>| (e.e0.map(Vec4::splat), e.step.map(Vec4::splat));
    let (e0v, stepv) = splat(inside);
    let limv = inside.limits.map(Vec4::splat);
    let plane_v = plane.map(|p| (p.e0.map(Vec4::splat), p.step.map(Vec4::splat)));
    let vv = v.map(Vec4::splat);
    let mut at = first;
    // (`row` is whole lanes: the last corners as a lane of four too.)
    debug_assert!(row.len().is_multiple_of(4));
    for out in row.chunks_exact_mut(4) {
        let i = Vec4::splat(at as f32) + lane;
        let e: [Vec4; N] = std::array::from_fn(|j| e0v[j] + stepv[j] * i);
        let mut within: BVec4A = e[0].cmpge(limv[0]);
        for j in 1..N {
            within &= e[j].cmpge(limv[j]);
        }
        let ep: [Vec4; 3] = match &plane_v {
            None => std::array::from_fn(|j| e[j]),
            Some((p0, ps)) => std::array::from_fn(|j| p0[j] + ps[j] * i),
        };
        let w = (ep[0] * vv[0] + ep[1] * vv[1] + ep[2] * vv[2]) * inv_area;
        let d = if perspective { Vec4::ONE / w } else { w };
        Vec4::select(within, d, Vec4::INFINITY).write_to_slice(out);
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
            let inside = Edges { e0, step, limits };
            corner_values(&mut row, 0, &inside, None, v, inv_area, perspective);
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

    /// A polygon writes a cell only where brute force (in f64) finds all four of the
    /// cell's corners inside it, and then at least the largest depth of its plane at
    /// them; and it writes every cell whose corners lie inside by a twentieth of a cell,
    /// those its diagonals cut too. Random convex polygons of 4 to 12 corners and every
    /// size, either winding, in both projections.
    #[test]
    fn a_polygon_writes_the_cells_it_covers_whole() {
        let mut lcg = crate::util::test_rng::Lcg(23);
        let mut next = || lcg.f32() as f64;
        let (nx, ny) = (64, 48);
        let mut across = 0;
        for perspective in [false, true] {
            let mut raster = Raster::new(nx, 0..ny, perspective);
            for t in 0..600 {
                let (cx, cy) = (next() * 64.0, next() * 48.0);
                let (rx, ry) = (1.0 + next() * 30.0, 1.0 + next() * 30.0);
                let n = 4 + t % 9;
                let mut ang: Vec<f64> = (0..n).map(|_| next() * std::f64::consts::TAU).collect();
                ang.sort_by(f64::total_cmp);
                if t % 2 == 1 {
                    ang.reverse();
                }
                let pts: Vec<[f64; 2]> = ang
                    .iter()
                    .map(|a| {
                        [
                            (cx + rx * a.cos()) as f32 as f64,
                            (cy + ry * a.sin()) as f32 as f64,
                        ]
                    })
                    .collect();
                // The interpolated value (depth, or 1/depth) is affine in the image.
                let (p0, px, py) = (1.0 + next(), (next() - 0.5) * 0.01, (next() - 0.5) * 0.01);
                let value = |x: f64, y: f64| p0 + px * x + py * y;
                let depth = |x: f64, y: f64| {
                    if perspective {
                        1.0 / value(x, y)
                    } else {
                        value(x, y)
                    }
                };
                let v: Vec<[f32; 3]> = pts
                    .iter()
                    .map(|p| [p[0] as f32, p[1] as f32, depth(p[0], p[1]) as f32])
                    .collect();
                let mut got = vec![f32::INFINITY; nx * ny];
                raster.polygon(&v, &mut got);
                // Signed distances of a point from each side, positive inside.
                let orient = if t % 2 == 1 { -1.0 } else { 1.0 };
                let inside_by = |x: f64, y: f64| {
                    (0..n)
                        .map(|k| {
                            let (a, b) = (pts[k], pts[(k + 1) % n]);
                            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
                            orient * (dx * (y - a[1]) - dy * (x - a[0])) / dx.hypot(dy).max(1e-12)
                        })
                        .fold(f64::INFINITY, f64::min)
                };
                for j in 0..ny {
                    for i in 0..nx {
                        let corners = [(i, j), (i + 1, j), (i, j + 1), (i + 1, j + 1)]
                            .map(|(x, y)| (x as f64, y as f64));
                        let inside = corners
                            .iter()
                            .map(|&(x, y)| inside_by(x, y))
                            .fold(f64::INFINITY, f64::min);
                        let g = got[j * nx + i];
                        if g.is_finite() {
                            assert!(
                                inside > -1e-4,
                                "{perspective}, polygon {t}, cell ({i}, {j}): {inside}"
                            );
                            let most = corners
                                .iter()
                                .map(|&(x, y)| depth(x, y))
                                .fold(f64::MIN, f64::max);
                            assert!(
                                g as f64 >= most * (1.0 - 1e-5),
                                "{perspective}, polygon {t}, cell ({i}, {j}): {g} {most}"
                            );
                        } else {
                            assert!(
                                inside < 0.05,
                                "{perspective}, polygon {t}, cell ({i}, {j}) left out"
                            );
                        }
                        // Cells the diagonal from the first corner to the third cuts.
                        let (a, c) = (pts[0], pts[2]);
                        let side = |(x, y): (f64, f64)| {
                            (c[0] - a[0]) * (y - a[1]) - (c[1] - a[1]) * (x - a[0])
                        };
                        if g.is_finite()
                            && corners.iter().any(|&p| side(p) > 0.0)
                            && corners.iter().any(|&p| side(p) < 0.0)
                        {
                            across += 1;
                        }
                    }
                }
            }
        }
        assert!(across > 1000, "{across} cells across a diagonal written");
    }
}
