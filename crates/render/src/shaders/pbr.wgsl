// glTF 2.0 metallic-roughness shading (the specification's appendix B), lit by the frame's directional light
// and a constant ambient; no image-based lighting. Per fragment:
//   base     = baseColorFactor * baseColorTexture (sRGB decoded by the texture format) * COLOR_0
//   metallic = metallicFactor * texture.b,  roughness = roughnessFactor * texture.g,  alpha = roughness^2
//   c_diff   = mix(base.rgb, 0, metallic),  F0 = mix(0.04, base.rgb, metallic)
//   F        = F0 + (1 - F0) (1 - |V.H|)^5                                        (Schlick)
//   D        = alpha^2 X(N.H) / (pi ((N.H)^2 (alpha^2 - 1) + 1)^2)                 (Trowbridge-Reitz)
//   Vis      = X(H.L) / (|N.L| + sqrt(alpha^2 + (1 - alpha^2)(N.L)^2))
//            * X(H.V) / (|N.V| + sqrt(alpha^2 + (1 - alpha^2)(N.V)^2))            (separable Smith-GGX)
//   f        = (1 - F) c_diff / pi + F D Vis
//   colour   = pi * f * max(N.L, 0)                      (the light's irradiance is pi: see lighting.rs)
//            + ambient * (c_diff + F0) * occlusion       (a uniform environment, crudely integrated)
//            + emissiveFactor * emissiveTexture
// World space is the draw's transform applied to the mesh; back faces (drawn only for double-sided
// materials) are lit with the normal reversed.

const PI: f32 = 3.141592653589793;

// One texture's use: uv' = (row0.xyz . (u, v, 1), row1.xyz . (u, v, 1)), row0.w: the UV set (0 or 1).
struct TextureSlot {
    row0: vec4<f32>,
    row1: vec4<f32>,
};

struct Material {
    // Linear RGBA.
    base_colour: vec4<f32>,
    // rgb: linear emission.
    emissive: vec4<f32>,
    // x: metallic factor, y: roughness factor, z: normal scale, w: occlusion strength.
    factors: vec4<f32>,
    // x: 0 opaque, 1 mask, 2 blend; y: alpha cutoff; z: 1 if there is a normal texture.
    alpha: vec4<f32>,
    // Base colour, metallic-roughness, normal, occlusion, emissive.
    slots: array<TextureSlot, 5>,
};

struct Draw {
    // Object to world.
    model: mat4x4<f32>,
    // Its inverse transpose (columns 0..2), for normals.
    normal_matrix: mat4x4<f32>,
    // x: 1 if the mesh has normals (else flat normals), y: sign of the model's determinant.
    flags: vec4<f32>,
};

@group(1) @binding(0) var<uniform> material: Material;
@group(1) @binding(1) var base_colour_texture: texture_2d<f32>;
@group(1) @binding(2) var metallic_roughness_texture: texture_2d<f32>;
@group(1) @binding(3) var normal_texture: texture_2d<f32>;
@group(1) @binding(4) var occlusion_texture: texture_2d<f32>;
@group(1) @binding(5) var emissive_texture: texture_2d<f32>;
@group(1) @binding(6) var base_colour_sampler: sampler;
@group(1) @binding(7) var metallic_roughness_sampler: sampler;
@group(1) @binding(8) var normal_sampler: sampler;
@group(1) @binding(9) var occlusion_sampler: sampler;
@group(1) @binding(10) var emissive_sampler: sampler;
@group(2) @binding(0) var<uniform> draw: Draw;

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    // At the pixel centre: its screen-space derivatives give the flat normal.
    @location(0) world: vec3<f32>,
    @location(1) @interpolate(perspective, centroid) normal: vec3<f32>,
    @location(2) @interpolate(perspective, centroid) tangent: vec4<f32>,
    @location(3) @interpolate(perspective, centroid) uv0: vec2<f32>,
    @location(4) @interpolate(perspective, centroid) uv1: vec2<f32>,
    @location(5) @interpolate(perspective, centroid) colour: vec4<f32>,
};

@vertex
fn vs_main(
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv0: vec2<f32>,
    @location(3) tangent: vec4<f32>,
    @location(4) uv1: vec2<f32>,
    @location(5) colour: vec4<f32>,
) -> VertexOut {
    let world = draw.model * vec4<f32>(position, 1.0);
    var out: VertexOut;
    out.clip = frame.view_projection * world;
    out.world = world.xyz;
    out.normal = mat3x3<f32>(draw.normal_matrix[0].xyz, draw.normal_matrix[1].xyz, draw.normal_matrix[2].xyz) * normal;
    // A mirroring transform reverses cross(N, T): the handedness compensates.
    let model3 = mat3x3<f32>(draw.model[0].xyz, draw.model[1].xyz, draw.model[2].xyz);
    out.tangent = vec4<f32>(model3 * tangent.xyz, tangent.w * draw.flags.y);
    out.uv0 = uv0;
    out.uv1 = uv1;
    out.colour = colour;
    return out;
}

fn slot_uv(slot: TextureSlot, uv0: vec2<f32>, uv1: vec2<f32>) -> vec2<f32> {
    let uv = vec3<f32>(select(uv0, uv1, slot.row0.w > 0.5), 1.0);
    return vec2<f32>(dot(slot.row0.xyz, uv), dot(slot.row1.xyz, uv));
}

// Appendix B's separable Smith-GGX term for one direction, with |N.X| = n_x.
fn smith_ggx_half(n_x: f32, a2: f32) -> f32 {
    return 1.0 / (n_x + sqrt(a2 + (1.0 - a2) * n_x * n_x));
}

@fragment
fn fs_main(in: VertexOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    // Every texture is sampled here, in uniform control flow (their implicit derivatives need it).
    let base_texel = textureSample(base_colour_texture, base_colour_sampler, slot_uv(material.slots[0], in.uv0, in.uv1));
    let mr_texel = textureSample(metallic_roughness_texture, metallic_roughness_sampler, slot_uv(material.slots[1], in.uv0, in.uv1));
    let normal_texel = textureSample(normal_texture, normal_sampler, slot_uv(material.slots[2], in.uv0, in.uv1));
    let occlusion_texel = textureSample(occlusion_texture, occlusion_sampler, slot_uv(material.slots[3], in.uv0, in.uv1));
    let emissive_texel = textureSample(emissive_texture, emissive_sampler, slot_uv(material.slots[4], in.uv0, in.uv1));
    // Facing the viewer whatever the winding; turned to the front side's orientation below.
    let towards_viewer = normalize(cross(dpdy(in.world), dpdx(in.world)));

    let base = material.base_colour * base_texel * in.colour;
    var alpha = 1.0;
    if material.alpha.x == 1.0 && base.a < material.alpha.y {
        discard;
    }
    if material.alpha.x == 2.0 {
        alpha = base.a;
    }

    // The front side's normal (flat when the mesh has none), then the normal map in its tangent frame.
    var n = select(-towards_viewer, towards_viewer, front);
    if draw.flags.x > 0.5 {
        n = normalize(in.normal);
    }
    if material.alpha.z > 0.5 {
        let t = normalize(in.tangent.xyz - n * dot(n, in.tangent.xyz));
        let b = select(1.0, -1.0, in.tangent.w < 0.0) * cross(n, t);
        let scale = material.factors.z;
        let n_ts = normalize((normal_texel.xyz * 2.0 - 1.0) * vec3<f32>(scale, scale, 1.0));
        n = normalize(n_ts.x * t + n_ts.y * b + n_ts.z * n);
    }
    n = select(-n, n, front);

    let metallic = clamp(material.factors.x * mr_texel.b, 0.0, 1.0);
    let roughness = clamp(material.factors.y * mr_texel.g, 0.0, 1.0);
    // A floor on alpha keeps D finite for a perfect mirror (roughness 0).
    let a = max(roughness * roughness, 1e-3);
    let a2 = a * a;
    let c_diff = mix(base.rgb, vec3<f32>(0.0), metallic);
    let f0 = mix(vec3<f32>(0.04), base.rgb, metallic);

    let l = frame.light.xyz;
    let v = normalize(frame.eye.xyz - in.world);
    let n_l = dot(n, l);
    var direct = vec3<f32>(0.0);
    if n_l > 0.0 {
        let h = normalize(l + v);
        let n_h = dot(n, h);
        let fresnel = f0 + (1.0 - f0) * pow(1.0 - abs(dot(v, h)), 5.0);
        let d_denominator = n_h * n_h * (a2 - 1.0) + 1.0;
        let distribution = select(0.0, a2 / (PI * d_denominator * d_denominator), n_h > 0.0);
        let visibility = smith_ggx_half(n_l, a2) * smith_ggx_half(abs(dot(n, v)), a2);
        let f = (1.0 - fresnel) * c_diff / PI + fresnel * distribution * visibility;
        direct = PI * f * n_l;
    }
    let occlusion = 1.0 + material.factors.w * (occlusion_texel.r - 1.0);
    let ambient = frame.ambient.rgb * (c_diff + f0) * occlusion;
    let emitted = material.emissive.rgb * emissive_texel.rgb;
    return vec4<f32>(direct + ambient + emitted, alpha);
}
