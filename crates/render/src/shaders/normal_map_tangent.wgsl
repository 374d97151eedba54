// Tangent-space normal mapping, the efficient variant: the vertex shader moves the light and eye directions
// into each vertex's tangent frame (T, B, N), the rasteriser interpolates them, and the fragment shader lights
// the normal read from the map without any per-fragment matrix.
// Frame (docs/CONVENTIONS.md): T along +u, B = w * cross(N, T) towards the top of the image (decreasing
// glTF v, green = +Y), N the vertex normal; texel rgb = n * 0.5 + 0.5.

@group(1) @binding(0) var normal_map: texture_2d<f32>;
@group(1) @binding(1) var map_sampler: sampler;

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(perspective, centroid) uv: vec2<f32>,
    // Unnormalised on purpose: both are linear in the position over a planar triangle with a constant
    // frame, so interpolating them is exact there; the fragment shader normalises.
    @location(1) @interpolate(perspective, centroid) light_ts: vec3<f32>,
    @location(2) @interpolate(perspective, centroid) eye_ts: vec3<f32>,
};

@vertex
fn vs_main(
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) tangent: vec4<f32>,
) -> VertexOut {
    let n = normalize(normal);
    // Gram-Schmidt: the stored tangent is orthogonal to N already in a well-formed mesh; this keeps the
    // frame orthonormal after the mesh's own rounding.
    let t = normalize(tangent.xyz - n * dot(n, tangent.xyz));
    let b = tangent.w * cross(n, t);
    // The rows of the world-to-tangent matrix are T, B, N.
    let to_tangent = transpose(mat3x3<f32>(t, b, n));
    var out: VertexOut;
    out.clip = frame.view_projection * vec4<f32>(position, 1.0);
    out.uv = uv;
    out.light_ts = to_tangent * frame.light.xyz;
    out.eye_ts = to_tangent * (frame.eye.xyz - position);
    return out;
}

@fragment
fn fs_main(in: VertexOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    let n = normalize(textureSample(normal_map, map_sampler, in.uv).xyz * 2.0 - 1.0);
    return opaque(blinn_phong(select(-n, n, front), normalize(in.light_ts), normalize(in.eye_ts)));
}
