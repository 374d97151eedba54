// Flat shading: one normal for the whole triangle. It is the triangle's geometric normal, taken from the
// screen-space derivatives of the interpolated position (constant over a planar triangle), not the first
// vertex's normal: a smooth mesh's vertex normals would make the facets inconsistent, and meshes without
// normals render too. cross(dpdy, dpdx) faces the viewer whatever the winding, so back faces are lit as
// seen (two-sided lighting). The eye direction is still per fragment, like in every mode.

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
};

@vertex
fn vs_main(@location(0) position: vec3<f32>) -> VertexOut {
    var out: VertexOut;
    out.clip = frame.view_projection * vec4<f32>(position, 1.0);
    out.world = position;
    return out;
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    let n = normalize(cross(dpdy(in.world), dpdx(in.world)));
    let v = normalize(frame.eye.xyz - in.world);
    return opaque(blinn_phong(n, frame.light.xyz, v));
}
