//! Stage 4 — **classify**, per view: which faces face the eye, and which edges are
//! feature lines ([`LineKind`]) in this view.
//!
//! * `silhouette`: one face front-facing, the other not;
//! * `boundary`: one face, more than two (non-manifold), or two with inconsistent winding;
//! * `crease`: the angle between the two face normals is at least the crease angle.
//!
//! An edge that is several of these is reported once, silhouette > boundary > crease.
//! Silhouette and boundary edges are also the *contours*: the only places where the
//! visibility of other lines can change (see [`crate::visibility`]).

use rayon::prelude::*;
use serde::Serialize;

use crate::adjacency::{EdgeTopology, Topology};
use crate::camera::Camera;
use glam::Vec3;

/// The kind of a feature line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum LineKind {
    /// Between a front-facing and a back-facing face: the outline.
    Silhouette,
    /// Open border of a surface, or a non-manifold edge.
    Boundary,
    /// A sharp edge: the dihedral angle is at least the crease angle.
    Crease,
    /// Between faces of different objects (or materials): each part's outline in an
    /// assembly, even where the surface is flat. Off by default.
    Border,
    /// Where two triangles of the mesh pass through each other (of two objects, or of one
    /// object with itself): computed once per model.
    Intersection,
}

impl LineKind {
    /// All kinds, in priority order (an edge that is several is reported as the first).
    pub const ALL: [LineKind; 5] = [
        LineKind::Silhouette,
        LineKind::Boundary,
        LineKind::Crease,
        LineKind::Border,
        LineKind::Intersection,
    ];

    /// The order layers are drawn in: thin lines first, the outline on top.
    pub const DRAW_ORDER: [LineKind; 5] = [
        LineKind::Border,
        LineKind::Crease,
        LineKind::Intersection,
        LineKind::Boundary,
        LineKind::Silhouette,
    ];

    /// Lower-case name, as in the SVG ids and the JSON.
    pub fn name(self) -> &'static str {
        match self {
            LineKind::Silhouette => "silhouette",
            LineKind::Boundary => "boundary",
            LineKind::Crease => "crease",
            LineKind::Border => "border",
            LineKind::Intersection => "intersection",
        }
    }

    /// Parses a lower-case name.
    pub fn from_name(s: &str) -> Option<LineKind> {
        LineKind::ALL.into_iter().find(|k| k.name() == s)
    }
}

/// A set of line kinds. Default: all but [`LineKind::Border`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct KindSet(u8);

impl KindSet {
    /// Every kind.
    pub const ALL: KindSet = KindSet(0b11111);
    /// No kind.
    pub const NONE: KindSet = KindSet(0);

    /// The kinds named in `names` (`silhouette`, `crease`, …); an error names an unknown
    /// one, or says none was given.
    pub fn parse<'a>(names: impl IntoIterator<Item = &'a str>) -> Result<KindSet, String> {
        let mut set = KindSet::NONE;
        for name in names.into_iter().map(str::trim).filter(|n| !n.is_empty()) {
            let k = LineKind::from_name(name).ok_or_else(|| {
                format!(
                    "unknown kind `{name}` (silhouette, crease, boundary, intersection, border)"
                )
            })?;
            set = set.with(k);
        }
        if set == KindSet::NONE {
            return Err("no kinds given".into());
        }
        Ok(set)
    }

    /// Whether `k` is in the set.
    pub fn contains(self, k: LineKind) -> bool {
        self.0 & (1 << k as u8) != 0
    }

    /// The set with `k` added.
    pub fn with(self, k: LineKind) -> KindSet {
        KindSet(self.0 | (1 << k as u8))
    }

    /// The set with `k` added if it was not in it, removed if it was.
    pub fn toggled(self, k: LineKind) -> KindSet {
        KindSet(self.0 ^ (1 << k as u8))
    }
}

impl Default for KindSet {
    fn default() -> Self {
        KindSet::ALL.toggled(LineKind::Border)
    }
}

/// What a [`LineKind::Border`] separates.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BorderBy {
    /// Faces of different objects (OBJ `o`/`g`, one per LDraw part). The default.
    #[default]
    Object,
    /// Faces of different materials.
    Material,
}

/// An edge to draw in this view.
#[derive(Clone, Copy, Debug)]
pub struct Candidate {
    /// Edge id in the [`Topology`].
    pub edge: u32,
    /// Its kind in this view.
    pub kind: LineKind,
    /// Hidden without a ray test: both faces turn away from the eye and belong to a
    /// closed component the eye is outside of, so the component itself covers the edge.
    pub self_hidden: bool,
}

/// The per-view classification.
#[derive(Clone, Debug)]
pub struct Classification {
    /// Per face: faces the eye.
    pub front: Vec<bool>,
    /// Edges to draw (filtered by the requested kinds).
    pub candidates: Vec<Candidate>,
    /// All silhouette and boundary edges of the view, whatever kinds are drawn.
    pub contours: Vec<u32>,
}

/// Classifies every edge for `camera`. `crease_deg` is the crease threshold, `kinds` the
/// kinds to draw. `eye_outside` tells, per component, whether the eye is certainly
/// outside it (for the self-hidden shortcut).
///
/// `parts` gives each face's part (object or material) for [`LineKind::Border`]: an edge
/// that is no other kind is a border where its two faces' parts differ.
///
/// `smooth`: the silhouette is drawn as a smooth contour ([`crate::contour`]), so mesh
/// silhouette edges flatter than the crease angle are no candidates (they stay contours,
/// where other lines' visibility changes). Sharp ones — a cylinder's rim seen edge-on —
/// are still drawn.
#[allow(clippy::too_many_arguments)]
pub fn classify(
    topo: &Topology,
    positions: &[Vec3],
    camera: &Camera,
    crease_deg: f32,
    kinds: KindSet,
    eye_outside: &[bool],
    parts: &[u32],
    smooth: bool,
) -> Classification {
    classify_impl(
        topo,
        positions,
        camera,
        crease_deg,
        kinds,
        eye_outside,
        false,
        parts,
        smooth,
    )
}

/// Like [`classify`], but *every* edge is a candidate (for pictures of the whole mesh,
/// such as the inspection view). Edges that are no feature line get the kind
/// [`LineKind::Crease`]; callers that need to tell them apart look at the dihedral angle.
pub fn classify_every_edge(
    topo: &Topology,
    positions: &[Vec3],
    camera: &Camera,
    crease_deg: f32,
    eye_outside: &[bool],
) -> Classification {
    classify_impl(
        topo,
        positions,
        camera,
        crease_deg,
        KindSet::ALL,
        eye_outside,
        true,
        &[],
        false,
    )
}

#[allow(clippy::too_many_arguments)]
fn classify_impl(
    topo: &Topology,
    positions: &[Vec3],
    camera: &Camera,
    crease_deg: f32,
    kinds: KindSet,
    eye_outside: &[bool],
    every_edge: bool,
    parts: &[u32],
    smooth: bool,
) -> Classification {
    let borders = kinds.contains(LineKind::Border) && parts.len() == topo.triangles.len();
    // (An orthographic view needs only the normals: half the memory to read.)
    let front: Vec<bool> = if camera.is_perspective() {
        topo.triangles
            .par_iter()
            .zip(&topo.normals)
            .map(|(t, &n)| camera.is_front_facing(n, positions[t[0] as usize]))
            .collect()
    } else {
        topo.normals
            .par_iter()
            .map(|&n| camera.is_front_facing(n, Vec3::ZERO))
            .collect()
    };
    // Per block of edges, in parallel: its candidates and contours, in edge order.
    const BLOCK: usize = 1 << 14;
    let blocks: Vec<(Vec<Candidate>, Vec<u32>)> = topo
        .edges
        .par_chunks(BLOCK)
        .enumerate()
        .map(|(b, edges)| {
            let mut candidates = Vec::new();
            let mut contours = Vec::new();
            for (k, e) in edges.iter().enumerate() {
                let id = b * BLOCK + k;
                let (kind, self_hidden) = match e.topology {
                    EdgeTopology::Boundary
                    | EdgeTopology::NonManifold
                    | EdgeTopology::Inconsistent => (LineKind::Boundary, false),
                    EdgeTopology::Manifold => {
                        let (f0, f1) = (e.faces[0] as usize, e.faces[1] as usize);
                        // Both faces turned away (they agree, or this would be a
                        // silhouette).
                        let self_hidden = || {
                            let comp = topo.component[f0] as usize;
                            !front[f0] && topo.component_closed[comp] && eye_outside[comp]
                        };
                        if front[f0] != front[f1] {
                            (LineKind::Silhouette, false)
                        } else if every_edge || topo.dihedral_deg[id] >= crease_deg {
                            (LineKind::Crease, self_hidden())
                        } else if borders && parts[f0] != parts[f1] {
                            (LineKind::Border, self_hidden())
                        } else {
                            continue;
                        }
                    }
                };
                if matches!(kind, LineKind::Silhouette | LineKind::Boundary) {
                    contours.push(id as u32);
                }
                // In smooth mode a smooth silhouette edge is a contour, not a line.
                let drawn =
                    kind != LineKind::Silhouette || !smooth || topo.dihedral_deg[id] >= crease_deg;
                if kinds.contains(kind) && drawn {
                    candidates.push(Candidate {
                        edge: id as u32,
                        kind,
                        self_hidden,
                    });
                }
            }
            (candidates, contours)
        })
        .collect();
    let mut candidates = Vec::with_capacity(blocks.iter().map(|b| b.0.len()).sum());
    let mut contours = Vec::with_capacity(blocks.iter().map(|b| b.1.len()).sum());
    for (c, k) in blocks {
        candidates.extend(c);
        contours.extend(k);
    }
    Classification {
        front,
        candidates,
        contours,
    }
}
