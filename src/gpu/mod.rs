//! Raster output on the GPU (feature `gpu`): a Gooch cool-to-warm tone fill of the mesh
//! with the [`Drawing`](crate::drawing::Drawing)'s exact vector lines on top, in one image
//! whose lines match the SVG of `draw` pixel for pixel.
//!
//! In: a [`Model`](crate::model::Model) (or, while one is prepared, a welded mesh as a
//! [`FillMesh`]), a [`Camera`](crate::camera::Camera), the drawing and [`RenderOptions`].
//! Out: an RGBA8 [`Image`] (PNG bytes by [`Image::to_png`]), or a [`Frame`] left on the GPU
//! for the viewer's window, with the [`RenderTimings`] of each pass.
//!
//! Headless wgpu, in the order a render runs:
//!
//! * `device`: the adapter chosen and the [`Gpu`] opened on it, once;
//! * `pipelines`: the fill and line pipelines, compiled once per sample count;
//! * `fill`: the mesh's vertex and index buffers, by material colour, kept in `cache`
//!   while the same mesh is drawn again;
//! * `uniforms`: the camera's clip matrix and the `tone` of the fill;
//! * `stroke`: the polylines stroked on the CPU with lyon (round caps and joins, the
//!   SVG's widths, hidden lines dashed as in the SVG);
//! * `frame`: an offscreen colour target and depth buffer; pass 1 draws the fill, pass 2
//!   the lines, without a depth test — their visibility is already exact, so there is no
//!   z-fighting and no offset;
//! * `image`: the frame read back (rows padded to 256 bytes) and written as PNG;
//! * `render`: the whole of `linework render`, options to image;
//! * `objects`: the fill of some objects only, some emphasised (building instructions).

mod cache;
mod device;
mod fill;
mod frame;
mod image;
mod objects;
mod pipelines;
mod render;
mod stroke;
mod tone;
mod uniforms;

pub use device::Gpu;
pub use fill::{FillMesh, Materials};
pub use frame::{Frame, RenderOptions, RenderTimings};
pub use image::Image;
pub use stroke::dashes;
pub use tone::{Fill, Light, Shading, ToneOptions};
pub use uniforms::clip_matrix;
