//! Union–find over ids `0..n` stored as a parent array (`parent[x] == x` at a root):
//! groups of vertices to weld, corners to join into wedges, points into chains.

/// The root of `x`, halving the path on the way.
pub fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        let up = parent[parent[x as usize] as usize];
        parent[x as usize] = up;
        x = up;
    }
    x
}

/// Joins the groups of `a` and `b`. The smaller root becomes the root, so the groups'
/// roots (each group's smallest id) do not depend on the order of the joins.
pub fn union(parent: &mut [u32], a: u32, b: u32) {
    let (ra, rb) = (find(parent, a), find(parent, b));
    parent[ra.max(rb) as usize] = ra.min(rb);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn groups_have_their_smallest_id_as_root_in_any_order() {
        for pairs in [[(4, 2), (2, 7), (0, 5)], [(0, 5), (7, 2), (2, 4)]] {
            let mut parent: Vec<u32> = (0..8).collect();
            for (a, b) in pairs {
                union(&mut parent, a, b);
            }
            let roots: Vec<u32> = (0..8).map(|x| find(&mut parent, x)).collect();
            assert_eq!(roots, [0, 1, 2, 3, 2, 0, 6, 2]);
        }
    }
}
