//! A model from arrays (`Model::from_arrays`): the model a file of the same triangles
//! loads as, drawn byte for byte alike, and malformed arrays refused with a message that
//! names the array and the row.

use linework::mesh::load::load_mesh;
use linework::output::{to_json, to_svg};
use linework::{CameraOptions, Error, LineOptions, MeshArrays, Model, SvgOptions, WeldOptions};

use crate::util::*;

/// A loaded mesh's arrays, as a caller holding them would hand them over.
struct Held {
    positions: Vec<[f64; 3]>,
    triangles: Vec<[i64; 3]>,
    objects: Vec<i64>,
    names: Vec<String>,
}

impl Held {
    fn arrays(&self) -> MeshArrays<'_> {
        MeshArrays {
            positions: &self.positions,
            triangles: &self.triangles,
            object_ids: Some(&self.objects),
            object_names: &self.names,
            ..Default::default()
        }
    }
}

#[test]
fn a_model_from_arrays_draws_as_the_file_of_its_triangles() {
    for name in ["ldraw-car.obj", "fandisk.obj", "stanford-bunny.obj"] {
        let path = shared_mesh(name);
        let mesh = load_mesh(&path).unwrap();
        let held = Held {
            positions: mesh.positions.iter().map(|p| p.to_array()).collect(),
            triangles: mesh.triangles.iter().map(|t| t.map(|v| v as i64)).collect(),
            objects: mesh.triangle_objects.iter().map(|&o| o as i64).collect(),
            names: mesh.objects.clone(),
        };
        let weld = WeldOptions::default();
        let from_file = Model::load(&path, &Default::default(), &weld).unwrap();
        let from_arrays = Model::from_arrays(&held.arrays(), &weld).unwrap();
        assert_eq!(
            from_arrays.stats.welded_vertices,
            from_file.stats.welded_vertices
        );
        let lines = LineOptions {
            hidden: linework::HiddenLines::Dashed,
            ..Default::default()
        };
        for view in [
            CameraOptions::default(),
            CameraOptions {
                view: linework::ViewPreset::Top,
                ..Default::default()
            },
        ] {
            let (a, b) = (
                from_file.draw(&view, &lines).unwrap(),
                from_arrays.draw(&view, &lines).unwrap(),
            );
            assert!(!a.polylines.is_empty(), "{name}");
            let svg = SvgOptions::default();
            assert!(
                to_svg(&a, &svg) == to_svg(&b, &svg),
                "{name}: the SVGs differ"
            );
            // The JSON too, but for the timings.
            let json = |d: &linework::Drawing| {
                let mut v: serde_json::Value = serde_json::from_str(&to_json(d)).unwrap();
                v["stats"].as_object_mut().unwrap().remove("timings_ms");
                v
            };
            assert!(json(&a) == json(&b), "{name}: the JSON drawings differ");
        }
    }
}

/// A change to a tetrahedron's positions, triangles and object ids.
type Spoil = dyn Fn(&mut Vec<[f64; 3]>, &mut Vec<[i64; 3]>, &mut Vec<i64>);

/// One tetrahedron's arrays, and the message its model gives after `spoil`.
fn refused(spoil: &Spoil) -> String {
    let mut positions = vec![
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ];
    let mut triangles = vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
    let mut objects = vec![0, 0, 0, 0];
    spoil(&mut positions, &mut triangles, &mut objects);
    let arrays = MeshArrays {
        positions: &positions,
        triangles: &triangles,
        object_ids: Some(&objects),
        ..Default::default()
    };
    match Model::from_arrays(&arrays, &WeldOptions::default()) {
        Err(e @ Error::Arrays(_)) => e.to_string(),
        Err(e) => panic!("another error: {e}"),
        Ok(_) => panic!("accepted"),
    }
}

#[test]
fn malformed_arrays_are_refused_by_array_and_row() {
    let cases: [(&str, &Spoil); 6] = [
        ("positions: row 2 is not finite (0, NaN, 0)", &|p, _, _| {
            p[2][1] = f64::NAN
        }),
        (
            "triangles: row 1 refers to vertex 4, of 4 (0 to 3)",
            &|_, t, _| t[1][2] = 4,
        ),
        ("triangles: row 0 refers to vertex -1, of 4", &|_, t, _| {
            t[0][0] = -1
        }),
        (
            "object_ids: 3 ids for 4 triangles (one per triangle)",
            &|_, _, o| {
                o.pop();
            },
        ),
        ("object_ids: row 2 is -1, not an id", &|_, _, o| o[2] = -1),
        (
            "triangles: none with a non-zero area (1 given)",
            &|_, t, o| {
                *t = vec![[0, 0, 1]];
                *o = vec![0];
            },
        ),
    ];
    for (want, spoil) in cases {
        let got = refused(spoil);
        assert!(got.starts_with(want), "{got:?} is not {want:?}");
        assert!(!got.contains('\n'), "{got:?}: one line");
    }
    // Unspoilt, the tetrahedron is a model of its four corners.
    let positions = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ];
    let triangles = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
    let arrays = MeshArrays {
        positions: &positions,
        triangles: &triangles,
        ..Default::default()
    };
    let m = Model::from_arrays(&arrays, &WeldOptions::default()).unwrap();
    assert_eq!((m.stats.welded_vertices, m.stats.triangles), (4, 4));
    assert_eq!(m.mesh.objects, ["mesh"]);
}
