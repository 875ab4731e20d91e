/// Whose measurement sets a target's information value to zero for a UAV's planner.
///
/// Sec. V-A: "When a target has been measured, its information value is set as zero because the
/// uncertainty in the target state cannot be reduced by further measurements of the same sensor."
/// The paper's rule is about the *sensor*; the planner's default reads it per UAV.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ValueZeroing {
    /// V = 0 for a target the UAV itself has measured; a teammate carrying the same sensor
    /// still values it (a second reading of an equal sensor is worth its expected bits). The
    /// `apf_plus` default.
    #[default]
    PerUav,
    /// Sec. V-A as written: V = 0 for a target that any UAV carrying the same sensor model has
    /// measured, for every UAV carrying it. The `apf_paper` setting.
    PerSensor,
}

/// Whether a target measured by `measured_by_sensor` (one flag per UAV: whether it carries the
/// same sensor model as the planning UAV *and* has measured the target; the planning UAV's own
/// flag included) is worth nothing to the planning UAV `uav` under `rule` (Sec. V-A).
pub fn value_is_zeroed(rule: ValueZeroing, uav: usize, measured_by_sensor: &[bool]) -> bool {
    match rule {
        ValueZeroing::PerUav => measured_by_sensor.get(uav).copied().unwrap_or(false),
        ValueZeroing::PerSensor => measured_by_sensor.iter().any(|&m| m),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn per_sensor_zeroes_for_every_carrier_per_uav_only_for_the_measurer() {
        // UAV 0 measured the target; UAV 1 carries the same sensor and has not.
        let flags = [true, false];
        assert!(value_is_zeroed(ValueZeroing::PerUav, 0, &flags));
        assert!(!value_is_zeroed(ValueZeroing::PerUav, 1, &flags));
        assert!(value_is_zeroed(ValueZeroing::PerSensor, 1, &flags));
        assert!(!value_is_zeroed(
            ValueZeroing::PerSensor,
            1,
            &[false, false]
        ));
    }

    #[test]
    fn names_are_snake_case_and_unknown_ones_rejected() {
        #[derive(serde::Deserialize)]
        struct T {
            rule: ValueZeroing,
        }
        let t: T = toml::from_str("rule = \"per_sensor\"").unwrap();
        assert_eq!(t.rule, ValueZeroing::PerSensor);
        assert!(toml::from_str::<T>("rule = \"per_team\"").is_err());
    }
}
