//! Counts carried out of seen groups, with the occlusion buffer on
//! (`design/output-sensitive.md` §1.3).
//!
//! In: the groups of parts ([`Groups`]), the steps between them ([`Step`]), a clear ray
//! (`Some(seen)`, or `None` in doubt), a plain ray, and which groups a counted answer of
//! is checked by its own ray. Out: every part's answer ([`Answers`]) and what the counts
//! did ([`CountWork`]).
//!
//! With the buffer, a contour it proves hidden splits nothing, so a count carried along
//! an edge misses that contour's change where the edge passes behind it. But the edge
//! passes behind a hidden contour only where it is hidden itself: the buffer's surface
//! lies in front of every point of the contour, and so in front of the edge where the
//! contour crosses in front of it. A group that is seen holds no such crossing (its
//! visibility is one along it), so a count carried *out of a seen group* is exact:
//! across a step of 0 the next group is seen as well, across a step up it is hidden,
//! and a step down is a contradiction. A hidden group stops the count.
//!
//! So each web is decided from seeds: in rounds, the open group of each web with the
//! least relative level (the likeliest seen) casts a clear ray, and every group a seen
//! seed's counts reach is decided; after [`ROUNDS`] rounds the groups left open cast
//! their own rays. A web whose steps contradict one another, or where one of a
//! deterministic sample of counted answers (a hash of the edge and the view, about 1 in
//! [`CHECK_ONE_IN`]) differs from its own ray, drops its counts: every group in it casts
//! its own ray, and [`CountWork::disagreements`] counts it.

use rayon::prelude::*;

use super::links::{Answers, Groups};
use super::webs::{across, Step, Webs};

/// Rounds of seeds before the groups still open cast their own rays.
pub(super) const ROUNDS: usize = 4;
/// About one counted answer in this many is checked by its own ray.
pub(super) const CHECK_ONE_IN: u64 = 32;

/// What a group is known as.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum State {
    Open,
    Seen,
    Hidden,
    /// Its clear ray was in doubt: it takes its own ray, and carries no count.
    OwnRay,
}

/// What the counts did in one view.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CountWork {
    /// Groups of pieces decided by a count carried from a seen group, without a ray.
    pub counted: usize,
    /// Counted groups checked by their own ray (the sample).
    pub checked: usize,
    /// Webs whose counts contradicted one another or a checking ray, and were dropped.
    pub disagreements: usize,
}

/// Where [`Groups::resolve_from_seen`] stands: every group's state, which were counted,
/// and which webs dropped their counts.
struct Walk<'w> {
    webs: &'w Webs,
    state: Vec<State>,
    counted: Vec<bool>,
    web_of: Vec<u32>,
    dropped: Vec<bool>,
}

impl Walk<'_> {
    /// Decides every group the counts reach from the seen groups on `stack`.
    fn flood(&mut self, stack: &mut Vec<u32>) {
        while let Some(g) = stack.pop() {
            let w = self.web_of[g as usize] as usize;
            if self.dropped[w] {
                continue;
            }
            for &i in self.webs.adjacent.row(g as usize) {
                let (other, rise) = across(self.webs.links[i as usize], g);
                let o = other as usize;
                let agrees = match (self.state[o], rise) {
                    (State::Open, 0) => {
                        self.state[o] = State::Seen;
                        self.counted[o] = true;
                        stack.push(other);
                        true
                    }
                    (State::Open, r) if r > 0 => {
                        self.state[o] = State::Hidden;
                        self.counted[o] = true;
                        true
                    }
                    (State::Seen, 0) | (State::OwnRay, _) => true,
                    (State::Hidden, r) => r > 0,
                    _ => false,
                };
                if !agrees {
                    self.dropped[w] = true;
                    break;
                }
            }
        }
    }

    /// Per web not dropped and not decided: its open group at the least level.
    fn seeds(&self) -> Vec<u32> {
        (0..self.webs.webs.len())
            .filter(|&w| !self.dropped[w])
            .filter_map(|w| {
                self.webs
                    .of(w)
                    .iter()
                    .filter(|&&g| self.state[g as usize] == State::Open)
                    .min_by_key(|&&g| (self.webs.level[g as usize], g))
                    .copied()
            })
            .collect()
    }
}

impl Groups {
    /// Decides the groups as the module's documentation says: `steps` as for
    /// [`Groups::resolve_counted`], `clear` and `ray` for a group (at its smallest
    /// part), `checked` whether a group's counted answer is checked by its own ray.
    pub fn resolve_from_seen(
        &self,
        steps: &[Step],
        clear: impl Fn(u32) -> Option<bool> + Sync,
        ray: impl Fn(u32) -> bool + Sync,
        checked: impl Fn(u32) -> bool,
    ) -> (Answers, CountWork) {
        let n = self.root.len();
        let is_group = |k: usize| self.root[k] == k as u32;
        let webs = Webs::new(&self.root, steps);
        let mut web_of = vec![u32::MAX; n];
        for w in 0..webs.webs.len() {
            for &g in webs.of(w) {
                web_of[g as usize] = w as u32;
            }
        }
        let state = (0..n)
            .map(|k| match self.group_hidden[k] {
                true => State::Hidden,
                false => State::Open,
            })
            .collect();
        let mut walk = Walk {
            webs: &webs,
            state,
            counted: vec![false; n],
            web_of,
            dropped: vec![false; webs.webs.len()],
        };
        let mut rays = 0;
        for _ in 0..ROUNDS {
            let seeds = walk.seeds();
            if seeds.is_empty() {
                break;
            }
            rays += seeds.len();
            let answers: Vec<Option<bool>> =
                seeds.par_iter().with_min_len(64).map(|&g| clear(g)).collect();
            let mut stack = Vec::new();
            for (&g, answer) in seeds.iter().zip(answers) {
                walk.state[g as usize] = match answer {
                    Some(true) => {
                        stack.push(g);
                        State::Seen
                    }
                    Some(false) => State::Hidden,
                    None => State::OwnRay,
                };
            }
            let dbg_seen = stack.len();
            let before = walk.counted.iter().filter(|&&c| c).count();
            walk.flood(&mut stack);
            if std::env::var("LW_DEBUG").is_ok() {
                let after = walk.counted.iter().filter(|&&c| c).count();
                let dropped = walk.dropped.iter().filter(|&&d| d).count();
                eprintln!("round: webs {} seeds {} seen {} counted +{} dropped {}", webs.webs.len(), seeds.len(), dbg_seen, after - before, dropped);
            }
        }
        let mut work = CountWork::default();
        // The sample of counted answers, each checked by its own ray.
        let sample: Vec<u32> = (0..n as u32)
            .filter(|&g| walk.counted[g as usize] && checked(g))
            .filter(|&g| !walk.dropped[walk.web_of[g as usize] as usize])
            .collect();
        let sample_rays: Vec<bool> = sample.par_iter().with_min_len(64).map(|&g| ray(g)).collect();
        rays += sample.len();
        work.checked = sample.len();
        for (&g, &seen) in sample.iter().zip(&sample_rays) {
            if seen != (walk.state[g as usize] == State::Seen) {
                walk.dropped[walk.web_of[g as usize] as usize] = true;
            }
        }
        work.disagreements = walk.dropped.iter().filter(|&&d| d).count();
        // Own rays: the groups still open, those whose clear ray was in doubt, and every
        // group of a dropped web that no ray or shortcut of its own decided.
        let own: Vec<u32> = (0..n)
            .filter(|&k| is_group(k) && !self.group_hidden[k])
            .filter(|&k| {
                let dropped = walk.web_of[k] != u32::MAX && walk.dropped[walk.web_of[k] as usize];
                match walk.state[k] {
                    State::Open | State::OwnRay => true,
                    _ => dropped && walk.counted[k],
                }
            })
            .map(|k| k as u32)
            .collect();
        let own_rays: Vec<bool> = own.par_iter().with_min_len(64).map(|&g| ray(g)).collect();
        rays += own.len();
        let mut seen: Vec<bool> = walk.state.iter().map(|&s| s == State::Seen).collect();
        for (&g, &s) in own.iter().zip(&own_rays) {
            seen[g as usize] = s;
            walk.counted[g as usize] = false;
        }
        work.counted = walk.counted.iter().filter(|&&c| c).count();
        if std::env::var("LW_DEBUG").is_ok() {
            let lone_hidden = own.iter().zip(&own_rays).filter(|(g, s)| walk.web_of[**g as usize] == u32::MAX && !**s).count();
            let lone = own.iter().filter(|g| walk.web_of[**g as usize] == u32::MAX).count();
            let web_hidden = own.iter().zip(&own_rays).filter(|(g, s)| walk.web_of[**g as usize] != u32::MAX && !**s).count();
            eprintln!("lone {lone} hidden {lone_hidden}; in webs {} hidden {web_hidden}", own.len() - lone);
            eprintln!("groups {} sample {} own {} counted {} disagreements {} rays {}", (0..n).filter(|&k| is_group(k)).count(), sample.len(), own.len(), work.counted, work.disagreements, rays);
        }
        let visible = self.root.iter().map(|&r| seen[r as usize]).collect();
        let answers = Answers {
            visible,
            rays,
            shared: self.undecided.saturating_sub(rays),
        };
        (answers, work)
    }
}
