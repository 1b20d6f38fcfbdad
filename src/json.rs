//! JSON input files (scenes, configs) with errors that name the offending key.

use serde::de::DeserializeOwned;

/// What is wrong with a JSON input, and where: `key` is a path such as `camera.fx` or
/// `trajectory.keyframes[2].look_at` (empty for a syntax error, which carries line and column).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{}{message}", if key.is_empty() { String::new() } else { format!("{key}: ") })]
pub struct SpecError {
    /// Path of the key, `a.b[3].c`.
    pub key: String,
    /// What is wrong.
    pub message: String,
}

impl SpecError {
    /// An error at `key`. Both are clipped ([`clip`]: a key to [`MAX_KEY_CHARS`] characters, a
    /// message to [`MAX_MESSAGE_CHARS`]), so that input echoed in them (a huge JSON key, say)
    /// never makes a huge message.
    pub fn new(key: impl Into<String>, message: impl Into<String>) -> Self {
        SpecError { key: clip(&key.into(), MAX_KEY_CHARS), message: clip(&message.into(), MAX_MESSAGE_CHARS) }
    }
}

/// The longest key an error names, in characters.
pub const MAX_KEY_CHARS: usize = 200;
/// The longest message an error gives, in characters.
pub const MAX_MESSAGE_CHARS: usize = 600;

/// `text` cut to its first `max` characters, with "…" when it was longer.
pub fn clip(text: &str, max: usize) -> String {
    match text.char_indices().nth(max) {
        None => text.to_string(),
        Some((i, _)) => format!("{}…", &text[..i]),
    }
}

/// `text` without a leading UTF-8 byte-order mark (which editors on Windows write, and which
/// would otherwise read as part of the first field or key).
pub fn without_bom(text: &str) -> &str {
    text.strip_prefix('\u{feff}').unwrap_or(text)
}

/// Parses JSON text into `T`, naming the key of any error; a leading byte-order mark is skipped.
pub fn parse_json<T: DeserializeOwned>(text: &str) -> Result<T, SpecError> {
    let de = &mut serde_json::Deserializer::from_str(without_bom(text));
    let value = serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let key = if path == "." { String::new() } else { path };
        SpecError::new(key, e.into_inner().to_string())
    })?;
    Ok(value)
}

/// `Ok(v)` if `v` is finite, else an error at `key`.
pub fn finite(key: &str, v: f64) -> Result<f64, SpecError> {
    if v.is_finite() { Ok(v) } else { Err(SpecError::new(key, format!("{v} is not a finite number"))) }
}

/// `Ok(v)` if `v` is finite and positive, else an error at `key`.
pub fn positive(key: &str, v: f64) -> Result<f64, SpecError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(SpecError::new(key, format!("must be a positive number, found {v}")))
    }
}

/// `Ok(v)` if `v` is finite and not negative, else an error at `key`.
pub fn non_negative(key: &str, v: f64) -> Result<f64, SpecError> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(SpecError::new(key, format!("must be a number ≥ 0, found {v}")))
    }
}

/// A finite 3-vector.
pub fn vector3(key: &str, v: [f64; 3]) -> Result<nalgebra::Vector3<f64>, SpecError> {
    for (i, x) in v.iter().enumerate() {
        finite(&format!("{key}[{i}]"), *x)?;
    }
    Ok(nalgebra::Vector3::from(v))
}
