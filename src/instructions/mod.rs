//! **Building instructions**, per model: which parts each building step adds, and the
//! pages that show them (`linework steps`).
//!
//! In: a prepared [`Model`](crate::Model) whose objects name their step, as the LDraw
//! reader names every part: `parts/3001.dat (step 4)`, or inside a submodel the main
//! model places, `parts/3001.dat (step 4, leg.ldr#2 step 3)` (the main model's step 4
//! places the second leg, whose own step 3 adds the part). An object without a step comes
//! with the first. Out: a [`StepPlan`]: per step, its new objects and their parts
//! counted by part and colour; a submodel's own steps, built alone, come just before the
//! main step that first places it. Then [`layout::pages`] draws a cover and a page per
//! step, each a view of the prepared model with only the parts built so far in play
//! ([`Model::draw_objects`](crate::Model::draw_objects)).

pub mod layout;

use std::collections::BTreeMap;

use crate::mesh::weld::WeldedMesh;

/// Which step: the main model's `number`, and where it is a step of a submodel built
/// alone before it, that submodel and its own step.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct StepId {
    /// The main model's step (from 1).
    pub number: u32,
    /// The submodel (`leg.ldr`) and its own step (from 1).
    pub sub: Option<(String, u32)>,
}

/// What an object's name says of its step.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct NamedStep {
    /// The main model's step that places it.
    pub number: u32,
    /// Inside a submodel: the submodel, which placement of it (from 1), its own step.
    pub sub: Option<(String, u32, u32)>,
}

/// The parts one step adds, counted: one entry per part file and colour, or per
/// submodel placed whole.
#[derive(Clone, Debug, PartialEq)]
pub struct PartCount {
    /// The part's file (`parts/3001.dat`), or the submodel's (`leg.ldr`).
    pub part: String,
    /// Its colour's name (the material most of its faces have); a submodel's is empty.
    pub colour: String,
    /// That colour, where known.
    pub rgb: Option<[f32; 3]>,
    /// How many of it the step adds.
    pub count: usize,
    /// The objects to draw in the callout: one part, or a submodel's first placement.
    pub shown: Vec<u32>,
}

/// One building step.
#[derive(Clone, Debug, PartialEq)]
pub struct Step {
    /// Which step.
    pub id: StepId,
    /// Its number on the page: the main step's (`4`), or for the steps of the submodels
    /// a main step first places, that step's and a count through them (`4.1`, `4.2`, …).
    pub label: String,
    /// The objects it adds.
    pub objects: Vec<u32>,
    /// Those as parts counted by part and colour (and submodels placed whole), in order of
    /// first appearance.
    pub parts: Vec<PartCount>,
}

/// The steps of a model, in building order.
#[derive(Clone, Debug, PartialEq)]
pub struct StepPlan {
    /// Per object: what its name says.
    pub named: Vec<NamedStep>,
    /// The steps that add something: per main step, the steps of each submodel it first
    /// places, then itself.
    pub steps: Vec<Step>,
}

/// The step an object's name gives: the main model's, from `… (step N)` or
/// `… (step N, MODEL#K step J)`.
pub fn step_of_name(name: &str) -> Option<u32> {
    named_step(name).map(|s| s.number)
}

/// What an object's name says of its step (see the module notes).
pub fn named_step(name: &str) -> Option<NamedStep> {
    let rest = name.strip_suffix(')')?;
    let at = rest.rfind(" (step ")?;
    let inner = &rest[at + " (step ".len()..];
    let (main, sub) = match inner.split_once(", ") {
        Some((main, sub)) => (main, Some(sub)),
        None => (inner, None),
    };
    let number: u32 = main.parse().ok().filter(|&n| n > 0)?;
    let sub = match sub {
        None => None,
        Some(sub) => {
            let (model, step) = sub.rsplit_once(" step ")?;
            let (model, k) = model.rsplit_once('#')?;
            Some((
                model.to_owned(),
                k.parse().ok()?,
                step.parse().ok().filter(|&j| j > 0)?,
            ))
        }
    };
    Some(NamedStep { number, sub })
}

/// The part an object's name gives: the name without its step.
pub fn part_of_name(name: &str) -> &str {
    match name.rfind(" (step ") {
        Some(at) if named_step(name).is_some() => &name[..at],
        _ => name,
    }
}

impl StepPlan {
    /// The steps of `mesh`'s objects; `None` where no object names a step.
    pub fn of(mesh: &WeldedMesh) -> Option<StepPlan> {
        let parsed: Vec<Option<NamedStep>> = mesh.objects.iter().map(|n| named_step(n)).collect();
        if parsed.iter().all(Option::is_none) {
            return None;
        }
        let named: Vec<NamedStep> = parsed
            .into_iter()
            .map(|s| {
                s.unwrap_or(NamedStep {
                    number: 1,
                    sub: None,
                })
            })
            .collect();
        let colours = main_materials(mesh);
        let mut used = vec![false; mesh.objects.len()];
        for &o in &mesh.triangle_objects {
            used[o as usize] = true;
        }
        // Per step, its new objects, keyed in building order: a submodel's steps (0)
        // before the main step that first places it (1).
        let mut by_step: BTreeMap<StepKey, Vec<u32>> = BTreeMap::new();
        let first_placement = |s: &NamedStep| s.sub.as_ref().is_some_and(|(_, k, _)| *k == 1);
        for (o, s) in named.iter().enumerate() {
            if !used[o] {
                continue;
            }
            by_step
                .entry((s.number, 1, None))
                .or_default()
                .push(o as u32);
            if first_placement(s) {
                let (model, _, j) = s.sub.clone().unwrap_or_default();
                by_step
                    .entry((s.number, 0, Some((model, j))))
                    .or_default()
                    .push(o as u32);
            }
        }
        let mut sub_count = (0, 0);
        let steps = by_step
            .into_iter()
            .map(|((number, _, sub), objects)| {
                let parts = match sub {
                    Some(_) => count_parts(mesh, &objects, &colours),
                    None => count_parts_and_submodels(mesh, &named, &objects, &colours),
                };
                let label = match sub {
                    Some(_) => {
                        sub_count = (
                            number,
                            if sub_count.0 == number {
                                sub_count.1 + 1
                            } else {
                                1
                            },
                        );
                        format!("{number}.{}", sub_count.1)
                    }
                    None => number.to_string(),
                };
                Step {
                    id: StepId { number, sub },
                    label,
                    parts,
                    objects,
                }
            })
            .collect();
        Some(StepPlan { named, steps })
    }

    /// Per object: whether it is built by the end of step `id`: for a main step, every
    /// part of it and of the steps before; for a submodel's step, the parts of that
    /// submodel's first placement up to it (built alone).
    pub fn built_by(&self, id: &StepId) -> Vec<bool> {
        self.named
            .iter()
            .map(|s| match (&id.sub, &s.sub) {
                (None, _) => s.number <= id.number,
                (Some((model, j)), Some((m, 1, step))) => m == model && step <= j,
                (Some(_), _) => false,
            })
            .collect()
    }

    /// Per object: whether it is in the finished model of step `id`'s view: the whole
    /// model for a main step, the submodel's first placement for one of its steps.
    pub fn finished(&self, id: &StepId) -> Vec<bool> {
        let last = StepId {
            number: id.number,
            sub: id.sub.as_ref().map(|(m, _)| (m.clone(), u32::MAX)),
        };
        match id.sub {
            None => vec![true; self.named.len()],
            Some(_) => self.built_by(&last),
        }
    }

    /// Whether object `o` is new in step `id`.
    pub fn is_new(&self, o: usize, id: &StepId) -> bool {
        is_new_in(&self.named[o], id)
    }
}

/// Whether an object whose name says `s` is new in step `id`: placed by main step `id`,
/// or for a submodel's step, added by that step to the submodel's first placement.
pub fn is_new_in(s: &NamedStep, id: &StepId) -> bool {
    match (&id.sub, &s.sub) {
        (None, _) => s.number == id.number,
        (Some((model, j)), Some((m, 1, step))) => m == model && step == j,
        (Some(_), _) => false,
    }
}

/// A step in building order: the main step, 0 for a submodel's step (before) or 1 for
/// the main step itself, and the submodel's name and step.
type StepKey = (u32, u8, Option<(String, u32)>);

/// Per object: the material most of its faces have (`u32::MAX` for none).
fn main_materials(mesh: &WeldedMesh) -> Vec<u32> {
    let mut counts: Vec<BTreeMap<u32, usize>> = vec![BTreeMap::new(); mesh.objects.len()];
    for (&o, &m) in mesh.triangle_objects.iter().zip(&mesh.triangle_materials) {
        *counts[o as usize].entry(m).or_default() += 1;
    }
    counts
        .iter()
        .map(|c| {
            // The most faces; of equals, the smallest material id.
            c.iter()
                .max_by_key(|&(&m, &n)| (n, std::cmp::Reverse(m)))
                .map_or(u32::MAX, |(&m, _)| m)
        })
        .collect()
}

/// `objects` counted by part file and main colour, in order of first appearance.
fn count_parts(mesh: &WeldedMesh, objects: &[u32], colours: &[u32]) -> Vec<PartCount> {
    let mut out: Vec<PartCount> = Vec::new();
    for &o in objects {
        let part = part_of_name(&mesh.objects[o as usize]);
        let m = colours[o as usize];
        let colour = mesh
            .materials
            .get(m as usize)
            .cloned()
            .unwrap_or_else(|| "no colour".to_owned());
        match out
            .iter_mut()
            .find(|p| p.part == part && p.colour == colour)
        {
            Some(p) => p.count += 1,
            None => out.push(PartCount {
                part: part.to_owned(),
                rgb: mesh.material_colors.get(m as usize).copied().flatten(),
                colour,
                count: 1,
                shown: vec![o],
            }),
        }
    }
    out
}

/// A main step's `objects` counted: its own parts by part and colour, and each
/// submodel placement once, by submodel, shown as its first placement.
fn count_parts_and_submodels(
    mesh: &WeldedMesh,
    named: &[NamedStep],
    objects: &[u32],
    colours: &[u32],
) -> Vec<PartCount> {
    let own: Vec<u32> = objects
        .iter()
        .copied()
        .filter(|&o| named[o as usize].sub.is_none())
        .collect();
    let mut out = count_parts(mesh, &own, colours);
    // Placements in order of first appearance: (model, placement).
    let mut placements: Vec<(&str, u32)> = Vec::new();
    for &o in objects {
        if let Some((m, k, _)) = &named[o as usize].sub {
            if !placements.contains(&(m.as_str(), *k)) {
                placements.push((m.as_str(), *k));
            }
        }
    }
    let mut models: Vec<&str> = placements.iter().map(|p| p.0).collect();
    models.dedup();
    for model in models {
        if out.iter().any(|p| p.part == model) {
            continue;
        }
        let shown = (0..named.len() as u32)
            .filter(|&o| {
                named[o as usize]
                    .sub
                    .as_ref()
                    .is_some_and(|(m, k, _)| m == model && *k == 1)
            })
            .collect();
        out.push(PartCount {
            part: model.to_owned(),
            colour: String::new(),
            rgb: None,
            count: placements.iter().filter(|p| p.0 == model).count(),
            shown,
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_give_steps_and_parts() {
        assert_eq!(step_of_name("parts/3001.dat (step 12)"), Some(12));
        assert_eq!(part_of_name("parts/3001.dat (step 12)"), "parts/3001.dat");
        assert_eq!(step_of_name("car.ldr"), None);
        assert_eq!(part_of_name("car.ldr"), "car.ldr");
        assert_eq!(step_of_name("x (step 0)"), None);
        assert_eq!(step_of_name("x (step two)"), None);
        let sub = "parts/3001.dat (step 4, leg.ldr#2 step 3)";
        assert_eq!(
            named_step(sub),
            Some(NamedStep {
                number: 4,
                sub: Some(("leg.ldr".into(), 2, 3))
            })
        );
        assert_eq!(part_of_name(sub), "parts/3001.dat");
    }
}
