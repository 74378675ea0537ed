//! `--model DIR` or the built-in model, loaded once.

use std::path::Path;

use fingerwalk_core::synth::Model;

pub fn load(dir: Option<&Path>) -> anyhow::Result<Model> {
    Ok(match dir {
        Some(d) => Model::from_dir(d)?,
        None => Model::builtin()?,
    })
}
