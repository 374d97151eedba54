//! Figures: panels side by side on white, each with a one-line caption above it, drawn with the public
//! domain 8x8 bitmap font of the `font8x8` crate (scaled by whole pixels, so it stays crisp).

use font8x8::UnicodeFonts;
use image::{Rgba, RgbaImage};

/// Height of the caption strip above each panel, pixels, for a glyph scale of 1; it grows with the scale.
pub const PANEL_LABEL_HEIGHT: u32 = 12;

/// The three-panel figure: original / simplified / simplified + normal map, each panel captioned
/// with its triangle count (thousands grouped: "original: 3,995,148 triangles").
pub fn three_panel_figure(
    original: (RgbaImage, usize),
    simplified: RgbaImage,
    mapped: RgbaImage,
    simplified_triangles: usize,
) -> RgbaImage {
    let count = |n: usize| {
        let digits = n.to_string();
        let mut grouped = String::new();
        for (k, d) in digits.chars().enumerate() {
            if k > 0 && (digits.len() - k).is_multiple_of(3) {
                grouped.push(',');
            }
            grouped.push(d);
        }
        format!("{grouped} triangles")
    };
    label_panels(&[
        (original.0, format!("original: {}", count(original.1))),
        (simplified, format!("simplified: {}", count(simplified_triangles))),
        (mapped, format!("simplified + normal map: {}", count(simplified_triangles))),
    ])
}

/// Puts `panels` (image, caption) left to right on an opaque white canvas, all top-aligned, each under its
/// caption in black. The glyph scale is the largest whole factor (up to 4) that lets the longest caption
/// fit its panel's width. Transparent background pixels of the panels become white.
pub fn label_panels(panels: &[(RgbaImage, String)]) -> RgbaImage {
    let width: u32 = panels.iter().map(|(p, _)| p.width()).sum();
    let tallest = panels.iter().map(|(p, _)| p.height()).max().unwrap_or(0);
    let scale = panels
        .iter()
        .map(|(p, caption)| p.width() / (8 * caption.chars().count().max(1) as u32 + 8))
        .min()
        .unwrap_or(1)
        .clamp(1, 4);
    let strip = PANEL_LABEL_HEIGHT * scale;
    let mut canvas = RgbaImage::from_pixel(width, tallest + strip, Rgba([255, 255, 255, 255]));
    let mut left = 0;
    for (panel, caption) in panels {
        for (x, y, p) in panel.enumerate_pixels() {
            let a = p[3] as f32 / 255.0;
            let over_white = |c: u8| (c as f32 * a + 255.0 * (1.0 - a)).round() as u8;
            canvas.put_pixel(
                left + x,
                strip + y,
                Rgba([over_white(p[0]), over_white(p[1]), over_white(p[2]), 255]),
            );
        }
        draw_text(&mut canvas, caption, left + 4 * scale, 2 * scale, scale);
        left += panel.width();
    }
    canvas
}

/// Draws `text` in black with its top-left corner at (`x`, `y`), each font pixel `scale` x `scale`;
/// characters the font lacks are drawn as '?'. Clipped at the canvas's edges.
pub fn draw_text(canvas: &mut RgbaImage, text: &str, x: u32, y: u32, scale: u32) {
    for (k, ch) in text.chars().enumerate() {
        let glyph = font8x8::BASIC_FONTS.get(ch).or_else(|| font8x8::BASIC_FONTS.get('?')).unwrap_or([0; 8]);
        for (row, bits) in glyph.iter().enumerate() {
            for column in 0..8 {
                // Bit 0 is the leftmost pixel of the row.
                if bits >> column & 1 == 0 {
                    continue;
                }
                for dy in 0..scale {
                    for dx in 0..scale {
                        let px = x + (k as u32 * 8 + column) * scale + dx;
                        let py = y + row as u32 * scale + dy;
                        if px < canvas.width() && py < canvas.height() {
                            canvas.put_pixel(px, py, Rgba([0, 0, 0, 255]));
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn panels_sit_side_by_side_under_their_captions() {
        let red = RgbaImage::from_pixel(100, 80, Rgba([255, 0, 0, 255]));
        let clear = RgbaImage::from_pixel(60, 50, Rgba([0, 0, 0, 0]));
        let figure = label_panels(&[(red, "A".into()), (clear, "B".into())]);
        // Scale: min(100 / 16, 60 / 16) = 3, so the strip is 36 pixels.
        assert_eq!(figure.dimensions(), (160, 80 + 36));
        assert_eq!(figure.get_pixel(50, 36 + 40), &Rgba([255, 0, 0, 255]));
        assert_eq!(figure.get_pixel(130, 36 + 20), &Rgba([255, 255, 255, 255]));
        // Some caption pixels are black, inside the strip of each panel.
        let black_in = |x0: u32, x1: u32| {
            (x0..x1).any(|x| (0..36).any(|y| figure.get_pixel(x, y) == &Rgba([0, 0, 0, 255])))
        };
        assert!(black_in(0, 100) && black_in(100, 160));
        assert!(!black_in(40, 100), "caption 'A' is one glyph wide: 12 + 24 px");
    }
}
