//! All tract code lives here (its API changes between releases): load a
//! network once with fixed input shapes and optimise it into a plan that
//! is shared read-only ([`Network`]); each synthesis stream spawns its own
//! run state ([`NetState`]) and runs it one frame at a time with the
//! recurrent state passed explicitly, so that several streams (the live
//! stream, a whole take, a batch on several threads) use one model.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use tract_onnx::prelude::*;
use tract_onnx::tract_core::model::TypedSimpleState;

/// Set once a network has been loaded: tract probes the CPU's features
/// when it first plans a model and keeps the answer for the process, so
/// the kernel family can be chosen only before that.
static LOADED: AtomicBool = AtomicBool::new(false);

/// Every x86-64 instruction-set feature that tract has kernels for, taken
/// away by [`use_portable_kernels`]: what is left are its generic kernels,
/// plain Rust with a fixed summation order.
#[cfg(target_arch = "x86_64")]
const PORTABLE_ISA: &str =
    "-avx,-avx2,-fma,-f16c,-avx512f,-avx512vnni,-avx512fp16,-avxvnni,-amx-int8,-amx-bf16";

/// Runs every network of this process on tract's generic kernels instead
/// of the ones this CPU's features select (AVX-512, FMA, AVX), so that an
/// export is byte-identical on every x86-64 CPU, at about 2.4 times the
/// networks' cost. The fast kernels differ in the last bits from one CPU
/// to another (another tile shape, fused multiply-adds), and a recurrent
/// network carries those bits into every later frame.
///
/// Must be called before the first network is loaded; an error says why
/// not (too late, or not an x86-64 build).
pub fn use_portable_kernels() -> Result<(), String> {
    #[cfg(target_arch = "x86_64")]
    {
        if LOADED.load(Ordering::SeqCst) {
            return Err(
                "the portable kernels must be chosen before the first network is loaded".into(),
            );
        }
        tract_onnx::tract_core::tract_linalg::knobs::TRACT_CPU_ISA
            .set(Some(PORTABLE_ISA.to_string()));
        Ok(())
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        Err("the portable kernels are for x86-64 builds only".into())
    }
}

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
        LOADED.store(true, Ordering::SeqCst);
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
