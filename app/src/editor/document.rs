//! The open take: the session's [`Editor`], which holds every change and
//! its undo (replacing the whole session with a new recording or a session
//! made from a BVH is an [`Edit::ReplaceSession`] like any other), plus
//! what only the editor app needs: the file it came from, whether it has
//! unsaved changes, and its identity.
//!
//! A synthesized take belongs to the content it was made from: a
//! [`SynthKey`] is the document's identity (unique in the run, never
//! reused) and the revision of what synthesis reads. A new, opened,
//! recovered or reverted document is a new identity, so its take is always
//! made anew, and an edit, an undo or a replacement is a new revision.

use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};

use fingerwalk_core::session::{Edit, EditRefused, Editor, Session};

/// Identities of documents: one more for every document made in this run.
static NEXT_DOCUMENT: AtomicU64 = AtomicU64::new(1);

/// What a synthesized take was made from: which document, and the
/// revision of its content (everything but the take's settings).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SynthKey {
    pub document: u64,
    pub revision: u64,
}

#[derive(Debug)]
pub struct Document {
    editor: Editor,
    /// Unique among the documents of this run.
    id: u64,
    /// Where the session is saved; None for a new take.
    pub path: Option<PathBuf>,
    /// The editor's revision when the session was last saved; None when
    /// it never was (a recovered take).
    saved_revision: Option<u64>,
}

impl Document {
    /// A document for `session`, clean (no unsaved changes).
    pub fn new(session: Session, path: Option<PathBuf>) -> Self {
        let editor = Editor::new(session);
        Self {
            saved_revision: Some(editor.revision()),
            editor,
            id: NEXT_DOCUMENT.fetch_add(1, Ordering::Relaxed),
            path,
        }
    }

    /// The document's identity: no other document of this run has it.
    pub fn id(&self) -> u64 {
        self.id
    }

    /// The content a synthesized take must have been made from to be this
    /// document's take now.
    pub fn synth_key(&self) -> SynthKey {
        SynthKey {
            document: self.id,
            revision: self.editor.content_revision(),
        }
    }

    /// This state of the document, settings included (what autosave
    /// compares).
    pub fn state_key(&self) -> (u64, u64) {
        (self.id, self.editor.revision())
    }

    /// What Undo would undo, in a few words.
    pub fn undo_label(&self) -> Option<&str> {
        self.editor.undo_label()
    }

    /// What Redo would redo.
    pub fn redo_label(&self) -> Option<&str> {
        self.editor.redo_label()
    }

    pub fn session(&self) -> &Session {
        self.editor.session()
    }

    /// Increases on every change (edit, replacement, undo, redo); never 0,
    /// so that 0 can stand for "nothing synthesized yet".
    pub fn revision(&self) -> u64 {
        self.editor.revision() + 1
    }

    pub fn is_dirty(&self) -> bool {
        self.saved_revision != Some(self.editor.revision())
    }

    /// Marks the current state as saved (to `path`).
    pub fn mark_saved(&mut self, path: Option<PathBuf>) {
        if path.is_some() {
            self.path = path;
        }
        self.saved_revision = Some(self.editor.revision());
    }

    /// Marks the document as changed (e.g. a recovered take never saved).
    pub fn mark_dirty(&mut self) {
        self.saved_revision = None;
    }

    /// Applies one edit through [`Editor::apply`], the one undo boundary.
    pub fn apply(&mut self, edit: Edit) -> Result<(), EditRefused> {
        self.editor.apply(edit)
    }

    /// Replaces the whole session as one undo step
    /// ([`Edit::ReplaceSession`]) that Undo names `label` ("record take-2").
    pub fn replace_session(&mut self, session: Session, label: &str) {
        let before = self.editor.revision();
        // A valid session cannot be refused; nothing to report.
        let _ = self.editor.apply(Edit::ReplaceSession {
            session: Box::new(session),
        });
        if self.editor.revision() != before {
            self.editor.set_last_label(label);
        }
    }

    pub fn begin_group(&mut self) {
        self.editor.begin_group();
    }

    pub fn end_group(&mut self) {
        self.editor.end_group();
    }

    pub fn in_group(&self) -> bool {
        self.editor.in_group()
    }

    pub fn can_undo(&self) -> bool {
        self.editor.can_undo()
    }

    pub fn can_redo(&self) -> bool {
        self.editor.can_redo()
    }

    pub fn undo(&mut self) -> bool {
        self.editor.undo()
    }

    pub fn redo(&mut self) -> bool {
        self.editor.redo()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fingerwalk_core::session::{Contact, ContactId, Foot};
    use glam::Vec2;

    fn session(duration: f32) -> Session {
        Session::new(30.0, duration).unwrap()
    }

    fn add(doc: &mut Document, start: f32) -> ContactId {
        let id = doc.session().next_contact_id();
        doc.apply(Edit::AddContact {
            foot: Foot::Left,
            contact: Contact::stationary(id, start, start + 0.2, Vec2::ZERO),
        })
        .unwrap();
        id
    }

    #[test]
    fn edits_and_replacements_undo_in_order() {
        let mut doc = Document::new(session(5.0), None);
        assert!(!doc.is_dirty());
        add(&mut doc, 0.5);
        assert!(doc.is_dirty());
        doc.replace_session(session(2.0), "replace");
        assert_eq!(doc.session().duration_secs(), 2.0);
        add(&mut doc, 1.0);
        // Undo: the add in the new take, the replacement, the first add.
        assert!(doc.undo());
        assert_eq!(doc.session().contacts(Foot::Left).len(), 0);
        assert!(doc.undo());
        assert_eq!(doc.session().duration_secs(), 5.0);
        assert_eq!(doc.session().contacts(Foot::Left).len(), 1);
        assert!(doc.undo());
        assert_eq!(doc.session().contacts(Foot::Left).len(), 0);
        assert!(!doc.undo());
        // Redo in the same order.
        assert!(doc.redo());
        assert_eq!(doc.session().contacts(Foot::Left).len(), 1);
        assert!(doc.redo());
        assert_eq!(doc.session().duration_secs(), 2.0);
        assert!(doc.redo());
        assert_eq!(doc.session().contacts(Foot::Left).len(), 1);
        assert!(!doc.redo());
    }

    #[test]
    fn a_new_edit_clears_redo() {
        let mut doc = Document::new(session(5.0), None);
        doc.replace_session(session(3.0), "replace");
        assert!(doc.undo());
        add(&mut doc, 0.1);
        assert!(!doc.can_redo());
        assert!(!doc.redo());
    }

    #[test]
    fn a_replacement_during_a_drag_is_its_own_step() {
        let mut doc = Document::new(session(5.0), None);
        doc.begin_group();
        add(&mut doc, 0.5);
        doc.replace_session(session(2.0), "replace");
        assert!(!doc.in_group(), "the drag's group is closed");
        doc.end_group();
        assert!(doc.undo());
        assert_eq!(doc.session().duration_secs(), 5.0);
        assert_eq!(doc.session().contacts(Foot::Left).len(), 1);
        assert!(doc.undo());
        assert_eq!(doc.session().contacts(Foot::Left).len(), 0);
        let rev = doc.revision();
        // Replacing a session by an equal one changes nothing.
        doc.replace_session(doc.session().clone(), "replace");
        assert_eq!(doc.revision(), rev);
        assert!(doc.can_redo());
    }

    #[test]
    fn every_document_is_its_own_synthesis_and_undo_says_what_it_does() {
        let a = Document::new(session(5.0), None);
        let mut b = Document::new(session(5.0), None);
        // Same content, same revision: still not the same take.
        assert_ne!(a.synth_key(), b.synth_key());
        assert_eq!(a.synth_key().revision, b.synth_key().revision);
        let first = b.synth_key();
        add(&mut b, 0.5);
        assert_eq!(b.undo_label(), Some("add a contact"));
        b.replace_session(session(2.0), "record take-1");
        assert_eq!(b.undo_label(), Some("record take-1"));
        let recorded = b.synth_key();
        assert!(b.undo());
        assert_eq!(b.redo_label(), Some("record take-1"));
        assert_eq!(b.undo_label(), Some("add a contact"));
        // Undo past the replacement is another revision again.
        assert_ne!(b.synth_key(), recorded);
        assert_ne!(b.synth_key(), first);
        assert_eq!(b.synth_key().document, first.document);
    }

    #[test]
    fn saving_makes_it_clean() {
        let mut doc = Document::new(session(5.0), None);
        add(&mut doc, 0.5);
        doc.mark_saved(Some(PathBuf::from("x.fwalk.json")));
        assert!(!doc.is_dirty());
        assert_eq!(
            doc.path.as_deref(),
            Some(std::path::Path::new("x.fwalk.json"))
        );
        // A refused edit changes nothing.
        assert!(
            doc.apply(Edit::MoveContact {
                id: ContactId(99),
                delta_secs: 1.0
            })
            .is_err()
        );
        assert!(!doc.is_dirty());
    }
}
