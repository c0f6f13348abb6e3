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

use crate::camera::Camera;
pub use crate::drawing::BufferWork;
use crate::mesh::bvh::MeshBvh;
use crate::mesh::coplanar::CoplanarPolygons;
use crate::util::round::index;
pub use grid::BufferSize;
use grid::{raster_all, BoxImage, Faces, Grid, BLOCK, PAD};

mod cull;
mod grid;
mod raster;

/// The buffer of one view.
pub struct OcclusionBuffer {
    /// The cells' size and the tolerances (the margin: twice the ray offset, so that the
    /// ray test would meet the occluder past its starting offset).
    grid: Grid,
    nx: usize,
    ny: usize,
    /// Per cell (row-major): the least over triangles covering the whole cell of their
    /// largest depth in it; `f32::INFINITY` where no triangle covers it.
    depth: Vec<f32>,
    /// Per block of [`BLOCK`] × [`BLOCK`] cells (row-major, `bx` × `by` blocks): the
    /// largest of its cells' depths, so that a segment deep behind everything around it
    /// is proven hidden without walking its cells.
    block_max: Vec<f32>,
    bx: usize,
    by: usize,
    work: BufferWork,
    /// Per face (64 a word), with the BVH: whether it lies in a leaf the buffer hides.
    hidden_faces: Option<Vec<u64>>,
}

impl OcclusionBuffer {
    /// Rasterises the `triangles` (vertex ids into `positions`, centred frame) for which
    /// `occluder(index)` holds, as seen by `camera`. Leaving triangles out only makes
    /// the buffer prove less. With the mesh's
    /// [`CoplanarPolygons`](crate::mesh::coplanar::CoplanarPolygons), a polygon whose
    /// faces all occlude is rasterised as one: a cell cut by a diagonal between its
    /// triangles is covered by the polygon but by neither alone.
    ///
    /// With the triangles' `bvh`, the raster walks it front to back and skips the
    /// subtrees the cells written so far hide, which changes no cell (see `cull.rs`); the
    /// buffer then also knows which faces lie in a leaf it hides whole
    /// ([`OcclusionBuffer::hides_face`]). Without, every occluder is rasterised.
    ///
    /// The raster costs about the triangles' projected area in cells, so the cells are
    /// made as large as needed to keep that area within the `size`'s budget (and at
    /// least one pixel, at most `max_side` along the longer image side): coarser cells
    /// prove less, but large occluders still cover them. `None` when the budget allows
    /// no buffer of 128 cells along the longer side: the rays are cheaper then.
    pub fn new(
        positions: &[Vec3],
        triangles: &[[u32; 3]],
        occluder: impl Fn(usize) -> bool + Sync,
        polygons: Option<&CoplanarPolygons>,
        bvh: Option<&MeshBvh>,
        camera: &Camera,
        size: BufferSize,
    ) -> Option<OcclusionBuffer> {
        let (grid, projected) = Grid::fit(positions, triangles, &occluder, camera, size)?;
        let faces = Faces {
            positions,
            triangles,
            polygons,
            occluder: &occluder,
        };
        let Some(bvh) = bvh else {
            let (depth, work) = raster_all(&faces, &projected, &grid);
            return Some(OcclusionBuffer::from_cells(grid, depth, work));
        };
        let (depth, work, hidden) = cull::raster_culled(bvh, &faces, &grid, camera);
        let mut buffer = OcclusionBuffer::from_cells(grid, depth, work);
        buffer.hidden_faces = Some(hidden);
        Some(buffer)
    }

    /// Whether face `f` lies in a BVH leaf whose box the buffer hides whole: then so is
    /// every edge of it (`false` without the BVH).
    #[inline]
    pub fn hides_face(&self, f: u32) -> bool {
        self.hidden_faces
            .as_ref()
            .is_some_and(|h| h[f as usize / 64] >> (f % 64) & 1 != 0)
    }

    /// Counts a candidate edge that [`OcclusionBuffer::hides_face`] hid.
    pub fn count_culled(&mut self, n: u64) {
        self.work.candidates_culled += n;
    }

    /// The buffer of `depth`, its cells on `grid`, with its blocks' largest depths.
    fn from_cells(grid: Grid, depth: Vec<f32>, work: BufferWork) -> OcclusionBuffer {
        let (nx, ny) = (grid.nx, grid.ny);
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
        OcclusionBuffer {
            grid,
            nx,
            ny,
            depth,
            block_max,
            bx,
            by,
            work,
            hidden_faces: None,
        }
    }

    /// What building the buffer cost.
    pub fn work(&self) -> BufferWork {
        self.work
    }

    /// The cells, row-major (for comparing buffers).
    pub fn cells(&self) -> &[f32] {
        &self.depth
    }

    /// Whether a point at image position `px` with view depth `depth` is certainly
    /// hidden. `false` means "not proven", not "visible".
    #[inline]
    pub fn hides_point(&self, px: Vec2, depth: f32) -> bool {
        let c = px * self.grid.cells_per_px;
        if !(c.x >= 0.0 && c.y >= 0.0) {
            return false;
        }
        let (i, j) = (index(c.x), index(c.y));
        i < self.nx && j < self.ny && self.depth[j * self.nx + i] < depth - self.grid.margin
    }

    /// Whether every point of the image segment a→b is certainly hidden, by more than
    /// `slack` in depth, where the 3D segment behind it has view depths `da` at a and `db`
    /// at b. Walks the cells the segment passes through along its major axis, comparing
    /// each with the least depth of the segment's part in that column (or row).
    pub fn hides_segment(&self, a: Vec2, b: Vec2, da: f32, db: f32, slack: f32) -> bool {
        let margin = self.grid.margin + slack;
        let (a, b) = (a * self.grid.cells_per_px, b * self.grid.cells_per_px);
        let (nx, ny) = (self.nx as f32, self.ny as f32);
        let inside = |p: Vec2| p.x >= 0.0 && p.y >= 0.0 && p.x < nx && p.y < ny;
        if !(inside(a) && inside(b)) {
            return false;
        }
        // Most edges that are not hidden fail here, before the walk.
        let mid = (a + b) * 0.5;
        let dm = if self.grid.perspective {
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
            if self.grid.perspective {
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
        self.grid
            .box_image(camera, lo, hi)
            .is_some_and(|image| self.hides_image(image))
    }

    /// Whether the cells of a box's `image` prove all of it hidden (see
    /// [`OcclusionBuffer::hides_box`]).
    fn hides_image(&self, image: BoxImage) -> bool {
        let BoxImage {
            lo: a,
            hi: b,
            least,
        } = image;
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::{CameraOptions, ViewPreset};
    use crate::mesh::shapes::cuboid;
    use glam::DVec3;

    const UNLIMITED: BufferSize = BufferSize {
        diagonal: 4.0,
        max_side: 4096,
        budget: f64::INFINITY,
    };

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
        let buf = OcclusionBuffer::new(&pos, &tris, |_| true, None, None, &cam, UNLIMITED).unwrap();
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

    /// A box the buffer hides holds no segment it does not hide: random boxes over a
    /// pile of boxes' buffer, in both projections, and in every box it hides, random
    /// segments (and its diagonals).
    #[test]
    fn a_hidden_box_hides_every_segment_inside_it() {
        let (pos, tris) = boxes(600, 8);
        let mut lcg = crate::util::test_rng::Lcg(31);
        let mut next = |lo: f32, hi: f32| lo + (hi - lo) * lcg.f32();
        let mut hidden = 0;
        for perspective in [false, true] {
            let fov = perspective.then_some(45.0);
            let (cam, size) = pile_view(&pos, ViewPreset::Iso, (400, 300), fov);
            let buf = OcclusionBuffer::new(&pos, &tris, |_| true, None, None, &cam, size).unwrap();
            for _ in 0..4000 {
                let c = Vec3::new(next(-2.0, 2.0), next(-2.0, 2.0), next(-2.0, 2.0));
                let h = Vec3::new(next(0.0, 0.3), next(0.0, 0.3), next(0.0, 0.3));
                let (lo, hi) = (c - h, c + h);
                if !buf.hides_box(&cam, lo, hi) {
                    continue;
                }
                hidden += 1;
                for k in 0..12 {
                    let (p, q) = if k < 4 {
                        // The box's four diagonals.
                        let s = Vec3::new((k & 1) as f32, (k >> 1 & 1) as f32, 0.0);
                        (lo + (hi - lo) * s, hi - (hi - lo) * s)
                    } else {
                        let mut point = || {
                            lo + (hi - lo)
                                * Vec3::new(next(0.0, 1.0), next(0.0, 1.0), next(0.0, 1.0))
                        };
                        (point(), point())
                    };
                    let (a, b) = (cam.project(p).0, cam.project(q).0);
                    assert!(
                        buf.hides_segment(a, b, cam.depth(p), cam.depth(q), 0.0),
                        "{perspective}: box {lo} {hi}, segment {p} {q}"
                    );
                }
            }
        }
        assert!(hidden > 200, "{hidden} boxes hidden");
    }

    /// `n` random boxes (12 triangles each, [`cuboid`]s: a side's two triangles
    /// consecutive) in a cube of side 4 about the origin.
    fn boxes(n: usize, seed: u64) -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let mut lcg = crate::util::test_rng::Lcg(seed);
        let mut next = |lo: f32, hi: f32| (lo + (hi - lo) * lcg.f32()) as f64;
        let (mut pos, mut tris) = (Vec::new(), Vec::new());
        for _ in 0..n {
            let c = DVec3::new(next(-2.0, 2.0), next(-2.0, 2.0), next(-2.0, 2.0));
            let h = DVec3::new(next(0.03, 0.3), next(0.03, 0.3), next(0.03, 0.3));
            let part = cuboid("box", c - h, c + h);
            let base = pos.len() as u32;
            pos.extend(part.positions.iter().map(|p| p.as_vec3()));
            tris.extend(part.triangles.iter().map(|t| t.map(|v| base + v)));
        }
        (pos, tris)
    }

    /// A camera on a pile of [`boxes`] (`size` pixels, perspective with a field of view
    /// of `fov` degrees), and the size of an unlimited buffer for it.
    fn pile_view(
        pos: &[Vec3],
        view: ViewPreset,
        size: (u32, u32),
        fov: Option<f64>,
    ) -> (Camera, BufferSize) {
        let options = CameraOptions {
            view,
            size,
            perspective_fov_deg: fov,
            ..Default::default()
        };
        let cam = Camera::new(&options, pos, DVec3::ZERO, 7.0).unwrap();
        let size = BufferSize {
            diagonal: 7.0,
            ..UNLIMITED
        };
        (cam, size)
    }

    /// Rasterised front to back over the BVH, the buffer is the one of every occluder,
    /// bit for bit, from fewer faces; and every face it calls hidden has every edge
    /// hidden by the segment test. Several views of a pile of boxes, in both
    /// projections, their sides rasterised as quadrilaterals, some faces left out as
    /// occluders (and their sides as triangles then).
    #[test]
    fn the_walk_front_to_back_writes_the_cells_of_every_occluder() {
        let (pos, tris) = boxes(1500, 5);
        let bvh = MeshBvh::new(&pos, &tris);
        let occluder = |f: usize| f % 7 != 3;
        // Each side of a box is a polygon, rasterised as one.
        let sides: Vec<([u32; 4], [u32; 2])> = (0..tris.len() as u32 / 2)
            .map(|k| {
                let ([a, b, c], [_, _, d]) = (tris[2 * k as usize], tris[2 * k as usize + 1]);
                ([a, b, c, d], [2 * k, 2 * k + 1])
            })
            .collect();
        let polygons = CoplanarPolygons::from_lists(tris.len(), &sides);
        let sides = Some(&polygons);
        let (mut culled, mut hidden, mut faces) = (0, 0, [0, 0]);
        for (k, view) in [
            ViewPreset::Front,
            ViewPreset::Iso,
            ViewPreset::Top,
            ViewPreset::Left,
        ]
        .into_iter()
        .enumerate()
        {
            let perspective = k % 2 == 1;
            let fov = perspective.then_some(50.0);
            let (cam, size) = pile_view(&pos, view, (300, 200), fov);
            let all = OcclusionBuffer::new(&pos, &tris, occluder, sides, None, &cam, size).unwrap();
            let walk =
                OcclusionBuffer::new(&pos, &tris, occluder, sides, Some(&bvh), &cam, size).unwrap();
            assert!(all
                .cells()
                .iter()
                .zip(walk.cells())
                .all(|(a, b)| a.to_bits() == b.to_bits()));
            faces[0] += all.work().faces_rasterised;
            faces[1] += walk.work().faces_rasterised;
            culled += walk.work().nodes_culled;
            for (f, t) in tris.iter().enumerate() {
                if !walk.hides_face(f as u32) {
                    continue;
                }
                hidden += 1;
                for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
                    let (p, q) = (pos[a as usize], pos[b as usize]);
                    let (pa, pb) = (cam.project(p).0, cam.project(q).0);
                    assert!(
                        walk.hides_segment(pa, pb, cam.depth(p), cam.depth(q), 0.0),
                        "{view:?}: face {f}"
                    );
                }
            }
        }
        assert!(
            culled > 100 && hidden > 1000,
            "{culled} nodes culled, {hidden} faces hidden"
        );
    }
}
