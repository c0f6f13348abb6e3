//! **Building instructions**, per model: which parts each building step adds, and the
//! pages that show them (`linework steps`).
//!
//! In: a prepared [`Model`](crate::Model) whose objects name their step, as the LDraw
//! reader names every part (`parts/3001.dat (step 4)`; an object without a step comes with
//! the first). Out: a [`StepPlan`] (per step, its new objects and their parts counted by
//! part and colour), then [`layout::pages`]: a cover and one page per step, each step a
//! view of the prepared model with only the parts built so far in play
//! ([`Model::draw_objects`](crate::Model::draw_objects)), from one camera that fits the
//! finished model, and a callout of each new part drawn alone.

pub mod layout;

use std::collections::BTreeMap;

use crate::mesh::weld::WeldedMesh;

/// The parts one step adds, counted: one entry per part file and colour.
#[derive(Clone, Debug, PartialEq)]
pub struct PartCount {
    /// The part's file (`parts/3001.dat`).
    pub part: String,
    /// Its colour's name (the material most of its faces have).
    pub colour: String,
    /// That colour, where known.
    pub rgb: Option<[f32; 3]>,
    /// How many of it the step adds.
    pub count: usize,
    /// One object that is this part, to draw in the callout.
    pub example: u32,
}

/// One building step.
#[derive(Clone, Debug, PartialEq)]
pub struct Step {
    /// Its number, from 1.
    pub number: u32,
    /// The objects it adds.
    pub objects: Vec<u32>,
    /// Those objects as parts counted by part and colour, in order of first appearance.
    pub parts: Vec<PartCount>,
}

/// The steps of a model, in order.
#[derive(Clone, Debug, PartialEq)]
pub struct StepPlan {
    /// Per object: its step.
    pub object_step: Vec<u32>,
    /// The steps that add something, in order of their numbers.
    pub steps: Vec<Step>,
}

/// The step an object's name gives: `… (step N)`.
pub fn step_of_name(name: &str) -> Option<u32> {
    let rest = name.strip_suffix(')')?;
    let at = rest.rfind(" (step ")?;
    rest[at + " (step ".len()..].parse().ok().filter(|&n| n > 0)
}

/// The part an object's name gives: the name without its step.
pub fn part_of_name(name: &str) -> &str {
    match name.rfind(" (step ") {
        Some(at) if step_of_name(name).is_some() => &name[..at],
        _ => name,
    }
}

impl StepPlan {
    /// The steps of `mesh`'s objects; `None` where no object names a step.
    pub fn of(mesh: &WeldedMesh) -> Option<StepPlan> {
        let named: Vec<Option<u32>> = mesh.objects.iter().map(|n| step_of_name(n)).collect();
        if named.iter().all(Option::is_none) {
            return None;
        }
        let object_step: Vec<u32> = named.iter().map(|s| s.unwrap_or(1)).collect();
        let colours = main_materials(mesh);
        let mut used = vec![false; mesh.objects.len()];
        for &o in &mesh.triangle_objects {
            used[o as usize] = true;
        }
        let mut by_step: BTreeMap<u32, Vec<u32>> = BTreeMap::new();
        for (o, &s) in object_step.iter().enumerate() {
            if used[o] {
                by_step.entry(s).or_default().push(o as u32);
            }
        }
        let steps = by_step
            .into_iter()
            .map(|(number, objects)| Step {
                number,
                parts: count_parts(mesh, &objects, &colours),
                objects,
            })
            .collect();
        Some(StepPlan { object_step, steps })
    }

    /// Per object: whether it is built by the end of step `number`.
    pub fn built_by(&self, number: u32) -> Vec<bool> {
        self.object_step.iter().map(|&s| s <= number).collect()
    }
}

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
                example: o,
            }),
        }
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
    }
}
