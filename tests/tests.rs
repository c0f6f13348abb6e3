//! Integration tests, one binary grouped by theme (run with `cargo test --release`).
//! Real meshes are read from `../shared/meshes` beside the repository.

mod util;

mod analytic;
mod architecture;
mod arrays;
mod cli;
mod degenerate;
mod feature_size;
mod formats;
mod fuzz;
mod inspect;
mod ldraw;
mod levels;
mod page;
mod parts;
mod properties;
mod real;
#[cfg(feature = "gpu")]
mod render;
mod same_drawings;
mod smooth;
mod steps;
mod untrusted;
#[cfg(feature = "viewer")]
mod view;
