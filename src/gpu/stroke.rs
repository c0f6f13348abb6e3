//! The lines as triangles: a [`Drawing`]'s polylines stroked on the CPU with lyon's
//! `StrokeTessellator` (round caps and joins, the SVG's widths and colours, hidden lines
//! dashed as SVG's `stroke-dasharray` dashes them) into [`LineVertex`]es and indices for
//! the line pipeline.

use glam::Vec3;
use lyon::math::point;
use lyon::tessellation::{
    BuffersBuilder, LineCap, LineJoin, StrokeOptions, StrokeTessellator, StrokeVertex,
    VertexBuffers,
};

use crate::drawing::Drawing;
use crate::drawing::HiddenLines;
use crate::drawing::LineKind;
use crate::output::SvgOptions;

/// A vertex of the line pipeline: a pixel position and a colour.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(super) struct LineVertex {
    pos: [f32; 2],
    color: [f32; 4],
}

/// Strokes the drawing's polylines like the SVG does: hidden lines first (dashed or
/// grey), then creases, boundaries and silhouettes, with the SVG's widths.
pub(super) fn stroke_lines(drawing: &Drawing, svg: &SvgOptions) -> (Vec<LineVertex>, Vec<u32>) {
    let mut buffers: VertexBuffers<LineVertex, u32> = VertexBuffers::new();
    let mut tess = StrokeTessellator::new();
    let rgba = |c: [f32; 3]| Vec3::from(c).extend(1.0).to_array();
    let ink = rgba(svg.hidden_color);
    let grey = [0.5019608, 0.5019608, 0.5019608, 1.0];
    let mut stroke = |points: &[[f32; 2]], closed: bool, width: f32, color: [f32; 4]| {
        let pts: Vec<_> = points.iter().map(|p| point(p[0], p[1])).collect();
        let opts = StrokeOptions::default()
            .with_line_width(width)
            .with_line_join(LineJoin::Round)
            .with_line_cap(LineCap::Round)
            .with_tolerance(0.05);
        let _ = tess.tessellate_polygon(
            lyon::path::Polygon {
                points: &pts,
                closed,
            },
            &opts,
            &mut BuffersBuilder::new(&mut buffers, |v: StrokeVertex| LineVertex {
                pos: v.position().to_array(),
                color,
            }),
        );
    };
    let hw = svg.hidden_width;
    // (A drawing holds hidden polylines only where they were asked for: `hidden` dashed
    // or shown, or hidden-line levels, which are dashed unless shown, as in the SVG.)
    for p in drawing.polylines.iter().filter(|p| !p.visible) {
        match svg.hidden {
            HiddenLines::Show => stroke(&p.points, p.closed, hw, grey),
            HiddenLines::Dashed | HiddenLines::Hide => {
                for dash in dashes(&p.points, p.closed, hw * 4.0, hw * 3.0) {
                    stroke(&dash, false, hw, ink);
                }
            }
        }
    }
    for kind in LineKind::DRAW_ORDER {
        for p in drawing
            .polylines
            .iter()
            .filter(|p| p.visible && p.kind == kind)
        {
            stroke(&p.points, p.closed, svg.width(kind), rgba(svg.color(kind)));
        }
    }
    (buffers.vertices, buffers.indices)
}

/// Splits a polyline into dashes `on` long with gaps `off` long, as SVG's
/// `stroke-dasharray` does (the pattern runs on across vertices).
pub fn dashes(points: &[[f32; 2]], closed: bool, on: f32, off: f32) -> Vec<Vec<[f32; 2]>> {
    let mut pts: Vec<glam::Vec2> = points.iter().map(|&p| p.into()).collect();
    if closed && pts.len() > 2 {
        pts.push(pts[0]);
    }
    let mut out = Vec::new();
    let mut current: Vec<[f32; 2]> = Vec::new();
    let (mut drawing, mut left) = (true, on);
    for w in pts.windows(2) {
        let (mut a, b) = (w[0], w[1]);
        let mut seg = a.distance(b);
        while seg > 0.0 {
            if drawing && current.is_empty() {
                current.push(a.to_array());
            }
            let step = seg.min(left);
            let p = a + (b - a) * (step / seg);
            if drawing {
                current.push(p.to_array());
            }
            left -= step;
            seg -= step;
            a = p;
            if left <= 0.0 {
                if drawing {
                    out.push(std::mem::take(&mut current));
                }
                drawing = !drawing;
                left = if drawing { on } else { off };
            }
        }
    }
    if current.len() > 1 {
        out.push(current);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dashes_follow_the_pattern() {
        let d = dashes(&[[0.0, 0.0], [10.0, 0.0]], false, 3.0, 2.0);
        let lens: Vec<f32> = d.iter().map(|p| p.last().unwrap()[0] - p[0][0]).collect();
        assert_eq!(lens, vec![3.0, 3.0]);
        assert_eq!(d[1][0][0], 5.0);
    }
}
