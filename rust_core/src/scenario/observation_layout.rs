use super::schema::Scenario;

/// One named part of a flat observation: `values[offset..offset + len]`, each in `[low, high]`.
#[derive(Debug, Clone, PartialEq)]
pub struct ObservationField {
    /// Dotted name, e.g. `own.position`, `targets[3].entropy`, `obstacles[0].mask`.
    pub name: String,
    /// First index in the flat vector.
    pub offset: usize,
    /// Number of values.
    pub len: usize,
    /// Lower bound of every value.
    pub low: f32,
    /// Upper bound of every value.
    pub high: f32,
}

/// The layout of a flat float32 vector: its named fields in order (no gaps).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ObservationLayout {
    fields: Vec<ObservationField>,
    size: usize,
}

impl ObservationLayout {
    pub(crate) fn push(
        &mut self,
        name: impl Into<String>,
        len: usize,
        low: f32,
        high: f32,
    ) -> usize {
        let offset = self.size;
        self.fields.push(ObservationField {
            name: name.into(),
            offset,
            len,
            low,
            high,
        });
        self.size += len;
        offset
    }

    /// Number of values.
    pub fn size(&self) -> usize {
        self.size
    }

    /// The fields in order.
    pub fn fields(&self) -> &[ObservationField] {
        &self.fields
    }

    /// The field called `name`.
    pub fn field(&self, name: &str) -> Option<&ObservationField> {
        self.fields.iter().find(|f| f.name == name)
    }

    /// Per-value lower bounds (the Box's `low`).
    pub fn low(&self) -> Vec<f32> {
        self.bounds(|f| f.low)
    }

    /// Per-value upper bounds (the Box's `high`).
    pub fn high(&self) -> Vec<f32> {
        self.bounds(|f| f.high)
    }

    fn bounds(&self, pick: impl Fn(&ObservationField) -> f32) -> Vec<f32> {
        self.fields
            .iter()
            .flat_map(|f| std::iter::repeat_n(pick(f), f.len))
            .collect()
    }
}

/// Number of target slots an agent's observation has in `scenario`.
pub fn target_slot_count(scenario: &Scenario) -> usize {
    match scenario.observation.target_slots {
        0 => scenario.targets.len(),
        n => n,
    }
}

/// The layout of one agent's observation (the same for every agent of a scenario).
///
/// Every value is normalised and clipped to its field's bounds: positions by the workspace
/// (half-size for the own position, the diagonal for relative ones), speeds by the UAV's
/// `limits.max_speed`, yaw as (sin, cos), entropies and information values by `log2 K`,
/// obstacle vectors and distances by the UAV's detection range; masks and flags are 0 or 1.
pub fn agent_layout(scenario: &Scenario) -> ObservationLayout {
    let mut layout = ObservationLayout::default();
    layout.push("own.position", 3, -1.0, 1.0);
    layout.push("own.velocity", 3, -1.0, 1.0);
    layout.push("own.yaw", 2, -1.0, 1.0);
    layout.push("own.yaw_rate", 1, -1.0, 1.0);
    layout.push("own.alive", 1, 0.0, 1.0);
    for k in 0..target_slot_count(scenario) {
        layout.push(format!("targets[{k}].relative_position"), 3, -1.0, 1.0);
        layout.push(format!("targets[{k}].rho"), 1, 0.0, 1.0);
        layout.push(format!("targets[{k}].entropy"), 1, 0.0, 1.0);
        layout.push(format!("targets[{k}].value"), 1, 0.0, 1.0);
        layout.push(format!("targets[{k}].measured_by_me"), 1, 0.0, 1.0);
        if scenario.observation.target_line_of_sight {
            layout.push(format!("targets[{k}].line_of_sight"), 1, 0.0, 1.0);
        }
        layout.push(format!("targets[{k}].mask"), 1, 0.0, 1.0);
    }
    for k in 0..scenario.observation.obstacle_slots {
        layout.push(format!("obstacles[{k}].vector"), 3, -1.0, 1.0);
        layout.push(format!("obstacles[{k}].distance"), 1, 0.0, 1.0);
        layout.push(format!("obstacles[{k}].mask"), 1, 0.0, 1.0);
    }
    for k in 0..scenario.observation.uav_slots {
        layout.push(format!("uavs[{k}].relative_position"), 3, -1.0, 1.0);
        layout.push(format!("uavs[{k}].relative_velocity"), 3, -1.0, 1.0);
        layout.push(format!("uavs[{k}].mask"), 1, 0.0, 1.0);
    }
    layout
}

/// The layout of the global state (`state()`, for centralised critics): every UAV's own block,
/// then every target's position, entropy and known flag, then every
/// obstacle's position and known flag (positions by the workspace half-size).
pub fn state_layout(scenario: &Scenario) -> ObservationLayout {
    let mut layout = ObservationLayout::default();
    for i in 0..scenario.uavs.len() {
        layout.push(format!("uav_{i}.position"), 3, -1.0, 1.0);
        layout.push(format!("uav_{i}.velocity"), 3, -1.0, 1.0);
        layout.push(format!("uav_{i}.yaw"), 2, -1.0, 1.0);
        layout.push(format!("uav_{i}.alive"), 1, 0.0, 1.0);
    }
    for t in 0..scenario.targets.len() {
        layout.push(format!("target_{t}.position"), 3, -1.0, 1.0);
        layout.push(format!("target_{t}.entropy"), 1, 0.0, 1.0);
        layout.push(format!("target_{t}.known"), 1, 0.0, 1.0);
    }
    for o in 0..scenario.obstacles.len() {
        layout.push(format!("obstacle_{o}.position"), 3, -1.0, 1.0);
        layout.push(format!("obstacle_{o}.known"), 1, 0.0, 1.0);
    }
    layout
}
