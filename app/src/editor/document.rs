//! The open take: the session's [`Editor`] (edits and undo) plus what the
//! editor adds on top: undoable replacement of the whole session (a new
//! recording, a session made from a BVH), the file it came from and whether
//! it has unsaved changes.

use std::path::PathBuf;

use fingerwalk_core::session::{Edit, EditRefused, Editor, Session};

/// How many whole-session replacements undo can go back over.
const MAX_REPLACED: usize = 20;

/// What the next redo does: the inner editor's redo, or putting back a
/// replaced session. Kept in order so that undo and redo interleave right.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum RedoKind {
    Edit,
    Replace,
}

#[derive(Debug)]
pub struct Document {
    editor: Editor,
    replaced: Vec<Editor>,
    redo_replaced: Vec<Editor>,
    redo_order: Vec<RedoKind>,
    /// Where the session is saved; None for a new take.
    pub path: Option<PathBuf>,
    /// Increases on every change (edit, undo, redo, replacement), unlike
    /// [`Editor::revision`], which restarts with each replaced editor.
    revision: u64,
    saved_revision: u64,
}

impl Document {
    /// A document for `session`, clean (no unsaved changes).
    pub fn new(session: Session, path: Option<PathBuf>) -> Self {
        Self {
            editor: Editor::new(session),
            replaced: Vec::new(),
            redo_replaced: Vec::new(),
            redo_order: Vec::new(),
            path,
            revision: 1,
            saved_revision: 1,
        }
    }

    pub fn session(&self) -> &Session {
        self.editor.session()
    }

    pub fn revision(&self) -> u64 {
        self.revision
    }

    pub fn is_dirty(&self) -> bool {
        self.revision != self.saved_revision
    }

    /// Marks the current state as saved (to `path`).
    pub fn mark_saved(&mut self, path: Option<PathBuf>) {
        if path.is_some() {
            self.path = path;
        }
        self.saved_revision = self.revision;
    }

    /// Marks the document as changed (e.g. a recovered take never saved).
    pub fn mark_dirty(&mut self) {
        self.saved_revision = 0;
    }

    /// Applies one edit through [`Editor::apply`].
    pub fn apply(&mut self, edit: Edit) -> Result<(), EditRefused> {
        let before = self.editor.revision();
        self.editor.apply(edit)?;
        if self.editor.revision() != before {
            self.changed_forward();
        }
        Ok(())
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

    /// Replaces the whole session as one undo step.
    pub fn replace_session(&mut self, session: Session) {
        self.editor.end_group();
        let old = std::mem::replace(&mut self.editor, Editor::new(session));
        self.replaced.push(old);
        if self.replaced.len() > MAX_REPLACED {
            self.replaced.remove(0);
        }
        self.changed_forward();
    }

    pub fn can_undo(&self) -> bool {
        self.editor.can_undo() || !self.replaced.is_empty()
    }

    pub fn can_redo(&self) -> bool {
        !self.redo_order.is_empty()
    }

    pub fn undo(&mut self) -> bool {
        if self.editor.can_undo() {
            if !self.editor.undo() {
                return false;
            }
            self.redo_order.push(RedoKind::Edit);
        } else if let Some(prev) = self.replaced.pop() {
            let current = std::mem::replace(&mut self.editor, prev);
            self.redo_replaced.push(current);
            self.redo_order.push(RedoKind::Replace);
        } else {
            return false;
        }
        self.revision += 1;
        true
    }

    pub fn redo(&mut self) -> bool {
        let Some(kind) = self.redo_order.pop() else {
            return false;
        };
        match kind {
            RedoKind::Edit => {
                if !self.editor.redo() {
                    return false;
                }
            }
            RedoKind::Replace => {
                let Some(next) = self.redo_replaced.pop() else {
                    return false;
                };
                let current = std::mem::replace(&mut self.editor, next);
                self.replaced.push(current);
            }
        }
        self.revision += 1;
        true
    }

    /// A new change: the redo history is gone (the inner editor clears its
    /// own).
    fn changed_forward(&mut self) {
        self.revision += 1;
        self.redo_order.clear();
        self.redo_replaced.clear();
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
        doc.replace_session(session(2.0));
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
        doc.replace_session(session(3.0));
        assert!(doc.undo());
        add(&mut doc, 0.1);
        assert!(!doc.can_redo());
        assert!(!doc.redo());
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
