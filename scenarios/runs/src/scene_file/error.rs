//! Where in a scene file an error is: the table and key holding a byte offset, added to toml
//! errors. The error type itself (one line, its kind deciding the exit code) is the one every
//! `mog` command uses, `crate::error::CommandError`, named `SceneError` here.

use std::collections::BTreeMap;
use std::ops::Range;

use serde::Deserialize;
use toml::Spanned;

pub(super) use crate::error::at_span;
pub use crate::error::{CommandError as SceneError, ErrorKind};

/// The scene file read loosely, only to say where an error is: which table holds a byte
/// offset, and which of its keys.
#[derive(Deserialize)]
struct LooseScene {
    world: Option<Spanned<LooseTable>>,
    #[serde(default)]
    material: Vec<Spanned<LooseTable>>,
    #[serde(default)]
    material_pair: Vec<Spanned<LooseTable>>,
    #[serde(default)]
    body: Vec<Spanned<LooseTable>>,
    #[serde(default)]
    hand: Vec<Spanned<LooseTable>>,
}

type LooseTable = BTreeMap<String, Spanned<toml::Value>>;

/// `body 'cube' (#1): shape: ` for the table and key whose text holds `offset`; only the
/// top-level key when the tables do not have their expected shape; nothing when the file
/// cannot be read even loosely (a syntax error: the line and column say it).
fn context_of(text: &str, offset: usize) -> String {
    let inside = |span: Range<usize>| span.start <= offset && offset < span.end.max(span.start + 1);
    let key_at = |table: &LooseTable| table.iter().find(|(_, v)| inside(v.span())).map(|(k, _)| k.clone());
    let Ok(scene) = toml::from_str::<LooseScene>(text) else {
        let top = toml::from_str::<LooseTable>(text).ok();
        return top.as_ref().and_then(key_at).map(|k| format!("{k}: ")).unwrap_or_default();
    };

    // the table holding the offset
    let named = |what: &str, i: usize, table: &LooseTable| match table.get("name").and_then(|n| n.get_ref().as_str()).filter(|n| !n.is_empty()) {
        Some(name) => format!("{what} '{name}' (#{i})"),
        None => format!("{what} #{i}"),
    };
    let world = scene.world.iter().filter(|w| inside(w.span())).map(|w| ("world".to_string(), w.get_ref()));
    let materials = scene.material.iter().enumerate().filter(|(_, m)| inside(m.span())).map(|(i, m)| (named("material", i, m.get_ref()), m.get_ref()));
    let pairs = scene.material_pair.iter().enumerate().filter(|(_, p)| inside(p.span())).map(|(i, p)| (format!("material_pair #{i}"), p.get_ref()));
    let bodies = scene.body.iter().enumerate().filter(|(_, b)| inside(b.span())).map(|(i, b)| (named("body", i, b.get_ref()), b.get_ref()));
    let model = |h: &LooseTable| h.get("model").and_then(|m| m.get_ref().as_str()).map(|m| format!(" ({m})")).unwrap_or_default();
    let hands = scene.hand.iter().enumerate().filter(|(_, h)| inside(h.span())).map(|(i, h)| (format!("hand #{i}{}", model(h.get_ref())), h.get_ref()));
    let Some((table_name, table)) = world.chain(materials).chain(pairs).chain(bodies).chain(hands).next() else {
        return String::new();
    };

    // and the key within it
    match key_at(table) {
        Some(key) => format!("{table_name}: {key}: "),
        None => format!("{table_name}: "),
    }
}

/// A toml error (syntax, unknown key, wrong type) as one line:
/// `scene.toml:6:1: body 'b' (#1): unknown field `colour`, expected one of ...`.
pub(super) fn from_toml(source: &str, text: &str, e: &toml::de::Error) -> SceneError {
    crate::error::from_toml(source, text, e, |offset| context_of(text, offset))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn toml_errors_name_the_table_and_key() {
        let text = "[world]\ndt = 0.002\n\n[[body]]\nname = \"cube\"\ncolour = 1\n";
        let e = toml::from_str::<toml::Table>(&text.replace("colour = 1", "colour = = 1")).unwrap_err();
        let message = from_toml("s.toml", &text.replace("colour = 1", "colour = = 1"), &e).message;
        assert!(message.starts_with("s.toml:6:10: "), "{message}");
        // an offset in a key's value names the table and the key
        assert_eq!(context_of(text, text.find("= 1").unwrap() + 2), "body 'cube' (#0): colour: ");
        assert_eq!(context_of(text, text.find("0.002").unwrap()), "world: dt: ");
        assert_eq!(context_of(text, text.find("[[body]]").unwrap()), "body 'cube' (#0): ");
    }
}
