//! `model.json` -> checked metadata: every check `Model::load` makes before
//! it hands the networks to tract.
#![no_main]

use std::path::Path;

use fingerwalk_core::synth::ModelMeta;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = ModelMeta::parse_checked(data, Path::new("fuzz/model.json"));
});
