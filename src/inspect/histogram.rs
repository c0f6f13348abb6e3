//! The dihedral-angle histogram of a mesh's interior edges, the crease counts at a
//! threshold, and the crease angle suggested by the histogram's widest nearly empty
//! valley.

use crate::mesh::adjacency::{EdgeTopology, Topology};

/// A bin of the histogram is "nearly empty" when it holds at most this fraction of the
/// interior edges.
pub const VALLEY_FRACTION: f64 = 2e-4;
/// A valley must be at least this wide (degrees) to be suggested.
pub const MIN_VALLEY_DEG: usize = 5;
/// The valley must end at or above this angle: creases flatter than this read as
/// tessellation (a coarse sphere's facets), not as edges of a part.
pub const MIN_CREASE_DEG: usize = 25;
/// The fullest bin above a valley must hold this many times the fullest bin inside it:
/// a crease population, not a thinning tail.
pub const MIN_PEAK_RATIO: usize = 10;
/// The crease side of a valley must hold at least this fraction of the interior edges,
/// so that a few noisy edges do not count as "real creases".
pub const MIN_CREASE_FRACTION: f64 = 2e-3;

/// 181 bins of dihedral angle over the interior edges.
pub fn dihedral_histogram(topo: &Topology) -> Vec<usize> {
    let mut h = vec![0usize; 181];
    for (e, &a) in topo.edges.iter().zip(&topo.dihedral_deg) {
        if e.topology == EdgeTopology::Manifold {
            h[(a.floor() as usize).min(180)] += 1;
        }
    }
    h
}

/// Interior edges whose dihedral angle is at least `angle` — exactly the edges `draw`
/// classifies as creases at that threshold.
pub fn count_creases(topo: &Topology, angle: f32) -> usize {
    topo.edges
        .iter()
        .zip(&topo.dihedral_deg)
        .filter(|(e, &a)| e.topology == EdgeTopology::Manifold && a >= angle)
        .count()
}

/// Finds the widest nearly empty valley of the histogram between the small angles of
/// smooth-surface tessellation and a population of real creases; suggests its middle.
///
/// A bin is nearly empty when it holds at most [`VALLEY_FRACTION`] of the interior edges.
/// A valley must be at least [`MIN_VALLEY_DEG`] wide, start above the flat edges, end at
/// or above [`MIN_CREASE_DEG`], have at
/// least [`MIN_CREASE_FRACTION`] of the edges above it, and a bin above it with
/// [`MIN_PEAK_RATIO`] times the fullest bin inside it. Scans, whose angles spread
/// continuously, usually have none — and then none is suggested.
pub fn suggest_crease_angle(histogram: &[usize]) -> (Option<f32>, String) {
    let total: usize = histogram.iter().sum();
    if total == 0 {
        return (None, "the mesh has no interior edges".to_owned());
    }
    let empty = (total as f64 * VALLEY_FRACTION).floor() as usize;
    let mut below = vec![0usize; histogram.len() + 1];
    for (i, &n) in histogram.iter().enumerate() {
        below[i + 1] = below[i] + n;
    }
    let mut best: Option<(usize, usize)> = None;
    let mut i = 1; // A valley starts above the flat (0°) bin.
    while i < histogram.len() {
        if histogram[i] > empty {
            i += 1;
            continue;
        }
        let start = i;
        while i < histogram.len() && histogram[i] <= empty {
            i += 1;
        }
        let (lo, hi) = (start, i); // bins lo..hi are nearly empty
        let above = total - below[hi];
        let width = hi - lo;
        let valley_max = histogram[lo..hi].iter().copied().max().unwrap_or(0).max(1);
        let peak_above = histogram[hi..].iter().copied().max().unwrap_or(0);
        if width >= MIN_VALLEY_DEG
            && hi >= MIN_CREASE_DEG
            && above as f64 >= total as f64 * MIN_CREASE_FRACTION
            && peak_above >= MIN_PEAK_RATIO * valley_max
            && best.is_none_or(|(l, h)| width > h - l)
        {
            best = Some((lo, hi));
        }
    }
    match best {
        Some((lo, hi)) => {
            let mid = ((lo + hi) as f32 / 2.0).round();
            let smooth = below[lo];
            let creases = total - below[hi];
            let inside = below[hi] - below[lo];
            (
                Some(mid),
                format!(
                    "the widest nearly empty valley of the histogram runs from {lo}° to {hi}° ({inside} edges in it): \
                     below it {smooth} edges of flat and smoothly tessellated surface, above it {creases} creases; \
                     any threshold in the valley gives nearly the same lines, its middle is {mid}°"
                ),
            )
        }
        None => {
            let p99 = percentile(histogram, 0.99);
            (
                None,
                format!(
                    "no clear valley: the dihedral angles fall off without a gap of {MIN_VALLEY_DEG}° or more \
                     between smooth surface and creases (99% of interior edges are below {p99}°), as on scans \
                     and smoothly tessellated parts; choose the angle by the lines you want"
                ),
            )
        }
    }
}

fn percentile(h: &[usize], q: f64) -> usize {
    let total: usize = h.iter().sum();
    let mut acc = 0;
    for (i, &n) in h.iter().enumerate() {
        acc += n;
        if acc as f64 >= q * total as f64 {
            return i + 1;
        }
    }
    h.len()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn valley_is_found_and_scans_get_none() {
        // Tessellation up to 12°, creases around 90°: valley 13°..85°.
        let mut h = vec![0usize; 181];
        h[0] = 5000;
        for (i, b) in h.iter_mut().enumerate().take(13).skip(1) {
            *b = 1000 / i;
        }
        for b in &mut h[85..95] {
            *b = 30;
        }
        let (s, reason) = suggest_crease_angle(&h);
        assert_eq!(s, Some(49.0), "{reason}");
        // A continuous spread: no valley.
        let h: Vec<usize> = (0..181)
            .map(|i| if i < 120 { 1000 - 8 * i } else { 0 })
            .collect();
        assert_eq!(suggest_crease_angle(&h).0, None);
        // A handful of noisy edges far out is not a crease population.
        let mut h: Vec<usize> = (0..181).map(|i| if i < 30 { 10_000 } else { 0 }).collect();
        h[150] = 3;
        assert_eq!(suggest_crease_angle(&h).0, None);
    }
}
