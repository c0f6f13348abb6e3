//! The keyboard: a key press named as in the key table (`G`, `shift+]`, `ctrl+1`,
//! `ArrowLeft`, the names scripts use too) and each key's action on the fill, the lines,
//! the camera or the window. Actions that change the lines ask for the new ones.

use winit::event_loop::ActiveEventLoop;
use winit::keyboard::{Key, NamedKey};

use super::app::App;
use crate::camera::ViewPreset;
use crate::drawing::HiddenLines;
use crate::drawing::LineKind;
use crate::error::Result;
use crate::gpu::Fill;
use crate::lines::contour::Contours;

impl App {
    /// A key pressed in the window: its name, with the modifiers held, to [`App::key`].
    pub(super) fn key_pressed(&mut self, event_loop: &ActiveEventLoop, logical_key: &Key) {
        let Some(name) = self.key_name(logical_key) else {
            return;
        };
        if let Err(e) = self.key(event_loop, &name) {
            self.fail(event_loop, e);
        }
    }

    /// The key table's name of `logical_key` with the modifiers held (`ctrl+shift+1`);
    /// `None` for keys that do nothing.
    fn key_name(&self, logical_key: &Key) -> Option<String> {
        let base = match logical_key {
            Key::Character(c) => c.to_string(),
            Key::Named(NamedKey::ArrowLeft) => "ArrowLeft".into(),
            Key::Named(NamedKey::ArrowRight) => "ArrowRight".into(),
            Key::Named(NamedKey::ArrowUp) => "ArrowUp".into(),
            Key::Named(NamedKey::ArrowDown) => "ArrowDown".into(),
            Key::Named(NamedKey::Home) => "Home".into(),
            Key::Named(NamedKey::Escape) => "Escape".into(),
            Key::Named(NamedKey::Tab) => "Tab".into(),
            Key::Named(NamedKey::F1) => "F1".into(),
            Key::Named(NamedKey::Space) => "Space".into(),
            // Left Ctrl alone moves down in FPS mode.
            Key::Named(NamedKey::Control) if self.fps => "Control".into(),
            _ => return None,
        };
        let mut name = base;
        if self.modifiers.shift_key() {
            name = format!("shift+{name}");
        }
        if self.modifiers.control_key() {
            name = format!("ctrl+{name}");
        }
        Some(name)
    }

    /// A key, named as in the key table (`G`, `shift+]`, `ctrl+1`, `ArrowLeft`).
    pub(super) fn key(&mut self, event_loop: &ActiveEventLoop, name: &str) -> Result<()> {
        let lower = name.to_ascii_lowercase();
        let (mods, key) = match lower.rsplit_once('+') {
            Some((m, k)) if !k.is_empty() => (m.to_owned(), k.to_owned()),
            _ => (String::new(), lower.clone()),
        };
        let (shift, ctrl) = (mods.contains("shift"), mods.contains("ctrl"));
        if self.fps && self.walk_key(&key, shift, ctrl)? {
            return Ok(());
        }
        match key.as_str() {
            "g" => self.set_fill(Fill::Gooch),
            "f" => self.set_fill(Fill::Diffuse),
            "u" => self.set_fill(Fill::Normals),
            "i" => self.set_fill(Fill::Depth),
            "n" => self.set_fill(Fill::None),
            "e" => self.toggle_lines(),
            "h" => self.toggle_kinds(&[LineKind::Crease]),
            "j" => self.toggle_kinds(&[LineKind::Silhouette, LineKind::Boundary]),
            "k" => self.toggle_kinds(&[LineKind::Suggestive]),
            "-" | "=" => self.step_feature_size(&key),
            "arrowleft" | "arrowright" | "arrowup" | "arrowdown" => self.nudge_tone(&key),
            // Shift+[ arrives as `{` on most layouts.
            "[" | "]" | "{" | "}" => self.step_crease_angle(&key, shift),
            "c" => self.toggle_contours(),
            "d" => self.cycle_hidden_lines(),
            "l" => self.cycle_hidden_levels(),
            "1" | "3" | "7" | "0" => self.view_preset(&key, ctrl),
            "5" => self.toggle_perspective()?,
            "home" => self.home_view(),
            "tab" => self.toggle_fps()?,
            "s" if ctrl => self.export(None)?,
            "p" => self.toggle_panel(),
            "f1" | "?" => self.toggle_help(),
            "escape" | "q" => event_loop.exit(),
            _ => {}
        }
        self.redraw();
        Ok(())
    }

    /// FPS mode's W A S D Space Ctrl (Shift: four times as far): moves the eye; whether
    /// `key` was one of them (and there is a model to walk in).
    fn walk_key(&mut self, key: &str, shift: bool, ctrl: bool) -> Result<bool> {
        let fast = if shift { 4.0 } else { 1.0 };
        let step = match key {
            "w" => Some((1.0, 0.0, 0.0)),
            "s" if !ctrl => Some((-1.0, 0.0, 0.0)),
            "a" => Some((0.0, -1.0, 0.0)),
            "d" => Some((0.0, 1.0, 0.0)),
            "space" | " " => Some((0.0, 0.0, 1.0)),
            "control" => Some((0.0, 0.0, -1.0)),
            _ => None,
        };
        if let (Some((f, r, u)), Some(model)) = (step, self.model.clone()) {
            self.orbit.walk(&model, f * fast, r * fast, u * fast)?;
            self.request_lines();
            return Ok(true);
        }
        Ok(false)
    }

    /// G F U I N: the fill.
    fn set_fill(&mut self, fill: Fill) {
        self.options.render.tone.fill = fill;
    }

    /// E: the lines shown or not.
    fn toggle_lines(&mut self) {
        self.show_lines = !self.show_lines;
    }

    /// `-` and `=`: the feature size one pixel smaller or larger (0 draws the mesh as it
    /// is).
    fn step_feature_size(&mut self, key: &str) {
        use crate::model::FeatureSize;
        let lines = &mut self.options.lines;
        let px = match lines.feature_size {
            FeatureSize::Pixels(p) => p,
            _ => 0.0,
        };
        let step = if key == "-" { -1.0 } else { 1.0 };
        let next = (px.round() + step).clamp(0.0, super::panel::MAX_FEATURE_PX);
        lines.feature_size = match next > 0.0 {
            true => FeatureSize::Pixels(next),
            false => FeatureSize::Off,
        };
    }

    /// H (creases), J (silhouettes and boundaries), K (suggestive contours): those kinds
    /// drawn or not.
    fn toggle_kinds(&mut self, kinds: &[LineKind]) {
        for &kind in kinds {
            self.options.lines.kinds = self.options.lines.kinds.toggled(kind);
        }
        self.request_lines();
    }

    /// The arrows: α (left, right) and β (up, down) by 0.05.
    fn nudge_tone(&mut self, key: &str) {
        let tone = &mut self.options.render.tone;
        match key {
            "arrowleft" => tone.alpha -= 0.05,
            "arrowright" => tone.alpha += 0.05,
            "arrowup" => tone.beta += 0.05,
            "arrowdown" => tone.beta -= 0.05,
            _ => {}
        }
    }

    /// `[` and `]`: the crease angle of the lines and of the smooth shading by 1° (5° with
    /// Shift, or as `{` and `}`), within 0–180°.
    fn step_crease_angle(&mut self, key: &str, shift: bool) {
        let step = if shift || key == "{" || key == "}" {
            5.0
        } else {
            1.0
        };
        let sign = if key == "[" || key == "{" { -1.0 } else { 1.0 };
        let a = (self.options.lines.crease_angle_deg + sign * step).clamp(0.0, 180.0);
        self.options.lines.crease_angle_deg = a;
        self.options.render.tone.crease_angle_deg = a;
        self.request_lines();
    }

    /// C: contours of the mesh or of the smooth surface.
    fn toggle_contours(&mut self) {
        self.options.lines.contours = match self.options.lines.contours {
            Contours::Mesh => Contours::Smooth,
            Contours::Smooth => Contours::Mesh,
        };
        self.request_lines();
    }

    /// D: hidden lines hidden, dashed, shown.
    fn cycle_hidden_lines(&mut self) {
        self.options.lines.hidden = match self.options.lines.hidden {
            HiddenLines::Hide => HiddenLines::Dashed,
            HiddenLines::Dashed => HiddenLines::Show,
            HiddenLines::Show => HiddenLines::Hide,
        };
        self.request_lines();
    }

    /// L: hidden-line levels none, 1, 2, 3 (the layers behind one, two, three surfaces).
    fn cycle_hidden_levels(&mut self) {
        let lines = &mut self.options.lines;
        lines.hidden_levels = (lines.hidden_levels + 1) % 4;
        self.request_lines();
    }

    /// 1 3 7 (Ctrl: the opposite side) and 0: the preset views, as on a numeric keypad.
    fn view_preset(&mut self, key: &str, ctrl: bool) {
        let view = match (key, ctrl) {
            ("1", false) => ViewPreset::Front,
            ("1", true) => ViewPreset::Back,
            ("3", false) => ViewPreset::Right,
            ("3", true) => ViewPreset::Left,
            ("7", false) => ViewPreset::Top,
            ("7", true) => ViewPreset::Bottom,
            _ => ViewPreset::Iso,
        };
        self.orbit.preset(view);
        self.request_lines();
    }

    /// 5: perspective (35°) or orthographic, once there is a model.
    fn toggle_perspective(&mut self) -> Result<()> {
        if let Some(model) = self.model.clone() {
            self.orbit.toggle_perspective(&model, 35.0)?;
            self.request_lines();
        }
        Ok(())
    }

    /// Home: the starting camera.
    fn home_view(&mut self) {
        self.orbit.home();
        self.request_lines();
    }

    /// Tab: FPS mode on or off; on, it turns to perspective.
    fn toggle_fps(&mut self) -> Result<()> {
        self.fps = !self.fps;
        if self.fps && !self.orbit.is_perspective() {
            self.toggle_perspective()?;
        }
        Ok(())
    }

    /// P: the panel shown or not.
    fn toggle_panel(&mut self) {
        if let Some(s) = &mut self.screen {
            s.panel.shown = !s.panel.shown;
        }
    }

    /// F1 and ?: the key table shown or not.
    fn toggle_help(&mut self) {
        if let Some(s) = &mut self.screen {
            s.panel.help = !s.panel.help;
        }
    }
}
