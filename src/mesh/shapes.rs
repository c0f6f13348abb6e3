//! Simple generated shapes — boxes, spheres, cylinders, plates with holes — with known
//! answers, for tests, benchmarks and the generator of `assets/`
//! (`cargo run --example gen_assets`). Each shape is a list of named parts, each part
//! with its own vertices (like a CAD or LDraw export), written as OBJ objects.

use std::f64::consts::TAU;
use std::fmt::Write as _;

use glam::{DVec2, DVec3};

use crate::mesh::load::{Mesh, NO_MATERIAL};

/// One object: its own vertices and triangles (indices into `positions`).
#[derive(Clone, Debug, Default)]
pub struct Part {
    /// Object name.
    pub name: String,
    /// Vertices.
    pub positions: Vec<DVec3>,
    /// Triangles, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
    /// Material name, written as `usemtl` by [`to_obj`]. Default: none.
    pub material: Option<String>,
}

impl Part {
    /// An empty part.
    pub fn new(name: &str) -> Part {
        Part {
            name: name.to_owned(),
            ..Part::default()
        }
    }

    /// Adds a vertex, returning its index.
    pub fn vertex(&mut self, p: DVec3) -> u32 {
        self.positions.push(p);
        self.positions.len() as u32 - 1
    }

    /// Adds a quad a-b-c-d (counter-clockwise) as two triangles.
    pub fn quad(&mut self, a: u32, b: u32, c: u32, d: u32) {
        self.triangles.push([a, b, c]);
        self.triangles.push([a, c, d]);
    }

    /// Moves the part.
    pub fn translated(mut self, by: DVec3) -> Part {
        for p in &mut self.positions {
            *p += by;
        }
        self
    }
}

/// Several parts → one [`Mesh`], vertices *not* shared between parts.
pub fn to_mesh(parts: &[Part]) -> Mesh {
    let mut mesh = Mesh::default();
    for (o, part) in parts.iter().enumerate() {
        let base = mesh.positions.len() as u32;
        mesh.positions.extend_from_slice(&part.positions);
        mesh.objects.push(part.name.clone());
        for t in &part.triangles {
            mesh.push_triangle(t.map(|i| i + base), o as u32, NO_MATERIAL);
        }
    }
    mesh
}

/// Several parts → OBJ text, one `o` per part.
pub fn to_obj(parts: &[Part], header: &str) -> String {
    let mut s = String::new();
    for line in header.lines() {
        let _ = writeln!(s, "# {line}");
    }
    let mut base = 1;
    for part in parts {
        let _ = writeln!(s, "o {}", part.name);
        if let Some(m) = &part.material {
            let _ = writeln!(s, "usemtl {m}");
        }
        for p in &part.positions {
            let _ = writeln!(s, "v {} {} {}", fmt(p.x), fmt(p.y), fmt(p.z));
        }
        for t in &part.triangles {
            let _ = writeln!(s, "f {} {} {}", t[0] + base, t[1] + base, t[2] + base);
        }
        base += part.positions.len() as u32;
    }
    s
}

fn fmt(x: f64) -> String {
    let s = format!("{x:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_owned()
    } else {
        s.to_owned()
    }
}

/// An axis-aligned box from `lo` to `hi` as one part (8 shared vertices).
pub fn cuboid(name: &str, lo: DVec3, hi: DVec3) -> Part {
    let mut p = Part::new(name);
    for i in 0..8 {
        p.vertex(DVec3::new(
            if i & 1 == 0 { lo.x } else { hi.x },
            if i & 2 == 0 { lo.y } else { hi.y },
            if i & 4 == 0 { lo.z } else { hi.z },
        ));
    }
    for [a, b, c, d] in CUBE_QUADS {
        p.quad(a, b, c, d);
    }
    p
}

/// The six faces of the cube over vertices `i = x + 2y + 4z`, counter-clockwise from outside.
const CUBE_QUADS: [[u32; 4]; 6] = [
    [0, 2, 3, 1], // -z
    [4, 5, 7, 6], // +z
    [0, 1, 5, 4], // -y
    [2, 6, 7, 3], // +y
    [0, 4, 6, 2], // -x
    [1, 3, 7, 5], // +x
];

/// A box whose six faces are separate parts with their own vertices (nothing welded).
pub fn unwelded_cuboid(lo: DVec3, hi: DVec3) -> Vec<Part> {
    let corner = |i: u32| {
        DVec3::new(
            if i & 1 == 0 { lo.x } else { hi.x },
            if i & 2 == 0 { lo.y } else { hi.y },
            if i & 4 == 0 { lo.z } else { hi.z },
        )
    };
    let names = ["back", "front", "bottom", "top", "left", "right"];
    CUBE_QUADS
        .iter()
        .zip(names)
        .map(|(q, name)| {
            let mut p = Part::new(name);
            let v = q.map(|i| p.vertex(corner(i)));
            p.quad(v[0], v[1], v[2], v[3]);
            p
        })
        .collect()
}

/// A UV sphere of radius `r` around `c` with `segments` around and `rings` from pole to pole.
pub fn uv_sphere(name: &str, c: DVec3, r: f64, segments: u32, rings: u32) -> Part {
    let mut p = Part::new(name);
    let top = p.vertex(c + DVec3::Y * r);
    for i in 1..rings {
        let phi = std::f64::consts::PI * i as f64 / rings as f64;
        for j in 0..segments {
            let th = TAU * j as f64 / segments as f64;
            p.vertex(c + r * DVec3::new(phi.sin() * th.cos(), phi.cos(), -phi.sin() * th.sin()));
        }
    }
    let bottom = p.vertex(c - DVec3::Y * r);
    let ring = |i: u32, j: u32| 1 + (i - 1) * segments + (j % segments);
    for j in 0..segments {
        p.triangles.push([top, ring(1, j), ring(1, j + 1)]);
        p.triangles
            .push([bottom, ring(rings - 1, j + 1), ring(rings - 1, j)]);
    }
    for i in 1..rings - 1 {
        for j in 0..segments {
            p.quad(
                ring(i, j),
                ring(i + 1, j),
                ring(i + 1, j + 1),
                ring(i, j + 1),
            );
        }
    }
    p
}

/// A torus around the Y axis through `c`: tube centre radius `big_r`, tube radius `r`,
/// `segments` around the axis and `sides` around the tube.
pub fn torus(name: &str, c: DVec3, big_r: f64, r: f64, segments: u32, sides: u32) -> Part {
    let mut p = Part::new(name);
    for i in 0..segments {
        let th = TAU * i as f64 / segments as f64;
        let radial = DVec3::new(th.cos(), 0.0, -th.sin());
        for j in 0..sides {
            let ph = TAU * j as f64 / sides as f64;
            p.vertex(c + radial * (big_r + r * ph.cos()) + DVec3::Y * (r * ph.sin()));
        }
    }
    let at = |i: u32, j: u32| (i % segments) * sides + (j % sides);
    for i in 0..segments {
        for j in 0..sides {
            p.quad(at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
        }
    }
    p
}

/// A vertical cylinder (axis +Y) from `base` up `height`, radius `r`; `caps` = (bottom, top).
pub fn cylinder(
    name: &str,
    base: DVec3,
    r: f64,
    height: f64,
    segments: u32,
    caps: (bool, bool),
) -> Part {
    let mut p = Part::new(name);
    let at = |j: u32, y: f64| {
        let th = TAU * j as f64 / segments as f64;
        base + DVec3::new(r * th.cos(), y, -r * th.sin())
    };
    for j in 0..segments {
        p.vertex(at(j, 0.0));
        p.vertex(at(j, height));
    }
    for j in 0..segments {
        let k = (j + 1) % segments;
        p.quad(2 * j, 2 * k, 2 * k + 1, 2 * j + 1);
    }
    if caps.1 {
        let c = p.vertex(base + DVec3::Y * height);
        for j in 0..segments {
            p.triangles
                .push([c, 2 * j + 1, 2 * ((j + 1) % segments) + 1]);
        }
    }
    if caps.0 {
        let c = p.vertex(base);
        for j in 0..segments {
            p.triangles.push([c, 2 * ((j + 1) % segments), 2 * j]);
        }
    }
    p
}

/// A LEGO-like brick `nx × nz` studs at `origin` (its low corner), LDraw units: pitch 20,
/// height 24, studs radius 6 and height 4. The body is one closed part; every stud is its
/// own part (side and top, open at the bottom where it sits on the body), as in LDraw.
pub fn brick(name: &str, origin: DVec3, nx: u32, nz: u32) -> Vec<Part> {
    let hi = origin + DVec3::new(20.0 * nx as f64, 24.0, 20.0 * nz as f64);
    let mut parts = vec![cuboid(name, origin, hi)];
    for i in 0..nx {
        for k in 0..nz {
            let c = origin + DVec3::new(10.0 + 20.0 * i as f64, 24.0, 10.0 + 20.0 * k as f64);
            parts.push(cylinder(
                &format!("{name}-stud-{i}-{k}"),
                c,
                6.0,
                4.0,
                16,
                (false, true),
            ));
        }
    }
    parts
}

/// A CAD-like bracket: a plate `cells × 1` squares of side `2h`, thickness `t`, one
/// through hole of radius `r` per cell and rounded outer corners of radius `fillet`.
/// Each face (top, bottom, outer wall, each hole) is its own part, as in a CAD export
/// with one group per face. Plan view in XZ, thickness along +Y.
pub fn bracket(cells: u32, h: f64, t: f64, r: f64, fillet: f64, samples: u32) -> Vec<Part> {
    assert!(
        samples.is_multiple_of(8),
        "samples must be a multiple of 8 so the corners are sampled"
    );
    let width = 2.0 * h * cells as f64;
    // Outline point of cell `i` at angle `th` from its centre.
    let outline = |i: u32, th: f64| -> DVec2 {
        let d = DVec2::new(th.cos(), th.sin());
        let c = DVec2::new(-width / 2.0 + h + 2.0 * h * i as f64, 0.0);
        let s = h / d.x.abs().max(d.y.abs());
        let p = d * s;
        // Outer corners of the end cells are filleted.
        let outer_x = (i == 0 && p.x < 0.0) || (i == cells - 1 && p.x > 0.0);
        if outer_x && p.x.abs() > h - fillet - 1e-12 && p.y.abs() > h - fillet - 1e-12 {
            let cc = DVec2::new(p.x.signum(), p.y.signum()) * (h - fillet);
            // |s d - cc| = fillet, larger root.
            let b = d.dot(cc);
            let disc = b * b - cc.length_squared() + fillet * fillet;
            return c + d * (b + disc.max(0.0).sqrt());
        }
        c + p
    };
    let angle = |k: u32| TAU * k as f64 / samples as f64;
    let to3 = |p: DVec2, y: f64| DVec3::new(p.x, y, -p.y);
    let mut top = Part::new("top");
    let mut bottom = Part::new("bottom");
    let mut wall = Part::new("outer-wall");
    let mut holes = Vec::new();
    for i in 0..cells {
        let c = DVec2::new(-width / 2.0 + h + 2.0 * h * i as f64, 0.0);
        let ring_out: Vec<DVec2> = (0..samples).map(|k| outline(i, angle(k))).collect();
        let ring_in: Vec<DVec2> = (0..samples)
            .map(|k| c + DVec2::new(angle(k).cos(), angle(k).sin()) * r)
            .collect();
        for (part, y, up) in [(&mut top, t, true), (&mut bottom, 0.0, false)] {
            let base = part.positions.len() as u32;
            for k in 0..samples as usize {
                part.vertex(to3(ring_out[k], y));
                part.vertex(to3(ring_in[k], y));
            }
            for k in 0..samples {
                let n = (k + 1) % samples;
                let (o0, i0, o1, i1) = (
                    base + 2 * k,
                    base + 2 * k + 1,
                    base + 2 * n,
                    base + 2 * n + 1,
                );
                if up {
                    part.quad(o0, o1, i1, i0);
                } else {
                    part.quad(o0, i0, i1, o1);
                }
            }
        }
        // Outer wall, leaving out the sides shared with neighbouring cells.
        for k in 0..samples as usize {
            let n = (k + 1) % samples as usize;
            let (a, b) = (ring_out[k], ring_out[n]);
            let shared = |x: f64| (a.x - x).abs() < 1e-9 && (b.x - x).abs() < 1e-9;
            if (i > 0 && shared(c.x - h)) || (i + 1 < cells && shared(c.x + h)) {
                continue;
            }
            let v = [to3(a, 0.0), to3(b, 0.0), to3(b, t), to3(a, t)].map(|p| wall.vertex(p));
            wall.quad(v[0], v[1], v[2], v[3]);
        }
        let mut hole = Part::new(&format!("hole-{}", i + 1));
        for k in 0..samples as usize {
            let n = (k + 1) % samples as usize;
            let (a, b) = (ring_in[k], ring_in[n]);
            let v = [to3(a, 0.0), to3(a, t), to3(b, t), to3(b, 0.0)].map(|p| hole.vertex(p));
            hole.quad(v[0], v[1], v[2], v[3]);
        }
        holes.push(hole);
    }
    let mut parts = vec![top, bottom, wall];
    parts.extend(holes);
    parts
}
