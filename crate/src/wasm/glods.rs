//! The GLODS optimiser (paper §5.2, `crate::glods`) exported to JavaScript as an ask/tell
//! object, so the page drives it with its own pool of simulation workers: `ask()` gives a
//! batch of `{id, x}` points, the workers evaluate them in any order, `tell([{id, f}])` returns
//! the values (`f` a number; `NaN`, `Infinity` or `null` for a failed evaluation). The state is
//! a JSON string (`state_json()` / `GlodsOptimizer.fromStateJson()`), so a study can be paused,
//! stored and resumed. The same settings and values give the same points as the native crate.

use serde::{Deserialize, Serialize};
use wasm_bindgen::prelude::*;

use crate::glods::{EvaluationResult, Glods, GlodsConfig};

/// One value from the page; `f` missing or null means a failed evaluation.
#[derive(Deserialize)]
struct ToldValue {
    id: u64,
    #[serde(default)]
    f: Option<f64>,
}

#[derive(Serialize)]
struct BestPoint {
    id: u64,
    x: Vec<f64>,
    f: f64,
}

fn to_js<T: Serialize>(value: &T) -> Result<JsValue, JsError> {
    serde_wasm_bindgen::to_value(value).map_err(|e| JsError::new(&format!("glods: {e}")))
}

/// GLODS as an ask/tell object.
#[wasm_bindgen]
pub struct GlodsOptimizer {
    inner: Glods,
}

#[wasm_bindgen]
impl GlodsOptimizer {
    /// `config_json`: the GLODS settings (`lower`, `upper` required; `budget`, `seed`,
    /// `search`, `poll`, `polling`, `decrease`, `initial_step`, … optional). Errors name the
    /// field.
    #[wasm_bindgen(constructor)]
    pub fn new(config_json: &str) -> Result<GlodsOptimizer, JsError> {
        let config: GlodsConfig = serde_json::from_str(config_json).map_err(|e| {
            JsError::new(&format!(
                "glods config: line {}, column {}: {e}",
                e.line(),
                e.column()
            ))
        })?;
        let inner = Glods::new(config).map_err(|e| JsError::new(&format!("glods config: {e}")))?;
        Ok(GlodsOptimizer { inner })
    }

    /// Restores an optimiser from `state_json()`.
    #[wasm_bindgen(js_name = fromStateJson)]
    pub fn from_state_json(state: &str) -> Result<GlodsOptimizer, JsError> {
        let inner = Glods::from_state_json(state).map_err(|e| JsError::new(&e.to_string()))?;
        Ok(GlodsOptimizer { inner })
    }

    /// The next batch `{batch, points: [{id, x}]}`; empty `points` when finished.
    pub fn ask(&mut self) -> Result<JsValue, JsError> {
        to_js(&self.inner.ask())
    }

    /// Values `[{id, f}]` of asked points, in any order, all at once or a few at a time.
    pub fn tell(&mut self, results: JsValue) -> Result<(), JsError> {
        let told: Vec<ToldValue> = serde_wasm_bindgen::from_value(results)
            .map_err(|e| JsError::new(&format!("glods tell: expected [{{id, f}}]: {e}")))?;
        let results: Vec<EvaluationResult> = told
            .into_iter()
            .map(|t| EvaluationResult {
                id: t.id,
                f: t.f.unwrap_or(f64::NAN),
            })
            .collect();
        self.inner
            .tell(&results)
            .map_err(|e| JsError::new(&format!("glods tell: {e}")))
    }

    /// Changes the budget (at least the evaluations already asked); a run that ended on its
    /// budget goes on when the new one is larger.
    pub fn set_budget(&mut self, budget: usize) -> Result<(), JsError> {
        self.inner.set_budget(budget).map_err(|e| JsError::new(&format!("glods budget: {e}")))
    }

    /// The full state as JSON.
    pub fn state_json(&self) -> String {
        self.inner.state_json()
    }

    /// `{id, x, f}` of the best finite evaluation, or null.
    pub fn best(&self) -> Result<JsValue, JsError> {
        match self.inner.best() {
            Some((x, f, id)) => to_js(&BestPoint { id, x, f }),
            None => Ok(JsValue::NULL),
        }
    }

    /// The active points `[{x, f, step, radius, evaluation}]`, best first.
    pub fn active_points(&self) -> Result<JsValue, JsError> {
        to_js(&self.inner.active_points())
    }

    pub fn is_finished(&self) -> bool {
        self.inner.is_finished()
    }

    /// Why the run ended, as a sentence; undefined while it runs.
    pub fn finish_message(&self) -> Option<String> {
        self.inner.finish_reason().map(|r| r.to_string())
    }

    /// Evaluations asked so far.
    pub fn evaluations_used(&self) -> usize {
        self.inner.evaluations_used()
    }

    /// FNV-1a fingerprint of the evaluation log (ids, points and values, bit for bit), to
    /// check that two runs — in the browser and natively — evaluated the same sequence.
    pub fn fingerprint(&self) -> String {
        format!(
            "{:016x}",
            crate::glods::optimizer::fingerprint(self.inner.evaluations())
        )
    }
}
