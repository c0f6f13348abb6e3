//! `linework view` (feature `viewer`): a window that orbits a model and keeps its exact
//! lines over the tone fill while the camera moves.
//!
//! * **Frames** are drawn by [`Gpu::render_frame`](crate::gpu::Gpu::render_frame), the
//!   very code of `render`, into an offscreen image that is copied to the window pixel
//!   for pixel; a screenshot is that image read back, so it matches `linework render`
//!   with the same flags and size.
//! * **Lines** are computed on a worker thread from the prepared
//!   [`Model`](crate::model::Model) whenever the camera or a line option changes; the
//!   window never waits for them. Requests carry a number, the worker takes only the
//!   latest, and lines of another camera are never drawn as if they were exact: while
//!   the camera moves, the last lines are shown *reprojected* from their 3D points
//!   through the current camera, in grey, and with one sample per pixel; once the exact
//!   lines of the resting camera arrive, they replace them, in black, with the full
//!   sample count.
//! * **Start-up**: the window opens at once, the mesh is loaded and prepared on a thread
//!   (the title says so), the fill appears when the model is ready, the lines after.
//!
//! The files, from the state up: `options` (what it is started with), `worker` (the
//! loader and line threads), `app` (the state), `screen` (the window and its blit),
//! `frame` (the picture), `keys`, `mouse` and `script` (the input), `export` (`Ctrl+S`),
//! `panel` (the egui side panel), `stats` (`--timings`), `events` (the event loop's
//! handler over all of them).

mod app;
mod events;
mod export;
mod frame;
mod keys;
mod mouse;
mod options;
mod orbit;
mod panel;
mod screen;
pub mod script;
mod stats;
mod worker;

use std::path::Path;

use winit::event_loop::EventLoop;

use crate::error::{Error, Result};
use app::App;
pub use options::ViewOptions;
pub use orbit::Orbit;
use worker::UserEvent;

/// Opens the window on `mesh` and runs until it is closed (or the script quits).
pub fn run(mesh: &Path, options: ViewOptions) -> Result<()> {
    if std::env::var_os("DISPLAY").is_none() && std::env::var_os("WAYLAND_DISPLAY").is_none() {
        return Err(Error::View(
            "no display: neither DISPLAY nor WAYLAND_DISPLAY is set (on a machine without \
             a screen, run it under `xvfb-run -a`)"
                .into(),
        ));
    }
    let event_loop = EventLoop::<UserEvent>::with_user_event()
        .build()
        .map_err(|e| Error::View(format!("cannot open a window: {e}")))?;
    let proxy = event_loop.create_proxy();
    worker::spawn_loader(
        mesh.to_owned(),
        options.load.clone(),
        options.weld,
        proxy.clone(),
    );
    let mut app = App::new(mesh, options, proxy);
    event_loop
        .run_app(&mut app)
        .map_err(|e| Error::View(format!("the window failed: {e}")))?;
    if let Some(e) = app.error.take() {
        return Err(e);
    }
    if app.options.timings {
        app.stats.print();
    }
    Ok(())
}
