//! The viewer's side panel (`P`) and key overlay (`F1`, `?`), drawn with egui over the
//! frame on the window only: screenshots and exports are the frame itself.

use winit::window::Window;

use crate::drawing::HiddenLines;
use crate::drawing::LineKind;
use crate::drawing::Stats;
use crate::gpu::{Fill, Gpu, RenderOptions};
use crate::lines::contour::Contours;
use crate::model::{FeatureSize, LineOptions};

/// The keys, as the overlay lists them.
pub const KEYS: &[(&str, &str)] = &[
    ("left drag", "orbit (Tab: look)"),
    ("right / middle / Shift+left drag", "pan"),
    ("wheel", "zoom"),
    (
        "1 3 7, Ctrl+1 3 7, 0",
        "front right top, back left bottom, iso",
    ),
    ("5", "perspective / orthographic"),
    ("Home", "frame the model"),
    ("Tab", "FPS mode: W A S D, Space, left Ctrl"),
    ("G F U I N", "fill: Gooch, diffuse, normals, depth, none"),
    ("E", "lines on/off"),
    (
        "H / J / K",
        "creases / silhouettes and boundaries / suggestive contours",
    ),
    ("← →  ↑ ↓", "alpha − +, beta + −"),
    ("[ ]  (Shift: 5°)", "crease angle − +"),
    ("D", "hidden: hide, dashed, show"),
    ("L", "hidden-line levels: none, 1, 2, 3"),
    ("C", "silhouettes: mesh edges / smooth contours"),
    (
        "- =",
        "feature size − + (steps of 1 px; 0: the mesh as it is)",
    ),
    ("Ctrl+S", "export SVG and PNG, print the commands"),
    ("P", "this panel"),
    ("F1 or ?", "these keys"),
    ("Esc or Q", "quit"),
];

/// The feature size in pixels (0: the mesh as it is); one given in model units shows as
/// such until the slider moves.
fn feature_size_slider(ui: &mut egui::Ui, lines: &mut LineOptions) {
    let mut px = match lines.feature_size {
        FeatureSize::Pixels(p) => p,
        _ => 0.0,
    };
    let text = match lines.feature_size {
        FeatureSize::Units(u) => format!("feature size px (now {u} model units)"),
        _ => "feature size px (0: the mesh as it is)".to_owned(),
    };
    let slider = egui::Slider::new(&mut px, 0.0..=MAX_FEATURE_PX)
        .step_by(0.5)
        .text(text);
    if ui.add(slider).changed() {
        lines.feature_size = match px > 0.0 {
            true => FeatureSize::Pixels(px),
            false => FeatureSize::Off,
        };
    }
}

/// The largest feature size the panel's slider and the keys reach (pixels).
pub const MAX_FEATURE_PX: f32 = 16.0;

/// What the panel shows besides the options it edits.
pub struct Numbers {
    /// The last exact drawing's counts and times.
    pub stats: Option<Stats>,
    /// The last frame, in milliseconds.
    pub frame_ms: f64,
    /// Dihedral angle histogram: 181 bins of 1°.
    pub histogram: Vec<usize>,
    /// The suggested crease angle, if the histogram has a clear valley.
    pub suggestion: Option<f32>,
}

/// egui's state for one window.
pub struct Panel {
    ctx: egui::Context,
    state: egui_winit::State,
    renderer: egui_wgpu::Renderer,
    /// The side panel is open.
    pub shown: bool,
    /// The key overlay is open.
    pub help: bool,
}

impl Panel {
    /// Sets up egui for `window`, drawing into `format`.
    pub fn new(window: &Window, gpu: &Gpu, format: wgpu::TextureFormat) -> Panel {
        let ctx = egui::Context::default();
        ctx.set_fonts(system_fonts());
        let state = egui_winit::State::new(
            ctx.clone(),
            egui::ViewportId::ROOT,
            window,
            Some(window.scale_factor() as f32),
            None,
            None,
        );
        let renderer = egui_wgpu::Renderer::new(gpu.device(), format, Default::default());
        Panel {
            ctx,
            state,
            renderer,
            shown: false,
            help: false,
        }
    }

    /// Passes a window event to egui; `true` when egui used it (a click on the panel).
    pub fn on_event(&mut self, window: &Window, event: &winit::event::WindowEvent) -> bool {
        if !(self.shown || self.help) {
            return false;
        }
        self.state.on_window_event(window, event).consumed
    }

    /// Draws the panel and overlay over `view` (the window's texture), editing `lines`,
    /// `render` and `show_lines`. Returns whether a line option changed, and whether egui
    /// wants another frame (a window's first frame only measures it).
    #[allow(clippy::too_many_arguments)]
    pub fn draw(
        &mut self,
        window: &Window,
        gpu: &Gpu,
        view: &wgpu::TextureView,
        lines: &mut LineOptions,
        render: &mut RenderOptions,
        show_lines: &mut bool,
        numbers: &Numbers,
    ) -> (bool, bool) {
        if !(self.shown || self.help) {
            return (false, false);
        }
        let before = *lines;
        let (shown, help) = (self.shown, self.help);
        let input = self.state.take_egui_input(window);
        let output = self.ctx.run_ui(input, |ui| {
            if shown {
                egui::Panel::right("linework").show(ui, |ui| {
                    egui::ScrollArea::vertical().show(ui, |ui| {
                        side_panel(ui, lines, render, show_lines, numbers);
                    });
                });
            }
            if help {
                egui::Window::new("Keys")
                    .collapsible(false)
                    .resizable(false)
                    .show(ui.ctx(), |ui| {
                        egui::Grid::new("keys").striped(true).show(ui, |ui| {
                            for (k, v) in KEYS {
                                ui.monospace(*k);
                                ui.label(*v);
                                ui.end_row();
                            }
                        });
                    });
            }
        });
        let again = output
            .viewport_output
            .get(&egui::ViewportId::ROOT)
            .is_some_and(|v| v.repaint_delay.is_zero());
        self.state
            .handle_platform_output(window, output.platform_output);
        let jobs = self.ctx.tessellate(output.shapes, output.pixels_per_point);
        let size = window.inner_size();
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [size.width, size.height],
            pixels_per_point: output.pixels_per_point,
        };
        let (device, queue) = (gpu.device(), gpu.queue());
        for (id, deltas) in &output.textures_delta.set {
            for delta in deltas {
                self.renderer.update_texture(device, queue, *id, delta);
            }
        }
        let mut encoder = device.create_command_encoder(&Default::default());
        let extra = self
            .renderer
            .update_buffers(device, queue, &mut encoder, &jobs, &screen);
        {
            let pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("panel"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Load,
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            self.renderer
                .render(&mut pass.forget_lifetime(), &jobs, &screen);
        }
        queue.submit(extra.into_iter().chain([encoder.finish()]));
        for id in &output.textures_delta.free {
            self.renderer.free_texture(id);
        }
        (*lines != before, again)
    }
}

/// The panel's text in the system's DejaVu fonts (Debian `fonts-dejavu-core`; this
/// build of egui has no fonts of its own). Without them its text shows as boxes.
fn system_fonts() -> egui::FontDefinitions {
    let mut fonts = egui::FontDefinitions::empty();
    let dirs = ["/usr/share/fonts/truetype/dejavu", "/usr/share/fonts/TTF"];
    for (family, file) in [
        (egui::FontFamily::Proportional, "DejaVuSans.ttf"),
        (egui::FontFamily::Monospace, "DejaVuSansMono.ttf"),
    ] {
        let Some(bytes) = dirs
            .iter()
            .find_map(|d| std::fs::read(std::path::Path::new(d).join(file)).ok())
        else {
            continue;
        };
        fonts.font_data.insert(
            file.to_owned(),
            std::sync::Arc::new(egui::FontData::from_owned(bytes)),
        );
        fonts
            .families
            .entry(family)
            .or_default()
            .push(file.to_owned());
    }
    // Either face stands in for the other when only one is there.
    let all: Vec<String> = fonts.font_data.keys().cloned().collect();
    for family in [egui::FontFamily::Proportional, egui::FontFamily::Monospace] {
        let list = fonts.families.entry(family).or_default();
        for name in &all {
            if !list.contains(name) {
                list.push(name.clone());
            }
        }
    }
    fonts
}

fn side_panel(
    ui: &mut egui::Ui,
    lines: &mut LineOptions,
    render: &mut RenderOptions,
    show_lines: &mut bool,
    n: &Numbers,
) {
    ui.heading("Tone");
    let tone = &mut render.tone;
    ui.horizontal_wrapped(|ui| {
        for (fill, name) in [
            (Fill::Gooch, "Gooch"),
            (Fill::Diffuse, "diffuse"),
            (Fill::Normals, "normals"),
            (Fill::Depth, "depth"),
            (Fill::None, "none"),
        ] {
            ui.radio_value(&mut tone.fill, fill, name);
        }
    });
    ui.add(egui::Slider::new(&mut tone.alpha, 0.0..=1.0).text("α (cool)"));
    ui.add(egui::Slider::new(&mut tone.beta, 0.0..=1.0).text("β (warm)"));
    ui.horizontal(|ui| {
        ui.color_edit_button_rgb(&mut tone.cool);
        ui.label("cool");
        ui.color_edit_button_rgb(&mut tone.warm);
        ui.label("warm");
        ui.color_edit_button_rgb(&mut tone.base);
        ui.label("base");
    });
    ui.separator();
    ui.heading("Lines");
    ui.checkbox(show_lines, "lines over the fill");
    histogram(ui, &n.histogram, lines.crease_angle_deg, n.suggestion);
    ui.add(
        egui::Slider::new(&mut lines.crease_angle_deg, 0.0..=180.0)
            .text("crease angle")
            .suffix("°"),
    );
    tone.crease_angle_deg = lines.crease_angle_deg;
    if let Some(s) = n.suggestion {
        ui.label(format!("suggested: {s:.0}°"));
    }
    ui.horizontal(|ui| {
        for kind in LineKind::ALL {
            let mut on = lines.kinds.contains(kind);
            if ui.checkbox(&mut on, kind.name()).changed() {
                lines.kinds = lines.kinds.toggled(kind);
            }
        }
    });
    ui.horizontal(|ui| {
        ui.label("silhouettes:");
        ui.radio_value(&mut lines.contours, Contours::Mesh, "mesh edges");
        ui.radio_value(&mut lines.contours, Contours::Smooth, "smooth");
    });
    ui.horizontal(|ui| {
        ui.label("hidden:");
        for (h, name) in [
            (HiddenLines::Hide, "hide"),
            (HiddenLines::Dashed, "dashed"),
            (HiddenLines::Show, "show"),
        ] {
            ui.radio_value(&mut lines.hidden, h, name);
        }
    });
    feature_size_slider(ui, lines);
    ui.add(
        egui::Slider::new(
            &mut lines.hidden_levels,
            0..=crate::drawing::MAX_HIDDEN_LEVELS,
        )
        .text("hidden-line levels (0: none)"),
    );
    let svg = &mut render.svg;
    for (w, name) in [
        (&mut svg.silhouette_width, "silhouette"),
        (&mut svg.boundary_width, "boundary"),
        (&mut svg.crease_width, "crease"),
        (&mut svg.intersection_width, "intersection"),
        (&mut svg.border_width, "border"),
        (&mut svg.suggestive_width, "suggestive"),
        (&mut svg.hidden_width, "hidden"),
    ] {
        ui.add(egui::Slider::new(w, 0.1..=6.0).text(format!("{name} px")));
    }
    ui.separator();
    ui.heading("Numbers");
    if let Some(s) = &n.stats {
        let t = &s.timings_ms;
        egui::Grid::new("numbers").show(ui, |ui| {
            for (k, v) in [
                ("triangles", s.triangles.to_string()),
                ("welded vertices", s.welded_vertices.to_string()),
                ("candidate edges", s.candidate_edges.to_string()),
                ("rays", s.rays.to_string()),
                ("sharing a ray", s.shared_rays.to_string()),
                ("proven hidden", s.proven_hidden.to_string()),
                (
                    "per view",
                    format!("{:.1} ms", t.classify + t.visibility + t.chain),
                ),
                ("frame", format!("{:.1} ms", n.frame_ms)),
                ("fps", format!("{:.1}", 1000.0 / n.frame_ms.max(1e-3))),
            ] {
                ui.label(k);
                ui.monospace(v);
                ui.end_row();
            }
            // At a feature size: the smoothed surface, and how far it moved the lines.
            for (k, v) in s.feature_size.iter().flat_map(|f| {
                [
                    ("σ", format!("{:.4}", f.sigma)),
                    (
                        "moved",
                        format!("{:.2} px (95 %: {:.2})", f.moved_max_px, f.moved_p95_px),
                    ),
                    ("specks left out", f.specks_dropped.to_string()),
                ]
            }) {
                ui.label(k);
                ui.monospace(v);
                ui.end_row();
            }
        });
    }
}

/// The dihedral histogram (log scale, 1° bins) with the crease angle and the suggestion.
fn histogram(ui: &mut egui::Ui, bins: &[usize], crease: f32, suggestion: Option<f32>) {
    let (rect, _) =
        ui.allocate_exact_size(egui::vec2(ui.available_width(), 60.0), egui::Sense::hover());
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 0.0, egui::Color32::from_gray(235));
    let top = bins
        .iter()
        .map(|&c| (c as f32 + 1.0).ln())
        .fold(0.0, f32::max);
    let x = |deg: f32| rect.left() + rect.width() * deg / 181.0;
    for (deg, &c) in bins.iter().enumerate() {
        if c == 0 {
            continue;
        }
        let h = rect.height() * (c as f32 + 1.0).ln() / top.max(1e-6);
        let bar = egui::Rect::from_min_max(
            egui::pos2(x(deg as f32), rect.bottom() - h),
            egui::pos2(x(deg as f32 + 1.0), rect.bottom()),
        );
        let colour = if deg as f32 >= crease {
            egui::Color32::from_rgb(40, 40, 40)
        } else {
            egui::Color32::from_rgb(150, 150, 150)
        };
        painter.rect_filled(bar, 0.0, colour);
    }
    let line = |deg: f32, colour| {
        painter.line_segment(
            [
                egui::pos2(x(deg), rect.top()),
                egui::pos2(x(deg), rect.bottom()),
            ],
            egui::Stroke::new(1.5, colour),
        )
    };
    if let Some(s) = suggestion {
        line(s, egui::Color32::from_rgb(0, 140, 60));
    }
    line(crease, egui::Color32::from_rgb(200, 30, 30));
}
