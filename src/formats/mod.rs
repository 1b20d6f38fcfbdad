//! Text formats besides tracks: TUM trajectories and `id x y z` point lists.

#[allow(unused_imports)]
use crate::prelude::*;
pub mod points;
pub mod tum;

/// A malformed line in a TUM or point file.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("line {line}: {message}")]
pub struct FormatError {
    /// 1-based line number.
    pub line: u64,
    /// What is wrong.
    pub message: String,
}

impl FormatError {
    /// The message in the `file:line: cause` form.
    pub fn located(&self, source: &str) -> String {
        format!("{source}:{}: {}", self.line, self.message)
    }
}

/// The whitespace-separated fields of a line without its `#` comment; `None` for a blank line.
pub(crate) fn data_fields(line: &str) -> Option<Vec<&str>> {
    let content = line.split('#').next().unwrap_or("");
    let fields: Vec<&str> = content.split_whitespace().collect();
    (!fields.is_empty()).then_some(fields)
}

/// A finite number, or a message naming the field.
pub(crate) fn parse_finite(name: &str, text: &str) -> Result<f64, String> {
    let shown = crate::json::clip(text, 40);
    let v: f64 = text.parse().map_err(|_| format!("{name}: expected a number, found `{shown}`"))?;
    if v.is_finite() { Ok(v) } else { Err(format!("{name}: `{shown}` is not finite")) }
}
