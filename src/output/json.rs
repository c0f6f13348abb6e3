//! A [`Drawing`] as JSON: the derived serialisation of [`Drawing`], its points in the
//! drawing's unit, formatted so that the time spent writing it can be reported in it.

use super::numbers::UnitScale;
use crate::camera::Unit;
use crate::drawing::{Drawing, Polyline};

/// The JSON document for `drawing` (see the README for its schema).
pub fn to_json(drawing: &Drawing) -> String {
    json_document(drawing, &json_polylines(drawing))
}

/// The JSON document with `stats.timings_ms.write` set to the time spent formatting it:
/// the polylines, which are nearly all of it, are formatted once, timed, and the rest
/// is put around them.
pub fn to_json_timed(drawing: &mut Drawing) -> String {
    let t = std::time::Instant::now();
    let polylines = json_polylines(drawing);
    drawing.stats.timings_ms.write = crate::util::ms(t.elapsed());
    json_document(drawing, &polylines)
}

/// The polylines as JSON, their image points in the drawing's unit.
fn json_polylines(drawing: &Drawing) -> String {
    if drawing.unit == Unit::Px {
        return serde_json::to_string(&drawing.polylines).expect("polylines always serialise");
    }
    let u = UnitScale::new(drawing.unit);
    let m = 10f64.powi(u.decimals as i32);
    let scaled: Vec<Polyline> = drawing
        .polylines
        .iter()
        .map(|p| Polyline {
            points: p
                .points
                .iter()
                .map(|q| q.map(|x| ((x as f64 * u.per_px * m).round() / m) as f32))
                .collect(),
            ..p.clone()
        })
        .collect();
    serde_json::to_string(&scaled).expect("polylines always serialise")
}

/// `drawing` as JSON, its polylines already formatted. Same keys, same order as the
/// derived `Serialize` of [`Drawing`].
fn json_document(drawing: &Drawing, polylines: &str) -> String {
    let camera = serde_json::to_string(&drawing.camera).expect("the camera always serialises");
    let stats = serde_json::to_string(&drawing.stats).expect("stats always serialise");
    let unit = serde_json::to_string(&drawing.unit).expect("the unit always serialises");
    let size = serde_json::to_string(&drawing.size).expect("the size always serialises");
    format!(
        "{{\"width\":{},\"height\":{},\"unit\":{unit},\"size\":{size},\"camera\":{camera},\"polylines\":{polylines},\"stats\":{stats}}}\n",
        drawing.width, drawing.height
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_document_equals_the_derived_serialisation() {
        let mesh = crate::mesh::shapes::to_mesh(&crate::mesh::shapes::unwelded_cuboid(
            glam::DVec3::ZERO,
            glam::DVec3::ONE,
        ));
        let model = crate::Model::new(&mesh, &Default::default()).unwrap();
        let mut d = model
            .draw(&Default::default(), &Default::default())
            .unwrap();
        // Byte for byte what serde derives for the whole Drawing.
        assert_eq!(to_json(&d), serde_json::to_string(&d).unwrap() + "\n");
        let timed = to_json_timed(&mut d);
        assert_eq!(timed, serde_json::to_string(&d).unwrap() + "\n");
    }
}
