//! The threads that feed the window, and what they tell it ([`UserEvent`]s through the
//! event loop): the loader (the mesh file → its welded mesh, for the first fill → the
//! prepared [`Model`]) and the line worker (a [`Request`]: camera and line options → the
//! exact [`Drawing`]). The window never waits for either.

use std::path::PathBuf;
use std::sync::mpsc;
use std::sync::Arc;
use std::time::{Duration, Instant};

use winit::event_loop::EventLoopProxy;

use crate::camera::Camera;
use crate::drawing::Drawing;
use crate::error::Result;
use crate::mesh::load::LoadOptions;
use crate::mesh::weld::{WeldOptions, WeldedMesh};
use crate::model::{LineOptions, Model};

/// What the threads tell the window.
pub(super) enum UserEvent {
    /// The mesh is loaded and welded: its fill can be shown while the model is prepared.
    Welded(Arc<WeldedMesh>),
    /// The model is ready (or failed to load).
    Model(Result<Arc<Model>>),
    /// Lines for request `id`, and how long they took.
    Lines(u64, Box<Drawing>, Duration),
}

/// A request to the line worker.
pub(super) struct Request {
    pub(super) id: u64,
    pub(super) camera: Camera,
    pub(super) lines: LineOptions,
}

/// Loads and prepares the model at `path` on a thread: the welded mesh first, then the
/// model (or the error).
pub(super) fn spawn_loader(
    path: PathBuf,
    load: LoadOptions,
    weld: WeldOptions,
    proxy: EventLoopProxy<UserEvent>,
) {
    std::thread::spawn(move || {
        let preview = proxy.clone();
        let progress = Default::default();
        let model = Model::load_with_progress(&path, &load, &weld, &progress, |welded| {
            let _ = preview.send_event(UserEvent::Welded(Arc::new(welded.clone())));
        })
        .map(Arc::new);
        let _ = proxy.send_event(UserEvent::Model(model));
    });
}

/// Starts the line worker on `model`: it draws the latest request it has (older ones
/// waiting behind it are dropped) and sends the lines back, until the window is gone.
pub(super) fn spawn_line_worker(
    model: Arc<Model>,
    proxy: EventLoopProxy<UserEvent>,
) -> mpsc::Sender<Request> {
    let (tx, rx) = mpsc::channel::<Request>();
    std::thread::spawn(move || {
        while let Ok(mut request) = rx.recv() {
            // Only the latest request counts.
            while let Ok(newer) = rx.try_recv() {
                request = newer;
            }
            let t = Instant::now();
            let drawing = model.draw_with(&request.camera, &request.lines);
            if proxy
                .send_event(UserEvent::Lines(request.id, Box::new(drawing), t.elapsed()))
                .is_err()
            {
                break;
            }
        }
    });
    tx
}
