//! The speed test for building instructions: every page of a model's instructions
//! against as many views of the finished model as the file has `0 STEP`s (later views,
//! the intersections found once), both in one process:
//! `cargo run --release --example steps_cost MODEL.mpd`.
use linework::instructions::layout::{pages, PageOptions};
use linework::instructions::StepPlan;
use linework::{CameraOptions, LineOptions, Model, WeldOptions};

fn main() {
    let path = std::env::args().nth(1).expect("a model");
    let steps = std::fs::read_to_string(&path)
        .unwrap()
        .lines()
        .filter(|l| l.trim() == "0 STEP")
        .count();
    let model = Model::open(path.as_ref(), &WeldOptions::default()).unwrap();
    let plan = StepPlan::of(&model.mesh).expect("a model with steps");
    let cam = model.camera(&CameraOptions::default()).unwrap();
    let lines = LineOptions {
        group_by_object: true,
        ..LineOptions::default()
    };
    model.draw_with(&cam, &lines);
    let t = std::time::Instant::now();
    let laid = pages(&model, &plan, &PageOptions::default()).unwrap();
    let pages_s = t.elapsed().as_secs_f64();
    let t = std::time::Instant::now();
    for _ in 0..steps {
        model.draw_with(&cam, &lines);
    }
    let views_s = t.elapsed().as_secs_f64();
    println!(
        "{} pages ({} steps planned): {pages_s:.1} s; {steps} views of the finished model: {views_s:.1} s; ratio {:.2}",
        laid.len(),
        plan.steps.len(),
        pages_s / views_s
    );
}
