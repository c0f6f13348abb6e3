//! The inspection report as readable text: its sections in order, with a bar chart of
//! the dihedral-angle histogram in 10° bins.

use std::fmt::Write as _;

use super::report::{angle_key, Report};

impl Report {
    /// The report as readable text, with a bar chart of the histogram in 10° bins.
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "{}", self.file);
        self.input_text(&mut s);
        self.welding_text(&mut s);
        self.topology_text(&mut s);
        self.histogram_text(&mut s);
        self.creases_text(&mut s);
        self.lines_text(&mut s);
        s
    }

    /// "Input": the objects (the largest five), materials, vertices, triangles and
    /// bounds as read.
    fn input_text(&self, s: &mut String) {
        let _ = writeln!(s, "\nInput");
        let _ = writeln!(s, "  objects        {}", self.objects);
        for o in &self.largest_objects {
            let _ = writeln!(
                s,
                "    {:<28} {:>9} triangles",
                truncate(&o.name, 28),
                o.triangles
            );
        }
        let _ = writeln!(s, "  materials      {}", self.materials);
        let _ = writeln!(s, "  vertices       {}", self.vertices.input);
        let _ = writeln!(
            s,
            "  triangles      {} ({} dropped: {} degenerate, {} duplicates)",
            self.triangles,
            self.degenerate,
            self.degenerate - self.duplicates,
            self.duplicates
        );
        let b = &self.bounds;
        let _ = writeln!(
            s,
            "  bounds         [{}] .. [{}], diagonal {}",
            fmt3(b.min),
            fmt3(b.max),
            sig(b.diagonal)
        );
    }

    /// "Welding": the tolerance, and what welding joined.
    fn welding_text(&self, s: &mut String) {
        let b = &self.bounds;
        let _ = writeln!(s, "\nWelding");
        match self.weld_tolerance {
            Some(t) => {
                let _ = writeln!(
                    s,
                    "  tolerance      {t:e} of the diagonal = {}",
                    sig(t * b.diagonal)
                );
            }
            None => {
                let _ = writeln!(s, "  tolerance      off (--no-weld)");
            }
        }
        let _ = writeln!(
            s,
            "  vertices       {} -> {}",
            self.vertices.input, self.vertices.welded
        );
        let _ = writeln!(
            s,
            "  seams closed   {} welded vertices join different objects",
            self.vertices.cross_object_welds
        );
        let _ = writeln!(
            s,
            "  boundary edges {} before welding -> {} after",
            self.edges.boundary_before_weld, self.edges.boundary
        );
    }

    /// "Topology": edges, components and the triangles whose winding was repaired.
    fn topology_text(&self, s: &mut String) {
        let _ = writeln!(s, "\nTopology");
        let e = &self.edges;
        let _ = writeln!(
            s,
            "  edges          {} interior, {} boundary, {} non-manifold, {} inconsistent",
            e.interior, e.boundary, e.nonmanifold, e.inconsistent
        );
        let c = &self.components;
        let _ = writeln!(
            s,
            "  components     {} ({} closed, {} not orientable)",
            c.total, c.closed, c.unorientable
        );
        let _ = writeln!(
            s,
            "  reoriented     {} triangles flipped to consistent winding",
            self.reoriented_triangles
        );
    }

    /// "Crease angles": the histogram as bars in 10° bins, on a log scale.
    fn histogram_text(&self, s: &mut String) {
        let _ = writeln!(
            s,
            "\nCrease angles (angle between face normals, interior edges)"
        );
        let bins: Vec<usize> = (0..18)
            .map(|k| {
                self.dihedral_histogram_deg[k * 10..(k * 10 + 10).min(181)]
                    .iter()
                    .sum::<usize>()
                    + if k == 17 {
                        self.dihedral_histogram_deg[180]
                    } else {
                        0
                    }
            })
            .collect();
        let max = bins.iter().copied().max().unwrap_or(0).max(1) as f64;
        for (k, &n) in bins.iter().enumerate() {
            // Log scale: flat and smooth edges outnumber creases by orders of magnitude.
            let w = if n == 0 {
                0
            } else {
                1 + ((n as f64).ln() / max.ln().max(1e-9) * 39.0).round() as usize
            };
            let label = format!("{}-{}°", k * 10, k * 10 + 10);
            let _ = writeln!(s, "  {label:>8} {n:>9} {}", "#".repeat(w));
        }
        let _ = writeln!(s, "  (bars on a log scale)");
    }

    /// The crease counts at each threshold, the chosen one marked, and the suggestion.
    fn creases_text(&self, s: &mut String) {
        let _ = write!(s, "  creases at   ");
        for (a, n) in &self.creases_at.0 {
            let mark = if *a == self.crease_angle_deg { "*" } else { "" };
            let _ = write!(s, " {}°{mark}: {n} ", angle_key(*a));
        }
        let _ = writeln!(
            s,
            "\n  (* the chosen --crease-angle {}°)",
            angle_key(self.crease_angle_deg)
        );
        match self.suggested_crease_angle_deg {
            Some(a) => {
                let _ = writeln!(s, "  suggested      --crease-angle {}", angle_key(a));
            }
            None => {
                let _ = writeln!(s, "  suggested      none");
            }
        }
        let _ = writeln!(s, "  why            {}", self.suggestion_reason);
    }

    /// "Lines (any view)": border edges and intersection segments.
    fn lines_text(&self, s: &mut String) {
        let l = &self.lines;
        let _ = writeln!(s, "\nLines (any view)");
        let _ = writeln!(
            s,
            "  border edges   {} between objects, {} between materials",
            l.border_edges_by_object, l.border_edges_by_material
        );
        let _ = writeln!(
            s,
            "  intersections  {} segments where {} triangles pass through others",
            l.intersection_segments, l.intersecting_triangles
        );
        if let Some(n) = &self.noise {
            super::noise::write_text(n, s);
        }
        if let Some(a) = &self.authored {
            let pct = |n: usize| 100.0 * n as f64 / a.along_edges.max(1) as f64;
            let _ = writeln!(
                s,
                "\nAuthored lines (LDraw type 2, drawn by the parts' authors)"
            );
            let _ = writeln!(
                s,
                "  lines          {} ({} along one mesh edge)",
                a.lines, a.along_edges
            );
            let _ = writeln!(
                s,
                "  {:<15}drawn {} ({:.1} %), {} creases more",
                format!("at {}°", self.crease_angle_deg),
                a.covered,
                pct(a.covered),
                a.extra_creases
            );
            let _ = writeln!(
                s,
                "  best match     {}°: drawn {} ({:.1} %), {} creases more",
                a.best_angle_deg,
                a.best_covered,
                pct(a.best_covered),
                a.best_extra_creases
            );
        }
    }
}

/// `s` cut to `n` characters, an ellipsis last where it was longer.
fn truncate(s: &str, n: usize) -> String {
    if s.chars().count() <= n {
        s.to_owned()
    } else {
        let mut t: String = s.chars().take(n - 1).collect();
        t.push('…');
        t
    }
}

/// `x` rounded to six decimals.
fn sig(x: f64) -> String {
    format!("{}", (x * 1e6).round() / 1e6)
}

/// Three coordinates as [`sig`] writes them, comma separated.
fn fmt3(a: [f64; 3]) -> String {
    a.map(sig).join(", ")
}
