//! What the caller asks for: a triangle count, a fraction of the input, or an error bound, checked and
//! resolved against a mesh's size.

use crate::SimplifyError;
use serde::Serialize;

/// How far to simplify.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Target {
    /// At most this many triangles (at least 1). The result never has more unless the topology forbids
    /// it (then the report says why), and has at least 90% of them whenever the input allows it.
    Triangles(usize),
    /// This fraction of the input's triangles (finite, > 0), rounded down. In an LOD chain, a fraction
    /// of the chain's input, not of the previous level.
    Ratio(f64),
    /// As many triangles as possible while meshoptimizer's error estimate stays at most `value`
    /// (finite, > 0). `absolute: false`: relative to meshoptimizer's extent of the mesh, the largest side
    /// of its bounding box (0.01 = 1%). `absolute: true`: object units.
    MaxError { value: f32, absolute: bool },
}

impl Target {
    /// Rejects counts of 0 and ratios or errors that are zero, negative, NaN or infinite.
    pub fn check(&self) -> Result<(), SimplifyError> {
        let bad = |message: String| Err(SimplifyError::InvalidTarget(message));
        match *self {
            Target::Triangles(0) => bad("target triangle count must be at least 1 (got 0)".into()),
            Target::Ratio(r) if !(r.is_finite() && r > 0.0) => {
                bad(format!("target ratio must be a finite number above 0 (got {r})"))
            }
            Target::MaxError { value, .. } if !(value.is_finite() && value > 0.0) => {
                bad(format!("maximum error must be a finite number above 0 (got {value})"))
            }
            _ => Ok(()),
        }
    }

    /// A triangle count as typed on a command line ("500").
    pub fn parse_triangles(text: &str) -> Result<Target, SimplifyError> {
        let count: i64 = text.trim().parse().map_err(|_| {
            SimplifyError::InvalidTarget(format!(
                "target triangle count must be a whole number (got {text:?})"
            ))
        })?;
        if count < 1 {
            return Err(SimplifyError::InvalidTarget(format!(
                "target triangle count must be at least 1 (got {count})"
            )));
        }
        let target = Target::Triangles(count as usize);
        target.check().map(|()| target)
    }

    /// A ratio as typed on a command line ("0.01").
    pub fn parse_ratio(text: &str) -> Result<Target, SimplifyError> {
        let ratio: f64 = text.trim().parse().map_err(|_| {
            SimplifyError::InvalidTarget(format!("target ratio must be a number (got {text:?})"))
        })?;
        let target = Target::Ratio(ratio);
        target.check().map(|()| target)
    }

    /// An error bound as typed on a command line ("0.005"), relative unless `absolute`.
    pub fn parse_max_error(text: &str, absolute: bool) -> Result<Target, SimplifyError> {
        let value: f32 = text.trim().parse().map_err(|_| {
            SimplifyError::InvalidTarget(format!("maximum error must be a number (got {text:?})"))
        })?;
        let target = Target::MaxError { value, absolute };
        target.check().map(|()| target)
    }

    /// An LOD list such as "0.25,0.05,500": an entry with a decimal point is a [`Target::Ratio`], a
    /// whole number a [`Target::Triangles`].
    pub fn parse_lod_list(text: &str) -> Result<Vec<Target>, SimplifyError> {
        let targets = text
            .split(',')
            .map(|entry| {
                let entry = entry.trim();
                if entry.contains(['.', 'e', 'E', 'n', 'N', 'i', 'I']) {
                    Target::parse_ratio(entry)
                } else {
                    Target::parse_triangles(entry)
                }
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(targets)
    }

    /// This target shared among parts of `triangle_counts` triangles simplified on their own (the
    /// primitives of a scene): an error bound applies to each part as it is, a ratio to each part's
    /// count (at least 1 triangle, so that a 2-triangle part at 0.25 is kept rather than refused), a
    /// triangle count is split in proportion to the parts' sizes (largest remainders first, ties to
    /// the earlier part, so the shares add up to the count), each share at least 1.
    pub fn shares(&self, triangle_counts: &[usize]) -> Vec<Target> {
        let total = match *self {
            Target::Triangles(total) => total,
            Target::Ratio(r) => {
                let share = |c: usize| Target::Triangles(((r * c as f64).floor() as usize).max(1));
                return triangle_counts.iter().map(|&c| share(c)).collect();
            }
            Target::MaxError { .. } => return vec![*self; triangle_counts.len()],
        };
        let sum: u128 = triangle_counts.iter().map(|&c| c as u128).sum();
        if sum == 0 {
            return vec![Target::Triangles(1); triangle_counts.len()];
        }
        // Integer arithmetic: the split must not depend on float rounding.
        let exact: Vec<(u128, u128)> = triangle_counts
            .iter()
            .map(|&c| ((total as u128 * c as u128) / sum, (total as u128 * c as u128) % sum))
            .collect();
        let mut shares: Vec<u128> = exact.iter().map(|&(q, _)| q).collect();
        let left = total as u128 - shares.iter().sum::<u128>();
        let mut order: Vec<usize> = (0..exact.len()).collect();
        order.sort_by(|&a, &b| exact[b].1.cmp(&exact[a].1).then(a.cmp(&b)));
        for &i in order.iter().take(left as usize) {
            shares[i] += 1;
        }
        shares.into_iter().map(|n| Target::Triangles((n as usize).max(1))).collect()
    }

    /// The triangle count this target asks of a mesh of `input_triangles`; `None` for error bounds.
    /// Errors when a ratio leaves less than one triangle.
    pub(crate) fn triangles_for(&self, input_triangles: usize) -> Result<Option<usize>, SimplifyError> {
        self.check()?;
        match *self {
            Target::Triangles(n) => Ok(Some(n)),
            Target::Ratio(r) => {
                let n = (r * input_triangles as f64).floor();
                if n < 1.0 {
                    return Err(SimplifyError::InvalidTarget(format!(
                        "ratio {r} of {input_triangles} triangles leaves less than one triangle"
                    )));
                }
                Ok(Some(n.min(usize::MAX as f64) as usize))
            }
            Target::MaxError { .. } => Ok(None),
        }
    }
}

impl std::fmt::Display for Target {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Target::Triangles(n) => write!(f, "{n} triangles"),
            Target::Ratio(r) => write!(f, "ratio {r}"),
            Target::MaxError { value, absolute: true } => write!(f, "error at most {value} object units"),
            Target::MaxError { value, absolute: false } => write!(f, "error at most {value} of the extent"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lod_list_mixes_ratios_and_counts() {
        assert_eq!(
            Target::parse_lod_list("0.25, 0.05,500").unwrap(),
            vec![Target::Ratio(0.25), Target::Ratio(0.05), Target::Triangles(500)]
        );
    }

    #[test]
    fn bad_targets_are_errors_with_the_value_in_the_message() {
        for text in ["0", "-5", "abc", "1.5e99999"] {
            let message = Target::parse_triangles(text).unwrap_err().to_string();
            assert!(message.contains("triangle count"), "{text}: {message}");
        }
        for text in ["0", "-0.5", "NaN", "inf", "x"] {
            let message = Target::parse_ratio(text).unwrap_err().to_string();
            assert!(message.contains("ratio") && message.contains(text), "{text}: {message}");
        }
        for text in ["0", "-1e-3", "nan", "-inf"] {
            assert!(Target::parse_max_error(text, true).is_err(), "{text}");
        }
        for list in ["0.5,0", "0.5,,10", "0.5,nan", "0.5,-3"] {
            assert!(Target::parse_lod_list(list).is_err(), "{list}");
        }
        assert!(Target::Ratio(f64::NAN).check().is_err());
        assert!(Target::MaxError { value: f32::INFINITY, absolute: false }.check().is_err());
    }

    #[test]
    fn a_count_is_shared_in_proportion_and_adds_up() {
        let shares = Target::Triangles(100).shares(&[1000, 500, 500, 1]);
        assert_eq!(
            shares,
            [50, 25, 25, 1].map(Target::Triangles).to_vec(),
            "the 1-triangle part gets at least 1"
        );
        let shares = Target::Triangles(10).shares(&[1, 1, 1]);
        assert_eq!(shares, [4, 3, 3].map(Target::Triangles).to_vec(), "remainder to the earliest");
        assert_eq!(Target::Ratio(0.25).shares(&[8, 4, 2]), [2, 1, 1].map(Target::Triangles).to_vec());
        let bound = Target::MaxError { value: 0.01, absolute: false };
        assert_eq!(bound.shares(&[8, 4]), vec![bound; 2]);
    }

    #[test]
    fn ratio_rounds_down_and_must_leave_a_triangle() {
        assert_eq!(Target::Ratio(0.0105).triangles_for(1000).unwrap(), Some(10));
        assert_eq!(Target::Ratio(2.0).triangles_for(1000).unwrap(), Some(2000));
        assert!(Target::Ratio(1e-4).triangles_for(1000).is_err());
        assert_eq!(Target::MaxError { value: 0.01, absolute: false }.triangles_for(1000).unwrap(), None);
    }
}
