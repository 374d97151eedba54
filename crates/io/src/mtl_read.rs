//! Wavefront MTL material libraries (`mtllib` of an OBJ file) as glTF metallic-roughness materials.
//!
//! Read: `newmtl`, `Kd` (base colour), `d` or `Tr` (opacity: below 1 the material blends), `map_Kd`
//! (base colour texture), `map_Bump` / `bump` / `norm` (taken as a tangent-space normal map, which is
//! what current exporters write there; `-bm S` is its scale). OBJ has no metalness: materials are
//! dielectric (metallic 0) and fully rough (roughness 1). Every other statement (Ka, Ks, Ns, illum,
//! other maps) is reported as not carried. Texture paths are relative to the MTL file.

use lodbake_scene::{AlphaMode, Material, Vec4};

/// One `newmtl` block, with its texture paths still unresolved.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct MtlMaterial {
    pub name: String,
    pub material: Material,
    /// `map_Kd`'s file, relative to the MTL file.
    pub base_color_map: Option<String>,
    /// `map_Bump`/`bump`/`norm`'s file, relative to the MTL file.
    pub normal_map: Option<String>,
}

/// Parses an MTL file's text. `dropped` receives one line per kind of statement not carried. Errors
/// are one line with the line number.
pub(crate) fn parse(text: &str, dropped: &mut Vec<String>) -> Result<Vec<MtlMaterial>, String> {
    let mut materials: Vec<MtlMaterial> = Vec::new();
    for (index, line) in text.lines().enumerate() {
        let at = |problem: String| format!("line {}: {problem}", index + 1);
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let (keyword, rest) = line.split_once(char::is_whitespace).unwrap_or((line, ""));
        let rest = rest.trim();
        if keyword == "newmtl" {
            materials.push(MtlMaterial {
                name: rest.to_string(),
                material: Material {
                    name: Some(rest.to_string()),
                    metallic_factor: 0.0,
                    roughness_factor: 1.0,
                    ..Material::default()
                },
                ..MtlMaterial::default()
            });
            continue;
        }
        let Some(current) = materials.last_mut() else {
            return Err(at(format!("`{keyword}` before any `newmtl`")));
        };
        let numbers = || -> Result<Vec<f32>, String> {
            rest.split_whitespace()
                .map(|t| t.parse::<f32>().map_err(|_| at(format!("invalid number {t:?}"))))
                .collect()
        };
        match keyword {
            "Kd" => {
                let v = numbers()?;
                let rgb = match v.as_slice() {
                    [r, g, b] => [*r, *g, *b],
                    [grey] => [*grey; 3],
                    _ => return Err(at(format!("Kd needs 3 numbers, got {}", v.len()))),
                };
                let alpha = current.material.base_color_factor.w;
                current.material.base_color_factor = Vec4::new(rgb[0], rgb[1], rgb[2], alpha);
            }
            "d" | "Tr" => {
                let v = numbers()?;
                let &[value] = v.as_slice() else {
                    return Err(at(format!("{keyword} needs one number")));
                };
                let opacity = if keyword == "d" { value } else { 1.0 - value };
                current.material.base_color_factor.w = opacity.clamp(0.0, 1.0);
                current.material.alpha_mode =
                    if opacity < 1.0 { AlphaMode::Blend } else { AlphaMode::Opaque };
            }
            "map_Kd" => current.base_color_map = Some(map_file(rest).map_err(at)?.0),
            "map_Bump" | "map_bump" | "bump" | "norm" => {
                let (file, scale) = map_file(rest).map_err(at)?;
                current.normal_map = Some(file);
                current.material.normal_scale = scale;
            }
            other => {
                let line = format!("MTL statement `{other}` is not carried");
                if !dropped.contains(&line) {
                    dropped.push(line);
                }
            }
        }
    }
    Ok(materials)
}

/// The file of a texture statement (its last token: options such as `-bm 0.5` or `-s 1 1 1` come
/// first) and the bump multiplier `-bm` (1 when absent).
fn map_file(rest: &str) -> Result<(String, f32), String> {
    let tokens: Vec<&str> = rest.split_whitespace().collect();
    let file = tokens.last().ok_or("a texture statement without a file name")?;
    let scale = match tokens.iter().position(|&t| t == "-bm") {
        Some(i) => {
            let value = tokens.get(i + 1).ok_or("-bm without a value")?;
            value.parse().map_err(|_| format!("invalid -bm value {value:?}"))?
        }
        None => 1.0,
    };
    Ok((file.to_string(), scale))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colours_opacity_and_maps_are_read() {
        let text = "# two\nnewmtl red\nKd 1 0 0\nNs 10\nd 0.25\nmap_Kd tex/red.png\n\nnewmtl bumpy\nKd 0.5\nbump -bm 0.5 n.png\nTr 0\n";
        let mut dropped = Vec::new();
        let m = parse(text, &mut dropped).unwrap();
        assert_eq!(m.len(), 2);
        assert_eq!(m[0].material.base_color_factor, Vec4::new(1.0, 0.0, 0.0, 0.25));
        assert_eq!(m[0].material.alpha_mode, AlphaMode::Blend);
        assert_eq!(m[0].base_color_map.as_deref(), Some("tex/red.png"));
        assert_eq!(m[1].material.base_color_factor, Vec4::new(0.5, 0.5, 0.5, 1.0));
        assert_eq!((m[1].normal_map.as_deref(), m[1].material.normal_scale), (Some("n.png"), 0.5));
        assert_eq!(m[1].material.alpha_mode, AlphaMode::Opaque);
        assert_eq!((m[1].material.metallic_factor, m[1].material.roughness_factor), (0.0, 1.0));
        assert_eq!(dropped, vec!["MTL statement `Ns` is not carried"]);
        assert_eq!(parse("Kd 1 1 1\n", &mut dropped).unwrap_err(), "line 1: `Kd` before any `newmtl`");
    }
}
