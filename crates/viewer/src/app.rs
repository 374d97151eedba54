//! The window: winit's event loop, the wgpu surface on the renderer's own device, and one frame
//! (script events, renders of both meshes, composition, presentation, screenshots, stats).

use crate::compose::{self, Geometry};
use crate::input::Scene;
use crate::script::{Event, Script};
use crate::state::{Button, Layout, ViewState};
use crate::{STAND_IN_TRIANGLES, ViewerConfig, ViewerError, ViewerReport};
use image::RgbaImage;
use lodbake_mesh::{Aabb, Mesh, Vec3};
use lodbake_render::{
    GpuMaterial, GpuMesh, HeightMap, Material, RenderError, RenderOptions, Renderer, Shading, View,
};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::mpsc::{Receiver, TryRecvError};
use std::time::Instant;
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{Key, NamedKey};
use winit::window::{Window, WindowId};

/// Wheel pixels (touchpads) per line.
const PIXELS_PER_LINE: f64 = 40.0;

pub(crate) fn run_window(
    config: &ViewerConfig,
    scene: Scene,
    script: Script,
) -> Result<ViewerReport, ViewerError> {
    let event_loop = event_loop()?;
    let after_frames = match (config.after_frames, &config.screenshot) {
        (Some(n), _) => Some(n.max(1)),
        (None, Some(_)) => Some(script.last_frame().max(1)),
        (None, None) => None,
    };
    let state = ViewState::new(scene.lods.len(), scene.lods.first().is_some_and(|l| l.normal_map.is_some()));
    let mut app = App {
        config,
        bounds: scene.original.bounds(),
        scene,
        script,
        after_frames,
        state,
        gpu: None,
        frame: 0,
        cursor: [0.0; 2],
        cache: Cache::default(),
        last_drawn: None,
        refine: false,
        screenshot_counter: 0,
        report: ViewerReport::default(),
        error: None,
    };
    event_loop.run_app(&mut app).map_err(|e| ViewerError::Internal(format!("event loop: {e}")))?;
    match app.error {
        Some(error) => Err(error),
        None => {
            if config.stats {
                eprintln!("{}", stats_summary(&app.report));
            }
            Ok(app.report)
        }
    }
}

fn event_loop() -> Result<EventLoop<()>, ViewerError> {
    let mut builder = EventLoop::builder();
    // Tests run the window on a test thread; X11 itself does not mind.
    #[cfg(target_os = "linux")]
    winit::platform::x11::EventLoopBuilderExtX11::with_any_thread(&mut builder, true);
    builder.build().map_err(|e| {
        let display = std::env::var("DISPLAY").unwrap_or_default();
        ViewerError::Display(format!("display `{display}`: {e}"))
    })
}

/// Which mesh a panel image was rendered from.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Source {
    Original,
    StandIn,
    Lod(usize),
}

/// Everything a panel image depends on: it is rendered again only when this changes.
#[derive(Clone, Copy, Debug, PartialEq)]
struct RenderKey {
    source: Source,
    shading: Shading,
    view: View,
    light: Vec3,
    width: u32,
    height: u32,
}

#[derive(Default)]
struct Cache {
    original: Option<(RenderKey, RgbaImage)>,
    lod: Option<(RenderKey, RgbaImage)>,
    /// The heat map and FLIP mean of (original key, LOD key).
    heat_map: Option<((RenderKey, RenderKey), RgbaImage, f64)>,
    last_flip: Option<f64>,
}

struct Gpu {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    surface_config: wgpu::SurfaceConfiguration,
    renderer: Renderer,
    original: GpuMesh,
    stand_in: Option<GpuMesh>,
    /// The stand-in being simplified on another thread.
    stand_in_job: Option<Receiver<Option<Mesh>>>,
    lods: Vec<(GpuMesh, GpuMaterial)>,
    no_material: GpuMaterial,
}

struct App<'a> {
    config: &'a ViewerConfig,
    scene: Scene,
    bounds: Aabb,
    script: Script,
    after_frames: Option<u32>,
    state: ViewState,
    gpu: Option<Gpu>,
    /// Frames drawn so far.
    frame: u32,
    cursor: [f32; 2],
    cache: Cache,
    /// Camera and light of the last frame drawn: motion since then means the camera is moving.
    last_drawn: Option<(View, Vec3)>,
    /// A stand-in frame was drawn: draw again (with the original) once the motion stops.
    refine: bool,
    screenshot_counter: u32,
    report: ViewerReport,
    error: Option<ViewerError>,
}

impl ApplicationHandler for App<'_> {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.gpu.is_some() {
            return;
        }
        match self.open(event_loop) {
            Ok(gpu) => {
                self.report.adapter = gpu.renderer.adapter_name();
                gpu.window.request_redraw();
                self.gpu = Some(gpu);
            }
            Err(e) => self.fail(event_loop, e),
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(gpu) = &mut self.gpu else { return };
        let size = (gpu.surface_config.width, gpu.surface_config.height);
        let view_height = Geometry::new(size.0, size.1).view_height();
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(new) if new.width > 0 && new.height > 0 => {
                gpu.surface_config.width = new.width;
                gpu.surface_config.height = new.height;
                gpu.surface.configure(gpu.renderer.device(), &gpu.surface_config);
                gpu.window.request_redraw();
            }
            WindowEvent::KeyboardInput { event, .. } if event.state == ElementState::Pressed => {
                let name = match &event.logical_key {
                    Key::Character(text) => Some(text.to_lowercase()),
                    Key::Named(named) => named_key(*named).map(str::to_string),
                    _ => None,
                };
                if let Some(action) = name.as_deref().and_then(crate::state::Action::from_key_name) {
                    self.state.apply(action);
                    gpu.window.request_redraw();
                }
            }
            WindowEvent::MouseInput { state, button, .. } => {
                let button = match button {
                    MouseButton::Left => Button::Left,
                    MouseButton::Middle => Button::Middle,
                    MouseButton::Right => Button::Right,
                    _ => return,
                };
                match state {
                    ElementState::Pressed => self.state.press(button, self.cursor, size.0),
                    ElementState::Released => self.state.release(),
                }
                gpu.window.request_redraw();
            }
            WindowEvent::CursorMoved { position, .. } => {
                self.cursor = [position.x as f32, position.y as f32];
                self.state.pointer_moved(self.cursor, size.0, view_height);
                gpu.window.request_redraw();
            }
            WindowEvent::MouseWheel { delta, .. } => {
                let lines = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => (p.y / PIXELS_PER_LINE) as f32,
                };
                self.state.zoom(lines);
                gpu.window.request_redraw();
            }
            WindowEvent::RedrawRequested => {
                if let Err(e) = self.draw_frame(event_loop) {
                    self.fail(event_loop, e);
                }
            }
            _ => {}
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        let Some(gpu) = &self.gpu else { return };
        // A script or a frame count draws frame after frame; otherwise only on input (and once more
        // after a stand-in frame, or when the stand-in is ready).
        let scripted = self.after_frames.is_some() || self.frame < self.script.last_frame();
        if scripted || self.refine {
            event_loop.set_control_flow(ControlFlow::Poll);
            gpu.window.request_redraw();
        } else {
            event_loop.set_control_flow(ControlFlow::Wait);
        }
    }
}

/// The key names of `Action::from_key_name` for winit's named keys.
fn named_key(key: NamedKey) -> Option<&'static str> {
    Some(match key {
        NamedKey::ArrowLeft => "left",
        NamedKey::ArrowRight => "right",
        NamedKey::ArrowUp => "up",
        NamedKey::ArrowDown => "down",
        NamedKey::PageUp => "pageup",
        NamedKey::PageDown => "pagedown",
        NamedKey::Home => "home",
        NamedKey::F12 => "f12",
        NamedKey::Escape => "escape",
        _ => return None,
    })
}

impl App<'_> {
    fn fail(&mut self, event_loop: &ActiveEventLoop, error: ViewerError) {
        self.error.get_or_insert(error);
        event_loop.exit();
    }

    /// The window, its surface, the renderer on an adapter that can present to it, the uploads.
    fn open(&mut self, event_loop: &ActiveEventLoop) -> Result<Gpu, ViewerError> {
        let attributes = Window::default_attributes()
            .with_title("lodbake view")
            .with_inner_size(winit::dpi::PhysicalSize::new(self.config.width, self.config.height));
        let window =
            Arc::new(event_loop.create_window(attributes).map_err(|e| ViewerError::Display(e.to_string()))?);
        let instance = Renderer::instance();
        let surface = instance
            .create_surface(window.clone())
            .map_err(|e| ViewerError::Display(format!("window surface: {e}")))?;
        let adapter = Renderer::request_adapter(&instance, Some(&surface))?;
        let renderer = Renderer::from_adapter(&adapter)?;
        let size = window.inner_size();
        let capabilities = surface.get_capabilities(&adapter);
        // The window is filled by copying the composed image in, so the surface must take copies of
        // 8-bit RGBA or BGRA (sRGB or not: the bytes are sRGB-encoded either way).
        use wgpu::TextureFormat as F;
        let format = [F::Bgra8UnormSrgb, F::Rgba8UnormSrgb, F::Bgra8Unorm, F::Rgba8Unorm]
            .into_iter()
            .find(|f| capabilities.formats.contains(f));
        let (Some(format), true) = (format, capabilities.usages.contains(wgpu::TextureUsages::COPY_DST))
        else {
            return Err(ViewerError::Display(format!(
                "the window surface on {} takes no copies of 8-bit RGBA (formats {:?}, usages {:?})",
                renderer.adapter_name(),
                capabilities.formats,
                capabilities.usages
            )));
        };
        let mut surface_config = surface
            .get_default_config(&adapter, size.width.max(1), size.height.max(1))
            .ok_or_else(|| ViewerError::Display("the adapter cannot present to this window".into()))?;
        surface_config.format = format;
        // COPY_SRC where the surface allows it: screenshots are then read back from the window's own
        // image, so they show what the window shows (format, channel order and all).
        surface_config.usage =
            wgpu::TextureUsages::COPY_DST | (capabilities.usages & wgpu::TextureUsages::COPY_SRC);
        // Frame times are the renderer's, not the display's refresh.
        surface_config.present_mode = wgpu::PresentMode::AutoNoVsync;
        surface.configure(renderer.device(), &surface_config);

        let original = renderer.upload_mesh(&self.scene.original)?;
        let mut lods = Vec::new();
        for lod in &self.scene.lods {
            let material = Material {
                normal_map: lod.normal_map.as_ref(),
                height_map: lod.height_map.as_ref().map(|(image, min, max)| HeightMap {
                    image,
                    min: *min,
                    max: *max,
                }),
                ..Default::default()
            };
            lods.push((renderer.upload_mesh(&lod.mesh)?, renderer.upload_material(&material)?));
        }
        let no_material = renderer.upload_material(&Material::default())?;
        let simplified = |mesh: &Mesh, target: usize| {
            let options = lodbake_simplify::SimplifyOptions::default();
            // A stand-in that cannot be made is no stand-in: the original is drawn throughout.
            lodbake_simplify::simplify(mesh, lodbake_simplify::Target::Triangles(target), &options)
                .ok()
                .map(|(m, _)| m)
        };
        let (mut stand_in, mut stand_in_job) = (None, None);
        match (self.stand_in_triangles(renderer.is_software()), self.config.stand_in_triangles) {
            (None, _) => {}
            // Asked for explicitly: made before the first frame, so scripted sessions see it from the start.
            (Some(target), Some(_)) => {
                stand_in =
                    simplified(&self.scene.original, target).map(|m| renderer.upload_mesh(&m)).transpose()?
            }
            (Some(target), None) => {
                let (sender, receiver) = std::sync::mpsc::channel();
                let mesh = self.scene.original.clone();
                std::thread::spawn(move || sender.send(simplified(&mesh, target)));
                stand_in_job = Some(receiver);
            }
        }
        Ok(Gpu {
            window,
            surface,
            surface_config,
            renderer,
            original,
            stand_in,
            stand_in_job,
            lods,
            no_material,
        })
    }

    /// The stand-in's triangle budget, if the original gets one.
    fn stand_in_triangles(&self, software: bool) -> Option<usize> {
        let triangles = self.scene.original.triangle_count();
        match self.config.stand_in_triangles {
            None => (software && triangles > 2 * STAND_IN_TRIANGLES).then_some(STAND_IN_TRIANGLES),
            Some(n) => (n > 0 && triangles > n).then_some(n),
        }
    }

    fn draw_frame(&mut self, event_loop: &ActiveEventLoop) -> Result<(), ViewerError> {
        let start = Instant::now();
        self.frame += 1;
        let frame = self.frame;
        let gpu = self.gpu.as_mut().expect("frames are drawn once the window is open");
        let (width, height) = (gpu.surface_config.width, gpu.surface_config.height);
        let geometry = Geometry::new(width, height);

        // Script events of this frame, through the same state changes as the mouse and keys.
        let mut screenshots: Vec<PathBuf> = Vec::new();
        let mut quit = false;
        for event in self.script.at(frame) {
            match event {
                Event::Key(action) => self.state.apply(*action),
                Event::Press(button, at) => self.state.press(*button, *at, width),
                Event::Move(to) => self.state.pointer_moved(*to, width, geometry.view_height()),
                Event::Release(_) => self.state.release(),
                Event::Scroll(lines) => self.state.zoom(*lines),
                Event::Screenshot(path) => screenshots.push(path.clone()),
                Event::Quit => quit = true,
            }
        }
        if std::mem::take(&mut self.state.screenshot_requested) {
            self.screenshot_counter += 1;
            screenshots.push(
                self.config.screenshot_dir.join(format!("lodbake-view-{:04}.png", self.screenshot_counter)),
            );
        }
        if self.after_frames == Some(frame) {
            screenshots.extend(self.config.screenshot.clone());
            quit = true;
        }
        quit |= std::mem::take(&mut self.state.quit_requested);

        if let Some(job) = &gpu.stand_in_job {
            match job.try_recv() {
                Ok(mesh) => {
                    gpu.stand_in = mesh.map(|m| gpu.renderer.upload_mesh(&m)).transpose()?;
                    gpu.stand_in_job = None;
                }
                Err(TryRecvError::Empty) => {}
                Err(TryRecvError::Disconnected) => gpu.stand_in_job = None,
            }
        }

        let view = self.state.camera.view(self.bounds);
        let light = self.state.light_dir;
        let moving = self.last_drawn.is_some_and(|last| last != (view, light));
        // Screenshots and the heat map always see the original itself.
        let stand_in = moving && screenshots.is_empty() && !self.state.heat_map && gpu.stand_in.is_some();
        let panel_width = match self.state.layout {
            Layout::SideBySide => geometry.side_by_side()[0].1,
            Layout::Split => width,
        };
        let lod_width = match self.state.layout {
            Layout::SideBySide => geometry.side_by_side()[1].1,
            Layout::Split => width,
        };
        let view_height = geometry.view_height();
        let original_key = RenderKey {
            source: if stand_in { Source::StandIn } else { Source::Original },
            shading: self.state.original_shading(),
            view,
            light,
            width: panel_width,
            height: view_height,
        };
        let level = self.state.level.min(gpu.lods.len().saturating_sub(1));
        let lod_key = RenderKey {
            source: Source::Lod(level),
            shading: self.state.lod_shading(),
            width: lod_width,
            ..original_key
        };
        let rendered_original = self.cache.original.as_ref().is_none_or(|(k, _)| *k != original_key);
        let render_start = Instant::now();
        if rendered_original {
            let mesh = if stand_in { gpu.stand_in.as_ref().expect("checked") } else { &gpu.original };
            let image = render(&gpu.renderer, mesh, &gpu.no_material, &original_key)?;
            self.cache.original = Some((original_key, image));
        }
        if self.cache.lod.as_ref().is_none_or(|(k, _)| *k != lod_key) {
            let (mesh, material) = &gpu.lods[level];
            let image = match render(&gpu.renderer, mesh, material, &lod_key) {
                // The level lacks the map (or attribute) this mode needs: say so, draw Phong.
                Err(ViewerError::Render(RenderError::BadInput(problem))) => {
                    self.state.note = Some(problem);
                    render(&gpu.renderer, mesh, material, &RenderKey { shading: Shading::Phong, ..lod_key })?
                }
                other => other?,
            };
            self.cache.lod = Some((lod_key, image));
        }
        let (_, original_image) = self.cache.original.as_ref().expect("rendered above");
        let (_, lod_image) = self.cache.lod.as_ref().expect("rendered above");
        if self.state.heat_map
            && self.cache.heat_map.as_ref().is_none_or(|(k, _, _)| *k != (original_key, lod_key))
        {
            let comparison = if original_key.width == lod_key.width {
                lodbake_metrics::compare_images(original_image, lod_image, &Default::default()).ok()
            } else {
                // Side by side with an odd width the halves differ by a column: compare at the LOD's.
                let original = render(
                    &gpu.renderer,
                    &gpu.original,
                    &gpu.no_material,
                    &RenderKey { width: lod_width, ..original_key },
                )?;
                lodbake_metrics::compare_images(&original, lod_image, &Default::default()).ok()
            };
            self.cache.heat_map = comparison.map(|c| {
                let heat = image::DynamicImage::ImageRgb8(c.heatmap()).to_rgba8();
                ((original_key, lod_key), heat, c.metrics.flip_mean)
            });
            self.cache.last_flip = self.cache.heat_map.as_ref().map(|h| h.2);
        }
        let render_ms = render_start.elapsed().as_secs_f64() * 1e3;

        let compose_start = Instant::now();
        let mut canvas = RgbaImage::from_pixel(width, height, compose::BACKGROUND);
        let lod_shown = match (&self.cache.heat_map, self.state.heat_map) {
            (Some(((o, l), heat, _)), true) if (*o, *l) == (original_key, lod_key) => heat,
            _ => lod_image,
        };
        let (lod_left, lod_columns) = match self.state.layout {
            Layout::SideBySide => {
                let [(_, left_width), (right, right_width)] = geometry.side_by_side();
                compose::put_over_background(&mut canvas, original_image, 0, 0..left_width);
                compose::put_over_background(&mut canvas, lod_shown, right, 0..right_width);
                (right, right..width)
            }
            Layout::Split => {
                let split = (self.state.split * width as f32).round() as u32;
                compose::put_over_background(&mut canvas, original_image, 0, 0..split);
                compose::put_over_background(&mut canvas, lod_shown, 0, split..width);
                (0, split..width)
            }
        };
        if self.state.wireframe {
            let projection = view.view_projection(lod_width, view_height);
            let mesh = &self.scene.lods[level].mesh;
            compose::draw_wireframe(
                &mut canvas,
                mesh,
                projection,
                (lod_left, lod_width, view_height),
                lod_columns,
            );
        }
        if self.state.layout == Layout::Split {
            compose::draw_split_line(
                &mut canvas,
                (self.state.split * width as f32).round() as u32,
                view_height,
            );
        }
        let stand_in_triangles = gpu.stand_in.as_ref().filter(|_| stand_in).map(|m| m.triangle_count);
        let rows = status_rows(
            &self.scene,
            &self.state,
            &self.cache,
            &self.report,
            &geometry,
            level,
            stand_in_triangles,
        );
        compose::draw_status(&mut canvas, &geometry, &rows);
        let compose_ms = compose_start.elapsed().as_secs_f64() * 1e3;

        let present_start = Instant::now();
        let shown = present(gpu, &canvas, !screenshots.is_empty())?;
        let present_ms = present_start.elapsed().as_secs_f64() * 1e3;
        if !screenshots.is_empty() {
            self.report.screenshots_from_surface = shown.is_some();
        }
        for path in &screenshots {
            write_png(path, shown.as_ref().unwrap_or(&canvas))?;
            self.state.note = Some(format!("wrote {}", path.display()));
            self.report.screenshots.push(path.clone());
        }

        let total_ms = start.elapsed().as_secs_f64() * 1e3;
        self.report.frames = frame;
        self.report.frame_ms.push(total_ms);
        self.report.last_flip = self.cache.last_flip;
        if stand_in {
            self.report.stand_in_frames.push(frame);
        } else if rendered_original {
            self.report.full_frames.push(frame);
        }
        if self.config.stats {
            let drawn = match (rendered_original, stand_in) {
                (_, true) => "stand-in",
                (true, false) => "original",
                (false, false) => "cached",
            };
            eprintln!(
                "frame {frame}: {total_ms:.1} ms (render {render_ms:.1}, compose {compose_ms:.1}, present {present_ms:.1}; {drawn})"
            );
        }
        self.last_drawn = Some((view, light));
        self.refine = stand_in;
        if quit {
            event_loop.exit();
        }
        Ok(())
    }
}

/// Row 1: the two meshes; row 2: mode, toggles, FLIP, frame time and the last note.
fn status_rows(
    scene: &Scene,
    state: &ViewState,
    cache: &Cache,
    report: &ViewerReport,
    geometry: &Geometry,
    level: usize,
    stand_in_triangles: Option<usize>,
) -> [Vec<(u32, String)>; 2] {
    let original = match stand_in_triangles {
        Some(n) => format!("original {} tris (moving: {n})", scene.original.triangle_count()),
        None => format!("original {} tris", scene.original.triangle_count()),
    };
    let lod = &scene.lods[level];
    let map = match &lod.normal_map {
        Some(map) => format!("map {}x{}", map.width(), map.height()),
        None => "no map".into(),
    };
    let lod_text = format!(
        "LOD {}/{} {} tris {map} {}",
        level + 1,
        scene.lods.len(),
        lod.mesh.triangle_count(),
        lod.name
    );
    let on = |b: bool| if b { "on" } else { "off" };
    let flip = match cache.last_flip {
        Some(f) => format!("{f:.3}"),
        None => "-".into(),
    };
    let mut status = format!(
        "{} n:map {} t:tex {} w:wire {} FLIP {flip}",
        shading_name(state.lod_shading()),
        on(state.normal_map),
        on(state.textures),
        on(state.wireframe),
    );
    if let Some(last) = report.frame_ms.last() {
        status.push_str(&format!(" {last:.0}ms"));
    }
    if let Some(note) = &state.note {
        status.push_str(&format!(" | {note}"));
    }
    let half = geometry.side_by_side()[1].0;
    let pad = 4 * geometry.scale;
    [vec![(pad, original), (half + pad, lod_text)], vec![(pad, status)]]
}

fn shading_name(shading: Shading) -> &'static str {
    match shading {
        Shading::Flat => "flat",
        Shading::Gouraud => "gouraud",
        Shading::Phong => "phong",
        Shading::NormalMap => "normal-map",
        Shading::Bump => "bump",
        Shading::Pbr => "pbr",
    }
}

/// The renderer's image for `key` (its MSAA, colours and shininess are `RenderOptions::new`'s, as
/// `lodbake render`'s defaults).
fn render(
    renderer: &Renderer,
    mesh: &GpuMesh,
    material: &GpuMaterial,
    key: &RenderKey,
) -> Result<RgbaImage, ViewerError> {
    let options = RenderOptions {
        shading: key.shading,
        width: key.width,
        height: key.height,
        light_dir: key.light,
        ..RenderOptions::new(key.view)
    };
    Ok(renderer.render(mesh, material, &options)?)
}

/// Copies `canvas` into the next surface texture and presents it; with `read_back`, also returns the
/// surface texture's pixels as presented (None where the surface cannot be copied from).
fn present(gpu: &mut Gpu, canvas: &RgbaImage, read_back: bool) -> Result<Option<RgbaImage>, ViewerError> {
    let texture = match gpu.surface.get_current_texture() {
        wgpu::CurrentSurfaceTexture::Success(t) | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
        wgpu::CurrentSurfaceTexture::Timeout | wgpu::CurrentSurfaceTexture::Occluded => return Ok(None),
        wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
            // The window changed under us: configure again, show the next frame.
            gpu.surface.configure(gpu.renderer.device(), &gpu.surface_config);
            return Ok(None);
        }
        other => return Err(ViewerError::Internal(format!("window surface: {other:?}"))),
    };
    let size = texture.texture.size();
    if (size.width, size.height) != canvas.dimensions() {
        return Ok(None);
    }
    let bgra = matches!(
        texture.texture.format(),
        wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb
    );
    let bytes: Vec<u8> = if bgra {
        canvas.pixels().flat_map(|p| [p[2], p[1], p[0], p[3]]).collect()
    } else {
        canvas.as_raw().clone()
    };
    gpu.renderer.queue().write_texture(
        texture.texture.as_image_copy(),
        &bytes,
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(size.width * 4),
            rows_per_image: Some(size.height),
        },
        size,
    );
    gpu.renderer.queue().submit([]);
    let shown = match read_back && gpu.surface_config.usage.contains(wgpu::TextureUsages::COPY_SRC) {
        true => Some(gpu.renderer.read_texture(&texture.texture)?),
        false => None,
    };
    gpu.window.pre_present_notify();
    gpu.renderer.queue().present(texture);
    Ok(shown)
}

fn write_png(path: &Path, image: &RgbaImage) -> Result<(), ViewerError> {
    lodbake_io::write_atomically(path, |w| {
        image.write_to(w, image::ImageFormat::Png).map_err(std::io::Error::other)
    })
    .map_err(|e| ViewerError::BadInput(e.to_string()))
}

/// `--stats`' closing line: frame counts and times by what the frame drew.
fn stats_summary(report: &ViewerReport) -> String {
    let describe = |frames: &[u32]| {
        let mut times: Vec<f64> = frames.iter().map(|&f| report.frame_ms[f as usize - 1]).collect();
        if times.is_empty() {
            return "none".to_string();
        }
        times.sort_by(f64::total_cmp);
        let mean = times.iter().sum::<f64>() / times.len() as f64;
        format!(
            "{} frames, mean {mean:.1} ms, median {:.1} ms, max {:.1} ms",
            times.len(),
            times[times.len() / 2],
            times[times.len() - 1]
        )
    };
    let all: Vec<u32> = (1..=report.frames).collect();
    format!(
        "stats on {}: all {}; full original {}; stand-in {}",
        report.adapter,
        describe(&all),
        describe(&report.full_frames),
        describe(&report.stand_in_frames)
    )
}
