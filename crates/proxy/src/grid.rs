//! The sampling grid: points spaced one voxel apart around the input's bounding box, with a margin of
//! outside points on every side so that the outside region surrounds the asset.

use lodbake_mesh::{Aabb, Vec3};

/// Grid points laid out x fastest, then y, then z (ndshape's `RuntimeShape` order, which
/// fast-surface-nets reads).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Grid {
    /// Points along x, y and z.
    pub dims: [usize; 3],
    /// World position of point (0, 0, 0).
    pub origin: Vec3,
    /// Spacing of the points, object units.
    pub voxel: f32,
}

impl Grid {
    /// `resolution` cells along the longest side of `bounds`, plus `margin` cells beyond each face.
    pub fn around(bounds: Aabb, resolution: u32, margin: usize) -> Grid {
        let extent = bounds.max - bounds.min;
        let voxel = extent.max_element() / resolution as f32;
        let cells = (extent / voxel).ceil().to_array().map(|c| c as usize);
        let dims = cells.map(|c| c + 2 * margin + 1);
        // Centred so the margin is the same on both sides of each axis (up to float rounding).
        let span = Vec3::new(dims[0] as f32, dims[1] as f32, dims[2] as f32) - Vec3::ONE;
        let origin = bounds.center() - span * 0.5 * voxel;
        Grid { dims, origin, voxel }
    }

    pub fn len(&self) -> usize {
        self.dims[0] * self.dims[1] * self.dims[2]
    }

    pub fn index(&self, x: usize, y: usize, z: usize) -> usize {
        x + self.dims[0] * (y + self.dims[1] * z)
    }

    pub fn coords(&self, i: usize) -> [usize; 3] {
        let [nx, ny, _] = self.dims;
        [i % nx, (i / nx) % ny, i / (nx * ny)]
    }

    /// Whether point `i` lies on a face of the grid (where the outside starts).
    pub fn on_border(&self, i: usize) -> bool {
        let c = self.coords(i);
        (0..3).any(|a| c[a] == 0 || c[a] + 1 == self.dims[a])
    }

    /// The up to six face neighbours of point `i`, in a fixed order.
    pub fn neighbours(&self, i: usize) -> impl Iterator<Item = usize> + use<> {
        let c = self.coords(i);
        let dims = self.dims;
        let strides = [1, dims[0], dims[0] * dims[1]];
        (0..6).filter_map(move |k| {
            let axis = k / 2;
            if k % 2 == 0 {
                (c[axis] > 0).then(|| i - strides[axis])
            } else {
                (c[axis] + 1 < dims[axis]).then(|| i + strides[axis])
            }
        })
    }

    /// Object-space position of a point given in grid units (a fractional grid coordinate).
    pub fn to_world(&self, p: [f32; 3]) -> Vec3 {
        self.origin + Vec3::from(p) * self.voxel
    }

    /// Grid units of an object-space position.
    pub fn to_grid(&self, p: Vec3) -> Vec3 {
        (p - self.origin) / self.voxel
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_covers_the_box_with_its_margin() {
        let bounds = Aabb { min: Vec3::ZERO, max: Vec3::new(2.0, 1.0, 0.5) };
        let g = Grid::around(bounds, 8, 3);
        assert_eq!(g.voxel, 0.25);
        assert_eq!(g.dims, [8 + 7, 4 + 7, 2 + 7]);
        assert!((g.origin - Vec3::splat(-0.75)).abs().max_element() < 1e-6);
        let i = g.index(2, 5, 7);
        assert_eq!(g.coords(i), [2, 5, 7]);
        assert_eq!(g.neighbours(i).count(), 6);
        assert_eq!(g.neighbours(0).collect::<Vec<_>>(), vec![1, g.dims[0], g.dims[0] * g.dims[1]]);
        assert!(g.on_border(0) && !g.on_border(i));
    }
}
