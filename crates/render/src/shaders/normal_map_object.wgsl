// Object-space normal mapping: the map stores the object-space normal itself (rgb = n * 0.5 + 0.5), so
// no tangent frame is involved; the world is the object space (no model matrix).

@group(1) @binding(0) var normal_map: texture_2d<f32>;
@group(1) @binding(1) var map_sampler: sampler;

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(perspective, centroid) world: vec3<f32>,
    @location(1) @interpolate(perspective, centroid) uv: vec2<f32>,
};

@vertex
fn vs_main(@location(0) position: vec3<f32>, @location(2) uv: vec2<f32>) -> VertexOut {
    var out: VertexOut;
    out.clip = frame.view_projection * vec4<f32>(position, 1.0);
    out.world = position;
    out.uv = uv;
    return out;
}

@fragment
fn fs_main(in: VertexOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    let n = normalize(textureSample(normal_map, map_sampler, in.uv).xyz * 2.0 - 1.0);
    let v = normalize(frame.eye.xyz - in.world);
    return opaque(blinn_phong(select(-n, n, front), frame.light.xyz, v));
}
