//! A step's events as Python dicts (`type`: measurement, collision, discovery or sync).
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rust_core::world::{CollisionWith, Event, ObjectRef};

fn collision_name(with: &CollisionWith) -> (&'static str, Option<usize>) {
    match with {
        CollisionWith::Obstacle(i) => ("obstacle", Some(*i)),
        CollisionWith::Uav(j) => ("uav", Some(*j)),
        CollisionWith::Ground => ("ground", None),
        CollisionWith::OutOfBounds => ("out_of_bounds", None),
        CollisionWith::Diverged => ("diverged", None),
    }
}

pub(crate) fn event_dict<'py>(py: Python<'py>, event: &Event) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    match event {
        Event::Measurement {
            uav,
            target,
            reading,
            bits,
            substep,
        } => {
            d.set_item("type", "measurement")?;
            d.set_item("uav", uav)?;
            d.set_item("target", target)?;
            d.set_item("reading", reading)?;
            d.set_item("bits", bits)?;
            d.set_item("substep", substep)?;
        }
        Event::Collision { uav, with, substep } => {
            let (kind, index) = collision_name(with);
            d.set_item("type", "collision")?;
            d.set_item("uav", uav)?;
            d.set_item("with", kind)?;
            d.set_item("index", index)?;
            d.set_item("substep", substep)?;
        }
        Event::Discovery {
            uav,
            object,
            substep,
        } => {
            let (kind, index) = match object {
                ObjectRef::Target(i) => ("target", *i),
                ObjectRef::Obstacle(i) => ("obstacle", *i),
            };
            d.set_item("type", "discovery")?;
            d.set_item("uav", uav)?;
            d.set_item("object", kind)?;
            d.set_item("index", index)?;
            d.set_item("substep", substep)?;
        }
        Event::Sync {
            uav,
            records,
            substep,
        } => {
            d.set_item("type", "sync")?;
            d.set_item("uav", uav)?;
            d.set_item("records", records)?;
            d.set_item("substep", substep)?;
        }
    }
    Ok(d)
}
