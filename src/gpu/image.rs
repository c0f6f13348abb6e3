//! Images on the CPU: a [`Frame`] copied back from the GPU (rows padded to 256 bytes on
//! the way, unpadded here) into an RGBA8 [`Image`], and the image as PNG bytes.

use super::device::Gpu;
use super::frame::Frame;
use crate::error::{Error, Result};

/// An RGBA8 image, rows top to bottom, not premultiplied.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width × height × 4` bytes.
    pub rgba: Vec<u8>,
}

impl Image {
    /// The pixel at (x, y).
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 4] {
        let i = ((y * self.width + x) * 4) as usize;
        [
            self.rgba[i],
            self.rgba[i + 1],
            self.rgba[i + 2],
            self.rgba[i + 3],
        ]
    }

    /// PNG bytes of the image.
    pub fn to_png(&self) -> Vec<u8> {
        let mut out = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut out, self.width, self.height);
            enc.set_color(png::ColorType::Rgba);
            enc.set_compression(png::Compression::Fast);
            enc.set_depth(png::BitDepth::Eight);
            let mut w = enc.write_header().expect("writing to a Vec cannot fail");
            w.write_image_data(&self.rgba)
                .expect("the buffer has the image's size");
        }
        out
    }
}

impl Gpu {
    /// Copies a frame back to the CPU, rows padded to 256 bytes on the way.
    pub fn read_back(&self, frame: &Frame) -> Result<Image> {
        let resolved = &frame.texture;
        let (w, h) = (resolved.width(), resolved.height());
        let extent = resolved.size();
        let device = &self.device;
        let row = w * 4;
        let padded =
            row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: (padded * h) as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let mut encoder = device.create_command_encoder(&Default::default());
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: resolved,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded),
                    rows_per_image: Some(h),
                },
            },
            extent,
        );
        self.queue.submit([encoder.finish()]);
        let slice = readback.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        self.wait()?;
        rx.recv()
            .map_err(|_| Error::Gpu("the GPU never answered the readback".into()))?
            .map_err(|e| Error::Gpu(format!("cannot read the image back: {e}")))?;
        let mut rgba = Vec::with_capacity((row * h) as usize);
        {
            let data = slice
                .get_mapped_range()
                .map_err(|e| Error::Gpu(format!("cannot read the image back: {e}")))?;
            for y in 0..h as usize {
                rgba.extend_from_slice(
                    &data[y * padded as usize..y * padded as usize + row as usize],
                );
            }
        }
        readback.unmap();
        Ok(Image {
            width: w,
            height: h,
            rgba,
        })
    }
}
