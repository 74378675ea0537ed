//! All tract code lives here (its API changes between releases): load a
//! network once with fixed input shapes and optimise it into a plan that
//! is shared read-only ([`Network`]); each synthesis stream spawns its own
//! run state ([`NetState`]) and runs it one frame at a time with the
//! recurrent state passed explicitly, so that several streams (the live
//! stream, a whole take, a batch on several threads) use one model.

use std::sync::Arc;

use tract_onnx::prelude::*;
use tract_onnx::tract_core::model::TypedSimpleState;

/// One optimised ONNX network with fixed input shapes, shared.
pub struct Network {
    plan: Arc<TypedRunnableModel>,
    input_shapes: Vec<Vec<usize>>,
    output_lens: Vec<usize>,
}

/// One stream's run state of a [`Network`].
pub struct NetState {
    state: TypedSimpleState,
    input_shapes: Vec<Vec<usize>>,
}

impl std::fmt::Debug for NetState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("NetState")
            .field("input_shapes", &self.input_shapes)
            .finish()
    }
}

impl std::fmt::Debug for Network {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Network")
            .field("input_shapes", &self.input_shapes)
            .field("output_lens", &self.output_lens)
            .finish()
    }
}

impl Network {
    /// Loads ONNX bytes with the given input shapes (in input order) and
    /// checks that the outputs have the expected element counts.
    pub fn load(
        bytes: &[u8],
        input_shapes: &[Vec<usize>],
        output_lens: &[usize],
    ) -> Result<Self, String> {
        let mut model = tract_onnx::onnx()
            .model_for_read(&mut &*bytes)
            .map_err(|e| format!("not a readable ONNX model: {e}"))?;
        let declared = model.inputs.len();
        if declared != input_shapes.len() {
            return Err(format!(
                "the network has {declared} inputs, the metadata describes {}",
                input_shapes.len()
            ));
        }
        for (i, shape) in input_shapes.iter().enumerate() {
            model = model
                .with_input_fact(i, f32::fact(shape.as_slice()).into())
                .map_err(|e| format!("input {i} cannot take shape {shape:?}: {e}"))?;
        }
        let typed = model.into_optimized().map_err(|e| {
            format!("the network does not accept the metadata's input shapes: {e:#}")
        })?;
        if typed.outputs.len() != output_lens.len() {
            return Err(format!(
                "the network has {} outputs, the metadata describes {}",
                typed.outputs.len(),
                output_lens.len()
            ));
        }
        for (i, &len) in output_lens.iter().enumerate() {
            let fact = typed
                .outlet_fact(typed.outputs[i])
                .map_err(|e| format!("output {i}: {e}"))?;
            let shape = fact
                .shape
                .as_concrete()
                .map(|s| s.iter().product::<usize>());
            if shape != Some(len) {
                return Err(format!(
                    "output {i} has shape {:?}, the metadata expects {len} values",
                    fact.shape
                ));
            }
        }
        let plan = typed
            .into_runnable()
            .map_err(|e| format!("cannot prepare the network: {e}"))?;
        let network = Self {
            plan,
            input_shapes: input_shapes.to_vec(),
            output_lens: output_lens.to_vec(),
        };
        // A state that cannot be made is an error when loading, not later.
        network.spawn()?;
        Ok(network)
    }

    /// A run state for one stream.
    pub fn spawn(&self) -> Result<NetState, String> {
        let state = self
            .plan
            .spawn()
            .map_err(|e| format!("cannot prepare the network: {e}"))?;
        Ok(NetState {
            state,
            input_shapes: self.input_shapes.clone(),
        })
    }
}

impl NetState {
    /// Runs one call; `inputs` in input order, flat. Outputs are written
    /// into `outputs` (reused buffers).
    pub fn run(&mut self, inputs: &[&[f32]], outputs: &mut [Vec<f32>]) -> Result<(), String> {
        let mut tv: TVec<TValue> = TVec::new();
        for (data, shape) in inputs.iter().zip(&self.input_shapes) {
            let t = Tensor::from_shape(shape, data).map_err(|e| e.to_string())?;
            tv.push(t.into_tvalue());
        }
        let out = self
            .state
            .run(tv)
            .map_err(|e| format!("network failed: {e}"))?;
        for (o, dst) in out.iter().zip(outputs.iter_mut()) {
            let view = o.to_plain_array_view::<f32>().map_err(|e| e.to_string())?;
            dst.clear();
            dst.extend(view.iter().copied());
        }
        Ok(())
    }
}
