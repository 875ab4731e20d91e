//! Scenario text: TOML in (with overrides merged before deserialisation), TOML out.
use toml::{Table, Value};

use super::field_error::at;
use super::schema::Scenario;
use super::strict::{check_depth, from_value, MAX_NESTING};
use crate::{Error, Result};

/// Longest override key accepted, characters (dotted keys included).
pub const MAX_KEY_LENGTH: usize = 256;

/// Merges `overrides` into `base`: tables merge key by key (recursively), any other value
/// replaces the base's. A key containing dots (`"planner.eta1"`) addresses a nested table, so
/// `{"planner.eta1" = 2}` and `{planner = {eta1 = 2}}` are the same override.
///
/// Errors, before `base` changes: a key longer than [`MAX_KEY_LENGTH`], or overrides nested
/// (tables, lists and dotted parts together) deeper than [`MAX_NESTING`].
pub fn merge_overrides(base: &mut Table, overrides: Table) -> Result<()> {
    check_overrides(&overrides, "", 0)?;
    merge_checked(base, overrides);
    Ok(())
}

fn check_overrides(overrides: &Table, prefix: &str, depth: usize) -> Result<()> {
    for (key, value) in overrides {
        let path = if prefix.is_empty() {
            key.clone()
        } else {
            format!("{prefix}.{key}")
        };
        if key.chars().count() > MAX_KEY_LENGTH {
            let shown: String = key.chars().take(40).collect();
            return Err(at(
                format!("overrides[{shown:?}...]"),
                format!("key longer than {MAX_KEY_LENGTH} characters"),
            ));
        }
        let depth = depth + key.split('.').count();
        match value {
            Value::Table(inner) if depth <= MAX_NESTING => check_overrides(inner, &path, depth)?,
            other => check_depth(other, &path, depth)?,
        }
    }
    Ok(())
}

fn merge_checked(base: &mut Table, overrides: Table) {
    for (key, value) in overrides {
        let mut parts = key.split('.').collect::<Vec<_>>();
        let last = parts.pop().unwrap_or_default().to_string();
        let mut table = &mut *base;
        for part in parts {
            let entry = table
                .entry(part.to_string())
                .or_insert_with(|| Value::Table(Table::new()));
            if !entry.is_table() {
                *entry = Value::Table(Table::new());
            }
            table = entry.as_table_mut().expect("just made a table");
        }
        match (table.get_mut(&last), value) {
            (Some(Value::Table(existing)), Value::Table(incoming)) => {
                merge_checked(existing, incoming)
            }
            (_, value) => {
                table.insert(last, value);
            }
        }
    }
}

impl Scenario {
    /// Deserialises a scenario from a TOML table (unknown fields rejected; the error names the
    /// field path) and validates it.
    pub fn from_table(table: Table) -> Result<Scenario> {
        let scenario: Scenario = from_value(Value::Table(table))?;
        scenario.validate()?;
        Ok(scenario)
    }

    /// Parses TOML text, merges `overrides` (see [`merge_overrides`]), deserialises and validates.
    pub fn from_toml_with(text: &str, overrides: Table) -> Result<Scenario> {
        let mut table: Table = text
            .parse()
            .map_err(|err: toml::de::Error| at("(toml)", format!("not valid TOML: {err}")))?;
        merge_overrides(&mut table, overrides)?;
        Self::from_table(table)
    }

    /// Parses and validates TOML text.
    ///
    /// Every field but `uavs` has a default; an invalid value is refused with its field path:
    ///
    /// ```
    /// use rust_core::scenario::Scenario;
    ///
    /// let text = "num_classes = 4\n[[uavs]]\nposition = [10.0, 10.0, 5.0]\n";
    /// let scenario = Scenario::from_toml(text).expect("a valid scenario");
    /// assert_eq!((scenario.num_classes, scenario.uavs.len()), (4, 1));
    /// assert_eq!(scenario.decision_period, 0.1); // the default
    ///
    /// let err = Scenario::from_toml(&text.replace("position = [10.0", "position = [-10.0"));
    /// match err {
    ///     Err(rust_core::Error::Scenario { path, .. }) => assert_eq!(path, "uavs[0].position"),
    ///     other => panic!("a UAV outside the workspace was accepted: {other:?}"),
    /// }
    /// ```
    pub fn from_toml(text: &str) -> Result<Scenario> {
        Self::from_toml_with(text, Table::new())
    }

    /// The scenario as TOML text (every field written, so the text documents the defaults in use;
    /// `from_toml` of it gives back an equal scenario).
    pub fn to_toml(&self) -> Result<String> {
        toml::to_string(self).map_err(|err| Error::InvalidState(format!("scenario to TOML: {err}")))
    }

    /// The scenario as a TOML table (for merging).
    pub fn to_table(&self) -> Result<Table> {
        Table::try_from(self).map_err(|err| Error::InvalidState(format!("scenario to TOML: {err}")))
    }
}
