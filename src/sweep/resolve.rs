//! A point of the sweep as a scenario of its own: the base scenario's table with `[sweep]`
//! removed and the point's keys set, written back as TOML (the text a unit runs and hashes).

use super::axes::AxisError;
use crate::scenario::{LoadedScenario, ScenarioError, locate};

/// One step of a dotted key path.
enum Step<'a> {
    Key(&'a str),
    Index(usize),
}

/// `"controllers[1].learning.filter_beta"` -> `controllers`, `1`, `learning`, `filter_beta`.
fn steps(key: &str) -> Result<Vec<Step<'_>>, String> {
    let mut out = Vec::new();
    for part in key.split('.') {
        let (name, rest) = part.split_once('[').map_or((part, ""), |(n, r)| (n, r));
        if name.is_empty() {
            return Err(format!("`{key}` has an empty name in its path"));
        }
        out.push(Step::Key(name));
        if !rest.is_empty() {
            for index in format!("[{rest}").split('[').skip(1) {
                let i = index
                    .strip_suffix(']')
                    .and_then(|i| i.parse::<usize>().ok())
                    .ok_or(format!("`{key}`: an array index is written `name[0]`"))?;
                out.push(Step::Index(i));
            }
        }
    }
    Ok(out)
}

/// Sets `key` (a dotted path, array elements by index) in `table` to `value`, creating the
/// tables on its way that are not written (a key left at its default).
///
/// # Errors
/// A message for a malformed path, a path through a value that is not a table or an array,
/// or an index past an array's end.
pub fn set_key(table: &mut toml::Table, key: &str, value: toml::Value) -> Result<(), String> {
    let path = steps(key)?;
    let Some((Step::Key(first), rest)) = path.split_first() else {
        return Err(format!("`{key}` must start with a name"));
    };
    if rest.is_empty() {
        table.insert((*first).to_owned(), value);
        return Ok(());
    }
    let mut node = table
        .entry((*first).to_owned())
        .or_insert_with(|| toml::Value::Table(toml::Table::new()));
    for (k, step) in rest.iter().enumerate() {
        let last = k + 1 == rest.len();
        match step {
            Step::Key(name) => {
                let toml::Value::Table(t) = node else {
                    return Err(format!(
                        "`{key}`: `{name}` lies inside a value, not a table"
                    ));
                };
                if last {
                    t.insert((*name).to_owned(), value);
                    return Ok(());
                }
                node = t
                    .entry((*name).to_owned())
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()));
            }
            Step::Index(i) => {
                let toml::Value::Array(a) = node else {
                    return Err(format!("`{key}`: [{i}] indexes a value that is not a list"));
                };
                let len = a.len();
                let Some(slot) = a.get_mut(*i) else {
                    return Err(format!(
                        "`{key}`: index {i} is past the end of the list ({len} written)"
                    ));
                };
                if last {
                    *slot = value;
                    return Ok(());
                }
                node = slot;
            }
        }
    }
    Ok(())
}

/// The base scenario's table (its `[sweep]` removed) with `assignments` set.
///
/// # Errors
/// As [`set_key`], with the key.
pub fn resolved_table(
    base: &toml::Table,
    assignments: &[(String, toml::Value)],
) -> Result<toml::Table, (String, String)> {
    let mut table = base.clone();
    table.remove("sweep");
    for (key, value) in assignments {
        set_key(&mut table, key, value.clone()).map_err(|m| (key.clone(), m))?;
    }
    Ok(table)
}

/// The TOML text of a resolved table (deterministic: keys in order).
///
/// # Errors
/// A message if the table cannot be written as TOML (it came from TOML, so in practice none).
pub fn unit_text(table: &toml::Table) -> Result<String, String> {
    toml::to_string(table).map_err(|e| format!("cannot write the unit's scenario: {e}"))
}

/// A [`ScenarioError`] about entry `key` of `[sweep]`, at its line and column in `base`.
#[must_use]
pub fn sweep_error(
    base: &LoadedScenario,
    key: &str,
    offset: usize,
    message: String,
) -> ScenarioError {
    let (line, column) = if offset == 0 {
        (0, 0)
    } else {
        locate::line_column(&base.text, offset)
    };
    ScenarioError {
        origin: base.origin.clone(),
        key: Some(format!("sweep.\"{key}\"")),
        line,
        column,
        message,
    }
}

/// An [`AxisError`] as a [`ScenarioError`] placed in `base`'s text.
#[must_use]
pub fn axis_error(base: &LoadedScenario, e: AxisError) -> ScenarioError {
    let mut err = sweep_error(base, &e.key, e.offset, e.message);
    if e.key == "sweep" {
        err.key = Some("sweep".into());
    }
    err
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_set_through_tables_and_list_elements_creating_missing_tables() {
        let mut t: toml::Table =
            toml::from_str("[[controllers]]\nname = \"a\"\n[[controllers]]\nname = \"b\"\n")
                .unwrap();
        set_key(&mut t, "reference.amplitude_rad", toml::Value::Float(0.2)).unwrap();
        set_key(&mut t, "controllers[1].gains.kp", toml::Value::Float(3.0)).unwrap();
        let text = toml::to_string(&t).unwrap();
        let back: toml::Table = toml::from_str(&text).unwrap();
        assert_eq!(back["reference"]["amplitude_rad"].as_float(), Some(0.2));
        assert_eq!(back["controllers"][1]["gains"]["kp"].as_float(), Some(3.0));
        assert_eq!(back["controllers"][0]["name"].as_str(), Some("a"));
    }

    #[test]
    fn a_path_past_a_list_or_through_a_value_is_refused() {
        let mut t: toml::Table = toml::from_str("[[controllers]]\nname = \"a\"\n").unwrap();
        let e = set_key(&mut t, "controllers[3].name", toml::Value::Float(1.0)).unwrap_err();
        assert!(e.contains("past the end"), "{e}");
        let e = set_key(&mut t, "controllers[0].name.x", toml::Value::Float(1.0)).unwrap_err();
        assert!(e.contains("inside a value"), "{e}");
        assert!(set_key(&mut t, "a..b", toml::Value::Float(1.0)).is_err());
    }
}
