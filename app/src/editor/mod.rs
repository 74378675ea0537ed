//! The editor: record finger-walking on a pad, edit the take on a
//! timeline, re-synthesize the motion and export it.
//!
//! Layout: the menu and transport bar on top, the pad on the left, the
//! inspector on the right, the timeline at the bottom and the viewport in
//! the middle. Panels read the state and return [`commands::Command`]s;
//! [`app::EditorApp::apply`] is the one place that changes anything.

pub mod app;
pub mod commands;
pub mod document;
pub mod export_dialog;
pub mod files;
pub mod inspector;
pub mod pad;
pub mod playback;
mod smoke;
pub mod stats;
pub mod synth_worker;
pub mod timeline;
pub mod timeline_map;
pub mod viewport;

use std::path::{Path, PathBuf};

use fingerwalk_core::session::Session;

pub use app::{EditorApp, Launch};
pub use synth_worker::ModelSource;

/// Environment variable: log frame times to stderr.
pub const STATS_ENV: &str = "FINGERWALK_STATS";
/// Environment variable: replay a recording, save a screenshot to this
/// PNG path and quit (the smoke test).
pub const SMOKE_ENV: &str = "FINGERWALK_SMOKE_SCREENSHOT";

/// The sample session the editor opens by default: `samples/walk.fwalk.json`
/// in the current folder, else next to the workspace this binary was built
/// from.
pub fn sample_session_path() -> Option<PathBuf> {
    let candidates = [
        PathBuf::from("samples/walk.fwalk.json"),
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../samples/walk.fwalk.json"),
    ];
    candidates.into_iter().find(|p| p.is_file())
}

/// Opens the editor window on `session` (a `.fwalk.json`), or on a new
/// empty take when None. A session that cannot be read is an error before
/// any window opens.
pub fn run_native(session_path: Option<&Path>, model: ModelSource) -> anyhow::Result<()> {
    let session = match session_path {
        // The error names the file and the field.
        Some(p) => Some(Session::load(p)?),
        None => None,
    };
    let stats = std::env::var_os(STATS_ENV).is_some_and(|v| !v.is_empty() && v != "0");
    let smoke = std::env::var_os(SMOKE_ENV)
        .filter(|v| !v.is_empty())
        .map(PathBuf::from);
    let launch = Launch {
        session,
        session_path: session_path.map(Path::to_path_buf),
        model,
        recovery_path: files::recovery_path(),
        stats,
        smoke_screenshot: smoke,
    };
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("fingerwalk")
            .with_app_id(files::APP_ID)
            .with_inner_size([1400.0, 900.0])
            .with_min_inner_size([800.0, 560.0])
            .with_drag_and_drop(true),
        ..Default::default()
    };
    eframe::run_native(
        "fingerwalk",
        options,
        Box::new(move |cc| Ok(Box::new(EditorApp::new(cc, launch)))),
    )
    .map_err(|e| anyhow::anyhow!("the editor window failed: {e}"))
}
