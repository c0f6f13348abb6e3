//! The occlusion buffer rasterised front to back over the BVH, and the faces it hides.
//!
//! In: the mesh's BVH (with its own copy of each triangle, projected here in the walk's
//! order), the faces that occlude and their coplanar polygons, the grid and the camera. Out: the
//! same cells as the raster of every occluder, bit for bit, written only from the faces
//! of leaves that the cells written before them do not hide; and which faces lie in a
//! leaf that the buffer hides whole.
//!
//! A subtree whose box lies behind the cells already written holds no triangle that could
//! lower any of them: each of its triangles is deeper, at every point of every cell it
//! would write, than that cell by the margin. Skipping it changes no cell, so the order
//! of the walk (nearest child first) changes only how much is skipped, never the buffer.
//! Cells only ever get nearer, so what is hidden when skipped is hidden in the finished
//! buffer: its faces, and every edge of them, are hidden whole.
//!
//! The image is cut into [`STRIPS`] strips of rows, each walked on its own (in
//! parallel), so that what is skipped, and the work counted, does not depend on the
//! threads. A face is hidden when no strip reached its leaf: each strip either skipped
//! it as hidden there, or it has no cell in that strip. Boxes that reach past the buffer
//! are never skipped as hidden (their edges are not hidden there), and those wholly
//! outside it are skipped, their faces counted as reached by the first strip.

use std::ops::Range;

use glam::{Vec2, Vec3};
use rayon::prelude::*;

use super::grid::{BoxImage, Faces, Grid, BLOCK};
use super::raster::Raster;
use crate::camera::Camera;
use crate::drawing::BufferWork;
use crate::mesh::bvh::MeshBvh;
use crate::mesh::coplanar::MAX_CORNERS;
use crate::util::round::index;

/// Strips of rows walked on their own. A fixed number, whatever the threads: the
/// counts of work stay the same from machine to machine.
const STRIPS: usize = 4;

/// How far (cells) a box's image is padded, beyond its own padding, before the walk
/// skips it as hidden: far beyond the roundings of an edge's image, so that where a
/// face is hidden, `hides_segment` finds each of its edges hidden too. (In depth, the
/// margin is doubled.)
const CULL_PAD: f32 = 0.01;

/// Cells of image below which a leaf is rasterised without testing its box: its few
/// triangles cost about what the test does.
const MIN_TESTED_CELLS: f32 = 64.0;

/// Whether a box of `image` is worth testing before the walk goes into `child`.
#[inline]
fn worth_testing(image: &BoxImage, child: Child) -> bool {
    let d = image.hi - image.lo;
    matches!(child, Child::Node(_)) || d.x * d.y >= MIN_TESTED_CELLS
}

/// A child of a BVH node: an inner node, or a leaf's run of primitives.
#[derive(Clone, Copy)]
enum Child {
    Node(u32),
    Leaf { first: u32, count: u32 },
}

/// The children of BVH node `n` with their boxes.
fn children(bvh: &MeshBvh, n: u32) -> impl Iterator<Item = (Child, Vec3, Vec3)> + '_ {
    let node = &bvh.bvh.nodes[n as usize];
    (0..8).filter(|&c| !node.is_child_empty(c)).map(move |c| {
        let child = if node.is_leaf(c) {
            let (first, count) = node.child_primitives(c);
            Child::Leaf { first, count }
        } else {
            Child::Node(node.child_node_index(c))
        };
        let b = node.child_aabb(c);
        (child, b.min.into(), b.max.into())
    })
}

/// Marks every face under `child` in `faces` (a bit set, 64 faces a word).
fn mark_all(bvh: &MeshBvh, child: Child, faces: &mut [u64]) {
    let mut stack = vec![child];
    while let Some(c) = stack.pop() {
        match c {
            Child::Node(n) => stack.extend(children(bvh, n).map(|(c, ..)| c)),
            Child::Leaf { first, count } => mark_leaf(bvh, first, count, faces),
        }
    }
}

/// Marks the faces of the leaf `first..first + count` in `faces`.
fn mark_leaf(bvh: &MeshBvh, first: u32, count: u32, faces: &mut [u64]) {
    for &f in &bvh.faces()[bvh.leaf_range(first, count)] {
        faces[f as usize / 64] |= 1 << (f % 64);
    }
}

/// Every occluder rasterised, front to back, strip by strip: the cells of
/// [`super::grid::raster_all`], what writing them cost, and per face (a bit set, 64
/// faces a word) whether it lies in a leaf the buffer hides whole.
pub(super) fn raster_culled(
    bvh: &MeshBvh,
    faces: &Faces<impl Fn(usize) -> bool + Sync>,
    grid: &Grid,
    camera: &Camera,
) -> (Vec<f32>, BufferWork, Vec<u64>) {
    let (nx, ny) = (grid.nx, grid.ny);
    let mut depth = vec![f32::INFINITY; nx * ny];
    let rows = ny.div_ceil(STRIPS).next_multiple_of(BLOCK).max(BLOCK);
    let words = bvh.faces().len().div_ceil(64);
    let walk = Walk { bvh, grid, camera };
    let strips: Vec<(BufferWork, Vec<u64>)> = depth
        .par_chunks_mut(rows * nx)
        .enumerate()
        .map(|(k, cells)| {
            let strip_rows = k * rows..(k * rows + cells.len() / nx);
            let mut reached = vec![0u64; words];
            let mut strip = Strip::new(nx, ny, strip_rows, cells);
            let work = walk.strip(&mut strip, faces, &mut reached, k == 0);
            (work, reached)
        })
        .collect();
    let mut work = BufferWork::default();
    let mut hidden = vec![!0u64; words];
    for (w, reached) in strips {
        work = work.plus(&w);
        for (h, r) in hidden.iter_mut().zip(reached) {
            *h &= !r;
        }
    }
    (depth, work, hidden)
}

/// What every strip's walk reads.
struct Walk<'a> {
    bvh: &'a MeshBvh,
    grid: &'a Grid,
    camera: &'a Camera,
}

/// What the walk of one strip does with a box.
enum Test {
    /// Its image holds a cell of the strip not nearer than it: walk into it.
    Open,
    /// Every cell of its image in the strip (there may be none) is nearer: skip it.
    Hidden,
    /// Its image lies wholly outside the buffer: nothing to write, nothing hidden.
    Outside,
}

impl Walk<'_> {
    /// The walk of `strip`, nearest child first: it writes the occluders of the leaves
    /// it reaches and marks their faces in `reached`; `first`: it also marks the faces
    /// of the subtrees outside the buffer.
    fn strip(
        &self,
        strip: &mut Strip,
        faces: &Faces<impl Fn(usize) -> bool + Sync>,
        reached: &mut [u64],
        first: bool,
    ) -> BufferWork {
        let mut work = BufferWork::default();
        if self.bvh.bvh.nodes.is_empty() {
            return work;
        }
        let mut raster = Raster::new(strip.nx, strip.rows.clone(), self.grid.perspective);
        // Per polygon (64 a word): whether this strip rasterised it.
        let mut polygons_done = vec![0u64; reached.len()];
        let mut stack = vec![(Child::Node(0), None)];
        let mut kids: Vec<(f32, Child, Option<BoxImage>)> = Vec::with_capacity(8);
        while let Some((child, image)) = stack.pop() {
            if let Some(image) = image.filter(|im| worth_testing(im, child)) {
                work.nodes_tested += 1;
                match strip.test(image) {
                    Test::Open => {}
                    Test::Hidden => {
                        work.nodes_culled += 1;
                        continue;
                    }
                    Test::Outside => {
                        work.nodes_culled += 1;
                        if first {
                            mark_all(self.bvh, child, reached);
                        }
                        continue;
                    }
                }
            }
            match child {
                Child::Node(n) => {
                    kids.clear();
                    kids.extend(children(self.bvh, n).map(|(c, lo, hi)| {
                        let im = self.image(lo, hi);
                        (im.map_or(f32::NEG_INFINITY, |im| im.least), c, im)
                    }));
                    // Farthest pushed first: the nearest is walked first.
                    kids.sort_unstable_by(|a, b| b.0.total_cmp(&a.0));
                    stack.extend(kids.iter().map(|&(_, c, im)| (c, im)));
                }
                Child::Leaf { first, count } => {
                    mark_leaf(self.bvh, first, count, reached);
                    let range = self.bvh.leaf_range(first, count);
                    for (i, &f) in range.clone().zip(&self.bvh.faces()[range]) {
                        let f = f as usize;
                        if !(faces.occluder)(f) {
                            continue;
                        }
                        work.faces_rasterised += 1;
                        let vertex = |p: Vec3| self.grid.vertex(self.camera, p);
                        let cells = match faces.whole_polygon(f) {
                            // (Once, whichever of its faces is reached first.)
                            Some((k, _, corners)) => {
                                let (word, bit) = (k as usize / 64, 1u64 << (k % 64));
                                if polygons_done[word] & bit != 0 {
                                    continue;
                                }
                                polygons_done[word] |= bit;
                                let mut v = [[0.0; 3]; MAX_CORNERS];
                                for (v, &c) in v.iter_mut().zip(corners) {
                                    *v = vertex(faces.positions[c as usize]);
                                }
                                raster.polygon(&v[..corners.len()], strip.depth)
                            }
                            // (Projected here, from the BVH's own copy of the triangle,
                            // in the walk's order: the mesh's vertices lie all over
                            // memory.)
                            None => {
                                let t = self.bvh.triangle(i);
                                raster.triangle(
                                    [t.v0, t.v1, t.v2].map(|p| vertex(p.into())),
                                    strip.depth,
                                )
                            }
                        };
                        if let Some(cells) = cells {
                            strip.mark_stale(cells);
                        }
                    }
                }
            }
        }
        work.cells_written = raster.cells_written;
        work
    }

    /// The image of the box `lo..hi`, padded by [`CULL_PAD`] and with the margin
    /// doubled (`None`: it reaches before the near plane).
    fn image(&self, lo: Vec3, hi: Vec3) -> Option<BoxImage> {
        self.grid.box_image(self.camera, lo, hi).map(|im| BoxImage {
            lo: im.lo - CULL_PAD,
            hi: im.hi + CULL_PAD,
            least: im.least - self.grid.margin,
        })
    }
}

/// One strip of a buffer's rows, with the largest depth of each of its blocks.
struct Strip<'a> {
    nx: usize,
    /// The buffer's rows, of which the strip holds `rows`.
    ny: usize,
    rows: Range<usize>,
    /// The strip's cells (row `r` of the buffer at `(r − rows.start) · nx`).
    depth: &'a mut [f32],
    /// Per block of [`BLOCK`] × [`BLOCK`] cells of the strip: the largest of its cells'
    /// depths, where `stale` is false.
    block_max: Vec<f32>,
    stale: Vec<bool>,
    bx: usize,
}

impl<'a> Strip<'a> {
    fn new(nx: usize, ny: usize, rows: Range<usize>, depth: &'a mut [f32]) -> Strip<'a> {
        let bx = nx.div_ceil(BLOCK);
        let blocks = bx * rows.len().div_ceil(BLOCK);
        Strip {
            nx,
            ny,
            rows,
            depth,
            block_max: vec![f32::INFINITY; blocks],
            stale: vec![false; blocks],
            bx,
        }
    }

    /// Marks the blocks of cells `[x0, y0, x1, y1]` (columns `x0..x1`, rows `y0..y1`) stale.
    fn mark_stale(&mut self, [x0, y0, x1, y1]: [usize; 4]) {
        let r0 = self.rows.start;
        for j in (y0 - r0) / BLOCK..=(y1 - 1 - r0) / BLOCK {
            let row = &mut self.stale[j * self.bx..(j + 1) * self.bx];
            row[x0 / BLOCK..=(x1 - 1) / BLOCK].fill(true);
        }
    }

    /// What the walk does with a box of `image` (see [`Test`]): a box reaching past the
    /// buffer is opened unless it lies wholly outside it.
    fn test(&mut self, image: BoxImage) -> Test {
        let BoxImage { lo, hi, least } = image;
        if !(lo.is_finite() && hi.is_finite()) {
            return Test::Open;
        }
        let (nx, ny) = (self.nx as f32, self.ny as f32);
        if hi.x < 0.0 || hi.y < 0.0 || lo.x >= nx || lo.y >= ny {
            return Test::Outside;
        }
        if !(lo.x >= 0.0 && lo.y >= 0.0 && hi.x < nx && hi.y < ny) {
            return Test::Open;
        }
        let (r0, r1) = (self.rows.start as f32, self.rows.end as f32);
        if hi.y < r0 || lo.y >= r1 {
            return Test::Hidden;
        }
        let (i0, i1) = (index(lo.x), index(hi.x));
        let j0 = index(lo.y).max(self.rows.start);
        let j1 = index(hi.y).min(self.rows.end - 1);
        if self.cells_nearer(i0..=i1, j0..=j1, least) {
            Test::Hidden
        } else {
            Test::Open
        }
    }

    /// Whether every cell of columns `cols` and rows `rows` (within the strip) is
    /// nearer than `least`: the middle cell first (most boxes that are not hidden fail
    /// there), then block by block, the cells of a block only where its largest depth
    /// is not nearer.
    fn cells_nearer(
        &mut self,
        cols: std::ops::RangeInclusive<usize>,
        rows: std::ops::RangeInclusive<usize>,
        least: f32,
    ) -> bool {
        let (i0, i1, j0, j1) = (*cols.start(), *cols.end(), *rows.start(), *rows.end());
        let mid = Vec2::new((i0 + i1) as f32, (j0 + j1) as f32) * 0.5;
        if self.cell(index(mid.x), index(mid.y)) >= least {
            return false;
        }
        let r0 = self.rows.start;
        for bj in (j0 - r0) / BLOCK..=(j1 - r0) / BLOCK {
            for bi in i0 / BLOCK..=i1 / BLOCK {
                if self.block(bi, bj) < least {
                    continue;
                }
                // Only the image's own cells of the block.
                let rows = (r0 + bj * BLOCK).max(j0)..=(r0 + bj * BLOCK + BLOCK - 1).min(j1);
                let cols = (bi * BLOCK).max(i0)..=(bi * BLOCK + BLOCK - 1).min(i1);
                for j in rows {
                    if cols.clone().any(|i| self.cell(i, j) >= least) {
                        return false;
                    }
                }
            }
        }
        true
    }

    /// Cell (`i`, `j`) of the buffer, `j` in the strip's rows.
    #[inline]
    fn cell(&self, i: usize, j: usize) -> f32 {
        self.depth[(j - self.rows.start) * self.nx + i]
    }

    /// The largest depth of block (`bi`, `bj`) of the strip, brought up to date.
    #[inline]
    fn block(&mut self, bi: usize, bj: usize) -> f32 {
        let k = bj * self.bx + bi;
        if self.stale[k] {
            self.stale[k] = false;
            let rows = bj * BLOCK..((bj + 1) * BLOCK).min(self.rows.len());
            let cols = bi * BLOCK..((bi + 1) * BLOCK).min(self.nx);
            self.block_max[k] = rows
                .flat_map(|r| self.depth[r * self.nx..][cols.clone()].iter().copied())
                .fold(f32::NEG_INFINITY, f32::max);
        }
        self.block_max[k]
    }
}
