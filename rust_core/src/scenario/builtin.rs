//! The built-in scenarios. The TOML files are the Python package's data
//! (`uav_info_env/scenarios/*.toml`); they are embedded here from the same files, so Rust and
//! Python read one source.
use super::schema::Scenario;
use crate::{Error, Result};

/// (name, TOML text) of every built-in scenario.
pub const BUILTIN_SCENARIOS: [(&str, &str); 3] = [
    (
        "paper_single",
        include_str!("../../../uav_info_env/scenarios/paper_single.toml"),
    ),
    (
        "paper_heterogeneous",
        include_str!("../../../uav_info_env/scenarios/paper_heterogeneous.toml"),
    ),
    (
        "paper_wall",
        include_str!("../../../uav_info_env/scenarios/paper_wall.toml"),
    ),
];

impl Scenario {
    /// A built-in scenario by name (`paper_single`, `paper_heterogeneous`, `paper_wall`).
    ///
    /// ```
    /// use rust_core::scenario::Scenario;
    ///
    /// let single = Scenario::builtin("paper_single").expect("a built-in");
    /// assert_eq!((single.name.as_str(), single.uavs.len()), ("paper_single", 1));
    /// assert_eq!(single.targets.len(), 10); // paper Sec. V-A's ten targets
    /// assert!(Scenario::builtin("paper_double").is_err());
    /// ```
    pub fn builtin(name: &str) -> Result<Scenario> {
        let (_, text) = BUILTIN_SCENARIOS
            .iter()
            .find(|(n, _)| *n == name)
            .ok_or_else(|| {
                let names: Vec<&str> = BUILTIN_SCENARIOS.iter().map(|(n, _)| *n).collect();
                Error::param(
                    "name",
                    format!("no built-in scenario {name:?}; built-ins: {names:?}"),
                )
            })?;
        Scenario::from_toml(text)
    }
}
