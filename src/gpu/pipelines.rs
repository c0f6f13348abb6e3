//! The render pipelines: the fill, smooth (position and normal per corner) and flat
//! (shared positions, normals from derivatives), and the lines, each compiled once per
//! sample count and kept on the [`Gpu`].

use std::sync::Arc;

use super::cache::Pipelines;
use super::device::{Gpu, DEPTH, FORMAT};

impl Gpu {
    /// The pipelines for `samples` samples per pixel, compiled at the first call.
    pub(super) fn pipelines_for(&self, samples: u32) -> Arc<Pipelines> {
        let mut cache = self.pipelines.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((_, p)) = cache.iter().find(|(n, _)| *n == samples) {
            return p.clone();
        }
        let multisample = wgpu::MultisampleState {
            count: samples,
            mask: !0,
            alpha_to_coverage_enabled: false,
        };
        let depth = Some(wgpu::DepthStencilState {
            format: DEPTH,
            depth_write_enabled: Some(true),
            depth_compare: Some(wgpu::CompareFunction::Less),
            stencil: Default::default(),
            bias: Default::default(),
        });
        let fill = self.pipeline(
            "fill",
            &self.fill_shader,
            ("vs_main", "fs_main"),
            &[wgpu::VertexBufferLayout {
                array_stride: 24,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3],
            }],
            depth.clone(),
            multisample,
        );
        let flat = self.pipeline(
            "fill flat",
            &self.fill_shader,
            ("vs_flat", "fs_flat"),
            &[wgpu::VertexBufferLayout {
                array_stride: 12,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &wgpu::vertex_attr_array![0 => Float32x3],
            }],
            depth,
            multisample,
        );
        let lines = self.pipeline(
            "lines",
            &self.line_shader,
            ("vs_main", "fs_main"),
            &[wgpu::VertexBufferLayout {
                array_stride: 24,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &wgpu::vertex_attr_array![0 => Float32x2, 1 => Float32x4],
            }],
            None,
            multisample,
        );
        let p = Arc::new((fill, lines, flat));
        cache.push((samples, p.clone()));
        p
    }

    /// One pipeline of `shader`'s entry points `vs` and `fs` into the colour target.
    fn pipeline(
        &self,
        label: &str,
        shader: &wgpu::ShaderModule,
        (vs, fs): (&str, &str),
        buffers: &[wgpu::VertexBufferLayout],
        depth_stencil: Option<wgpu::DepthStencilState>,
        multisample: wgpu::MultisampleState,
    ) -> wgpu::RenderPipeline {
        let layout = self
            .device
            .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(label),
                bind_group_layouts: &[Some(&self.uniform_layout)],
                immediate_size: 0,
            });
        let buffers: Vec<Option<wgpu::VertexBufferLayout>> =
            buffers.iter().cloned().map(Some).collect();
        self.device
            .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: shader,
                    entry_point: Some(vs),
                    compilation_options: Default::default(),
                    buffers: &buffers,
                },
                primitive: wgpu::PrimitiveState {
                    topology: wgpu::PrimitiveTopology::TriangleList,
                    cull_mode: None,
                    ..Default::default()
                },
                depth_stencil,
                multisample,
                fragment: Some(wgpu::FragmentState {
                    module: shader,
                    entry_point: Some(fs),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format: FORMAT,
                        blend: Some(wgpu::BlendState::ALPHA_BLENDING),
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
    }
}
