//! Scene keys set from the command line (`--set liquid.capillary=young-laplace`): a variant of
//! a scene or of a Table 4 case without a copy of its file, checked as any scene file is.

use super::{Scene, SceneError};

use toml_edit::{Decor, DocumentMut, Item, Table, TableLike, Value};

/// One `KEY=VALUE`: a key by its dotted path in the scene file (`liquid.capillary`,
/// `particles.class.0.diameter` for the first class) and a TOML value (`0.45`, `[0, 0, 4.5e-4]`,
/// `"willett"`; a bare word is a string).
#[derive(Clone, Debug)]
pub struct Setting {
    pub key: String,
    pub value: Value,
}

impl Setting {
    /// The key at `key`'s dotted path set to `value`.
    pub fn new(key: &str, value: impl Into<Value>) -> Setting {
        Setting {
            key: key.into(),
            value: value.into(),
        }
    }
}

/// `text` as a TOML value, if it is one.
fn toml_value(text: &str) -> Option<Value> {
    let doc: DocumentMut = format!("v = {text}").parse().ok()?;
    doc.get("v")?.as_value().cloned()
}

impl std::str::FromStr for Setting {
    type Err = String;

    fn from_str(text: &str) -> Result<Setting, String> {
        let Some((key, value)) = text.split_once('=') else {
            return Err(format!("`{text}` is not KEY=VALUE"));
        };
        let key = key.trim();
        if key.is_empty() || key.split('.').any(str::is_empty) {
            return Err(format!(
                "`{key}` is not a dotted scene key such as liquid.capillary"
            ));
        }
        let value = value.trim();
        let value = toml_value(value).unwrap_or_else(|| Value::from(value));
        Ok(Setting {
            key: key.into(),
            value,
        })
    }
}

impl std::fmt::Display for Setting {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "{}={}", self.key, self.value.to_string().trim())
    }
}

/// Sets `value` at the dotted path `parts` below `table`: tables by name, elements of a list
/// by number; a table not there is made (the scene's check then names the key it does not
/// know).
fn set_in(table: &mut dyn TableLike, parts: &[&str], value: Value) -> Result<(), String> {
    let (first, rest) = parts.split_first().expect("a key has a name");
    if rest.is_empty() {
        table.insert(first, Item::Value(value));
        return Ok(());
    }
    if table.get(first).is_none() {
        table.insert(first, Item::Table(Table::new()));
    }
    let element = |len: usize| -> Result<usize, String> {
        rest[0]
            .parse::<usize>()
            .ok()
            .filter(|&k| k < len)
            .ok_or_else(|| {
                format!(
                    "`{}`: the list has elements 0 to {}",
                    rest[0],
                    len.saturating_sub(1)
                )
            })
    };
    match table.get_mut(first).expect("made above") {
        Item::Table(t) => set_in(t, rest, value),
        Item::Value(Value::InlineTable(t)) => set_in(t, rest, value),
        Item::ArrayOfTables(list) if rest.len() > 1 => {
            let k = element(list.len())?;
            set_in(list.get_mut(k).expect("in range"), &rest[1..], value)
        }
        Item::Value(Value::Array(list)) if rest.len() == 1 => {
            let k = element(list.len())?;
            list.replace(k, value);
            Ok(())
        }
        _ => Err(format!("`{first}` has no part `{}`", rest.join("."))),
    }
}

/// A comment that a program deriving a scene writes above a key or a table: where the value
/// comes from, in the source's words.
#[derive(Clone, Debug)]
pub struct Note {
    /// The dotted path of the key or table (`run.release`, `motion`, `particles.class.0`).
    pub path: String,
    /// The comment's lines, without their `#`.
    pub text: String,
}

impl Note {
    pub fn new(path: &str, text: &str) -> Note {
        Note {
            path: path.into(),
            text: text.into(),
        }
    }
}

/// `text` as comment lines, each ending its line.
fn comment_lines(text: &str) -> String {
    text.lines()
        .map(|l| format!("# {l}").trim_end().to_string() + "\n")
        .collect()
}

/// The comment right above a key or a table header (the lines after the last blank line of
/// its TOML decor), without the `#`s.
pub fn comment_text(decor: &Decor) -> String {
    let raw = decor.prefix().and_then(|p| p.as_str()).unwrap_or("");
    let lines: Vec<&str> = raw.lines().map(str::trim).collect();
    let block = lines
        .rsplit(|l| l.is_empty())
        .find(|b| !b.is_empty())
        .unwrap_or(&[]);
    block
        .iter()
        .filter_map(|l| l.strip_prefix('#'))
        .map(|l| l.strip_prefix(' ').unwrap_or(l))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Puts `comment` above the key or table at the dotted path `parts` below `table`, in place of
/// the comment there; a table keeps a blank line above it.
fn note_in(table: &mut dyn TableLike, parts: &[&str], comment: &str) -> Result<(), String> {
    let (first, rest) = parts.split_first().expect("a path has a name");
    match (table.get_mut(first), rest) {
        (Some(Item::Table(t)), []) => {
            t.decor_mut().set_prefix(format!("\n{comment}"));
            Ok(())
        }
        (Some(Item::Value(_)), []) => {
            let mut key = table.key_mut(first).expect("the key is there");
            key.leaf_decor_mut().set_prefix(comment);
            Ok(())
        }
        (Some(Item::Table(t)), rest) => note_in(t, rest, comment),
        (Some(Item::ArrayOfTables(list)), [k, rest @ ..]) => {
            let len = list.len();
            let element = k
                .parse::<usize>()
                .ok()
                .and_then(|k| list.get_mut(k))
                .ok_or_else(|| {
                    format!(
                        "`{k}`: the list has elements 0 to {}",
                        len.saturating_sub(1)
                    )
                })?;
            if rest.is_empty() {
                element.decor_mut().set_prefix(format!("\n{comment}"));
                Ok(())
            } else {
                note_in(element, rest, comment)
            }
        }
        (None, _) => Err(format!("no key `{first}` to comment")),
        _ => Err(format!("`{first}` has no part `{}`", rest.join("."))),
    }
}

impl Scene {
    /// This scene's text as TOML with `settings` applied in order and `notes` written, its
    /// other comments kept.
    fn edited(&self, settings: &[Setting], notes: &[Note]) -> Result<DocumentMut, SceneError> {
        let refuse = |key: &str, message: String| SceneError {
            file: self.name.clone(),
            line: None,
            field: key.into(),
            message,
        };
        let mut doc: DocumentMut = self
            .source
            .parse()
            .map_err(|e| refuse("", format!("cannot be read as TOML: {e}")))?;
        for s in settings {
            let parts: Vec<&str> = s.key.split('.').collect();
            set_in(doc.as_table_mut(), &parts, s.value.clone()).map_err(|m| refuse(&s.key, m))?;
        }
        for n in notes {
            let parts: Vec<&str> = n.path.split('.').collect();
            note_in(doc.as_table_mut(), &parts, &comment_lines(&n.text))
                .map_err(|m| refuse(&n.path, m))?;
        }
        Ok(doc)
    }

    /// This scene with `settings` applied in order, its comments kept, read and checked again:
    /// an error names the key, or the line and field of the value as for a file.
    pub fn with_settings(&self, settings: &[Setting]) -> Result<Scene, SceneError> {
        if settings.is_empty() {
            return Ok(self.clone());
        }
        let doc = self.edited(settings, &[])?;
        let listed: Vec<String> = settings.iter().map(Setting::to_string).collect();
        let text = format!(
            "# {} with --set {}\n{doc}",
            self.name,
            listed.join(" --set ")
        );
        let mut scene = Scene::parse(&text, &self.name)?;
        scene.dir = self.dir.clone();
        Ok(scene)
    }

    /// A scene a program derives from this one (a Table 4 case, a campaign's run), named
    /// `name`: `settings` applied, each of `notes` above its key, and `header` in place of the
    /// comment that opens the text (which describes the scene it came from). Read and checked
    /// as any scene file is.
    pub fn derived(
        &self,
        settings: &[Setting],
        notes: &[Note],
        header: &str,
        name: &str,
    ) -> Result<Scene, SceneError> {
        let mut doc = self.edited(settings, notes)?;
        let header = comment_lines(header);
        let root = doc.as_table_mut();
        let first = root.iter().next().map(|(k, _)| k.to_string());
        match first.and_then(|k| root.get_key_value_mut(&k)) {
            Some((_, Item::Table(t))) => t.decor_mut().set_prefix(header),
            Some((mut key, _)) => key.leaf_decor_mut().set_prefix(header),
            None => root.decor_mut().set_prefix(header),
        }
        let mut scene = Scene::parse(&doc.to_string(), name)?;
        scene.dir = self.dir.clone();
        Ok(scene)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use wetdem_core::bridge::CapillaryModel;

    fn set(text: &str) -> Result<Scene, SceneError> {
        let settings: Vec<Setting> = text.split(' ').map(|s| s.parse().unwrap()).collect();
        Scene::builtin().with_settings(&settings)
    }

    #[test]
    fn a_setting_replaces_a_key_and_the_scene_is_checked_again() {
        let s = set("liquid.capillary=young-laplace particles.class.0.diameter=0.0055").unwrap();
        assert_eq!(
            s.file.liquid.as_ref().unwrap().capillary,
            CapillaryModel::YoungLaplace
        );
        assert_eq!(s.file.particles.class[0].diameter, 0.0055);
        let builtin = Scene::builtin();
        assert_eq!(
            s.file.particles.class[1].diameter,
            builtin.file.particles.class[1].diameter
        );
        assert!(s
            .source
            .starts_with("# <built-in scene> with --set liquid.capillary"));
        // TOML values keep their type: a number is a number, a quoted word a string.
        let duration: Setting = "run.duration=0.5".parse().unwrap();
        assert_eq!(duration.value.as_float(), Some(0.5));
        let bare: Setting = "liquid.capillary=willett".parse().unwrap();
        assert_eq!(bare.value.as_str(), Some("willett"));
        assert_eq!(bare.to_string(), r#"liquid.capillary="willett""#);
        // The file's comments stay, and the changed line is where it was, one line down.
        let line = |text: &str, key: &str| text.lines().position(|l| l.starts_with(key));
        let builtin_text = Scene::builtin().source;
        assert!(s
            .source
            .contains(builtin_text.lines().find(|l| l.starts_with('#')).unwrap()));
        assert_eq!(
            line(&s.source, "capillary"),
            line(&builtin_text, "capillary").map(|k| k + 1)
        );
    }

    #[test]
    fn a_bad_setting_names_its_key() {
        let typo = set("liquid.capilary=willett").unwrap_err().to_string();
        assert!(typo.contains("capilary"), "{typo}");
        let range = set("moisture.percent=-1").unwrap_err().to_string();
        assert!(range.contains("moisture.percent"), "{range}");
        let past = set("particles.class.7.diameter=0.005")
            .unwrap_err()
            .to_string();
        assert!(
            past.contains("particles.class.7.diameter") && past.contains("0 to 2"),
            "{past}"
        );
        assert!("liquid.capillary".parse::<Setting>().is_err());
        assert!("..x=1".parse::<Setting>().is_err());
    }
}
