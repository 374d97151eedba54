//! The rows of `lodbake sweep` and their CSV: one row per (triangle target, map size), the scores of the
//! simplified mesh without and with its normal map, averaged over the views.

use serde::Serialize;

/// One sweep point. The `without_map` scores depend only on the triangle target; they are repeated on
/// each map size's row so that every row stands alone.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SweepRow {
    pub target_triangles: usize,
    pub triangles: usize,
    pub map_size_px: u32,
    pub flip_without_map: f64,
    pub flip_with_map: f64,
    pub ssim_without_map: f64,
    pub ssim_with_map: f64,
    pub psnr_db_without_map: f64,
    pub psnr_db_with_map: f64,
    /// The bake of this row's map, without the input's BVH: the sweep builds that once for every row.
    pub bake_seconds: f64,
}

const HEADER: &str = "target_triangles,triangles,map_size_px,flip_without_map,flip_with_map,ssim_without_map,\
ssim_with_map,psnr_db_without_map,psnr_db_with_map,bake_seconds";

/// The CSV text: a header line, then one line per row; scores with 6 decimals, seconds with 3.
pub fn to_csv(rows: &[SweepRow]) -> String {
    let mut csv = format!("{HEADER}\n");
    for r in rows {
        csv += &format!(
            "{},{},{},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.3}\n",
            r.target_triangles,
            r.triangles,
            r.map_size_px,
            r.flip_without_map,
            r.flip_with_map,
            r.ssim_without_map,
            r.ssim_with_map,
            r.psnr_db_without_map,
            r.psnr_db_with_map,
            r.bake_seconds
        );
    }
    csv
}

/// Parses a comma-separated list of positive integers ("100,250,500"), for `--targets` and `--sizes`.
pub fn parse_list(text: &str) -> Result<Vec<u32>, String> {
    let values: Result<Vec<u32>, String> = text
        .split(',')
        .map(|item| match item.trim().parse::<u32>() {
            Ok(v) if v > 0 => Ok(v),
            _ => Err(format!("`{}` in `{text}` is not a positive integer", item.trim())),
        })
        .collect();
    let mut values = values?;
    values.sort_unstable();
    values.dedup();
    Ok(values)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_has_a_header_and_one_line_per_row_with_every_column() {
        let row = SweepRow {
            target_triangles: 500,
            triangles: 498,
            map_size_px: 1024,
            flip_without_map: 0.25,
            flip_with_map: 0.1,
            ssim_without_map: 0.8,
            ssim_with_map: 0.9,
            psnr_db_without_map: 20.0,
            psnr_db_with_map: 25.5,
            bake_seconds: 1.23456,
        };
        let csv = to_csv(&[row.clone(), SweepRow { map_size_px: 2048, ..row }]);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines.len(), 3);
        assert_eq!(lines[0].split(',').count(), lines[1].split(',').count());
        assert_eq!(lines[1], "500,498,1024,0.250000,0.100000,0.800000,0.900000,20.000000,25.500000,1.235");
        assert!(lines[2].starts_with("500,498,2048,"));
    }

    #[test]
    fn lists_are_sorted_deduplicated_and_checked() {
        assert_eq!(parse_list("500, 100,250,100").unwrap(), vec![100, 250, 500]);
        assert!(parse_list("100,x").unwrap_err().contains("`x`"));
        assert!(parse_list("0").is_err());
        assert!(parse_list("").is_err());
    }
}
