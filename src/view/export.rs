//! `Ctrl+S` in the viewer: the view on screen as `STEM-N.svg` and `STEM-N.png`, and the
//! `linework draw` and `linework render` command lines that write exactly those files.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::app::App;
use crate::camera::{CameraOptions, Fit};
use crate::drawing::HiddenLines;
use crate::drawing::LineKind;
use crate::error::Result;
use crate::gpu::{Fill, Light, RenderOptions, Shading, ToneOptions};
use crate::mesh::weld::WeldOptions;
use crate::model::LineOptions;
use crate::output::{hex, SvgOptions};

impl App {
    /// `Ctrl+S`: the view as `STEM-N.svg` and `STEM-N.png` (the exact lines of this
    /// camera, computed now), and on stdout the `draw` and `render` commands that
    /// write the same files.
    pub(super) fn export(&self, dir: Option<&Path>) -> Result<()> {
        let (Some(screen), Some(model)) = (&self.screen, &self.model) else {
            return Ok(());
        };
        let camera_options = self.orbit.camera_options();
        let camera = model.camera(&camera_options)?;
        let drawing = model.draw_with(&camera, &self.options.lines);
        let mut render = self.options.render.clone();
        render.lines = self.show_lines;
        render.svg.hidden = self.options.lines.hidden;
        let (svg_path, png_path) = next_paths(&self.mesh, dir.or(self.options.out_dir.as_deref()));
        let svg_options = SvgOptions {
            title: self.mesh.display().to_string(),
            ..render.svg.clone()
        };
        let svg = crate::output::to_svg(&drawing, &svg_options);
        // At a feature size the exported fill shows the smoothed surface the lines are on.
        let surface = model.feature_surface(&camera, &self.options.lines);
        let fill = surface.as_ref().map_or(&**model, |s| &s.model);
        let (image, _) = screen.gpu.render(fill, &camera, Some(&drawing), &render)?;
        crate::output::write_output(&svg_path, svg.as_bytes())?;
        crate::output::write_output(&png_path, &image.to_png())?;
        let flags = Flags {
            mesh: &self.mesh,
            camera: &camera_options,
            lines: &self.options.lines,
            weld: &self.options.weld,
            render: &render,
        };
        println!("{}", flags.draw(&svg_path));
        println!("{}", flags.render(&png_path));
        Ok(())
    }
}

/// The first `DIR/STEM-N.svg` (N from 1) for which neither it nor its `.png` exists.
pub fn next_paths(mesh: &Path, dir: Option<&Path>) -> (PathBuf, PathBuf) {
    let dir = dir
        .map(Path::to_owned)
        .or_else(|| mesh.parent().map(Path::to_owned))
        .unwrap_or_default();
    let stem = mesh.file_stem().unwrap_or_default().to_string_lossy();
    (1..)
        .map(|n| {
            (
                dir.join(format!("{stem}-{n}.svg")),
                dir.join(format!("{stem}-{n}.png")),
            )
        })
        .find(|(s, p)| !s.exists() && !p.exists())
        .expect("some index is free")
}

/// Everything a command line must say about a view.
pub struct Flags<'a> {
    /// The mesh as given.
    pub mesh: &'a Path,
    /// The camera.
    pub camera: &'a CameraOptions,
    /// The lines.
    pub lines: &'a LineOptions,
    /// Welding.
    pub weld: &'a WeldOptions,
    /// Fill and raster options (with the SVG's stroke widths).
    pub render: &'a RenderOptions,
}

impl Flags<'_> {
    /// `linework draw …` writing `svg`.
    pub fn draw(&self, svg: &Path) -> String {
        let mut s = format!("linework draw {} -o {}", quote(self.mesh), quote(svg));
        self.camera_flags(&mut s);
        self.line_flags(&mut s);
        s
    }

    /// `linework render …` writing `png`.
    pub fn render(&self, png: &Path) -> String {
        let mut s = format!("linework render {} -o {}", quote(self.mesh), quote(png));
        self.camera_flags(&mut s);
        self.line_flags(&mut s);
        let (r, d) = (self.render, RenderOptions::default());
        tone_flags(&mut s, &r.tone, &d.tone);
        if !r.lines {
            s += " --lines off";
        }
        if r.msaa != d.msaa {
            let _ = write!(s, " --msaa {}", r.msaa);
        }
        match r.background {
            None => s += " --background transparent",
            Some(c) if Some(c) != d.background => {
                let _ = write!(s, " --background {}", hex(c));
            }
            _ => {}
        }
        s
    }

    fn camera_flags(&self, s: &mut String) {
        let c = self.camera;
        let d = CameraOptions::default();
        let v3 = |v: glam::DVec3| format!("{},{},{}", v.x, v.y, v.z);
        match c.eye {
            Some(eye) => {
                let up = c.up.unwrap_or(c.view.direction_and_up().1);
                let _ = write!(s, " --eye {} --up {}", v3(eye), v3(up));
            }
            None => {
                let _ = write!(s, " --view {}", c.view.name());
                if let Some(up) = c.up {
                    let _ = write!(s, " --up {}", v3(up));
                }
            }
        }
        if let Some(t) = c.target {
            let _ = write!(s, " --target {}", v3(t));
        }
        if let Some(fov) = c.perspective_fov_deg {
            let _ = write!(s, " --perspective --fov {fov}");
        }
        let _ = write!(s, " --size {}x{}", c.size.0, c.size.1);
        if c.margin != d.margin {
            let _ = write!(s, " --margin {}", c.margin);
        }
        if c.orbit_deg != 0.0 {
            let _ = write!(s, " --orbit {}", c.orbit_deg);
        }
        if c.fit == Fit::Sphere {
            *s += " --fit sphere";
        }
        if c.zoom != 1.0 {
            let _ = write!(s, " --zoom {}", c.zoom);
        }
        if c.pan != (0.0, 0.0) {
            let _ = write!(s, " --pan {},{}", c.pan.0, c.pan.1);
        }
    }

    fn line_flags(&self, s: &mut String) {
        let (l, d) = (self.lines, LineOptions::default());
        if l.crease_angle_deg != d.crease_angle_deg {
            let _ = write!(s, " --crease-angle {}", l.crease_angle_deg);
        }
        if l.hidden != d.hidden {
            let _ = write!(
                s,
                " --hidden {}",
                match l.hidden {
                    HiddenLines::Hide => "hide",
                    HiddenLines::Dashed => "dashed",
                    HiddenLines::Show => "show",
                }
            );
        }
        if l.kinds != d.kinds {
            let names: Vec<&str> = LineKind::ALL
                .into_iter()
                .filter(|k| l.kinds.contains(*k))
                .map(LineKind::name)
                .collect();
            let _ = write!(s, " --kinds {}", names.join(","));
        }
        if l.border_by != d.border_by {
            *s += " --border-by material";
        }
        if l.hidden_levels != d.hidden_levels {
            let _ = write!(s, " --hidden-levels {}", l.hidden_levels);
        }
        if l.contours != d.contours {
            *s += " --contours smooth";
        }
        if l.min_length_px != d.min_length_px {
            let _ = write!(s, " --min-length {}", l.min_length_px);
        }
        match l.feature_size {
            crate::model::FeatureSize::Off => {}
            crate::model::FeatureSize::Pixels(p) => {
                let _ = write!(s, " --feature-size {p}px");
            }
            crate::model::FeatureSize::Units(u) => {
                let _ = write!(s, " --feature-size {u}");
            }
        }
        let (w, dw) = (&self.render.svg, SvgOptions::default());
        for (name, a, b) in [
            ("silhouette", w.silhouette_width, dw.silhouette_width),
            ("boundary", w.boundary_width, dw.boundary_width),
            ("crease", w.crease_width, dw.crease_width),
            ("intersection", w.intersection_width, dw.intersection_width),
            ("border", w.border_width, dw.border_width),
            ("authored", w.authored_width, dw.authored_width),
            ("suggestive", w.suggestive_width, dw.suggestive_width),
            ("hidden", w.hidden_width, dw.hidden_width),
        ] {
            if a != b {
                let _ = write!(s, " --stroke-width {name}={a}");
            }
        }
        if w.colors.iter().all(|&c| c == w.hidden_color) {
            if w.hidden_color != dw.hidden_color {
                let _ = write!(s, " --line-color {}", hex(w.hidden_color));
            }
        } else {
            for kind in LineKind::ALL {
                if w.color(kind) != dw.color(kind) {
                    let _ = write!(s, " --line-color {}={}", kind.name(), hex(w.color(kind)));
                }
            }
            if w.hidden_color != dw.hidden_color {
                let _ = write!(s, " --line-color hidden={}", hex(w.hidden_color));
            }
        }
        match self.weld.relative_tolerance {
            None => *s += " --no-weld",
            Some(t) if Some(t) != WeldOptions::default().relative_tolerance => {
                let _ = write!(s, " --weld-tolerance {t}");
            }
            _ => {}
        }
    }
}

fn tone_flags(s: &mut String, t: &ToneOptions, d: &ToneOptions) {
    if t.fill != d.fill {
        let name = match t.fill {
            Fill::Gooch => "gooch",
            Fill::Diffuse => "diffuse",
            Fill::Normals => "normals",
            Fill::Depth => "depth",
            Fill::None => "none",
        };
        let _ = write!(s, " --fill {name}");
    }
    for (flag, a, b) in [
        ("cool", t.cool, d.cool),
        ("warm", t.warm, d.warm),
        ("base", t.base, d.base),
    ] {
        if a != b {
            let _ = write!(s, " --{flag} {}", hex(a));
        }
    }
    if t.alpha != d.alpha {
        let _ = write!(s, " --alpha {}", t.alpha);
    }
    if t.beta != d.beta {
        let _ = write!(s, " --beta {}", t.beta);
    }
    if let Light::Direction(v) = t.light {
        let _ = write!(s, " --light {},{},{}", v.x, v.y, v.z);
    }
    if t.shading == Shading::Smooth {
        *s += " --shading smooth";
    }
}

/// A path for a POSIX shell.
fn quote(p: &Path) -> String {
    let s = p.to_string_lossy();
    if s.chars()
        .all(|c| c.is_ascii_alphanumeric() || "/._-+,=:@".contains(c))
    {
        s.into_owned()
    } else {
        format!("'{}'", s.replace('\'', r"'\''"))
    }
}
