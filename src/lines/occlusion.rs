//! A conservative occlusion buffer, per view: proves points and whole edges hidden
//! without casting a ray.
//!
//! Per cell of a grid over the image, the buffer keeps the smallest, over the triangles
//! that cover the *whole* cell, of that triangle's *largest* view depth within the cell
//! (a triangle that covers only part of a cell writes nothing). A point deeper than that
//! value (by more than a margin) at its cell is certainly hidden: one triangle lies in
//! front of it over the whole cell, so the ray from the point toward the eye meets that
//! triangle. The edge's own faces can never prove it hidden — their depth at the point is
//! the point's own — so the buffer's answer is the answer of the ray test of
//! [`crate::lines::visibility`], and where it cannot be sure it says so and the ray is cast.
//!
//! Cheap on big occluders (LEGO brick faces, CAD planes), useless on fine triangles
//! (scans), exact either way. See `design/visibility.md`, "Fewer rays".

use glam::{Vec2, Vec3};
use rayon::prelude::*;

use crate::camera::{Camera, NEAR_REL};
use crate::mesh::bvh::RAY_OFFSET_REL;
use crate::util::round::{ceil_i32, floor_i32, index};

/// The smallest buffer worth building, in cells along the longer image side.
const MIN_SIDE: f32 = 128.0;

/// Triangles sampled, at most, to estimate the occluders' projected area.
const AREA_SAMPLE: usize = 1 << 16;

/// Cells a side of the blocks of [`OcclusionBuffer::block_max`].
const BLOCK: usize = 4;

/// Corners closer than this to a triangle's edge (in cells) do not count as inside it.
const INSIDE_MARGIN: f32 = 1e-3;

/// How far (in cells) the image of what is tested is padded, past the rounding of its
/// projection.
const PAD: f32 = 1e-3;

/// The buffer of one view.
pub struct OcclusionBuffer {
    nx: usize,
    ny: usize,
    /// Buffer cells per image pixel.
    cells_per_px: f32,
    /// Per cell (row-major): the least over triangles covering the whole cell of their
    /// largest depth in it; `f32::INFINITY` where no triangle covers it.
    depth: Vec<f32>,
    /// Per block of [`BLOCK`] × [`BLOCK`] cells (row-major, `bx` × `by` blocks): the
    /// largest of its cells' depths, so that a segment deep behind everything around it
    /// is proven hidden without walking its cells.
    block_max: Vec<f32>,
    bx: usize,
    by: usize,
    /// How much deeper than the buffer a point must be to count as hidden: twice the
    /// ray offset, so that the ray test would meet the occluder past its starting offset.
    margin: f32,
    perspective: bool,
    /// The near plane's view depth.
    near: f32,
}

impl OcclusionBuffer {
    /// Rasterises the `triangles` (vertex ids into `positions`, centred frame) for which
    /// `occluder(index)` holds, as seen by `camera`. Leaving triangles out only makes the
    /// buffer prove less.
    ///
    /// The raster costs about the triangles' projected area in cells, so the cells are
    /// made as large as needed to keep that area within `budget` (and at least one pixel,
    /// at most `max_side` along the longer image side): coarser cells prove less, but
    /// large occluders still cover them. `None` when the budget allows no buffer of
    /// 128 cells along the longer side: the rays are cheaper then.
    pub fn new(
        positions: &[Vec3],
        triangles: &[[u32; 3]],
        occluder: impl Fn(usize) -> bool + Sync,
        camera: &Camera,
        diagonal: f32,
        max_side: u32,
        budget: f64,
    ) -> Option<OcclusionBuffer> {
        let (w, h) = (camera.width as f32, camera.height as f32);
        let near = NEAR_REL * diagonal;
        let perspective = camera.is_perspective();
        // Vertices in pixels, with their depth (NaN: before the near plane).
        let mut projected: Vec<[f32; 3]> = positions
            .par_iter()
            .map(|&p| {
                let d = camera.depth(p);
                if perspective && d < near {
                    return [f32::NAN; 3];
                }
                let q = camera.project(p).0;
                [q.x, q.y, d]
            })
            .collect();
        // Projected bounding-box area of the occluders, each clipped to the image: on a
        // large mesh estimated from an even sample of the triangles (it only sizes the
        // cells; the buffer's answers are exact at any size).
        let stride = (triangles.len() / AREA_SAMPLE).max(1);
        let area: f64 = triangles
            .par_iter()
            .enumerate()
            .step_by(stride)
            .filter(|&(f, _)| occluder(f))
            .map(|(_, t)| {
                let [a, b, c] = t.map(|v| projected[v as usize]);
                let lo = (
                    a[0].min(b[0]).min(c[0]).max(0.0),
                    a[1].min(b[1]).min(c[1]).max(0.0),
                );
                let hi = (
                    a[0].max(b[0]).max(c[0]).min(w),
                    a[1].max(b[1]).max(c[1]).min(h),
                );
                let r = (hi.0 - lo.0).max(0.0) as f64 * (hi.1 - lo.1).max(0.0) as f64;
                if r.is_finite() {
                    r
                } else {
                    0.0
                }
            })
            .sum::<f64>()
            * stride as f64;
        let cells_per_px = (max_side as f32 / w.max(h))
            .min((budget / area.max(1.0)).sqrt() as f32)
            .min(1.0);
        if cells_per_px < 1.0 && w.max(h) * cells_per_px < MIN_SIDE {
            return None;
        }
        let nx = (w * cells_per_px).ceil() as usize;
        let ny = (h * cells_per_px).ceil() as usize;
        if cells_per_px < 1.0 {
            projected.par_iter_mut().for_each(|p| {
                p[0] *= cells_per_px;
                p[1] *= cells_per_px;
            });
        }
        // One buffer per thread over its share of the triangles, then the least of them.
        let threads = rayon::current_num_threads().max(1);
        let chunk = triangles.len().div_ceil(threads).max(1);
        let buffers: Vec<Vec<f32>> = triangles
            .par_chunks(chunk)
            .enumerate()
            .map(|(k, tris)| {
                let mut depth = vec![f32::INFINITY; nx * ny];
                let mut raster = Raster::new(nx, ny, perspective);
                for (i, t) in tris.iter().enumerate() {
                    if occluder(k * chunk + i) {
                        raster.triangle(t.map(|v| projected[v as usize]), &mut depth);
                    }
                }
                depth
            })
            .collect();
        let mut iter = buffers.into_iter();
        let mut depth = iter.next().unwrap_or_else(|| vec![f32::INFINITY; nx * ny]);
        for other in iter {
            depth
                .par_iter_mut()
                .zip(other.par_iter())
                .for_each(|(a, &b)| *a = a.min(b));
        }
        let (bx, by) = (nx.div_ceil(BLOCK), ny.div_ceil(BLOCK));
        let block_max = (0..bx * by)
            .into_par_iter()
            .map(|k| {
                let (i, j) = (k % bx * BLOCK, k / bx * BLOCK);
                let mut most = f32::NEG_INFINITY;
                for row in j..(j + BLOCK).min(ny) {
                    for &d in &depth[row * nx + i..row * nx + (i + BLOCK).min(nx)] {
                        most = most.max(d);
                    }
                }
                most
            })
            .collect();
        Some(OcclusionBuffer {
            nx,
            ny,
            cells_per_px,
            depth,
            block_max,
            bx,
            by,
            margin: 2.0 * RAY_OFFSET_REL * diagonal,
            perspective,
            near,
        })
    }

    /// Whether a point at image position `px` with view depth `depth` is certainly
    /// hidden. `false` means "not proven", not "visible".
    #[inline]
    pub fn hides_point(&self, px: Vec2, depth: f32) -> bool {
        let c = px * self.cells_per_px;
        if !(c.x >= 0.0 && c.y >= 0.0) {
            return false;
        }
        let (i, j) = (index(c.x), index(c.y));
        i < self.nx && j < self.ny && self.depth[j * self.nx + i] < depth - self.margin
    }

    /// Whether every point of the image segment a→b is certainly hidden, by more than
    /// `slack` in depth, where the 3D segment behind it has view depths `da` at a and `db`
    /// at b. Walks the cells the segment passes through along its major axis, comparing
    /// each with the least depth of the segment's part in that column (or row).
    pub fn hides_segment(&self, a: Vec2, b: Vec2, da: f32, db: f32, slack: f32) -> bool {
        let margin = self.margin + slack;
        let (a, b) = (a * self.cells_per_px, b * self.cells_per_px);
        let (nx, ny) = (self.nx as f32, self.ny as f32);
        let inside = |p: Vec2| p.x >= 0.0 && p.y >= 0.0 && p.x < nx && p.y < ny;
        if !(inside(a) && inside(b)) {
            return false;
        }
        // Most edges that are not hidden fail here, before the walk.
        let mid = (a + b) * 0.5;
        let dm = if self.perspective {
            2.0 / (1.0 / da + 1.0 / db)
        } else {
            0.5 * (da + db)
        };
        if self.depth[index(mid.y) * self.nx + index(mid.x)] >= dm - margin {
            return false;
        }
        // Deeper than every cell of the blocks its box touches: hidden, without the walk.
        // (The segment is least deep at one of its ends, in either projection.)
        let least = da.min(db) - margin;
        // (The box padded as the walk below pads its cells.)
        let (lo, hi) = ((a.min(b) - PAD).max(Vec2::ZERO), a.max(b) + PAD);
        if self.blocks_nearer(lo, hi, least, 9) {
            return true;
        }
        // Depth at image fraction s: linear in orthographic views; in perspective 1/depth
        // is the linear one.
        let depth_at = |s: f32| {
            if self.perspective {
                1.0 / ((1.0 - s) / da + s / db)
            } else {
                da + (db - da) * s
            }
        };
        let d = b - a;
        let x_major = d.x.abs() >= d.y.abs();
        // Coordinates as (major, minor).
        let swap = |p: Vec2| if x_major { p } else { Vec2::new(p.y, p.x) };
        let (a, b) = (swap(a), swap(b));
        let span = b.x - a.x;
        let (lo, hi) = (a.x.min(b.x), a.x.max(b.x));
        for c in index(lo)..=index(hi) {
            // The part of the segment whose major coordinate lies in [c, c + 1].
            let (s0, s1) = if span.abs() < 1e-9 {
                (0.0, 1.0)
            } else {
                let sa = ((c as f32 - a.x) / span).clamp(0.0, 1.0);
                let sb = ((c as f32 + 1.0 - a.x) / span).clamp(0.0, 1.0);
                (sa.min(sb), sa.max(sb))
            };
            let (n0, n1) = (a.y + (b.y - a.y) * s0, a.y + (b.y - a.y) * s1);
            let least = depth_at(s0).min(depth_at(s1)) - margin;
            let (r0, r1) = (index(n0.min(n1) - PAD), index(n0.max(n1) + PAD));
            for r in r0..=r1 {
                let (i, j) = if x_major { (c, r) } else { (r, c) };
                if i >= self.nx || j >= self.ny || self.depth[j * self.nx + i] >= least {
                    return false;
                }
            }
        }
        true
    }

    /// Whether every point of the box `lo`..`hi` (centred frame) is certainly hidden
    /// from `camera`, the view the buffer was built for: the box's image (its corners'
    /// bounds, padded) lies within the buffer, and every cell it touches is nearer than
    /// the box's nearest corner by the margin. The box's image must be small (a few
    /// hundred cells) to be walked; a larger one is proven only by the blocks.
    pub fn hides_box(&self, camera: &Camera, lo: Vec3, hi: Vec3) -> bool {
        let (a, b, least) = if self.perspective {
            let mut least = f32::INFINITY;
            let (mut a, mut b) = (Vec2::INFINITY, Vec2::NEG_INFINITY);
            for k in 0..8 {
                let c = Vec3::select(glam::BVec3::new(k & 1 != 0, k & 2 != 0, k & 4 != 0), hi, lo);
                let d = camera.depth(c);
                // (NaN fails here too.)
                if d.is_nan() || d < self.near {
                    return false;
                }
                least = least.min(d);
                let q = camera.project(c).0;
                a = a.min(q);
                b = b.max(q);
            }
            (a, b, least)
        } else {
            // An orthographic image of the box: its centre's, give or take the half
            // extent along each image axis.
            let (c, h) = ((lo + hi) * 0.5, (hi - lo) * 0.5);
            let q = camera.project(c).0;
            let r =
                camera.scale * Vec2::new(camera.right.abs().dot(h), camera.true_up.abs().dot(h));
            (q - r, q + r, camera.depth(c) - camera.forward.abs().dot(h))
        };
        let least = least - self.margin;
        let (a, b) = (a * self.cells_per_px - PAD, b * self.cells_per_px + PAD);
        if !(a.x >= 0.0 && a.y >= 0.0 && b.x < self.nx as f32 && b.y < self.ny as f32) {
            return false;
        }
        // Most boxes that are not hidden fail here.
        let mid = (a + b) * 0.5;
        if self.depth[index(mid.y) * self.nx + index(mid.x)] >= least {
            return false;
        }
        if self.blocks_nearer(a, b, least, usize::MAX) {
            return true;
        }
        let (i0, i1, j0, j1) = (index(a.x), index(b.x), index(a.y), index(b.y));
        (i1 - i0 + 1) * (j1 - j0 + 1) <= 256
            && (j0..=j1).all(|j| {
                self.depth[j * self.nx + i0..=j * self.nx + i1]
                    .iter()
                    .all(|&d| d < least)
            })
    }

    /// Whether every cell of the blocks that the cells `lo..=hi` (cell coordinates,
    /// `lo` not negative) touch is nearer than `least`: at most `most` blocks are read,
    /// `false` beyond.
    fn blocks_nearer(&self, lo: Vec2, hi: Vec2, least: f32, most: usize) -> bool {
        let (i0, i1) = (index(lo.x) / BLOCK, (index(hi.x) / BLOCK).min(self.bx - 1));
        let (j0, j1) = (index(lo.y) / BLOCK, (index(hi.y) / BLOCK).min(self.by - 1));
        (i1 - i0 + 1) * (j1 - j0 + 1) <= most
            && (j0..=j1).all(|j| {
                self.block_max[j * self.bx + i0..=j * self.bx + i1]
                    .iter()
                    .all(|&d| d < least)
            })
    }
}

/// Scratch space for rasterising triangles into a buffer.
struct Raster {
    nx: usize,
    ny: usize,
    perspective: bool,
    /// Per corner of the current and the previous row: the depth there, or infinity
    /// where the corner is outside the triangle.
    rows: [Vec<f32>; 2],
}

impl Raster {
    fn new(nx: usize, ny: usize, perspective: bool) -> Raster {
        Raster {
            nx,
            ny,
            perspective,
            rows: [Vec::new(), Vec::new()],
        }
    }

    /// Writes one triangle (cell coordinates and depth per vertex) into `depth`.
    fn triangle(&mut self, v: [[f32; 3]; 3], depth: &mut [f32]) {
        let [a, mut b, mut c] = v.map(|p| (Vec2::new(p[0], p[1]), p[2]));
        if !(a.0.is_finite() && b.0.is_finite() && c.0.is_finite()) {
            return;
        }
        let (lo, hi) = (a.0.min(b.0).min(c.0), a.0.max(b.0).max(c.0));
        // Corner indices inside the bounding box, clamped to the buffer.
        let x0 = ceil_i32(lo.x).max(0);
        let y0 = ceil_i32(lo.y).max(0);
        let x1 = floor_i32(hi.x).min(self.nx as i32);
        let y1 = floor_i32(hi.y).min(self.ny as i32);
        // A whole cell needs two corner columns and two corner rows.
        if !(x1 > x0 && y1 > y0) {
            return;
        }
        let mut area = (b.0 - a.0).perp_dot(c.0 - a.0);
        if area < 0.0 {
            std::mem::swap(&mut b, &mut c);
            area = -area;
        }
        if area.is_nan() || area <= 0.0 {
            return;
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
        for r in &mut self.rows {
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
                let row = &mut self.rows[cur][lanes.clone()];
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
            let (prev, now) = (&self.rows[1 - cur], &self.rows[cur]);
            let m = hi - lo;
            let cells = &mut depth[(y - 1) * self.nx + x0 + lo..][..m];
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
    use crate::camera::{CameraOptions, ViewPreset};
    use glam::DVec3;

    /// A unit square at z = `z` (facing +Z), as two triangles.
    fn square(z: f32, base: u32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let p = vec![
            Vec3::new(-1.0, -1.0, z),
            Vec3::new(1.0, -1.0, z),
            Vec3::new(1.0, 1.0, z),
            Vec3::new(-1.0, 1.0, z),
        ];
        (
            p,
            vec![[base, base + 1, base + 2], [base, base + 2, base + 3]],
        )
    }

    /// The unit square at z = 0 with a point behind it (so that the view fits both), the
    /// camera seeing them from the front, and the buffer of the square alone.
    fn square_seen(perspective: bool) -> (Camera, OcclusionBuffer) {
        let (mut pos, tris) = square(0.0, 0);
        pos.push(Vec3::new(0.0, 0.0, -1.0));
        let cam = camera(&pos, perspective);
        let buf =
            OcclusionBuffer::new(&pos, &tris, |_| true, &cam, 4.0, 4096, f64::INFINITY).unwrap();
        (cam, buf)
    }

    fn camera(positions: &[Vec3], perspective: bool) -> Camera {
        let options = CameraOptions {
            view: ViewPreset::Front,
            size: (100, 100),
            margin: 10.0,
            perspective_fov_deg: perspective.then_some(40.0),
            ..Default::default()
        };
        Camera::new(&options, positions, DVec3::ZERO, 4.0).unwrap()
    }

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
            let mut raster = Raster::new(nx, ny, perspective);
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

    #[test]
    fn a_square_hides_what_is_behind_it_and_nothing_else() {
        for perspective in [false, true] {
            let (cam, buf) = square_seen(perspective);
            let behind = Vec3::new(0.3, -0.2, -1.0);
            let front = Vec3::new(0.3, -0.2, 1.0);
            let on = Vec3::new(0.3, -0.2, 0.0);
            let px = |p: Vec3| cam.project(p).0;
            assert!(
                buf.hides_point(px(behind), cam.depth(behind)),
                "{perspective}"
            );
            assert!(!buf.hides_point(px(front), cam.depth(front)));
            // The square's own points are not hidden by the square.
            assert!(!buf.hides_point(px(on), cam.depth(on)));
            // Behind, but outside the square's image.
            let beside = Vec3::new(3.0, 0.0, -1.0);
            assert!(!buf.hides_point(px(beside), cam.depth(beside)));
            // A segment behind the square's middle is hidden; one that leaves its image
            // or lies on it is not.
            let seg =
                |p: Vec3, q: Vec3| buf.hides_segment(px(p), px(q), cam.depth(p), cam.depth(q), 0.0);
            assert!(seg(Vec3::new(-0.7, -0.5, -0.5), Vec3::new(0.6, 0.7, -0.8)));
            assert!(seg(Vec3::new(-0.7, 0.0, -0.5), Vec3::new(-0.7, 0.5, -0.8)));
            assert!(!seg(Vec3::new(-0.7, -0.5, -0.5), Vec3::new(1.6, 0.7, -0.8)));
            assert!(!seg(Vec3::new(-0.7, -0.5, 0.0), Vec3::new(0.6, 0.7, 0.0)));
            // An edge of the square itself.
            assert!(!seg(Vec3::new(-1.0, -1.0, 0.0), Vec3::new(1.0, 1.0, 0.0)));
        }
    }

    /// A box is proven hidden only where every point of it is (its corners and points
    /// inside it, one at a time), and is proven behind the square's middle: small boxes
    /// (walked cell by cell) and large ones (by blocks), in both projections.
    #[test]
    fn a_box_is_hidden_only_where_all_its_points_are() {
        for perspective in [false, true] {
            let (cam, buf) = square_seen(perspective);
            let hides = |lo: Vec3, hi: Vec3| buf.hides_box(&cam, lo, hi);
            let point = |p: Vec3| buf.hides_point(cam.project(p).0, cam.depth(p));
            // Small and large, behind one of the square's triangles (the cells along
            // the diagonal between them are covered by neither as a whole).
            assert!(hides(
                Vec3::new(0.3, -0.4, -0.9),
                Vec3::new(0.5, -0.2, -0.5)
            ));
            assert!(hides(
                Vec3::new(0.2, -0.9, -1.0),
                Vec3::new(0.9, -0.2, -0.5)
            ));
            // Across the diagonal, reaching the square's plane, in front of it, or out
            // of its image.
            assert!(!hides(
                Vec3::new(0.2, -0.5, -0.9),
                Vec3::new(0.9, 0.8, -0.5)
            ));
            assert!(!hides(
                Vec3::new(0.3, -0.4, -0.9),
                Vec3::new(0.5, -0.2, 0.0)
            ));
            assert!(!hides(Vec3::new(0.3, -0.4, 0.5), Vec3::new(0.5, -0.2, 0.9)));
            assert!(!hides(
                Vec3::new(0.3, -0.4, -0.9),
                Vec3::new(1.2, -0.2, -0.5)
            ));

            let mut lcg = crate::util::test_rng::Lcg(11);
            let mut next = |lo: f32, hi: f32| lo + (hi - lo) * lcg.f32();
            let mut hidden = 0;
            for trial in 0..2000 {
                let c = Vec3::new(next(-1.3, 1.3), next(-1.3, 1.3), next(-1.2, 0.3));
                let h = Vec3::new(next(0.0, 0.6), next(0.0, 0.6), next(0.0, 0.4));
                let (lo, hi) = (c - h, c + h);
                if !hides(lo, hi) {
                    continue;
                }
                hidden += 1;
                for k in 0..40 {
                    let f = if k < 8 {
                        Vec3::new((k & 1) as f32, (k >> 1 & 1) as f32, (k >> 2 & 1) as f32)
                    } else {
                        Vec3::new(next(0.0, 1.0), next(0.0, 1.0), next(0.0, 1.0))
                    };
                    let p = lo + (hi - lo) * f;
                    assert!(point(p), "{perspective}, trial {trial}: {lo} {hi}, {p}");
                }
            }
            assert!(hidden > 100, "{perspective}: {hidden} boxes proven hidden");
        }
    }
}
