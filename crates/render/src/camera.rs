//! The orbit camera: framed from a bounding box, turned by azimuth and elevation, so that an original mesh
//! and its simplified version are seen from exactly the same place when both are given the original's box.

use glam::Mat4;
use glam::camera::rh::{proj::directx::perspective, view::look_at_mat4};
use lodbake_mesh::{Aabb, Vec3};

/// Vertical field of view of every [`View::orbit`] camera, degrees. Narrow enough that perspective
/// distortion stays mild, wide enough that depth precision is no concern.
pub const FIELD_OF_VIEW_DEG: f32 = 30.0;

/// How much room is left around the bounding sphere, as a factor on the distance that would make it touch
/// the image's edges.
const FRAMING_MARGIN: f32 = 1.05;

/// A perspective camera in world space (right-handed, +Y up).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct View {
    /// Camera position.
    pub eye: Vec3,
    /// The point the camera looks at (centre of the image).
    pub target: Vec3,
    /// World direction that appears upwards in the image (need not be orthogonal to the view direction).
    pub up: Vec3,
    /// Vertical field of view, degrees.
    pub fov_y_deg: f32,
    /// Near and far clip distances from the eye, world units (> 0, near < far).
    pub near: f32,
    pub far: f32,
}

impl View {
    /// Frames `bounds` (its bounding sphere: centre of the box, radius half its diagonal) from orbit angles
    /// around it. `azimuth_deg` turns around +Y: 0 looks from +Z towards -Z (glTF's front view), 90 from
    /// +X. `elevation_deg` lifts the camera: positive looks down onto the object, +-90 are excluded (the up
    /// direction would be undefined) and clamped to +-89.
    ///
    /// Pass the ORIGINAL mesh's box when rendering a simplified version, so both are framed identically.
    pub fn orbit(bounds: Aabb, azimuth_deg: f32, elevation_deg: f32) -> View {
        let (centre, radius) = if bounds.is_empty() {
            (Vec3::ZERO, 1.0)
        } else {
            (bounds.center(), (0.5 * bounds.diagonal()).max(f32::MIN_POSITIVE))
        };
        let azimuth = azimuth_deg.to_radians();
        let elevation = elevation_deg.clamp(-89.0, 89.0).to_radians();
        let direction =
            Vec3::new(azimuth.sin() * elevation.cos(), elevation.sin(), azimuth.cos() * elevation.cos());
        // The sphere fits the vertical field of view (the narrower one for square and landscape images).
        let distance = FRAMING_MARGIN * radius / (0.5 * FIELD_OF_VIEW_DEG.to_radians()).sin();
        View {
            eye: centre + distance * direction,
            target: centre,
            up: Vec3::Y,
            fov_y_deg: FIELD_OF_VIEW_DEG,
            near: (distance - radius) * 0.5,
            far: (distance + radius) * 1.5,
        }
    }

    /// `count` views evenly spaced in azimuth (0, 360/count, ...) at one elevation: the `--views N` set.
    pub fn orbits(bounds: Aabb, count: usize, first_azimuth_deg: f32, elevation_deg: f32) -> Vec<View> {
        (0..count)
            .map(|k| View::orbit(bounds, first_azimuth_deg + 360.0 * k as f32 / count as f32, elevation_deg))
            .collect()
    }

    /// World to view space (right-handed, camera looking down -Z, +Y up).
    pub fn view_matrix(&self) -> Mat4 {
        look_at_mat4(self.eye, self.target, self.up)
    }

    /// World to clip space for an image of `width` x `height` pixels, with wgpu's depth range [0, 1].
    pub fn view_projection(&self, width: u32, height: u32) -> Mat4 {
        let aspect = width as f32 / height as f32;
        perspective(self.fov_y_deg.to_radians(), aspect, self.near, self.far) * self.view_matrix()
    }

    /// A direction given in camera space (x right, y up, z towards the viewer) in world space.
    pub fn camera_to_world_direction(&self, direction: Vec3) -> Vec3 {
        self.view_matrix().inverse().transform_vector3(direction)
    }

    /// The world-space ray through the centre of pixel (`column`, `row`) (row 0 at the top) of a `width` x
    /// `height` image: origin at the eye, unit direction. For CPU references of what the GPU draws.
    pub fn pixel_ray(&self, column: u32, row: u32, width: u32, height: u32) -> (Vec3, Vec3) {
        let ndc_x = (column as f32 + 0.5) / width as f32 * 2.0 - 1.0;
        let ndc_y = 1.0 - (row as f32 + 0.5) / height as f32 * 2.0;
        let inverse = self.view_projection(width, height).inverse();
        let far_point = inverse.project_point3(Vec3::new(ndc_x, ndc_y, 1.0));
        (self.eye, (far_point - self.eye).normalize())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orbit_frames_the_whole_box_and_turns_as_documented() {
        let bounds = Aabb { min: Vec3::new(-1.0, 0.0, -3.0), max: Vec3::new(3.0, 2.0, 1.0) };
        for (azimuth, elevation) in [(0.0, 0.0), (90.0, 0.0), (33.0, 60.0), (200.0, -45.0)] {
            let view = View::orbit(bounds, azimuth, elevation);
            let clip = view.view_projection(640, 480);
            for k in 0..8 {
                let corner = Vec3::select(
                    glam::BVec3::new(k & 1 != 0, k & 2 != 0, k & 4 != 0),
                    bounds.max,
                    bounds.min,
                );
                let ndc = clip.project_point3(corner);
                assert!(ndc.x.abs() < 1.0 && ndc.y.abs() < 1.0, "corner {corner} at {ndc}");
                assert!(ndc.z > 0.0 && ndc.z < 1.0, "corner {corner} depth {}", ndc.z);
            }
            // The centre of the box is the centre of the image.
            assert!(clip.project_point3(bounds.center()).truncate().length() < 1e-5);
        }
        let front = View::orbit(bounds, 0.0, 0.0);
        assert!((front.eye - front.target).normalize().abs_diff_eq(Vec3::Z, 1e-6));
        let side = View::orbit(bounds, 90.0, 0.0);
        assert!((side.eye - side.target).normalize().abs_diff_eq(Vec3::X, 1e-6));
        // Camera space +X (right) on the front view is world +X.
        assert!(front.camera_to_world_direction(Vec3::X).abs_diff_eq(Vec3::X, 1e-6));
        let four = View::orbits(bounds, 4, 10.0, 0.0);
        assert_eq!(four.len(), 4);
        assert!(four[2].eye.abs_diff_eq(View::orbit(bounds, 190.0, 0.0).eye, 1e-4));
    }

    #[test]
    fn pixel_rays_go_through_the_pixel_centres() {
        let view = View::orbit(Aabb { min: Vec3::splat(-1.0), max: Vec3::ONE }, 0.0, 0.0);
        // The two middle pixels of an even-sized image straddle the view axis symmetrically.
        let (_, left) = view.pixel_ray(49, 50, 100, 100);
        let (_, right) = view.pixel_ray(50, 50, 100, 100);
        assert!((left.x + right.x).abs() < 1e-6 && left.x < 0.0);
        assert!(left.y < 0.0, "row 50 of 100 is just below the centre line");
        let (_, above) = view.pixel_ray(49, 49, 100, 100);
        assert!((above.y + left.y).abs() < 1e-6);
        let (_, top) = view.pixel_ray(50, 0, 100, 100);
        assert!(top.y > 0.0, "row 0 is the top of the image");
    }
}
