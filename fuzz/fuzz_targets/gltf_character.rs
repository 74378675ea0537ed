//! glTF / GLB bytes -> a character: its rig with the sole points found on
//! the vertices its feet carry, then its meshes to draw (the accessors
//! read where they lie in the buffer), as `--character CHAR.glb` reads
//! them. External buffers resolve under a folder that does not exist, so
//! no file is read.
#![no_main]

use std::path::Path;

use fingerwalk_exporters::character::{read_character_from, CharacterOptions};
use fingerwalk_exporters::character_mesh::meshes_from;
use fingerwalk_exporters::gltf_reader::GltfFile;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let path = Path::new("/nonexistent-fingerwalk-fuzz/fuzz.glb");
    if let Ok(file) = GltfFile::from_bytes(data.to_vec(), path) {
        let options = CharacterOptions::default();
        if let Ok(character) = read_character_from(&file, &options) {
            let _ = meshes_from(&file, &options, &character);
        }
    }
});
