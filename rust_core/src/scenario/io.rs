//! Scenario text: TOML in (with overrides merged before deserialisation), TOML out.
use toml::{Table, Value};

use super::schema::Scenario;
use super::validate::at;
use crate::{Error, Result};

/// Merges `overrides` into `base`: tables merge key by key (recursively), any other value
/// replaces the base's. A key containing dots (`"planner.eta1"`) addresses a nested table, so
/// `{"planner.eta1" = 2}` and `{planner = {eta1 = 2}}` are the same override.
pub fn merge_overrides(base: &mut Table, overrides: Table) {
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
                merge_overrides(existing, incoming)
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
        let scenario: Scenario =
            serde_path_to_error::deserialize(Value::Table(table)).map_err(|err| {
                let path = err.path().to_string();
                let path = if path == "." {
                    "(top level)".to_string()
                } else {
                    path
                };
                at(path, err.into_inner().message().to_string())
            })?;
        scenario.validate()?;
        Ok(scenario)
    }

    /// Parses TOML text, merges `overrides` (see [`merge_overrides`]), deserialises and validates.
    pub fn from_toml_with(text: &str, overrides: Table) -> Result<Scenario> {
        let mut table: Table = text
            .parse()
            .map_err(|err: toml::de::Error| at("(toml)", format!("not valid TOML: {err}")))?;
        merge_overrides(&mut table, overrides);
        Self::from_table(table)
    }

    /// Parses and validates TOML text.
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
