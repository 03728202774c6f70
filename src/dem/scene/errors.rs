//! Where a scene is wrong: the file, the line and the dotted field, from a TOML parse error or a
//! failed check.

use super::Scene;
use crate::apparatus::Apparatus;
use serde::Deserialize;
use std::fmt;

/// A scene error with its place.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneError {
    pub file: String,
    pub line: Option<usize>,
    pub field: String,
    pub message: String,
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(line) => write!(f, "{}:{line}: ", self.file)?,
            None => write!(f, "{}: ", self.file)?,
        }
        if self.field.is_empty() {
            write!(f, "{}", self.message)
        } else {
            write!(f, "field `{}`: {}", self.field, self.message)
        }
    }
}

impl std::error::Error for SceneError {}

/// One step of a path into the TOML document.
#[derive(Clone, Debug)]
pub enum Seg {
    Key(&'static str),
    Name(String),
    Index(usize),
}

/// A validation failure located by its path in the document.
pub(super) struct Fault {
    path: Vec<Seg>,
    message: String,
}

pub(super) fn fault(path: Vec<Seg>, message: impl Into<String>) -> Fault {
    Fault {
        path,
        message: message.into(),
    }
}

/// The key of `[apparatus]` whose value the scene cannot take. The table's dimensions are read
/// into [`Apparatus`] through `serde(flatten)`, which loses the position of a bad value (the
/// error then points at the table): each key is tried alone to find it.
fn apparatus_offender(text: &str) -> Option<String> {
    let root: toml::Table = toml::from_str(text).ok()?;
    let table = root.get("apparatus")?.as_table()?;
    table
        .iter()
        .find(|(key, value)| match key.as_str() {
            "wall_material" => !value.is_str(),
            "natural_geometry" => !value.is_bool(),
            _ => {
                let alone = toml::Table::from_iter([((*key).clone(), (*value).clone())]);
                Apparatus::deserialize(alone).is_err()
            }
        })
        .map(|(key, _)| key.clone())
}

fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())]
        .bytes()
        .filter(|&b| b == b'\n')
        .count()
        + 1
}

/// A TOML or schema error of scene `name` (source `text`), with the line and the dotted field.
pub(super) fn parse_error(text: &str, name: &str, e: toml::de::Error) -> SceneError {
    let message = e.message().trim().to_string();
    // A missing field is reported with the span of its whole table: name the table's
    // line (none for the top level), and let the message name the field.
    if message.starts_with("missing field") {
        let line = e
            .span()
            .filter(|s| s.start > 0)
            .map(|s| line_of(text, s.start));
        return SceneError {
            file: name.into(),
            line,
            field: String::new(),
            message,
        };
    }
    let mut line = e.span().map(|s| line_of(text, s.start));
    // The field at fault is the key whose value holds the error; in a file that is not
    // TOML at all, the key on the error's line.
    let mut field = e
        .span()
        .and_then(|s| {
            let doc = toml_edit::ImDocument::parse(text).ok()?;
            key_path_at(doc.as_table(), s.start)
        })
        .or_else(|| {
            line.and_then(|l| text.lines().nth(l - 1))
                .and_then(|l| l.split_once('=').map(|(k, _)| k.trim().to_string()))
                .filter(|k| !k.is_empty() && !k.starts_with('['))
        })
        .unwrap_or_default();
    if field.is_empty() {
        if let Some(key) = apparatus_offender(text) {
            let path = [Seg::Key("apparatus"), Seg::Name(key.clone())];
            line = toml_edit::ImDocument::parse(text)
                .ok()
                .and_then(|doc| span_of(doc.as_item(), &path))
                .map(|offset| line_of(text, offset))
                .or(line);
            field = format!("apparatus.{key}");
        }
    }
    SceneError {
        file: name.into(),
        line,
        field,
        message,
    }
}

impl Scene {
    /// Turns a path into the line of that field and a dotted name.
    pub(super) fn locate(&self, f: Fault) -> SceneError {
        let field = f
            .path
            .iter()
            .map(|s| match s {
                Seg::Key(k) => k.to_string(),
                Seg::Name(n) => n.clone(),
                Seg::Index(i) => format!("[{i}]"),
            })
            .collect::<Vec<_>>()
            .join(".")
            .replace(".[", "[");
        let line = toml_edit::ImDocument::parse(self.source.as_str())
            .ok()
            .and_then(|doc| span_of(doc.as_item(), &f.path))
            .map(|offset| line_of(&self.source, offset));
        SceneError {
            file: self.name.clone(),
            line,
            field,
            message: f.message,
        }
    }
}

/// The dotted path of the innermost key that spans byte `offset`, itself or with its value
/// (`liquid.transfer`, `interaction[1].restitution`).
fn key_path_at(table: &dyn toml_edit::TableLike, offset: usize) -> Option<String> {
    let holds = |span: Option<std::ops::Range<usize>>| span.is_some_and(|s| s.contains(&offset));
    table.iter().find_map(|(key, item)| {
        let inner = match item {
            toml_edit::Item::Table(t) => key_path_at(t, offset).map(|p| format!(".{p}")),
            toml_edit::Item::Value(toml_edit::Value::InlineTable(t)) => {
                key_path_at(t, offset).map(|p| format!(".{p}"))
            }
            toml_edit::Item::ArrayOfTables(a) => a
                .iter()
                .enumerate()
                .find_map(|(i, t)| key_path_at(t, offset).map(|p| format!("[{i}].{p}"))),
            _ => None,
        };
        match inner {
            Some(p) => Some(format!("{key}{p}")),
            None if holds(table.get_key_value(key).and_then(|(k, _)| k.span()))
                || matches!(item, toml_edit::Item::Value(_)) && holds(item.span()) =>
            {
                Some(key.to_string())
            }
            None => None,
        }
    })
}

/// Finds the byte offset of the item at `path` (for error lines).
fn span_of(item: &toml_edit::Item, path: &[Seg]) -> Option<usize> {
    let Some((first, rest)) = path.split_first() else {
        return item.span().map(|s| s.start);
    };
    let key = match first {
        Seg::Key(k) => Some(k.to_string()),
        Seg::Name(n) => Some(n.clone()),
        Seg::Index(_) => None,
    };
    let here = |found: Option<usize>| found.or_else(|| item.span().map(|s| s.start));
    match (item, key, first) {
        (toml_edit::Item::Table(t), Some(k), _) => match t.get_key_value(&k) {
            Some((key, child)) if rest.is_empty() => key.span().or(child.span()).map(|s| s.start),
            Some((_, child)) => here(span_of(child, rest)),
            None => t.span().map(|s| s.start),
        },
        (toml_edit::Item::Value(toml_edit::Value::InlineTable(t)), Some(k), _) => t
            .get(&k)
            .and_then(|v| v.span())
            .map(|s| s.start)
            .or(t.span().map(|s| s.start)),
        (toml_edit::Item::ArrayOfTables(a), None, Seg::Index(i)) => match a.get(*i) {
            Some(t) => {
                let item = toml_edit::Item::Table(t.clone());
                span_of(&item, rest).or(t.span().map(|s| s.start))
            }
            None => a.span().map(|s| s.start),
        },
        _ => item.span().map(|s| s.start),
    }
}
