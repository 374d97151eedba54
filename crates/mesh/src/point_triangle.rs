//! The point of a triangle closest to a query point (Ericson, Real-Time Collision Detection, 5.1.5):
//! classify the query against the Voronoi regions of the corners, edges and face, in that order.

use crate::Vec3;

/// Closest point of triangle `(a, b, c)` to `p`, as barycentric weights of `a`, `b`, `c`. The triangle
/// must have non-zero area (the face case divides by twice its squared area).
pub fn closest_point_barycentric(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Vec3 {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(ap);
    let d2 = ac.dot(ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return Vec3::X;
    }
    let bp = p - b;
    let d3 = ab.dot(bp);
    let d4 = ac.dot(bp);
    if d3 >= 0.0 && d4 <= d3 {
        return Vec3::Y;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return Vec3::new(1.0 - v, v, 0.0);
    }
    let cp = p - c;
    let d5 = ab.dot(cp);
    let d6 = ac.dot(cp);
    if d6 >= 0.0 && d5 <= d6 {
        return Vec3::Z;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return Vec3::new(1.0 - w, 0.0, w);
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return Vec3::new(0.0, 1.0 - w, w);
    }
    let denom = 1.0 / (va + vb + vc);
    let v = vb * denom;
    let w = vc * denom;
    Vec3::new(1.0 - v - w, v, w)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(bary: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Vec3 {
        a * bary.x + b * bary.y + c * bary.z
    }

    #[test]
    fn each_voronoi_region_gives_the_nearest_feature() {
        let (a, b, c) = (Vec3::ZERO, Vec3::X, Vec3::Y);
        let cases = [
            (Vec3::new(0.25, 0.25, 3.0), Vec3::new(0.25, 0.25, 0.0)), // face, above
            (Vec3::new(-1.0, -1.0, 0.5), a),                          // corner a
            (Vec3::new(2.0, -0.5, 0.0), b),                           // corner b
            (Vec3::new(-0.1, 3.0, 0.0), c),                           // corner c
            (Vec3::new(0.5, -2.0, 1.0), Vec3::new(0.5, 0.0, 0.0)),    // edge ab
            (Vec3::new(-2.0, 0.5, -1.0), Vec3::new(0.0, 0.5, 0.0)),   // edge ac
            (Vec3::new(1.0, 1.0, 0.0), Vec3::new(0.5, 0.5, 0.0)),     // edge bc
        ];
        for (p, expected) in cases {
            let bary = closest_point_barycentric(p, a, b, c);
            assert!((bary.element_sum() - 1.0).abs() < 1e-6 && bary.min_element() >= 0.0, "{bary}");
            let q = point(bary, a, b, c);
            assert!((q - expected).length() < 1e-6, "{p} -> {q}, expected {expected}");
        }
    }
}
