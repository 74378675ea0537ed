//! BVH text -> `Motion`: any input must give `Ok` or `Err`, never a panic,
//! an overflow, a huge allocation or a hang.
#![no_main]

use fingerwalk_core::bvh::{parse, ReadOptions};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    // `read_file` refuses non-UTF-8 before parsing; the parser sees text only.
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = parse(text, "fuzz", ReadOptions::default());
    }
});
