//! What a [`Gpu`](super::Gpu) keeps between renders: the compiled pipelines of each
//! sample count (compiling is the slow part on a software driver) and the last mesh's
//! fill buffers (the viewer draws many frames of one mesh). The types only; the device
//! fills them.

/// The pipelines for one sample count: smooth fill, lines, flat fill.
pub(super) type Pipelines = (
    wgpu::RenderPipeline,
    wgpu::RenderPipeline,
    wgpu::RenderPipeline,
);

/// A run of fill vertices (or indices) of one k_d: start, count, colour (`None`: base).
pub(super) type Run = (u32, u32, Option<[f32; 3]>);

/// A model's fill on the GPU, with what it was made for (model id, flat, crease bits).
#[derive(Clone)]
pub(super) struct FillBuffers {
    pub(super) key: (u64, bool, u32, bool),
    pub(super) vertices: wgpu::Buffer,
    pub(super) indices: Option<wgpu::Buffer>,
    pub(super) count: u32,
    /// Runs of vertices (or indices) drawn with one k_d: start, count, colour (`None`:
    /// the base colour). One run of everything without material colours.
    pub(super) runs: Vec<Run>,
}
