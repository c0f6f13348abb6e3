//! The grid of a view's occlusion buffer, the faces it rasterises, and the raster of
//! every occluder on it: in, the mesh's vertices, which faces occlude and their coplanar
//! polygons, the camera and a budget of raster work; out, the cells' size, every vertex
//! in cell coordinates with its view depth, and the buffer's cells with what writing them
//! cost. The sizes and faces that the buffer, this raster and the front-to-back walk
//! share are kept here.

use glam::{Vec2, Vec3};
use rayon::prelude::*;

use super::raster::Raster;
use crate::camera::{Camera, NEAR_REL};
use crate::drawing::BufferWork;
use crate::mesh::bvh::RAY_OFFSET_REL;
use crate::mesh::coplanar::{CoplanarPolygons, MAX_CORNERS};

/// The smallest buffer worth building, in cells along the longer image side.
const MIN_SIDE: f32 = 128.0;

/// Triangles sampled, at most, to estimate the occluders' projected area.
const AREA_SAMPLE: usize = 1 << 16;

/// How far (in cells) the image of what is tested is padded, past the rounding of its
/// projection.
pub(super) const PAD: f32 = 1e-3;

/// Cells a side of the blocks of the buffer's `block_max`.
pub(super) const BLOCK: usize = 4;

/// How large a buffer may be (see [`OcclusionBuffer::new`](super::OcclusionBuffer::new)).
#[derive(Clone, Copy, Debug)]
pub struct BufferSize {
    /// The model's bounding-box diagonal (the margin of the buffer's tests is relative
    /// to it).
    pub diagonal: f32,
    /// Cells along the longer image side, at most.
    pub max_side: u32,
    /// Raster work, in cells of projected triangle area.
    pub budget: f64,
}

/// The faces a buffer rasterises (see [`super::OcclusionBuffer::new`]).
pub(super) struct Faces<'a, F> {
    pub positions: &'a [Vec3],
    pub triangles: &'a [[u32; 3]],
    pub polygons: Option<&'a CoplanarPolygons>,
    pub occluder: &'a F,
}

/// How a face is rasterised.
pub(super) enum Shape<'a> {
    /// As its triangle.
    Triangle,
    /// As its polygon (these corners): the face is its lowest.
    Polygon(&'a [u32]),
    /// With its polygon, by another face.
    Done,
}

impl<F: Fn(usize) -> bool + Sync> Faces<'_, F> {
    /// How face `f`, an occluder, is rasterised: with its coplanar polygon where every
    /// face of that is an occluder too (by the lowest), otherwise alone.
    #[inline]
    pub fn shape(&self, f: usize) -> Shape<'_> {
        match self.whole_polygon(f) {
            None => Shape::Triangle,
            Some((_, faces, corners)) if faces[0] as usize == f => Shape::Polygon(corners),
            Some(_) => Shape::Done,
        }
    }

    /// The polygon of face `f` (its id, faces and corners) where every face of it is an
    /// occluder.
    #[inline]
    pub fn whole_polygon(&self, f: usize) -> Option<(u32, &[u32], &[u32])> {
        let polygons = self.polygons?;
        let k = polygons.of(f as u32)?;
        let faces = polygons.faces(k);
        faces
            .iter()
            .all(|&g| (self.occluder)(g as usize))
            .then(|| (k, faces, polygons.corners(k)))
    }
}

/// A buffer's cells and tolerances: what its raster and its tests read.
pub(super) struct Grid {
    pub nx: usize,
    pub ny: usize,
    /// Buffer cells per image pixel.
    pub cells_per_px: f32,
    /// See [`OcclusionBuffer`]'s `margin`.
    pub margin: f32,
    pub perspective: bool,
    /// The near plane's view depth.
    pub near: f32,
}

impl Grid {
    /// The grid of a buffer for `camera` (see [`OcclusionBuffer::new`] for its `size`),
    /// and every vertex in its cells with its view depth (NaN: before the
    /// near plane). `None`: no buffer is worth building.
    pub(super) fn fit(
        positions: &[Vec3],
        triangles: &[[u32; 3]],
        occluder: &(impl Fn(usize) -> bool + Sync),
        camera: &Camera,
        size: BufferSize,
    ) -> Option<(Grid, Vec<[f32; 3]>)> {
        let BufferSize {
            diagonal,
            max_side,
            budget,
        } = size;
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
        let area = occluder_area(triangles, &projected, occluder, (w, h));
        let cells_per_px = (max_side as f32 / w.max(h))
            .min((budget / area.max(1.0)).sqrt() as f32)
            .min(1.0);
        if cells_per_px < 1.0 && w.max(h) * cells_per_px < MIN_SIDE {
            return None;
        }
        if cells_per_px < 1.0 {
            projected.par_iter_mut().for_each(|p| {
                p[0] *= cells_per_px;
                p[1] *= cells_per_px;
            });
        }
        let grid = Grid {
            nx: (w * cells_per_px).ceil() as usize,
            ny: (h * cells_per_px).ceil() as usize,
            cells_per_px,
            margin: 2.0 * RAY_OFFSET_REL * diagonal,
            perspective,
            near,
        };
        Some((grid, projected))
    }

    /// Vertex `p` as the raster reads it: in cells, with its view depth (NaN: before the
    /// near plane), as [`Grid::fit`] projects every vertex.
    #[inline]
    pub(super) fn vertex(&self, camera: &Camera, p: Vec3) -> [f32; 3] {
        let d = camera.depth(p);
        if self.perspective && d < self.near {
            return [f32::NAN; 3];
        }
        let q = camera.project(p).0;
        if self.cells_per_px < 1.0 {
            [q.x * self.cells_per_px, q.y * self.cells_per_px, d]
        } else {
            [q.x, q.y, d]
        }
    }

    /// The image of the box `lo`..`hi` (centred frame) seen by `camera`, in cells: its
    /// corners' bounds padded by [`PAD`], with the box's least view depth less the
    /// margin, so that a cell nearer than that hides every point of the box there.
    /// `None` when a corner lies before the near plane (perspective).
    pub(super) fn box_image(&self, camera: &Camera, lo: Vec3, hi: Vec3) -> Option<BoxImage> {
        let (a, b, least) = if self.perspective {
            let mut least = f32::INFINITY;
            let (mut a, mut b) = (Vec2::INFINITY, Vec2::NEG_INFINITY);
            for k in 0..8 {
                let c = Vec3::select(glam::BVec3::new(k & 1 != 0, k & 2 != 0, k & 4 != 0), hi, lo);
                let d = camera.depth(c);
                // (NaN fails here too.)
                if d.is_nan() || d < self.near {
                    return None;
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
        Some(BoxImage {
            lo: a * self.cells_per_px - PAD,
            hi: b * self.cells_per_px + PAD,
            least: least - self.margin,
        })
    }
}

/// A box's image on a [`Grid`] (see [`Grid::box_image`]).
#[derive(Clone, Copy, Debug)]
pub(super) struct BoxImage {
    /// Its cell-coordinate bounds.
    pub lo: Vec2,
    pub hi: Vec2,
    /// Cells nearer than this hide the box.
    pub least: f32,
}

/// The occluders' projected bounding-box area (pixels), each clipped to the `image`:
/// on a large mesh estimated from an even sample of the triangles (it only sizes the
/// cells; the buffer's answers are exact at any size).
fn occluder_area(
    triangles: &[[u32; 3]],
    projected: &[[f32; 3]],
    occluder: &(impl Fn(usize) -> bool + Sync),
    (w, h): (f32, f32),
) -> f64 {
    let stride = (triangles.len() / AREA_SAMPLE).max(1);
    triangles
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
        * stride as f64
}

/// Every occluder rasterised: one buffer per thread over its share of the triangles,
/// then the least of them. A polygon of occluders is rasterised once, by the share of its
/// lowest face.
pub(super) fn raster_all(
    faces: &Faces<impl Fn(usize) -> bool + Sync>,
    projected: &[[f32; 3]],
    grid: &Grid,
) -> (Vec<f32>, BufferWork) {
    let (nx, ny) = (grid.nx, grid.ny);
    let triangles = faces.triangles;
    let threads = rayon::current_num_threads().max(1);
    let chunk = triangles.len().div_ceil(threads).max(1);
    let buffers: Vec<(Vec<f32>, BufferWork)> = triangles
        .par_chunks(chunk)
        .enumerate()
        .map(|(k, tris)| {
            let mut depth = vec![f32::INFINITY; nx * ny];
            let mut raster = Raster::new(nx, 0..ny, grid.perspective);
            let mut work = BufferWork::default();
            for (i, t) in tris.iter().enumerate() {
                let f = k * chunk + i;
                if !(faces.occluder)(f) {
                    continue;
                }
                match faces.shape(f) {
                    Shape::Done => {}
                    Shape::Polygon(corners) => {
                        work.faces_rasterised += corners.len() as u64 - 2;
                        let mut v = [[0.0; 3]; MAX_CORNERS];
                        for (v, &c) in v.iter_mut().zip(corners) {
                            *v = projected[c as usize];
                        }
                        raster.polygon(&v[..corners.len()], &mut depth);
                    }
                    Shape::Triangle => {
                        work.faces_rasterised += 1;
                        raster.triangle(t.map(|v| projected[v as usize]), &mut depth);
                    }
                }
            }
            work.cells_written = raster.cells_written;
            (depth, work)
        })
        .collect();
    let mut iter = buffers.into_iter();
    let (mut depth, mut work) = iter
        .next()
        .unwrap_or_else(|| (vec![f32::INFINITY; nx * ny], BufferWork::default()));
    for (other, w) in iter {
        work = work.plus(&w);
        depth
            .par_iter_mut()
            .zip(other.par_iter())
            .for_each(|(a, &b)| *a = a.min(b));
    }
    (depth, work)
}
