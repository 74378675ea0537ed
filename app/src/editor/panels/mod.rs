//! The editor's panels. Each is a function that reads the app's state and
//! pushes [`super::commands::Command`]s; none changes the session, the
//! files or a setting itself (widgets keep only their own view state: the
//! timeline's zoom, the pad's trails, the camera).

pub mod menu;
pub mod pad_panel;
pub mod prompts;
pub mod shortcuts;
pub mod status;
pub mod timeline_panel;
pub mod toolbar;
pub mod viewport_panel;
