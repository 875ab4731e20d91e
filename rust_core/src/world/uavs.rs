//! The UAVs: state, totals, geometry and dwell progress.
use super::contact::CollisionWith;
use super::state::World;
use crate::flight::{CommandKind, VehicleState};
use crate::geometry::Geometry;
use crate::Result;

impl World {
    /// Full state of UAV `uav` (position, velocity, attitude, body rate).
    pub fn uav_state(&self, uav: usize) -> Result<VehicleState> {
        self.check_uav(uav)?;
        Ok(self.uavs[uav].vehicle.state())
    }

    /// Configuration `q = [x, y, z, θ]` of UAV `uav`.
    pub fn configuration(&self, uav: usize) -> Result<[f64; 4]> {
        self.check_uav(uav)?;
        Ok(self.uavs[uav].configuration)
    }

    /// `q̇` of UAV `uav`.
    pub fn configuration_rate(&self, uav: usize) -> Result<[f64; 4]> {
        self.check_uav(uav)?;
        Ok(self.uavs[uav].vehicle.configuration_rate())
    }

    /// Whether each UAV is still flying (not disabled by a collision).
    pub fn alive(&self) -> Vec<bool> {
        self.uavs.iter().map(|u| u.alive).collect()
    }

    /// What UAV `uav` collided with, if it did.
    pub fn collision(&self, uav: usize) -> Result<Option<CollisionWith>> {
        self.check_uav(uav)?;
        Ok(self.uavs[uav].collision)
    }

    /// Command kind UAV `uav` is driven with.
    pub fn command_kind(&self, uav: usize) -> Result<CommandKind> {
        self.check_uav(uav)?;
        Ok(self.uavs[uav].command)
    }

    /// Episode totals of UAV `uav`: (distance flown m, information gained bits, measurements).
    pub fn uav_totals(&self, uav: usize) -> Result<(f64, f64, u32)> {
        self.check_uav(uav)?;
        let u = &self.uavs[uav];
        Ok((u.distance_flown, u.information_gain, u.measurements))
    }

    /// The FOV geometry of UAV `uav` (body frame).
    pub fn fov(&self, uav: usize) -> Result<&Geometry> {
        self.check_uav(uav)?;
        Ok(&self.fixed.compiled.uav_fovs[uav])
    }

    /// The sensor model of UAV `uav` (eq. (3)).
    pub fn sensor_model(&self, uav: usize) -> Result<&crate::info::SensorModel> {
        self.check_uav(uav)?;
        let compiled = &self.fixed.compiled;
        Ok(&compiled.sensors[compiled.uav_sensor[uav]])
    }

    /// The collision body of UAV `uav`.
    pub fn body(&self, uav: usize) -> Result<&Geometry> {
        self.check_uav(uav)?;
        Ok(&self.fixed.compiled.uav_bodies[uav])
    }

    /// Sub-steps target `target` has been continuously measurable by UAV `uav` (dwell progress).
    pub fn dwell_count(&self, uav: usize, target: usize) -> Result<u32> {
        self.check_uav(uav)?;
        self.check_target(target)?;
        Ok(self.uavs[uav].dwell.count(target))
    }

    /// Sub-steps a dwell needs (the scenario's dwell time, rounded up to whole sub-steps).
    pub fn dwell_substeps(&self) -> u32 {
        self.fixed.compiled.dwell_substeps
    }

    /// Physics sub-steps per decision step.
    pub fn substeps(&self) -> u32 {
        self.fixed.compiled.substeps
    }
}
