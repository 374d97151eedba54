//! The window's pixels, built on the CPU from the renderer's images: the two panels over the
//! background (or one view cut at the split line), the wireframe overlay, the split line and the
//! status strip in the render crate's 8x8 bitmap font.

use glam::Mat4;
use image::{Rgba, RgbaImage};
use lodbake_mesh::{Mesh, Vec3};

/// The window's background behind the meshes, sRGB.
pub const BACKGROUND: Rgba<u8> = Rgba([48, 48, 56, 255]);
/// The status strip's colour (the font draws black on it).
const STRIP: Rgba<u8> = Rgba([215, 215, 220, 255]);
const WIREFRAME: Rgba<u8> = Rgba([255, 150, 30, 255]);
const SPLIT_LINE: Rgba<u8> = Rgba([255, 255, 255, 255]);

/// Where things go in a window of `width` x `height` pixels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Geometry {
    pub width: u32,
    pub height: u32,
    /// Glyph scale of the status strip: 2 on windows at least 1200 pixels wide, else 1.
    pub scale: u32,
}

impl Geometry {
    pub fn new(width: u32, height: u32) -> Geometry {
        Geometry { width, height, scale: if width >= 1200 { 2 } else { 1 } }
    }

    /// Height of the status strip at the bottom: two text rows.
    pub fn strip_height(&self) -> u32 {
        (2 * 10 * self.scale + 4).min(self.height.saturating_sub(1))
    }

    /// Height of the 3D views above the strip (at least 1).
    pub fn view_height(&self) -> u32 {
        (self.height - self.strip_height()).max(1)
    }

    /// Left edge and width of the original's and the LOD's panels side by side.
    pub fn side_by_side(&self) -> [(u32, u32); 2] {
        let left = (self.width / 2).max(1);
        [(0, left), (left, (self.width - left).max(1))]
    }
}

/// Copies `image` over the background into `canvas` at column `left`, only columns `columns` of the
/// image (its own coordinates). The renderer's alpha is coverage (straight colour), so this is the
/// usual "over", in sRGB values as the figures do.
pub fn put_over_background(
    canvas: &mut RgbaImage,
    image: &RgbaImage,
    left: u32,
    columns: std::ops::Range<u32>,
) {
    for y in 0..image.height().min(canvas.height()) {
        for x in columns.start..columns.end.min(image.width()) {
            if left + x < canvas.width() {
                canvas.put_pixel(left + x, y, over_background(*image.get_pixel(x, y)));
            }
        }
    }
}

/// One render pixel over [`BACKGROUND`], opaque.
pub fn over_background(pixel: Rgba<u8>) -> Rgba<u8> {
    let a = pixel[3] as f32 / 255.0;
    let mix = |k: usize| (pixel[k] as f32 * a + BACKGROUND[k] as f32 * (1.0 - a)).round() as u8;
    Rgba([mix(0), mix(1), mix(2), 255])
}

/// The edges of `mesh`'s triangles that face the camera, one pixel wide, over a `width` x `height`
/// panel whose left edge is canvas column `left`, drawn only in canvas columns `columns`. Hidden
/// edges of front faces (behind other parts of a non-convex mesh) are drawn too: no depth test, which
/// a LOD of a few hundred triangles hardly needs.
pub fn draw_wireframe(
    canvas: &mut RgbaImage,
    mesh: &Mesh,
    view_projection: Mat4,
    (left, width, height): (u32, u32, u32),
    columns: std::ops::Range<u32>,
) {
    let project = |p: Vec3| {
        let clip = view_projection * p.extend(1.0);
        // Behind (or at) the eye: the triangle is skipped rather than wrapped around.
        (clip.w > 1e-6).then(|| {
            let ndc = clip.truncate() / clip.w;
            glam::Vec2::new((ndc.x + 1.0) * 0.5 * width as f32, (1.0 - ndc.y) * 0.5 * height as f32)
        })
    };
    let points: Vec<Option<glam::Vec2>> = mesh.positions.iter().map(|&p| project(p)).collect();
    for triangle in mesh.indices.chunks_exact(3) {
        let [Some(a), Some(b), Some(c)] = [0, 1, 2].map(|k| points[triangle[k] as usize]) else { continue };
        // Counter-clockwise in NDC (y up) is front-facing (the pipelines' FrontFace::Ccw); in pixel
        // rows (y down) that is a negative signed area.
        if (b - a).perp_dot(c - a) >= 0.0 {
            continue;
        }
        for (p, q) in [(a, b), (b, c), (c, a)] {
            draw_line(canvas, p, q, (left, height), &columns);
        }
    }
}

/// A line from `p` to `q` (panel pixels), one sample per pixel along its longer axis.
fn draw_line(
    canvas: &mut RgbaImage,
    p: glam::Vec2,
    q: glam::Vec2,
    (left, height): (u32, u32),
    columns: &std::ops::Range<u32>,
) {
    let steps = (q - p).abs().max_element().ceil().min(8192.0) as u32;
    for k in 0..=steps {
        let point = p + (q - p) * (k as f32 / steps.max(1) as f32);
        let (x, y) = (point.x.floor(), point.y.floor());
        if x < 0.0 || y < 0.0 || y >= height as f32 {
            continue;
        }
        let column = left + x as u32;
        if columns.contains(&column) && column < canvas.width() {
            canvas.put_pixel(column, y as u32, WIREFRAME);
        }
    }
}

/// The split line, two pixels wide, left of column `x`, over the views.
pub fn draw_split_line(canvas: &mut RgbaImage, x: u32, view_height: u32) {
    for column in x.saturating_sub(1)..(x + 1).min(canvas.width()) {
        for y in 0..view_height.min(canvas.height()) {
            canvas.put_pixel(column, y, SPLIT_LINE);
        }
    }
}

/// The status strip under the views: `rows` of (column, text), clipped at the window's edge.
pub fn draw_status(canvas: &mut RgbaImage, geometry: &Geometry, rows: &[Vec<(u32, String)>; 2]) {
    let top = geometry.view_height();
    for y in top..canvas.height() {
        for x in 0..canvas.width() {
            canvas.put_pixel(x, y, STRIP);
        }
    }
    for (k, row) in rows.iter().enumerate() {
        for (x, text) in row {
            let y = top + 2 + k as u32 * 10 * geometry.scale + geometry.scale;
            lodbake_render::draw_text(canvas, text, *x, y, geometry.scale);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use lodbake_mesh::Aabb;
    use lodbake_render::View;

    #[test]
    fn layout_of_a_1280_by_720_window() {
        let g = Geometry::new(1280, 720);
        assert_eq!((g.scale, g.strip_height(), g.view_height()), (2, 44, 676));
        assert_eq!(g.side_by_side(), [(0, 640), (640, 640)]);
        assert_eq!(Geometry::new(641, 400).side_by_side(), [(0, 320), (320, 321)]);
    }

    #[test]
    fn coverage_blends_with_the_background() {
        assert_eq!(over_background(Rgba([9, 9, 9, 0])), BACKGROUND);
        assert_eq!(over_background(Rgba([200, 100, 0, 255])), Rgba([200, 100, 0, 255]));
        assert_eq!(over_background(Rgba([148, 148, 148, 128])), Rgba([98, 98, 102, 255]));
    }

    #[test]
    fn wireframe_draws_front_faces_only() {
        // A quad facing +Z (the front view's camera) made of two CCW triangles, and its mirror facing -Z.
        let positions = vec![
            Vec3::new(-0.5, -0.5, 0.5),
            Vec3::new(0.5, -0.5, 0.5),
            Vec3::new(0.5, 0.5, 0.5),
            Vec3::new(-0.5, 0.5, 0.5),
        ];
        let front = Mesh::new(positions.clone(), vec![0, 1, 2, 0, 2, 3]);
        let back = Mesh::new(positions, vec![0, 2, 1, 0, 3, 2]);
        let view = View::orbit(Aabb { min: Vec3::splat(-1.0), max: Vec3::ONE }, 0.0, 0.0);
        let count = |mesh: &Mesh| {
            let mut canvas = RgbaImage::new(100, 100);
            draw_wireframe(&mut canvas, mesh, view.view_projection(100, 100), (0, 100, 100), 0..100);
            canvas.pixels().filter(|p| **p == WIREFRAME).count()
        };
        let drawn = count(&front);
        // Four sides and a diagonal of a square about 30 pixels wide.
        assert!((120..220).contains(&drawn), "{drawn}");
        assert_eq!(count(&back), 0);
    }
}
