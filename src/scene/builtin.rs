//! The library's built-in scenes, listed once: the CLI (`monoslam demo`, an experiment file's
//! `"scene": "room"`), the wasm bindings (`exampleScene`, `builtinScenes`) and through them the page
//! read this list. Their files are `data/builtin/*.json` (the library's data; `examples/` holds
//! examples, which the library does not read).

#[allow(unused_imports)]
use crate::prelude::*;
/// A built-in scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BuiltinScene {
    /// Its name, as an experiment file or `exampleScene` gives it.
    pub name: &'static str,
    /// What it is, in a few words for a menu.
    pub description: &'static str,
    /// The scene file's text.
    pub text: &'static str,
}

/// The built-in scenes in the order they are offered.
pub const BUILTIN_SCENES: [BuiltinScene; 2] = [
    BuiltinScene {
        name: "room",
        description: "an 8 × 6 × 2.8 m room, 1,000 points on four walls and the floor",
        text: include_str!("../../data/builtin/room.json"),
    },
    BuiltinScene {
        name: "corridor",
        description: "a 31 m corridor, points near and far",
        text: include_str!("../../data/builtin/corridor.json"),
    },
];

/// The text of the built-in scene `name`, if there is one.
pub fn builtin_scene(name: &str) -> Option<&'static str> {
    BUILTIN_SCENES.iter().find(|s| s.name == name).map(|s| s.text)
}

/// The built-in scenes' names, in order.
pub fn builtin_names() -> impl Iterator<Item = &'static str> {
    BUILTIN_SCENES.iter().map(|s| s.name)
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
        for BuiltinScene { name, description, text } in BUILTIN_SCENES {
            assert_eq!(builtin_scene(name), Some(text));
            let scene = crate::scene::Scene::from_json(text).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert!(!description.is_empty(), "{name}: a description for the menus");
            if name == "room" {
                assert!(
                    description.contains("1,000 points") && scene.points.len() == 1000,
                    "the room's description says its points"
                );
            }
        }
        assert_eq!(builtin_scene("kitchen"), None);
        assert_eq!(builtin_names_text(), "`room` and `corridor`");
    }
}
