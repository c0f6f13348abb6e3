//! Stage 6 — **chain**: join pieces of the same kind and visibility through shared mesh
//! vertices into maximal polylines.
//!
//! Chains start at loose ends (degree one, or an interior split point) and junctions, and
//! run on through vertices of degree two; at a junction of more than two pieces a chain
//! continues along the smallest turn in the image. What is left afterwards are closed
//! loops. Pieces of zero length are dropped.

use glam::Vec3;
use rayon::prelude::*;

use crate::camera::Camera;
use crate::drawing::Polyline;

// Where it lived before it moved beside the polylines it measures.
#[doc(hidden)]
pub use crate::drawing::image_length;
use crate::lines::ids::Lines;
use crate::lines::visibility::Piece;

const NONE: u32 = u32::MAX;

/// Chains `pieces` into polylines (in the image of `camera`). With `by_object`, chains
/// stop where one object (by name) meets another, and each polyline names its object.
pub fn chain(model: &Lines, camera: &Camera, pieces: &[Piece], by_object: bool) -> Vec<Polyline> {
    // Per piece: its object's name, as the first object index with that name.
    let part: Vec<u32> = if by_object {
        let mesh = &model.scene.mesh;
        let mut first = std::collections::HashMap::new();
        let name_id: Vec<u32> = (0..mesh.objects.len() as u32)
            .map(|o| *first.entry(&mesh.objects[o as usize]).or_insert(o))
            .collect();
        pieces
            .iter()
            .map(|p| {
                let o = mesh.triangle_objects[model.face(p.edge) as usize];
                name_id.get(o as usize).copied().unwrap_or(o)
            })
            .collect()
    } else {
        Vec::new()
    };
    let part_of = |i: u32| part.get(i as usize).copied().unwrap_or(0);
    let mut order: Vec<u32> = (0..pieces.len() as u32)
        .filter(|&i| pieces[i as usize].t1 > pieces[i as usize].t0)
        .collect();
    order.sort_by_key(|&i| {
        let p = &pieces[i as usize];
        (p.kind, !p.visible, p.level, part_of(i))
    });
    // Each group (kind, visibility, hidden level, object) chains on its own: on both cores.
    let groups: Vec<&[u32]> = order
        .chunk_by(|&a, &b| {
            let (pa, pb) = (&pieces[a as usize], &pieces[b as usize]);
            (pa.kind, pa.visible, pa.level) == (pb.kind, pb.visible, pb.level)
                && part_of(a) == part_of(b)
        })
        .collect();
    let chained: Vec<Vec<Polyline>> = groups
        .par_iter()
        .map(|group| {
            let first = &pieces[group[0] as usize];
            let mut out = Vec::new();
            chain_group(model, camera, pieces, group, &mut out);
            let qi = (first.level > 0).then_some(first.level);
            for p in &mut out {
                p.qi = qi;
            }
            if by_object {
                let name = model.scene.mesh.objects.get(part_of(group[0]) as usize);
                for p in &mut out {
                    p.object = name.cloned();
                }
            }
            out
        })
        .collect();
    let mut out = Vec::with_capacity(chained.iter().map(Vec::len).sum());
    for c in chained {
        out.extend(c);
    }
    out
}

/// The mesh vertex at an end of a piece, or `NONE` for a split point inside the edge.
fn end_vertex(model: &Lines, p: &Piece, end: usize) -> u32 {
    let v = model.ends(p.edge);
    match end {
        0 if p.t0 == 0.0 => v[0],
        1 if p.t1 == 1.0 => v[1],
        _ => NONE,
    }
}

fn end_point(model: &Lines, p: &Piece, end: usize) -> Vec3 {
    let (a, b) = model.points(p.edge);
    a.lerp(b, if end == 0 { p.t0 } else { p.t1 })
}

/// Chains one group of pieces (one kind, visibility, level and object) into `out`.
fn chain_group(
    model: &Lines,
    camera: &Camera,
    pieces: &[Piece],
    group: &[u32],
    out: &mut Vec<Polyline>,
) {
    let (kind, visible) = (
        pieces[group[0] as usize].kind,
        pieces[group[0] as usize].visible,
    );
    // Incidence: (vertex, local piece index, end), sorted by vertex.
    let mut inc: Vec<(u32, u32, u8)> = Vec::with_capacity(group.len() * 2);
    for (k, &i) in group.iter().enumerate() {
        for end in 0..2 {
            let v = end_vertex(model, &pieces[i as usize], end);
            if v != NONE {
                inc.push((v, k as u32, end as u8));
            }
        }
    }
    // (By vertex, then piece and end: they come in that order.)
    crate::util::csr::sort_by_u32_key(&mut inc, |i| i.0);
    // Per piece end, the run of `inc` at its vertex (empty at a split point): found once,
    // in one pass over the sorted incidences.
    let mut span = vec![(0u32, 0u32); group.len() * 2];
    let mut lo = 0;
    for run in inc.chunk_by(|a, b| a.0 == b.0) {
        let hi = lo + run.len() as u32;
        for &(_, k, end) in run {
            span[2 * k as usize + end as usize] = (lo, hi);
        }
        lo = hi;
    }
    let at = |k: u32, end: usize| -> &[(u32, u32, u8)] {
        let (lo, hi) = span[2 * k as usize + end];
        &inc[lo as usize..hi as usize]
    };
    let piece = |k: u32| &pieces[group[k as usize] as usize];

    // Start chains at loose ends and junctions first, loops last.
    let mut starts: Vec<(u8, u32, u8)> = Vec::with_capacity(group.len());
    for k in 0..group.len() as u32 {
        let (d0, d1) = (at(k, 0).len(), at(k, 1).len());
        let rank = |d: usize| match d {
            0 | 1 => 0u8,
            2 => 2,
            _ => 1,
        };
        let (r0, r1) = (rank(d0), rank(d1));
        if r0 <= r1 {
            starts.push((r0, k, 0));
        } else {
            starts.push((r1, k, 1));
        }
    }
    starts.sort_unstable();

    let mut used = vec![false; group.len()];
    for &(_, k0, start_end) in &starts {
        if used[k0 as usize] {
            continue;
        }
        used[k0 as usize] = true;
        let p0 = piece(k0);
        let start_vertex = end_vertex(model, p0, start_end as usize);
        let mut pts3 = vec![
            end_point(model, p0, start_end as usize),
            end_point(model, p0, 1 - start_end as usize),
        ];
        let mut node = end_vertex(model, p0, 1 - start_end as usize);
        // The piece end at `node`, whose vertex's incidences are the way on.
        let mut arrived = (k0, 1 - start_end as usize);
        while node != NONE {
            let here = at(arrived.0, arrived.1);
            let prev2 = camera.project(pts3[pts3.len() - 2]).0;
            let cur2 = camera.project(pts3[pts3.len() - 1]).0;
            let incoming = (cur2 - prev2).normalize_or_zero();
            let mut best: Option<(f32, u32, u8)> = None;
            for &(_, k, end) in here {
                if used[k as usize] {
                    continue;
                }
                let far = end_point(model, piece(k), 1 - end as usize);
                let outgoing = (camera.project(far).0 - cur2).normalize_or_zero();
                // Smallest turn = largest cosine between incoming and outgoing.
                let score = if here.len() == 2 {
                    2.0
                } else {
                    incoming.dot(outgoing)
                };
                if best.is_none_or(|b| score > b.0) {
                    best = Some((score, k, end));
                }
            }
            let Some((_, k, end)) = best else { break };
            used[k as usize] = true;
            pts3.push(end_point(model, piece(k), 1 - end as usize));
            node = end_vertex(model, piece(k), 1 - end as usize);
            arrived = (k, 1 - end as usize);
            if node == start_vertex {
                break;
            }
        }
        let closed = node != NONE && node == start_vertex && pts3.len() >= 4;
        if closed {
            pts3.pop();
        }
        let points: Vec<[f32; 2]> = pts3
            .iter()
            .map(|&p| camera.project(p).0.to_array())
            .collect();
        let points3d = pts3
            .iter()
            .map(|&p| model.scene.mesh.to_file_coords(p).to_array())
            .collect();
        out.push(Polyline {
            kind,
            visible,
            qi: None,
            closed,
            points,
            points3d,
            object: None,
        });
    }
}
