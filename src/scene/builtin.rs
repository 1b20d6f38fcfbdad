//! The library's built-in scenes, listed once: the CLI (`monoslam demo`, an experiment file's
//! `"scene": "room"`), the wasm bindings (`exampleScene`, `builtinScenes`) and through them the page
//! read this list. Their files are `data/builtin/*.json` (the library's data; `examples/` holds
//! examples, which the library does not read).

/// The built-in scenes in the order they are offered: name and the scene file's text.
pub const BUILTIN_SCENES: [(&str, &str); 2] = [
    ("room", include_str!("../../data/builtin/room.json")),
    ("corridor", include_str!("../../data/builtin/corridor.json")),
];

/// The text of the built-in scene `name`, if there is one.
pub fn builtin_scene(name: &str) -> Option<&'static str> {
    BUILTIN_SCENES.iter().find(|(n, _)| *n == name).map(|(_, text)| *text)
}

/// The built-in scenes' names, in order.
pub fn builtin_names() -> impl Iterator<Item = &'static str> {
    BUILTIN_SCENES.iter().map(|(name, _)| *name)
}

/// The names for an error message: "`room` and `corridor`".
pub fn builtin_names_text() -> String {
    let names: Vec<String> = builtin_names().map(|n| format!("`{n}`")).collect();
    match names.split_last() {
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} and {last}", rest.join(", ")),
        None => String::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_builtin_scene_is_a_scene_and_is_found_by_its_name() {
        for (name, text) in BUILTIN_SCENES {
            assert_eq!(builtin_scene(name), Some(text));
            crate::scene::Scene::from_json(text).unwrap_or_else(|e| panic!("{name}: {e}"));
        }
        assert_eq!(builtin_scene("kitchen"), None);
        assert_eq!(builtin_names_text(), "`room` and `corridor`");
    }
}
