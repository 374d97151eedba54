//! What the viewer shows and how input changes it: the camera, the light, the shading mode and the
//! toggles. Pure state, no window: the mouse, the keyboard and `--script` all end up here.

use glam::{Quat, Vec2};
use lodbake_mesh::{Aabb, Vec3};
use lodbake_render::{Shading, View};

/// Degrees the camera (or the light) turns per pixel dragged: a 180-pixel drag turns 90 degrees.
pub const DEGREES_PER_PIXEL: f32 = 0.5;
/// Degrees one arrow-key press orbits.
pub const DEGREES_PER_KEY: f32 = 15.0;
/// Distance factor of one wheel line or one +/- key press (zooming in divides the distance by it).
pub const ZOOM_PER_STEP: f32 = 1.1;
/// Initial orbit angles, degrees: those of `lodbake render`'s defaults, so both start alike.
pub const START_AZIMUTH_DEG: f32 = 30.0;
pub const START_ELEVATION_DEG: f32 = 20.0;
/// The light's initial direction in camera space: `lodbake render`'s default.
pub const START_LIGHT: Vec3 = Vec3::new(-0.4, 0.5, 1.0);
/// How close (pixels) to the split line a left press must be to drag the line instead of orbiting.
const SPLIT_GRAB_PX: f32 = 6.0;

/// A mouse button.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Button {
    Left,
    Middle,
    Right,
}

impl Button {
    pub(crate) fn from_name(name: &str) -> Option<Button> {
        match name {
            "left" => Some(Button::Left),
            "middle" => Some(Button::Middle),
            "right" => Some(Button::Right),
            _ => None,
        }
    }
}

/// What a key does. [`Action::from_key_name`] is the key table of the crate docs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Action {
    /// The LOD's shading mode (the original is drawn flat, Gouraud or Phong alike, and Phong for the
    /// two map modes: its own geometry is its detail).
    Shading(Shading),
    ToggleNormalMap,
    ToggleTextures,
    ToggleWireframe,
    ToggleHeatMap,
    ToggleLayout,
    /// +1 coarser level, -1 finer.
    Level(i32),
    /// Orbit by (azimuth, elevation) degrees.
    Orbit(f32, f32),
    /// Zoom steps, positive towards the object.
    Zoom(f32),
    FrameAll,
    Screenshot,
    Quit,
}

impl Action {
    /// The action of a key name, as winit's logical keys are named (lower case) and as scripts spell them.
    pub(crate) fn from_key_name(name: &str) -> Option<Action> {
        Some(match name {
            "1" => Action::Shading(Shading::Flat),
            "2" => Action::Shading(Shading::Gouraud),
            "3" => Action::Shading(Shading::Phong),
            "4" => Action::Shading(Shading::NormalMap),
            "5" => Action::Shading(Shading::Bump),
            "n" => Action::ToggleNormalMap,
            "t" => Action::ToggleTextures,
            "w" => Action::ToggleWireframe,
            "f" => Action::ToggleHeatMap,
            "s" => Action::ToggleLayout,
            "pageup" | "]" => Action::Level(-1),
            "pagedown" | "[" => Action::Level(1),
            "left" => Action::Orbit(-DEGREES_PER_KEY, 0.0),
            "right" => Action::Orbit(DEGREES_PER_KEY, 0.0),
            "up" => Action::Orbit(0.0, DEGREES_PER_KEY),
            "down" => Action::Orbit(0.0, -DEGREES_PER_KEY),
            "+" | "=" => Action::Zoom(1.0),
            "-" => Action::Zoom(-1.0),
            "a" | "home" => Action::FrameAll,
            "p" | "f12" => Action::Screenshot,
            "q" | "escape" => Action::Quit,
            _ => return None,
        })
    }
}

/// How the two meshes share the window.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// Original on the left half, LOD on the right, cameras linked.
    SideBySide,
    /// One view: the original left of the split line, the LOD right of it.
    Split,
}

/// The orbit camera: `View::orbit` of the original's box, then zoomed and panned.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub azimuth_deg: f32,
    pub elevation_deg: f32,
    /// Eye distance as a factor on the framing distance (1 = the whole object in view; < 1 closer).
    pub distance: f32,
    /// Target offset in camera-space (right, up), in units of the bounding sphere's radius.
    pub pan: Vec2,
}

impl Camera {
    pub fn framed() -> Camera {
        Camera {
            azimuth_deg: START_AZIMUTH_DEG,
            elevation_deg: START_ELEVATION_DEG,
            distance: 1.0,
            pan: Vec2::ZERO,
        }
    }

    /// The camera looking at `bounds`; at distance 1 without pan it is exactly `View::orbit`.
    pub fn view(&self, bounds: Aabb) -> View {
        let base = View::orbit(bounds, self.azimuth_deg, self.elevation_deg);
        if self.distance == 1.0 && self.pan == Vec2::ZERO {
            return base;
        }
        let radius = (0.5 * bounds.diagonal()).max(f32::MIN_POSITIVE);
        let shift = radius
            * (self.pan.x * base.camera_to_world_direction(Vec3::X)
                + self.pan.y * base.camera_to_world_direction(Vec3::Y));
        let offset = (base.eye - base.target) * self.distance;
        let distance = offset.length();
        View {
            eye: base.target + shift + offset,
            target: base.target + shift,
            // Close up the near plane moves in, never to 0 (depth precision).
            near: ((distance - radius) * 0.5).max(distance * 0.01),
            far: (distance + radius) * 1.5,
            ..base
        }
    }
}

/// What a mouse drag in progress does.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Drag {
    Orbit,
    Pan,
    Light,
    Split,
}

/// Everything the frame depends on besides the meshes.
#[derive(Clone, Debug, PartialEq)]
pub struct ViewState {
    pub camera: Camera,
    /// Direction towards the light in camera space (see `RenderOptions::light_dir`), unit.
    pub light_dir: Vec3,
    /// The LOD's shading mode.
    pub shading: Shading,
    /// Whether the LOD's normal map is used (off: normal-map mode draws Phong).
    pub normal_map: bool,
    /// Whether any of the LOD's textures is used (off: both map modes draw Phong).
    pub textures: bool,
    pub wireframe: bool,
    /// Whether the LOD panel shows the FLIP heat map against the original instead of the LOD.
    pub heat_map: bool,
    pub layout: Layout,
    /// Split line position as a fraction of the window width, in [0, 1].
    pub split: f32,
    /// Index into the LOD levels.
    pub level: usize,
    pub levels: usize,
    /// Set by a key whose effect needs the window (screenshot) or by a quit key; taken by the app.
    pub screenshot_requested: bool,
    pub quit_requested: bool,
    /// A one-off note for the status line (a mode the LOD cannot show, a screenshot written).
    pub note: Option<String>,
    drag: Option<(Drag, [f32; 2])>,
}

impl ViewState {
    /// The start: framed, `lodbake render`'s light, normal-map shading when the finest level has a
    /// normal map (else Phong), side by side.
    pub fn new(levels: usize, has_normal_map: bool) -> ViewState {
        ViewState {
            camera: Camera::framed(),
            light_dir: START_LIGHT.normalize(),
            shading: if has_normal_map { Shading::NormalMap } else { Shading::Phong },
            normal_map: true,
            textures: true,
            wireframe: false,
            heat_map: false,
            layout: Layout::SideBySide,
            split: 0.5,
            level: 0,
            levels,
            screenshot_requested: false,
            quit_requested: false,
            note: None,
            drag: None,
        }
    }

    /// The mode the LOD is drawn with after the toggles (maps off fall back to Phong).
    pub fn lod_shading(&self) -> Shading {
        match self.shading {
            Shading::NormalMap if !(self.normal_map && self.textures) => Shading::Phong,
            Shading::Bump if !self.textures => Shading::Phong,
            other => other,
        }
    }

    /// The mode the original is drawn with: the LOD's, except that the map modes draw Phong.
    pub fn original_shading(&self) -> Shading {
        match self.shading {
            Shading::NormalMap | Shading::Bump => Shading::Phong,
            other => other,
        }
    }

    pub fn apply(&mut self, action: Action) {
        match action {
            Action::Shading(shading) => self.shading = shading,
            Action::ToggleNormalMap => self.normal_map = !self.normal_map,
            Action::ToggleTextures => self.textures = !self.textures,
            Action::ToggleWireframe => self.wireframe = !self.wireframe,
            Action::ToggleHeatMap => self.heat_map = !self.heat_map,
            Action::ToggleLayout => {
                self.layout = match self.layout {
                    Layout::SideBySide => Layout::Split,
                    Layout::Split => Layout::SideBySide,
                }
            }
            Action::Level(step) => {
                let last = self.levels.saturating_sub(1) as i64;
                self.level = (self.level as i64 + step as i64).clamp(0, last) as usize;
            }
            Action::Orbit(azimuth, elevation) => self.orbit(azimuth, elevation),
            Action::Zoom(steps) => self.zoom(steps),
            Action::FrameAll => {
                self.camera.distance = 1.0;
                self.camera.pan = Vec2::ZERO;
            }
            Action::Screenshot => self.screenshot_requested = true,
            Action::Quit => self.quit_requested = true,
        }
    }

    fn orbit(&mut self, azimuth: f32, elevation: f32) {
        // Not wrapped to [0, 360): View::orbit of the sum is then exactly that of the same angles typed in.
        self.camera.azimuth_deg += azimuth;
        self.camera.elevation_deg = (self.camera.elevation_deg + elevation).clamp(-89.0, 89.0);
    }

    /// `steps` wheel lines or +/- presses; positive moves closer.
    pub fn zoom(&mut self, steps: f32) {
        self.camera.distance = (self.camera.distance * ZOOM_PER_STEP.powf(-steps)).clamp(0.05, 20.0);
    }

    /// A button went down at `at` (window pixels) in a window `width` wide: left orbits (or moves the
    /// split line when pressed on it), middle pans, right moves the light.
    pub fn press(&mut self, button: Button, at: [f32; 2], width: u32) {
        let kind = match button {
            Button::Left
                if self.layout == Layout::Split
                    && (at[0] - self.split * width as f32).abs() <= SPLIT_GRAB_PX =>
            {
                Drag::Split
            }
            Button::Left => Drag::Orbit,
            Button::Middle => Drag::Pan,
            Button::Right => Drag::Light,
        };
        self.drag = Some((kind, at));
    }

    /// The pointer moved to `to` in a `width` x `height` view area; without a button held nothing
    /// changes.
    pub fn pointer_moved(&mut self, to: [f32; 2], width: u32, height: u32) {
        let Some((kind, from)) = self.drag else { return };
        let (dx, dy) = (to[0] - from[0], to[1] - from[1]);
        match kind {
            // Dragging right turns the object to the right: the camera goes the other way round.
            Drag::Orbit => self.orbit(-dx * DEGREES_PER_PIXEL, dy * DEGREES_PER_PIXEL),
            Drag::Pan => {
                // One view height of drag moves the target by the framed sphere's diameter.
                let per_pixel = 2.0 * self.camera.distance / height.max(1) as f32;
                self.camera.pan += Vec2::new(-dx, dy) * per_pixel;
            }
            Drag::Light => {
                // Right drags the light right (about camera +Y), up drags it up (about camera +X).
                let turn = Quat::from_rotation_y((dx * DEGREES_PER_PIXEL).to_radians())
                    * Quat::from_rotation_x((dy * DEGREES_PER_PIXEL).to_radians());
                self.light_dir = (turn * self.light_dir).normalize();
            }
            Drag::Split => self.split = (to[0] / width.max(1) as f32).clamp(0.0, 1.0),
        }
        self.drag = Some((kind, to));
    }

    pub fn release(&mut self) {
        self.drag = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_box() -> Aabb {
        Aabb { min: Vec3::splat(-1.0), max: Vec3::ONE }
    }

    #[test]
    fn a_180_pixel_drag_orbits_90_degrees_and_the_framed_camera_is_render_s() {
        let mut state = ViewState::new(1, true);
        assert_eq!(state.camera.view(unit_box()), View::orbit(unit_box(), 30.0, 20.0));
        state.press(Button::Left, [100.0, 300.0], 1280);
        for x in [160.0, 220.0, 280.0] {
            state.pointer_moved([x, 300.0], 1280, 700);
        }
        state.release();
        state.pointer_moved([900.0, 100.0], 1280, 700);
        assert_eq!(state.camera.azimuth_deg, -60.0);
        assert_eq!(state.camera.elevation_deg, 20.0);
        assert_eq!(state.camera.view(unit_box()), View::orbit(unit_box(), -60.0, 20.0));
    }

    #[test]
    fn light_drag_turns_the_light_about_the_camera_axes() {
        let mut state = ViewState::new(1, true);
        state.light_dir = Vec3::Z;
        state.press(Button::Right, [0.0, 0.0], 100);
        state.pointer_moved([180.0, 0.0], 100, 100);
        assert!(state.light_dir.abs_diff_eq(Vec3::X, 1e-6), "{}", state.light_dir);
        state.light_dir = Vec3::Z;
        state.pointer_moved([180.0, -60.0], 100, 100);
        // 30 degrees up.
        assert!(
            state.light_dir.abs_diff_eq(Vec3::new(0.0, 0.5, 0.75f32.sqrt()), 1e-6),
            "{}",
            state.light_dir
        );
    }

    #[test]
    fn zoom_and_pan_move_the_camera_and_frame_all_restores_it() {
        let mut state = ViewState::new(1, false);
        let framed = state.camera.view(unit_box());
        state.apply(Action::Zoom(2.0));
        let near = state.camera.view(unit_box());
        let ratio = (near.eye - near.target).length() / (framed.eye - framed.target).length();
        assert!((ratio - 1.0 / 1.21).abs() < 1e-5, "{ratio}");
        state.press(Button::Middle, [0.0, 0.0], 100);
        state.pointer_moved([0.0, 50.0], 100, 100);
        let panned = state.camera.view(unit_box());
        // Dragging down pulls the object down with the mouse: the camera looks higher (camera +Y), by
        // half a view height of drag = the framed sphere's radius.
        let up = framed.camera_to_world_direction(Vec3::Y);
        let shift = panned.target - framed.target;
        assert!(shift.normalize().abs_diff_eq(up, 1e-5), "{shift}");
        assert!((shift.length() - 3f32.sqrt() / 1.21).abs() < 1e-4, "{shift}");
        state.apply(Action::FrameAll);
        assert_eq!(state.camera.view(unit_box()), framed);
    }

    #[test]
    fn toggles_and_levels() {
        let mut state = ViewState::new(3, true);
        assert_eq!(state.lod_shading(), Shading::NormalMap);
        assert_eq!(state.original_shading(), Shading::Phong);
        state.apply(Action::ToggleNormalMap);
        assert_eq!(state.lod_shading(), Shading::Phong);
        state.apply(Action::Shading(Shading::Bump));
        assert_eq!(state.lod_shading(), Shading::Bump);
        state.apply(Action::ToggleTextures);
        assert_eq!(state.lod_shading(), Shading::Phong);
        state.apply(Action::Shading(Shading::Flat));
        assert_eq!((state.lod_shading(), state.original_shading()), (Shading::Flat, Shading::Flat));
        state.apply(Action::Level(1));
        state.apply(Action::Level(5));
        assert_eq!(state.level, 2);
        state.apply(Action::Level(-1));
        assert_eq!(state.level, 1);
        // On the split line a left drag moves it.
        state.apply(Action::ToggleLayout);
        state.press(Button::Left, [203.0, 10.0], 400);
        state.pointer_moved([300.0, 10.0], 400, 300);
        assert_eq!(state.split, 0.75);
        assert_eq!(state.camera, Camera::framed());
    }
}
