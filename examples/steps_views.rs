//! What a building step costs: the whole model's view, then the views of the parts built
//! by a few steps (`Model::draw_objects`), and one part alone, with their rays:
//! `cargo run --release --example steps_views MODEL.mpd [STEP…]`.
use linework::instructions::StepPlan;
use linework::{CameraOptions, LineOptions, Model, WeldOptions};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let model = Model::open(args[1].as_ref(), &WeldOptions::default()).unwrap();
    let plan = StepPlan::of(&model.mesh).expect("a model with steps");
    let cam = model.camera(&CameraOptions::default()).unwrap();
    let lines = LineOptions {
        group_by_object: true,
        ..LineOptions::default()
    };
    let time = |what: &str, f: &dyn Fn() -> linework::Drawing| {
        let t = std::time::Instant::now();
        let d = f();
        eprintln!(
            "{what}: {:.0} ms, {} rays, {} proven hidden, {} polylines",
            t.elapsed().as_secs_f64() * 1e3,
            d.stats.rays,
            d.stats.proven_hidden,
            d.polylines.len()
        );
    };
    time("whole model, first view", &|| model.draw_with(&cam, &lines));
    time("whole model", &|| model.draw_with(&cam, &lines));
    let main: Vec<&linework::instructions::Step> =
        plan.steps.iter().filter(|s| s.id.sub.is_none()).collect();
    let last = main.last().unwrap().id.number;
    let steps: Vec<u32> = match args.len() {
        2 => vec![1, last / 2, last],
        _ => args[2..].iter().map(|s| s.parse().unwrap()).collect(),
    };
    for k in steps {
        let id = linework::instructions::StepId {
            number: k,
            sub: None,
        };
        let built = plan.built_by(&id);
        time(&format!("built by step {k}"), &|| {
            model.draw_objects(&cam, &lines, &built)
        });
    }
    let mut one = vec![false; model.mesh.objects.len()];
    one[main[0].objects[0] as usize] = true;
    time("one part", &|| model.draw_objects(&cam, &lines, &one));
}
