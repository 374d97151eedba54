//! LOD chains: each level simplified from the previous one (cheaper than from the input every time, and
//! the levels nest), with the error accumulated along the chain.

use crate::simplify::{Traced, pass_through, position_adapter, simplify_level};
use crate::{Mesh, SimplifyError, SimplifyExtras, SimplifyOptions, SimplifyReport, Target};
use std::time::Instant;

/// Simplifies `mesh` to each of `targets` in turn, each level from the previous level's result.
///
/// A [`Target::Ratio`] is a fraction of `mesh` (so "0.25,0.05" means a quarter, then a twentieth, of the
/// input); a [`Target::MaxError`] bounds the error accumulated since `mesh` (relative to `mesh`'s
/// extent unless absolute), so a level only spends what the previous ones left. A level at or above
/// the previous level's size passes it through with a warning. Every target is checked before any work.
pub fn simplify_lod_chain(
    mesh: &Mesh,
    targets: &[Target],
    options: &SimplifyOptions,
) -> Result<Vec<(Mesh, SimplifyReport)>, SimplifyError> {
    simplify_lod_chain_with(mesh, targets, options, &SimplifyExtras::default())
}

/// [`simplify_lod_chain`] with the settings of [`SimplifyExtras`], applied to every level (pruning
/// and position welding act on the first; later levels have nothing left for them to do).
pub fn simplify_lod_chain_with(
    mesh: &Mesh,
    targets: &[Target],
    options: &SimplifyOptions,
    extras: &SimplifyExtras,
) -> Result<Vec<(Mesh, SimplifyReport)>, SimplifyError> {
    if targets.is_empty() {
        return Err(SimplifyError::InvalidTarget("the LOD list is empty".into()));
    }
    let input_triangles = mesh.triangle_count();
    let mut step_targets = Vec::with_capacity(targets.len());
    for target in targets {
        step_targets.push(match *target {
            Target::Ratio(_) => Target::Triangles(target.triangles_for(input_triangles)?.unwrap_or(0)),
            _ => {
                target.check()?;
                *target
            }
        });
    }
    let diagonal = mesh.bounds().diagonal();
    let extent = meshopt::simplify_scale(&position_adapter(&mesh.positions));

    let mut levels: Vec<(Mesh, SimplifyReport)> = Vec::with_capacity(targets.len());
    let mut accumulated = 0.0f32;
    for (&target, step_target) in targets.iter().zip(step_targets) {
        let previous = levels.last().map_or(mesh, |(level, _)| level);
        let first = levels.is_empty();
        let Traced { mesh: level, mut report, .. } = match step_target {
            Target::MaxError { value, absolute } => {
                let bound = if absolute { value } else { value * extent };
                let budget = bound - accumulated;
                if budget > 0.0 {
                    simplify_level(
                        previous.into(),
                        None,
                        None,
                        Target::MaxError { value: budget, absolute: true },
                        options,
                        extras,
                        first,
                    )?
                } else {
                    let warning = format!("error bound {bound} already spent by the previous levels");
                    pass_through(previous.into(), target, warning, Instant::now())
                }
            }
            step_target => simplify_level(previous.into(), None, None, step_target, options, extras, first)?,
        };
        report.target = target;
        accumulated += report.error_object_units;
        report.accumulated_error_object_units = accumulated;
        report.accumulated_error_rel = if diagonal > 0.0 { accumulated / diagonal } else { 0.0 };
        levels.push((level, report));
    }
    Ok(levels)
}
