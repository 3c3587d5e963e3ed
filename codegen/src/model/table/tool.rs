//! A table's `[tool]`: the end effector in the last link's frame.

use super::{RawTool, S, Spans, error};
use crate::model::validate::{Item, ValidationError, ValidationErrorKind};
use crate::model::{AngleUnit, Transform};

/// The tool transform (the identity without a `[tool]`); a non-finite angle goes to `errors`.
pub(super) fn read(tool: Option<&S<RawTool>>, unit: AngleUnit, spans: &mut Spans, errors: &mut Vec<ValidationError>) -> Transform {
    let Some(t) = tool.map(S::get_ref) else { return Transform::identity() };
    let translation = t.translation.as_ref().map_or([0.0; 3], |s| {
        spans.put(Item::Tool, "translation", s);
        *s.get_ref()
    });
    let mut rpy = t.rpy.as_ref().map_or([0.0; 3], |s| {
        spans.put(Item::Tool, "rpy", s);
        *s.get_ref()
    });
    // Checked here, as written: the rotation built from a non-finite angle is all NaN.
    if let Some(&value) = rpy.iter().find(|v| !v.is_finite()) {
        errors.push(error(spans, Item::Tool, "rpy", ValidationErrorKind::NonFinite { value }));
        rpy = [0.0; 3];
    }
    Transform::from_xyz_rpy(translation, rpy.map(|v| unit.to_rad(v)))
}
