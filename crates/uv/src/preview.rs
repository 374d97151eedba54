//! A picture of an atlas for humans: each chart filled with its own colour, triangle edges in a darker
//! shade, chart outlines in white, flipped triangles' edges in red. Image rows follow glTF v (row 0 =
//! v 0 at the top), so the picture is the texture's layout as an image viewer shows it.

use crate::raster::{EMPTY, rasterise_bands};
use glam::Vec2;
use image::{Rgb, RgbImage};
use lodbake_mesh::Mesh;

/// Draws the UV layout of `mesh` on a `size`² image (black where no chart is). A mesh without UVs gives
/// a black image.
pub fn draw_preview(mesh: &Mesh, size: u32) -> RgbImage {
    let mut image = RgbImage::new(size, size);
    let Some(uvs) = mesh.uvs.as_deref() else {
        return image;
    };
    let (component_of_vertex, _) = mesh.connected_components();
    let chart_of_triangle: Vec<u32> = mesh.triangles().map(|t| component_of_vertex[t[0] as usize]).collect();
    let bands = rasterise_bands(uvs, &mesh.indices, &chart_of_triangle, size, |band| {
        (
            band.first_row,
            band.labels
                .iter()
                .map(|&l| if l == EMPTY { Rgb([0, 0, 0]) } else { chart_colour(l) })
                .collect::<Vec<_>>(),
        )
    });
    for (first_row, colours) in bands {
        for (k, colour) in colours.into_iter().enumerate() {
            image.put_pixel(k as u32 % size, first_row + k as u32 / size, colour);
        }
    }

    // An edge used once in the index buffer is a chart outline (seam vertices are split).
    let mut edges: Vec<(u32, u32, usize)> = Vec::with_capacity(mesh.indices.len());
    for (t, tri) in mesh.triangles().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            edges.push((a.min(b), a.max(b), t));
        }
    }
    edges.sort_unstable();
    let scale = size as f32;
    let mut k = 0;
    while k < edges.len() {
        let (a, b, t) = edges[k];
        let uses = edges[k..].iter().take_while(|e| (e.0, e.1) == (a, b)).count();
        let tri = mesh.triangle(t).map(|i| uvs[i as usize]);
        let flipped = (tri[1] - tri[0]).perp_dot(tri[2] - tri[0]) > 0.0;
        let colour = if flipped {
            Rgb([255, 0, 0])
        } else if uses == 1 {
            Rgb([255, 255, 255])
        } else {
            Rgb(chart_colour(chart_of_triangle[t]).0.map(|c| c / 2))
        };
        draw_line(&mut image, uvs[a as usize] * scale, uvs[b as usize] * scale, colour);
        k += uses;
    }
    image
}

/// A mid-bright colour per chart, spread around the hue circle by the golden angle so that neighbouring
/// chart numbers differ.
fn chart_colour(chart: u32) -> Rgb<u8> {
    let hue = (chart as f32 * 0.618_034).fract() * 6.0;
    let x = 1.0 - (hue % 2.0 - 1.0).abs();
    let (r, g, b) = match hue as u32 {
        0 => (1.0, x, 0.0),
        1 => (x, 1.0, 0.0),
        2 => (0.0, 1.0, x),
        3 => (0.0, x, 1.0),
        4 => (x, 0.0, 1.0),
        _ => (1.0, 0.0, x),
    };
    Rgb([r, g, b].map(|c: f32| (60.0 + 140.0 * c) as u8))
}

/// Plots a line from `a` to `b` (pixel units), one sample per pixel step along the longer axis.
fn draw_line(image: &mut RgbImage, a: Vec2, b: Vec2, colour: Rgb<u8>) {
    let steps = (b - a).abs().max_element().ceil().max(1.0) as u32;
    for s in 0..=steps {
        let p = a.lerp(b, s as f32 / steps as f32);
        let (x, y) = (p.x.floor(), p.y.floor());
        if x >= 0.0 && y >= 0.0 && (x as u32) < image.width() && (y as u32) < image.height() {
            image.put_pixel(x as u32, y as u32, colour);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use lodbake_mesh::Vec3;

    #[test]
    fn outline_is_white_and_inside_is_the_chart_colour() {
        let mut m = Mesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![0, 1, 2]);
        m.uvs = Some(vec![Vec2::new(0.1, 0.9), Vec2::new(0.9, 0.9), Vec2::new(0.1, 0.1)]);
        let image = draw_preview(&m, 100);
        assert_eq!(*image.get_pixel(50, 90), Rgb([255, 255, 255]));
        assert_eq!(*image.get_pixel(30, 70), chart_colour(0));
        assert_eq!(*image.get_pixel(90, 10), Rgb([0, 0, 0]));
        // Mirrored UVs are drawn red.
        m.indices.swap(1, 2);
        assert_eq!(*draw_preview(&m, 100).get_pixel(50, 90), Rgb([255, 0, 0]));
    }
}
