//! Reading an experiment file: its spec, the grid, list or set of points expanded and each point
//! checked, the `{"file": path}` references it makes, and serde's errors in JSON's words.

use super::*;

/// An experiment file as written.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct ExperimentSpec {
    #[serde(default)]
    name: Option<String>,
    #[serde(default)]
    description: Option<String>,
    #[serde(default)]
    scene: Option<Value>,
    #[serde(default)]
    tracks: Option<Value>,
    #[serde(default)]
    config: Option<Value>,
    #[serde(default)]
    filter: Option<Value>,
    #[serde(default)]
    seeds: Option<Value>,
    #[serde(default)]
    init_from_truth: Option<bool>,
    #[serde(default)]
    grid: Option<Map<String, Value>>,
    #[serde(default)]
    list: Option<Vec<Map<String, Value>>>,
    #[serde(default)]
    set: Option<Map<String, Value>>,
}

impl Experiment {
    /// Parses an experiment; `load(path)` returns the text of a `{"file": path}` reference.
    pub fn from_json(
        text: &str,
        load: &mut dyn FnMut(&str) -> Result<String, String>,
    ) -> Result<Experiment, SpecError> {
        Self::from_json_with_progress(text, load, &mut |_, _| {})
    }

    /// [`Self::from_json`], calling `progress(done, total)` as its points are checked (each
    /// point's scene and config are validated before anything runs: for 10⁵ points, seconds).
    pub fn from_json_with_progress(
        text: &str,
        load: &mut dyn FnMut(&str) -> Result<String, String>,
        progress: &mut dyn FnMut(usize, usize),
    ) -> Result<Experiment, SpecError> {
        let spec = parse_spec(text)?;
        let mut files = Files { load };
        let source = source_of(&spec, &mut files)?;
        let (parameters, points) = match (&spec.grid, &spec.list) {
            (Some(_), Some(_)) => return Err(SpecError::new("grid", "give either `grid` or `list`, not both")),
            (Some(grid), None) => grid_points(grid)?,
            (None, Some(list)) => list_points(list)?,
            (None, None) => (Vec::new(), vec![Vec::new()]),
        };
        let is_scene = matches!(source, Source::Scene(_));
        let (point_scenes, scenes) = point_scenes(&parameters, &points, is_scene, &mut files)?;
        if let Some(k) = parameters.iter().position(|p| p == INIT_PARAMETER)
            && let Some(i) = points.iter().position(|p| !p[k].is_boolean())
        {
            return Err(SpecError::new(format!("{INIT_PARAMETER} (point {i})"), "expected true or false"));
        }
        let seeds = if is_scene { seeds_of(spec.seeds.as_ref())? } else { vec![None] };
        // An experiment without runs is a mistake, not a sweep that succeeds at nothing.
        if points.is_empty() {
            return Err(SpecError::new("list", "expected at least one point, found an empty list"));
        }
        if points.len().saturating_mul(seeds.len()) > MAX_RUNS {
            return Err(SpecError::new(
                "grid",
                format!("{} runs is more than the limit of {MAX_RUNS}", points.len() * seeds.len()),
            ));
        }
        let set = spec.set.map(|m| m.into_iter().collect()).unwrap_or_default();
        let experiment = Experiment {
            name: spec.name.unwrap_or_else(|| "experiment".to_string()),
            description: spec.description.unwrap_or_default(),
            source,
            parameters,
            points,
            set,
            seeds,
            init_from_truth: spec.init_from_truth.unwrap_or(is_scene),
            point_scenes,
            scenes,
        };
        // Every run must be valid: check each point now, before anything runs (a seed changes
        // only seeds, which are valid whatever they are), one at a time, so that a bad point is
        // named before the files of the others are made.
        let total = experiment.points.len();
        for point in 0..total {
            experiment.check(point, experiment.seeds[0])?;
            progress(point + 1, total);
        }
        experiment.check_runs_distinct()?;
        Ok(experiment)
    }

    /// Two runs that are the same run (a seed or a point given twice) would write one file.
    fn check_runs_distinct(&self) -> Result<(), SpecError> {
        let runs = self.plan()?;
        let mut first_of: std::collections::HashMap<&str, &RunSpec> = std::collections::HashMap::new();
        for run in &runs {
            if let Some(first) = first_of.insert(&run.id, run) {
                let key = if first.point == run.point { "seeds" } else { "grid" };
                return Err(SpecError::new(
                    key,
                    format!(
                        "runs {} and {} are the same run ({}): give each seed and each point once",
                        first.index,
                        run.index,
                        self.label(run)
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// The experiment's `{"file": path}` references, read through the caller's `load`.
struct Files<'a> {
    load: &'a mut dyn FnMut(&str) -> Result<String, String>,
}

impl Files<'_> {
    /// The text of the file `v` (`{"file": path}`) refers to; `key` names it in errors.
    fn text(&mut self, key: &str, v: &Value) -> Result<String, SpecError> {
        match v.get("file").and_then(Value::as_str) {
            Some(path) if v.as_object().is_some_and(|o| o.len() == 1) => {
                (self.load)(path).map_err(|e| SpecError::new(format!("{key}.file"), e))
            }
            _ => Err(SpecError::new(key, "expected {\"file\": \"path\"}")),
        }
    }

    /// The JSON of the file `v` refers to; its errors under `error_key`.
    fn json(&mut self, key: &str, error_key: &str, v: &Value) -> Result<Value, SpecError> {
        json_of(error_key, &self.text(key, v)?)
    }

    /// A scene given by the name of a built-in, as an object, or as `{"file": …}`.
    fn scene(&mut self, key: &str, v: &Value) -> Result<Value, SpecError> {
        match v {
            Value::String(name) => {
                let text = builtin_scene(name).ok_or_else(|| {
                    SpecError::new(
                        key,
                        format!(
                            "no built-in scene `{name}` (there are {})",
                            crate::scene::builtin::builtin_names_text()
                        ),
                    )
                })?;
                Ok(serde_json::from_str(text).expect("built-in scenes are JSON"))
            }
            Value::Object(o) if o.contains_key("file") && o.len() == 1 => self.json(key, &format!("{key}.file"), v),
            Value::Object(_) => Ok(v.clone()),
            _ => Err(SpecError::new(key, "expected a name, a scene object or {\"file\": …}")),
        }
    }
}

fn json_of(key: &str, text: &str) -> Result<Value, SpecError> {
    serde_json::from_str(text).map_err(|e| SpecError::new(key, format!("the file is not JSON: {e}")))
}

/// What the runs filter: a scene (the spec's, or the grid's first) or tracks with their config,
/// the spec's `filter` file laid over the config's section field by field.
fn source_of(spec: &ExperimentSpec, files: &mut Files) -> Result<Source, SpecError> {
    let grid_scenes = spec.grid.as_ref().and_then(|g| g.get(SCENE_PARAMETER)).and_then(Value::as_array);
    let source = match (&spec.scene, &spec.tracks) {
        (Some(_), Some(_)) => return Err(SpecError::new("scene", "give either `scene` or `tracks`, not both")),
        (None, None) => match grid_scenes.and_then(|s| s.first()) {
            Some(first) => Source::Scene(files.scene("grid.scene[0]", first)?),
            None => return Err(SpecError::new("scene", "missing `scene` (or `tracks` with `config`)")),
        },
        (Some(v), None) => Source::Scene(files.scene("scene", v)?),
        (None, Some(t)) => {
            let tracks = files.text("tracks", t)?;
            let config_ref = spec.config.as_ref().ok_or_else(|| SpecError::new("config", "`tracks` needs `config`"))?;
            let mut config = files.json("config", "config.file", config_ref)?;
            if let Some(f) = &spec.filter {
                let overrides = files.json("filter", "filter.file", f)?;
                let section =
                    config.as_object_mut().ok_or_else(|| SpecError::new("config.file", "is not an object"))?;
                let filter = section.entry("filter").or_insert_with(|| Value::Object(Map::new()));
                let (Some(filter), Some(over)) = (filter.as_object_mut(), overrides.as_object()) else {
                    return Err(SpecError::new("filter.file", "is not an object"));
                };
                for (k, v) in over {
                    filter.insert(k.clone(), v.clone());
                }
            }
            Source::Tracks { tracks, config }
        }
    };
    if spec.tracks.is_none() && (spec.config.is_some() || spec.filter.is_some()) {
        return Err(SpecError::new("config", "`config` and `filter` files go with `tracks`; a scene has its own"));
    }
    Ok(source)
}

/// The grid's parameters and its points, the product of their values (the last varying
/// fastest), within the limits of runs and of the bytes the copies of the values take.
fn grid_points(grid: &Map<String, Value>) -> Result<(Vec<String>, Vec<Vec<Value>>), SpecError> {
    let parameters: Vec<String> = grid.keys().cloned().collect();
    let product = grid.values().fold(1usize, |n, v| n.saturating_mul(v.as_array().map_or(1, Vec::len)));
    if product > MAX_RUNS {
        return Err(SpecError::new("grid", format!("its {product} points are more than the limit of {MAX_RUNS} runs")));
    }
    // Each value of a parameter with n values is copied into product / n points.
    let bytes = grid.values().filter_map(Value::as_array).filter(|a| !a.is_empty()).fold(0usize, |sum, a| {
        let one: usize = a.iter().map(|v| v.to_string().len() + 16).sum();
        sum.saturating_add((product / a.len()).saturating_mul(one))
    });
    if bytes > MAX_POINT_BYTES {
        return Err(SpecError::new(
            "grid",
            format!(
                "its {product} points would hold {bytes} bytes of parameter values, more than the limit of \
                 {MAX_POINT_BYTES} (each point holds a copy of its values): put large values in `set` or in \
                 the scene"
            ),
        ));
    }
    let mut points: Vec<Vec<Value>> = vec![Vec::new()];
    for (k, values) in grid {
        let values = values
            .as_array()
            .filter(|a| !a.is_empty())
            .ok_or_else(|| SpecError::new(format!("grid.{k}"), "expected a non-empty list of values"))?;
        points = points
            .into_iter()
            .flat_map(|p| values.iter().map(move |v| p.iter().cloned().chain([v.clone()]).collect()))
            .collect();
    }
    Ok((parameters, points))
}

/// The list's parameters (in the order first written) and its points, each of which sets them all.
fn list_points(list: &[Map<String, Value>]) -> Result<(Vec<String>, Vec<Vec<Value>>), SpecError> {
    let mut parameters: Vec<String> = Vec::new();
    let mut seen = std::collections::HashSet::new();
    for p in list {
        for k in p.keys() {
            if seen.insert(k.as_str()) {
                parameters.push(k.clone());
            }
        }
    }
    let points = list
        .iter()
        .enumerate()
        .map(|(i, p)| {
            parameters
                .iter()
                .map(|k| {
                    p.get(k).cloned().ok_or_else(|| {
                        SpecError::new(
                            format!("list[{i}]"),
                            format!("every point sets the same parameters; `{k}` is missing"),
                        )
                    })
                })
                .collect::<Result<Vec<Value>, SpecError>>()
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok((parameters, points))
}

/// With a `scene` parameter: each point's index into the distinct scenes, each read once.
fn point_scenes(
    parameters: &[String],
    points: &[Vec<Value>],
    is_scene: bool,
    files: &mut Files,
) -> Result<(Vec<Option<usize>>, Vec<Value>), SpecError> {
    let mut point_scenes: Vec<Option<usize>> = vec![None; points.len()];
    let mut scenes: Vec<Value> = Vec::new();
    let Some(k) = parameters.iter().position(|p| p == SCENE_PARAMETER) else {
        return Ok((point_scenes, scenes));
    };
    if !is_scene {
        return Err(SpecError::new("grid.scene", "a `scene` parameter needs scenes, not `tracks`"));
    }
    // The parameter's values (as JSON text) and their index in `scenes`.
    let mut named: std::collections::HashMap<String, usize> = std::collections::HashMap::new();
    for (i, point) in points.iter().enumerate() {
        let v = &point[k];
        let index = match named.get(&v.to_string()) {
            Some(&j) => j,
            None => {
                scenes.push(files.scene(&format!("scene (point {i})"), v)?);
                named.insert(v.to_string(), scenes.len() - 1);
                scenes.len() - 1
            }
        };
        point_scenes[i] = Some(index);
    }
    Ok((point_scenes, scenes))
}

/// A scene experiment's noise seeds: a count `n` (0..n), a list, or seed 0 alone.
fn seeds_of(seeds: Option<&Value>) -> Result<Vec<Option<u64>>, SpecError> {
    match seeds {
        None => Ok(vec![Some(0)]),
        Some(Value::Number(n)) => {
            let n = n
                .as_u64()
                .filter(|n| (1..=10_000).contains(n))
                .ok_or_else(|| SpecError::new("seeds", "expected a count from 1 to 10000"))?;
            Ok((0..n).map(Some).collect())
        }
        Some(Value::Array(a)) if a.is_empty() => {
            Err(SpecError::new("seeds", "expected at least one seed, found an empty list"))
        }
        Some(Value::Array(a)) if a.len() > MAX_RUNS => {
            Err(SpecError::new("seeds", format!("more than the limit of {MAX_RUNS} runs")))
        }
        Some(Value::Array(a)) => a
            .iter()
            .map(|v| {
                v.as_u64().filter(|&s| s <= MAX_SEED).map(Some).ok_or_else(|| {
                    SpecError::new("seeds", format!("expected non-negative integers up to 2^53 = {MAX_SEED}"))
                })
            })
            .collect(),
        Some(_) => Err(SpecError::new("seeds", "expected a count or a list of seeds")),
    }
}

/// The paths of every `{"file": path}` reference in an experiment's text, each once, in the
/// order written: the files [`Experiment::from_json`] may ask its `load` for (the page fetches or
/// asks for them first, since it cannot read paths).
pub fn file_references(text: &str) -> Result<Vec<String>, SpecError> {
    fn walk(v: &Value, out: &mut Vec<String>) {
        if let Some(p) = file_path(v) {
            if !out.iter().any(|o| o == p) {
                out.push(p.to_string());
            }
            return;
        }
        match v {
            Value::Array(a) => a.iter().for_each(|x| walk(x, out)),
            Value::Object(o) => o.values().for_each(|x| walk(x, out)),
            _ => {}
        }
    }
    let v: Value = parse_json(text)?;
    let mut out = Vec::new();
    walk(&v, &mut out);
    Ok(out)
}

/// The path of a `{"file": path}` value.
pub(super) fn file_path(v: &Value) -> Option<&str> {
    v.as_object().filter(|o| o.len() == 1).and_then(|o| o.get("file")).and_then(Value::as_str)
}

/// Sets `path` (dotted) in a JSON object, creating objects on the way.
pub(super) fn set_path(doc: &mut Value, path: &str, value: Value) -> Result<(), String> {
    let mut node = doc;
    let keys: Vec<&str> = path.split('.').collect();
    if keys.iter().any(|k| k.is_empty()) {
        return Err(format!("`{path}` is not a dotted path such as `noise.pixel_std`"));
    }
    for key in &keys[..keys.len() - 1] {
        let obj =
            node.as_object_mut().ok_or_else(|| format!("`{path}`: `{key}` is inside a value that is not an object"))?;
        node = obj.entry(key.to_string()).or_insert_with(|| Value::Object(Map::new()));
    }
    let obj = node.as_object_mut().ok_or_else(|| format!("`{path}` is inside a value that is not an object"))?;
    obj.insert(keys[keys.len() - 1].to_string(), value);
    Ok(())
}

/// The experiment in `text`, with serde's errors in the words of the file's format: serde names
/// the Rust type and its data model's kinds ("sequence", "map"), and reads a JSON array as the
/// fields in order ("[0]: invalid type …, expected a string"); whoever wrote the file knows JSON's.
pub(super) fn parse_spec(text: &str) -> Result<ExperimentSpec, SpecError> {
    let e = match parse_json::<ExperimentSpec>(text) {
        Ok(spec) => return Ok(spec),
        Err(e) => e,
    };
    let top = crate::json::without_bom(text).trim_start();
    if !top.starts_with('{') && serde_json::from_str::<serde::de::IgnoredAny>(text).is_ok() {
        let found = match top.chars().next() {
            Some('[') => "an array",
            Some('"') => "a string",
            Some('t' | 'f') => "true or false",
            Some('n') => "null",
            _ => "a number",
        };
        return Err(SpecError::new(
            "",
            format!(
                "the file is not an experiment: expected a JSON object {{…}} with \"scene\" (or \"tracks\" and \"config\") \
                 and \"grid\", \"list\" or \"set\", found {found}"
            ),
        ));
    }
    let message = [
        ("invalid type: sequence", "invalid type: an array"),
        ("invalid type: map", "invalid type: an object"),
        ("expected a sequence", "expected an array"),
        ("expected a map", "expected an object"),
        ("invalid type: floating point `", "invalid type: number `"),
        ("invalid type: integer `", "invalid type: number `"),
    ]
    .iter()
    .fold(e.message, |m, (serde, json)| m.replace(serde, json));
    Err(SpecError::new(e.key, message))
}
