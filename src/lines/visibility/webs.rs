//! Groups of parts linked by known changes of quantitative invisibility (QI: how many
//! faces lie between a point and the eye), as webs.
//!
//! In: each part's group (its root part), and the steps between parts, `(part, previous
//! part, change)`: QI(part) = QI(previous) + change. Out: the [`Webs`], the connected
//! components of the groups those steps link, each with every group's QI relative to
//! the first group reached, and whether every path gives each group the same one.
//! Both ways of carrying counts read them: [`Groups::resolve_counted`] without an
//! occlusion buffer, [`Groups::resolve_from_seen`] with one.
//!
//! [`Groups::resolve_counted`]: super::links::Groups::resolve_counted
//! [`Groups::resolve_from_seen`]: super::links::Groups

use crate::util::csr::Csr;

/// `(part, previous part, change)`: the quantitative invisibility of `part` is that of
/// `previous part` plus `change`.
pub(super) type Step = (u32, u32, i8);

/// A group's level where it is in no web.
pub(super) const NO_LEVEL: i32 = i32::MIN;

/// The webs of linked groups.
pub(super) struct Webs {
    /// The steps, between groups (their roots).
    pub links: Vec<Step>,
    /// Per group: the ids of the links that touch it.
    pub adjacent: Csr,
    /// Per group: its QI relative to its web's first group ([`NO_LEVEL`] outside webs).
    pub level: Vec<i32>,
    /// The webs' groups, web after web.
    pub members: Vec<u32>,
    /// Per web: its run of `members`, and whether its steps agree.
    pub webs: Vec<(usize, usize, bool)>,
}

impl Webs {
    /// The webs of the groups (`root`: each part's group) that `steps` link, each
    /// walked from its smallest group.
    pub fn new(root: &[u32], steps: &[Step]) -> Webs {
        let n = root.len();
        let links: Vec<Step> = steps
            .iter()
            .map(|&(a, b, d)| (root[a as usize], root[b as usize], d))
            .collect();
        let adjacent = Csr::build(n, |emit| {
            for (i, &(a, b, _)) in links.iter().enumerate() {
                emit(a as usize, i as u32);
                emit(b as usize, i as u32);
            }
        });
        let mut level = vec![NO_LEVEL; n];
        let mut members: Vec<u32> = Vec::new();
        let mut webs: Vec<(usize, usize, bool)> = Vec::new();
        let mut stack = Vec::new();
        for g in 0..n {
            if root[g] != g as u32 || level[g] != NO_LEVEL || adjacent.row(g).is_empty() {
                continue;
            }
            let start = members.len();
            let mut sound = true;
            level[g] = 0;
            stack.push(g as u32);
            while let Some(h) = stack.pop() {
                members.push(h);
                for &i in adjacent.row(h as usize) {
                    let (other, rise) = across(links[i as usize], h);
                    let want = level[h as usize] + rise;
                    let known = level[other as usize];
                    if known == NO_LEVEL {
                        level[other as usize] = want;
                        stack.push(other);
                    } else if known != want {
                        sound = false;
                    }
                }
            }
            webs.push((start, members.len(), sound));
        }
        Webs {
            links,
            adjacent,
            level,
            members,
            webs,
        }
    }

    /// The groups of web `w`.
    pub fn of(&self, w: usize) -> &[u32] {
        let (start, end, _) = self.webs[w];
        &self.members[start..end]
    }
}

/// The group at the other end of `link` from group `g`, and how much its QI exceeds
/// `g`'s. (A link from a group to itself gives `g` and minus its change.)
#[inline]
pub(super) fn across(link: Step, g: u32) -> (u32, i32) {
    let (a, b, d) = link;
    // QI(a) = QI(b) + d.
    if a == g {
        (b, -(d as i32))
    } else {
        (a, d as i32)
    }
}
