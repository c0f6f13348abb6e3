//! What every step of a view's visibility reads: the [`Pass`] (the view's lines, camera,
//! classification and occlusion buffer, with the tolerances derived from the model's and
//! the image's size), the options, the constants, and the occlusion buffer's policy.

use glam::Vec3;

use crate::camera::{Camera, NEAR_REL};
use crate::lines::classify::Classification;
use crate::lines::ids::Lines;
use crate::lines::occlusion::{BufferSize, OcclusionBuffer};
use crate::lines::scene::Scene;
use crate::mesh::bvh::RAY_OFFSET_REL;

/// Pieces shorter than this in the image (pixels) take their neighbour's visibility
/// instead of a ray: 1/50 px is far below anything a renderer or plotter can show.
pub const MIN_PIECE_PX: f32 = 0.02;
/// Cells of the occlusion buffer along the longer image side (at most one per pixel).
const OCCLUSION_SIDE: u32 = 1024;
/// Raster work (cells of projected triangle area) the occlusion buffer may spend per
/// candidate edge.
const OCCLUSION_CELLS_PER_CANDIDATE: f64 = 64.0;
/// The occlusion buffer is built when candidates × this ≥ triangles.
const OCCLUSION_MIN_RATIO: usize = 4;
/// Split points closer than this (in edge parameter) are merged.
pub(super) const SPLIT_EPS: f32 = 1e-6;
/// An end of an edge joins the pieces it meets at its vertex only when no contour, and
/// no split of its own, lies nearer than this (pixels) to the vertex in the image (or
/// than [`JOIN_TOL_ULPS`] of the image's size, in a large image). What it guards
/// against is rounding: a contour that crosses the edge right by the vertex must not
/// slip past both of the vertex's edges unseen. The image-space tests are off by a few
/// ulps of the coordinates (1.2e-4 px at 1024 px), so even a contour crossing at a
/// grazing angle, found on the wrong side of the vertex, passes within about 1e-3 px of
/// it. Ten times that (80 ulps at 1024 px): on a dense scan, whose edges are under a
/// pixel long, a contour passes within 0.05 px of a quarter of the vertices, and each
/// such end that cannot join costs rays.
pub(super) const JOIN_TOL_PX: f32 = 0.01;
/// [`JOIN_TOL_PX`] in ulps of the image's larger side, where that is more.
pub(super) const JOIN_TOL_ULPS: f32 = 80.0;
/// A crossing into (or out of) a contour's covering face decides the pieces beside it,
/// and carries a known change of the count of faces in front, only this far (pixels)
/// from the ends of the edge and of the contour. By the edge's ends, the faces around
/// the vertex lie within the rays' offset, and a piece between the crossing and the
/// vertex is a sliver whose own ray may see past the face. By the contour's ends, other
/// contours meet it (its chain goes on, or branches at a cusp), and the change there is
/// theirs as well: on a dense scan a cusp's contours can run within a thousandth of a
/// pixel of an edge, and those that share a vertex with the edge are never tested
/// against it.
pub(super) const CLEAN_END_PX: f32 = 0.05;

/// Whether [`resolve`](super::resolve) proves pieces hidden with an [`OcclusionBuffer`] before casting
/// rays. The drawing is the same either way; only the time differs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Occlusion {
    /// When there are many candidate edges for the triangles (at least one for every
    /// four): assemblies, CAD parts. Not on scans, where the buffer proves little. The
    /// default.
    #[default]
    Auto,
    /// Always.
    On,
    /// Never, and no counting rays either: one ray per piece (or per group of pieces
    /// that share one), the plain reference the others are checked against.
    Off,
}

/// How [`resolve`](super::resolve) works a view: which pieces it returns, and which shortcuts it may take.
/// Default: visible pieces only, [`Occlusion::Auto`], shared rays, no checking, no
/// culling.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VisibilityOptions {
    /// Also return the hidden pieces (otherwise only visible ones).
    pub keep_hidden: bool,
    /// Whether an occlusion buffer proves pieces hidden before rays are cast.
    pub occlusion: Occlusion,
    /// Pieces that meet where nothing changes share one ray, and counts carry across
    /// clean crossings (see [`LineOptions::shared_rays`](crate::LineOptions)).
    pub shared_rays: bool,
    /// Every shortcut's answer also checked against its own ray (see
    /// [`LineOptions::check_shortcuts`](crate::LineOptions)).
    pub check: bool,
    /// The occlusion buffer culls (see [`LineOptions::cull`](crate::LineOptions)).
    pub cull: bool,
    /// N > 0: count the front-facing surfaces in front of every hidden piece up to
    /// N + 1 (its [`Piece::level`](super::Piece)), nearest first, along one ray per
    /// hidden part. Needs `keep_hidden` and [`Occlusion::Off`], so that every contour in
    /// front splits.
    pub levels: u32,
    /// The view holds only some of the mesh's faces (see
    /// [`Scene::with_faces_in_play`]): a contour's covering face, read from the whole
    /// mesh's edge table, may be out of play, so no crossing decides a piece; with
    /// `shared_rays` off, every piece the occlusion buffer (of the faces in play) does
    /// not prove hidden casts its own ray.
    pub subset: bool,
}

impl Default for VisibilityOptions {
    fn default() -> Self {
        VisibilityOptions {
            keep_hidden: false,
            occlusion: Occlusion::Auto,
            shared_rays: true,
            check: false,
            cull: false,
            levels: 0,
            subset: false,
        }
    }
}

/// The occlusion buffer [`resolve`](super::resolve) uses for a view classified as `cls` with
/// `candidates` candidate lines under policy `occlusion` (`None`: no buffer).
/// `eye_outside`: per component of the mesh, whether the eye is certainly outside it
/// ([`Model::eye_outside`](crate::Model::eye_outside)). `cull`: the raster walks the BVH
/// front to back (see [`OcclusionBuffer::new`]); the same cells either way.
///
/// The buffer pays where there are many candidates for the triangles (assemblies, where
/// most creases are hidden inside the model); on scans its raster costs more than the
/// rays it saves. Back faces of closed components the eye is outside of always lie
/// behind a front face of their own: no need to draw them.
pub fn occlusion_buffer(
    scene: Scene,
    eye_outside: &[bool],
    camera: &Camera,
    cls: &Classification,
    candidates: usize,
    occlusion: Occlusion,
    cull: bool,
) -> Option<OcclusionBuffer> {
    let topo = scene.topology;
    let budget = match occlusion {
        Occlusion::Auto if candidates * OCCLUSION_MIN_RATIO < scene.faces_in_play() => return None,
        Occlusion::Auto => candidates as f64 * OCCLUSION_CELLS_PER_CANDIDATE,
        Occlusion::On => f64::INFINITY,
        Occlusion::Off => return None,
    };
    let size = BufferSize {
        diagonal: scene.mesh.diagonal as f32,
        max_side: OCCLUSION_SIDE,
        budget,
    };
    OcclusionBuffer::new(
        &scene.mesh.positions,
        &topo.triangles,
        // (A face out of play is no occluder. Leaving out a back face is safe even where
        // its closed component is partly out of play: fewer occluders prove less.)
        |f| {
            let c = topo.component[f] as usize;
            scene.in_play(f as u32)
                && (cls.front[f] || !(topo.component_closed[c] && eye_outside[c]))
        },
        Some(scene.coplanar_polygons()),
        cull.then_some(scene.bvh),
        camera,
        size,
    )
}

/// Lengths a view's visibility compares with, from the model's size and the image's.
pub(super) struct Tolerances {
    /// The model's bounding-box diagonal.
    pub diag: f32,
    /// The near plane's distance from the eye (perspective).
    pub near: f32,
    /// Depths closer than this count as equal in the in-front tests.
    pub depth_eps: f32,
    /// How far in front a contour must pass for the face beside it to be taken as
    /// covering the edge, and for its change of count to be clear-cut: ten times the
    /// rays' own offset ([`RAY_OFFSET_REL`](crate::mesh::bvh::RAY_OFFSET_REL)), so that
    /// the ray from a piece behind it cannot start past that face. (At a thousandth of
    /// the model, a seventh of the dragon's crossings would be in doubt: a fold's
    /// contour often passes just in front of the surface behind it.)
    pub cover_gap: f32,
    /// See [`JOIN_TOL_PX`].
    pub join_tol: f32,
}

/// One view's visibility pass: what every step reads.
pub(super) struct Pass<'a> {
    pub lines: &'a Lines<'a>,
    pub scene: Scene<'a>,
    pub camera: &'a Camera,
    pub cls: &'a Classification,
    pub occlusion: Option<OcclusionBuffer>,
    pub tol: Tolerances,
    pub options: VisibilityOptions,
}

impl<'a> Pass<'a> {
    /// The pass of one view (see [`resolve`](super::resolve)).
    pub(super) fn new(
        lines: &'a Lines<'a>,
        camera: &'a Camera,
        cls: &'a Classification,
        eye_outside: &[bool],
        options: &VisibilityOptions,
        prebuilt: Option<OcclusionBuffer>,
    ) -> Pass<'a> {
        let scene = lines.scene;
        let diag = scene.mesh.diagonal as f32;
        let tol = Tolerances {
            diag,
            near: NEAR_REL * diag,
            depth_eps: 1e-6 * diag,
            cover_gap: 10.0 * RAY_OFFSET_REL * diag,
            join_tol: JOIN_TOL_PX
                .max(JOIN_TOL_ULPS * f32::EPSILON * camera.width.max(camera.height) as f32),
        };
        let occlusion = prebuilt.or_else(|| {
            let candidates = cls.candidates.len();
            occlusion_buffer(
                scene,
                eye_outside,
                camera,
                cls,
                candidates,
                options.occlusion,
                options.cull,
            )
        });
        Pass {
            lines,
            scene,
            camera,
            cls,
            occlusion,
            tol,
            options: *options,
        }
    }
}

/// The part `[t0, t1]` of the edge p→q in front of the near plane (perspective), or the
/// whole edge (orthographic); `None` when all of it is behind.
pub(super) fn clip_near(camera: &Camera, p: Vec3, q: Vec3, near: f32) -> Option<(f32, f32)> {
    if !camera.is_perspective() {
        return Some((0.0, 1.0));
    }
    let (wp, wq) = (camera.depth(p), camera.depth(q));
    match (wp >= near, wq >= near) {
        (true, true) => Some((0.0, 1.0)),
        (false, false) => None,
        (true, false) => Some((0.0, (wp - near) / (wp - wq))),
        (false, true) => Some(((near - wp) / (wq - wp), 1.0)),
    }
}
