//! Session JSON -> `Session`. A session that loads must also save and load
//! again (a saved file that cannot be reopened loses the take).
#![no_main]

use std::path::Path;

use fingerwalk_core::session::Session;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let path = Path::new("fuzz.fwalk.json");
    if let Ok(session) = Session::from_json_str(text, path) {
        let saved = session.to_json_string();
        if let Err(e) = Session::from_json_str(&saved, path) {
            panic!("a loaded session does not reload after saving: {e}\n{saved}");
        }
    }
});
