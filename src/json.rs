//! JSON input files (scenes, configs) with errors that name the offending key.

#[allow(unused_imports)]
use crate::prelude::*;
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
pub const MAX_KEY_CHARS: usize = 100;
/// The longest message an error gives, in characters (the input it echoes is clipped to
/// [`MAX_KEY_CHARS`] first).
pub const MAX_MESSAGE_CHARS: usize = 600;

/// `message` with each stretch between two quote marks (backticks or double quotes: serde echoes
/// the input so, "unknown field `…`", "invalid type: string \"…\"") cut to `max` characters.
pub fn clip_quoted(message: &str, max: usize) -> String {
    let mut out = String::with_capacity(message.len().min(8 * max));
    let mut run = 0; // characters since the last quote mark
    for c in message.chars() {
        if c == '`' || c == '"' {
            run = 0;
            out.push(c);
            continue;
        }
        run += 1;
        if run <= max {
            out.push(c);
        } else if run == max + 1 {
            out.push('…');
        }
    }
    out
}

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
        SpecError::new(key, clip_quoted(&e.into_inner().to_string(), MAX_KEY_CHARS))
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

#[cfg(test)]
mod clip_tests {
    use super::*;

    #[test]
    fn echoed_input_is_clipped_and_the_rest_of_the_message_kept() {
        assert_eq!(clip("abcdef", 3), "abc…");
        assert_eq!(clip("abc", 3), "abc");
        let key = "k".repeat(100_000);
        let text = format!(r#"{{"{key}": 1, "b": 2}}"#);
        #[derive(serde::Deserialize, Debug)]
        #[serde(deny_unknown_fields)]
        #[allow(dead_code)]
        struct S {
            b: u8,
        }
        let e = parse_json::<S>(&text).unwrap_err();
        let expect = format!("unknown field `{}…`, expected `b`", "k".repeat(MAX_KEY_CHARS));
        assert!(e.message.starts_with(&expect), "{}", &e.message[..300.min(e.message.len())]);
        assert!(e.to_string().chars().count() < 2 * MAX_KEY_CHARS + 60, "{} characters", e.to_string().len());
        assert_eq!(clip_quoted("a `abcdefgh` and \"pq\"", 5), "a `abcde…` and \"pq\"");
    }
}
