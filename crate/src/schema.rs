//! A description of every plant, controller and scenario and their parameters, produced from
//! the types themselves. The CLI's `list` prints it; the page builds its forms from it.

use crate::control::CONTROLLERS;
use crate::params::Params;
use crate::plant::PLANTS;
use crate::sim::scenario::SCENARIOS;
use crate::sim::SimSettings;
use serde_json::{json, Value};

pub fn catalog() -> Value {
    let plants: Vec<Value> = PLANTS
        .iter()
        .map(|e| {
            let p = (e.build)(&[]).expect("default parameters are valid");
            let info = p.info();
            json!({
                "id": e.id,
                "name": e.name,
                "paper": e.paper,
                "equations": info.paper,
                "states": info.states,
                "inputs": info.inputs,
                "outputs": info.outputs,
                "disturbances": info.disturbances,
                "input_limits": { "min": p.input_limits().0, "max": p.input_limits().1 },
                "has_tip": p.forward_kinematics(&vec![0.0; info.nx()]).is_some(),
                "params": e.all_specs(),
                "presets": e.presets,
                "defaults": e.defaults.iter().map(|(k, v)| json!({"key": k, "value": v})).collect::<Vec<_>>(),
            })
        })
        .collect();
    let controllers: Vec<Value> = CONTROLLERS
        .iter()
        .map(|c| {
            let ok: Vec<&str> = PLANTS
                .iter()
                .filter(|p| (c.supports)((p.build)(&[]).expect("valid").info()).is_ok())
                .map(|p| p.id)
                .collect();
            json!({ "id": c.id, "name": c.name, "plants": ok, "params": (c.specs)() })
        })
        .collect();
    let scenarios: Vec<Value> = SCENARIOS
        .iter()
        .map(|s| json!({ "id": s.id, "name": s.name, "params": (s.specs)(),
            "defaults": s.defaults.iter().map(|(k, v)| json!({"key": k, "value": v})).collect::<Vec<_>>() }))
        .collect();
    json!({ "plants": plants, "controllers": controllers, "scenarios": scenarios, "sim": SimSettings::specs() })
}
