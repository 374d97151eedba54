// Gouraud shading: Blinn-Phong evaluated at the vertices with their normals, the colour interpolated.
// A vertex whose normal faces away from the eye is lit as its back side (two-sided lighting).

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(perspective, centroid) colour: vec3<f32>,
};

@vertex
fn vs_main(@location(0) position: vec3<f32>, @location(1) normal: vec3<f32>) -> VertexOut {
    var out: VertexOut;
    out.clip = frame.view_projection * vec4<f32>(position, 1.0);
    let v = normalize(frame.eye.xyz - position);
    var n = normalize(normal);
    if dot(n, v) < 0.0 {
        n = -n;
    }
    out.colour = blinn_phong(n, frame.light.xyz, v);
    return out;
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    return opaque(in.colour);
}
