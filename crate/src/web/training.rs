//! Training paper 4's learned model (section 3.4) in the page's worker: a few mini-batches
//! per call, so the worker reports progress per epoch and answers Stop within its slice. The library's trainer, data
//! and settings, so the page's network is the CLI's `train` network, bit for bit.

use super::{parse_config, ser, to_js_err};
use crate::identify::learned::{weights_file, Trainer};
use wasm_bindgen::prelude::*;

#[wasm_bindgen]
pub struct WebTrainer {
    t: Trainer,
}

#[wasm_bindgen]
impl WebTrainer {
    /// `config`: the run request whose `controller.nn_*` / `controller.id_*` and `plant.*`
    /// keys say what to train on (as `train` reads them); the controller id is ignored.
    #[wasm_bindgen(constructor)]
    pub fn new(config: JsValue) -> Result<WebTrainer, JsValue> {
        let cfg = parse_config(config)?;
        let t = cfg.learned_trainer().map_err(|e| to_js_err(&e))?;
        Ok(WebTrainer { t })
    }

    /// One epoch: `{epoch, train_mse, validation_mse}` (rad²).
    pub fn epoch(&mut self) -> Result<JsValue, JsValue> {
        ser(&self.t.epoch())
    }

    /// At most `max` mini-batches: the epoch's `{epoch, train_mse, validation_mse}` when it
    /// ended with them, else null (the worker calls this in its slices, so that Stop is heard
    /// within a slice however long an epoch takes).
    pub fn batches(&mut self, max: usize) -> Result<JsValue, JsValue> {
        match self.t.batches(max) {
            Some(e) => ser(&e),
            None => Ok(JsValue::NULL),
        }
    }

    /// Whether training has stopped by itself (epoch limit or no better validation error).
    pub fn finished(&self) -> bool {
        self.t.finished()
    }

    pub fn max_epochs(&self) -> usize {
        self.t.settings().max_epochs
    }

    /// The weights file (the CLI's `train` output) of the best network so far.
    pub fn weights_json(&self) -> String {
        weights_file(&self.t.model(), &self.t.curve).to_string()
    }
}
