//! What the panels ask for. UI functions read the state and push
//! [`Command`]s; [`super::app::EditorApp`] applies them in one place after
//! the panels ran (rerun's `TimeControlCommand` pattern), which is also
//! where undo steps are cut and re-synthesis is triggered.

use std::path::PathBuf;

use fingerwalk_core::session::{ContactId, Edit};

/// What is selected on the timeline.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Selection {
    Contact(ContactId),
    /// A steering key by index (stable during a drag: keys cannot pass
    /// their neighbours).
    SteeringKey(usize),
}

#[derive(Clone, Debug, PartialEq)]
pub enum Command {
    /// One session edit (goes through `Editor::apply`).
    Edit(Edit),
    /// A drag starts: the edits until [`Command::EndDrag`] are one undo step.
    BeginDrag,
    EndDrag,
    Undo,
    Redo,
    Select(Option<Selection>),
    DeleteSelection,

    Seek(f32),
    TogglePlay,
    SetLooping(bool),
    StepFrames(i64),

    StartRecording,
    StopRecording,
    Resynthesize,

    NewSession,
    /// Open a session (.fwalk.json) or a BVH (as a reference clip).
    Open(PathBuf),
    Save,
    SaveAs(PathBuf),
    /// Turn the open reference clip into the session (undoable).
    SessionFromReference,
    Quit,
}
