//! What `linework view` is started with: the camera, lines, welding and raster options
//! of `draw` and `render`, and the viewer's own (a script, timings, where exports go).

use std::path::PathBuf;

use super::script::Command;
use crate::camera::CameraOptions;
use crate::gpu::RenderOptions;
use crate::mesh::load::LoadOptions;
use crate::mesh::weld::WeldOptions;
use crate::model::LineOptions;

/// Everything `linework view` is started with.
#[derive(Clone, Debug)]
pub struct ViewOptions {
    /// The starting camera; its size is the window's inner size.
    pub camera: CameraOptions,
    /// Lines.
    pub lines: LineOptions,
    /// What the model file may make linework read and cost.
    pub load: LoadOptions,
    /// Welding.
    pub weld: WeldOptions,
    /// Tone fill and raster options.
    pub render: RenderOptions,
    /// Commands to run as window events, with their lines, and the file they came from.
    pub script: Option<(PathBuf, Vec<(usize, Command)>)>,
    /// Print frame and line-latency statistics at exit.
    pub timings: bool,
    /// Where `Ctrl+S` writes (default: beside the model).
    pub out_dir: Option<PathBuf>,
}
