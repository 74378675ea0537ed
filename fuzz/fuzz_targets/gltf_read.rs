//! glTF / GLB bytes -> `Motion` (the reader behind `diff`). External buffers
//! resolve under a folder that does not exist, so no file is read.
#![no_main]

use std::path::Path;

use fingerwalk_exporters::gltf_reader::read_slice;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = read_slice(data, Path::new("/nonexistent-fingerwalk-fuzz/fuzz.glb"));
});
