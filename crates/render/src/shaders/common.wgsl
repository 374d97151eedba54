// Shared by every shading mode: the per-frame uniforms and the Blinn-Phong lighting model
// (the GPU twin of lighting.rs). All vectors in world space unless named *_ts (tangent space).
// Varyings that are lit are interpolated at the centroid of the covered MSAA samples: at the pixel
// centre, an edge pixel would extrapolate them beyond its triangle. Varyings whose screen-space
// derivatives are taken (flat's and bump's world position, bump's UV) stay at the centre, where the
// derivatives are exact.

struct Frame {
    // World to clip space.
    view_projection: mat4x4<f32>,
    // xyz: camera position.
    eye: vec4<f32>,
    // xyz: unit direction towards the (directional) light.
    light: vec4<f32>,
    // rgb: diffuse albedo, linear.
    albedo: vec4<f32>,
    // rgb: ambient light as a fraction of the albedo.
    ambient: vec4<f32>,
    // rgb: specular reflectance; w: shininess exponent.
    specular: vec4<f32>,
};

@group(0) @binding(0) var<uniform> frame: Frame;

// ambient * albedo + albedo * max(n.l, 0) + specular * max(n.h, 0)^shininess, highlight only where n.l > 0.
// n, l, v: unit normal, direction to the light, direction to the eye. Linear RGB.
fn blinn_phong(n: vec3<f32>, l: vec3<f32>, v: vec3<f32>) -> vec3<f32> {
    let diffuse = max(dot(n, l), 0.0);
    var highlight = 0.0;
    if diffuse > 0.0 {
        highlight = pow(max(dot(n, normalize(l + v)), 0.0), frame.specular.w);
    }
    return frame.ambient.rgb * frame.albedo.rgb + frame.albedo.rgb * diffuse + frame.specular.rgb * highlight;
}

// Alpha 1 marks the foreground: the background is cleared to alpha 0.
fn opaque(linear: vec3<f32>) -> vec4<f32> {
    return vec4<f32>(linear, 1.0);
}
