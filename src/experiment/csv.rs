//! The tidy CSV's columns and how a value is written in it.

use super::*;

/// The columns of the tidy CSV after the parameters (then `time_ms`).
pub const SUMMARY_COLUMNS: [&str; 18] = [
    "seed",
    "ate_rmse",
    "ate_rmse_sim3",
    "sim3_scale",
    "map_rmse_sim3",
    "reprojection_rms",
    "reprojection_rms_settled",
    "mean_nees",
    "mean_nis",
    "mean_nees_orientation",
    "mean_nees_pose",
    "scale",
    "scale_std",
    "scale_in_2sigma",
    "trajectory_length",
    "frames",
    "diverged",
    "trusted",
];

pub(super) fn value_field(v: &Value) -> String {
    if let Some(path) = file_path(v) {
        return csv_field(path);
    }
    match v {
        Value::Number(n) => n.as_f64().map_or_else(|| n.to_string(), |x| num(Some(x))),
        Value::String(s) => csv_field(s),
        other => csv_field(&other.to_string()),
    }
}

/// A parameter's value for a person: the path of a `{"file": path}`, else the JSON.
pub fn value_text(v: &Value) -> String {
    file_path(v).map_or_else(|| v.to_string(), str::to_string)
}

pub(super) fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) { format!("\"{}\"", s.replace('"', "\"\"")) } else { s.to_string() }
}

/// The fields of one line of the tidy CSV (`"…"` quotes a field, `""` a quote inside it, as
/// `csv_field` writes them); an error says what is malformed. The CLI reads its runs' rows
/// back with it, and the page its Workers' rows (wasm `csvFields`).
pub fn split_csv_line(line: &str) -> Result<Vec<String>, String> {
    let mut fields = Vec::new();
    let mut chars = line.chars().peekable();
    loop {
        let mut field = String::new();
        if chars.peek() == Some(&'"') {
            chars.next();
            loop {
                match chars.next() {
                    Some('"') if chars.peek() == Some(&'"') => {
                        chars.next();
                        field.push('"');
                    }
                    Some('"') => break,
                    Some(c) => field.push(c),
                    None => return Err("a quote is not closed".to_string()),
                }
            }
            if !matches!(chars.peek(), None | Some(',')) {
                return Err("a quoted field goes on after its closing quote".to_string());
            }
        } else {
            while let Some(c) = chars.next_if(|c| *c != ',') {
                field.push(c);
            }
        }
        fields.push(field);
        if chars.next().is_none() {
            return Ok(fields);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_fields_may_be_quoted_and_read_back_as_written() {
        assert_eq!(split_csv_line("a,,b").unwrap(), ["a", "", "b"]);
        assert_eq!(split_csv_line("a,").unwrap(), ["a", ""]);
        assert_eq!(split_csv_line(r#""x,y",1,"say ""hi""""#).unwrap(), ["x,y", "1", r#"say "hi""#]);
        assert_eq!(split_csv_line("").unwrap(), [""]);
        assert!(split_csv_line(r#""open,1"#).is_err());
        assert!(split_csv_line(r#""a"b,1"#).is_err());
        let fields = ["plain", "a,b", "say \"hi\"", "", "line\nbreak"];
        let line: Vec<String> = fields.iter().map(|f| csv_field(f)).collect();
        assert_eq!(split_csv_line(&line.join(",")).unwrap(), fields);
    }
}
