// Bump mapping (Blinn 1978): the interpolated normal perturbed by the gradient of the height field
// h(u, v) displacing the surface along it. The surface's own derivatives come from the screen-space
// derivatives of position and UV (Mikkelsen 2010, "Bump Mapping Unparametrized Surfaces on the GPU"), so
// neither tangents nor the UV scale are needed, and heights keep their object units:
//   sigma_x, sigma_y = dp/dx, dp/dy;  r1 = sigma_y x N;  r2 = N x sigma_x;  det = sigma_x . r1
//   dh/dx = grad_uv(h) . duv/dx (chain rule), likewise y
//   N' = normalize(|det| N - sign(det) (dh/dx r1 + dh/dy r2))
// The texture holds grad_uv(h) = (dh/du, dh/dv) in object units per unit UV (textures.rs).

@group(1) @binding(0) var height_gradient: texture_2d<f32>;
@group(1) @binding(1) var map_sampler: sampler;

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) @interpolate(perspective, centroid) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
};

@vertex
fn vs_main(@location(0) position: vec3<f32>, @location(1) normal: vec3<f32>, @location(2) uv: vec2<f32>) -> VertexOut {
    var out: VertexOut;
    out.clip = frame.view_projection * vec4<f32>(position, 1.0);
    out.world = position;
    out.normal = normal;
    out.uv = uv;
    return out;
}

@fragment
fn fs_main(in: VertexOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    let gradient_uv = textureSample(height_gradient, map_sampler, in.uv).xy;
    let sigma_x = dpdx(in.world);
    let sigma_y = dpdy(in.world);
    let dh_dx = dot(gradient_uv, dpdx(in.uv));
    let dh_dy = dot(gradient_uv, dpdy(in.uv));
    let n0 = normalize(select(-in.normal, in.normal, front));
    let r1 = cross(sigma_y, n0);
    let r2 = cross(n0, sigma_x);
    let det = dot(sigma_x, r1);
    let surface_gradient = sign(det) * (dh_dx * r1 + dh_dy * r2);
    let n = normalize(abs(det) * n0 - surface_gradient);
    let v = normalize(frame.eye.xyz - in.world);
    return opaque(blinn_phong(n, frame.light.xyz, v));
}
