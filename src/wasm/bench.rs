//! The benchmark case of `cargo bench --bench step` from JS (`benches/wasm-step.mjs`): the same
//! frames in wasm, timed by the caller around [`StepBench::run`].

use crate::ekf;
use crate::linalg::Isa;
use crate::run::bench::{STRETCH, StepCase};
use wasm_bindgen::prelude::*;

/// A filter about to step [`STRETCH`] frames of the room loop with a given state size.
#[wasm_bindgen]
pub struct StepBench {
    case: StepCase,
    ready: Option<ekf::Slam>,
}

#[wasm_bindgen]
impl StepBench {
    /// The case of `room-loop.json`'s text with `features` in the state and about `measured`
    /// measured ([`StepCase::new`]).
    #[wasm_bindgen(constructor)]
    pub fn new(scene_json: &str, features: usize, measured: usize) -> Result<StepBench, JsError> {
        let case = StepCase::new(scene_json, features, measured).map_err(|e| JsError::new(&e))?;
        Ok(StepBench { case, ready: None })
    }

    /// The state's size.
    pub fn dim(&self) -> usize {
        self.case.dim()
    }

    /// The number measured at the first frame.
    pub fn measured(&self) -> usize {
        self.case.measured()
    }

    /// Frames per [`StepBench::run`].
    pub fn stretch() -> u32 {
        STRETCH
    }

    /// The kernels of this build: `"simd128"` or `"scalar"`.
    pub fn kernels() -> String {
        Isa::detected().name().to_string()
    }

    /// Copies the filter for the next [`StepBench::run`] (outside the caller's timer).
    pub fn prepare(&mut self) {
        self.ready = Some(self.case.slam().clone());
    }

    /// Steps the prepared copy over the stretch.
    pub fn run(&mut self) -> Result<(), JsError> {
        let slam = self.ready.take().unwrap_or_else(|| self.case.slam().clone());
        self.case.stretch(slam).map(drop).map_err(|e| JsError::new(&e))
    }
}
