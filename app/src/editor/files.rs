//! Files: opening a session or a BVH, recent files, the recovery file that
//! autosave writes, and an in-app file dialog (a path field and a list of
//! the folder's entries: no GTK or portal needed).

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use fingerwalk_core::session::Session;
use fingerwalk_core::{FileKind, Motion};
use fingerwalk_exporters::export::Format;

/// The application id: eframe's storage folder name.
pub const APP_ID: &str = "fingerwalk";
/// How many recent files are remembered.
const MAX_RECENT: usize = 10;

/// What a path opened as.
pub enum Opened {
    Session(Session),
    /// A BVH: shown as a reference clip; can be turned into a session.
    Reference(Motion),
}

/// Opens a session (`.json`) or a BVH (`.bvh`), by extension.
pub fn open_path(path: &Path) -> anyhow::Result<Opened> {
    match FileKind::from_path(path) {
        Some(FileKind::Bvh) => {
            let m = fingerwalk_core::bvh::read_file(path, Default::default())
                .with_context(|| format!("{}: cannot read the BVH", path.display()))?;
            Ok(Opened::Reference(m))
        }
        Some(FileKind::Session) => Ok(Opened::Session(Session::load(path)?)),
        _ => anyhow::bail!(
            "{}: not a session (.fwalk.json) or a BVH (.bvh)",
            path.display()
        ),
    }
}

/// Where autosave writes the unsaved take: eframe's storage folder
/// (`$XDG_DATA_HOME/fingerwalk` on Linux).
pub fn recovery_path() -> Option<PathBuf> {
    eframe::storage_dir(APP_ID).map(|d| d.join("recovery.fwalk.json"))
}

/// Most recent first, no duplicates.
pub fn push_recent(recent: &mut Vec<PathBuf>, path: &Path) {
    let p = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
    recent.retain(|r| r != &p);
    recent.insert(0, p);
    recent.truncate(MAX_RECENT);
}

/// The folder new takes are saved in when they have none: `~/fingerwalk`
/// (made when needed), or the current folder without a home.
pub fn takes_dir() -> PathBuf {
    match std::env::var_os("HOME").filter(|h| !h.is_empty()) {
        Some(home) => {
            let dir = PathBuf::from(home).join("fingerwalk");
            // The dialog lists it; a failure shows there.
            let _ = std::fs::create_dir_all(&dir);
            dir
        }
        None => std::env::current_dir().unwrap_or_else(|_| PathBuf::from(".")),
    }
}

/// Whether `path` is one of the samples shipped in a fingerwalk checkout
/// (`samples/` beside the workspace's `Cargo.toml`): Save never writes over
/// one (it asks where, as for a new take).
pub fn is_shipped_sample(path: &Path) -> bool {
    let Ok(full) = path.canonicalize() else {
        return false;
    };
    let Some(dir) = full
        .parent()
        .filter(|d| d.file_name() == Some("samples".as_ref()))
    else {
        return false;
    };
    dir.parent().is_some_and(|root| {
        root.join("app/src/editor").is_dir()
            && std::fs::read_to_string(root.join("Cargo.toml"))
                .is_ok_and(|text| text.contains("[workspace]"))
    })
}

/// Where Save As starts: the take's own folder (or [`takes_dir`] for a
/// take that has no file yet or a shipped sample) and a name that no file
/// there has, from the take's name, so that saving never replaces a file
/// by accident.
pub fn save_as_start(current: Option<&Path>, take_name: &str) -> PathBuf {
    let dir = current
        .filter(|p| !is_shipped_sample(p))
        .and_then(Path::parent)
        .filter(|d| !d.as_os_str().is_empty())
        .map_or_else(takes_dir, Path::to_path_buf);
    unused_name(&dir, &safe_stem(take_name))
}

/// A take's name as a file name: letters, digits, `-` and `_` (others
/// become `-`), "take" when nothing is left.
fn safe_stem(take_name: &str) -> String {
    let stem: String = take_name
        .chars()
        .map(|c| {
            if c.is_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '-'
            }
        })
        .collect();
    if stem.trim_matches('-').is_empty() {
        "take".to_owned()
    } else {
        stem
    }
}

/// Where an export goes by default: beside the take's file and named
/// after it (`walk.fwalk.json` -> `walk.glb`); a take without a file (or a
/// shipped sample) goes to [`takes_dir`], named after the take.
pub fn export_start(session: Option<&Path>, take_name: &str, format: Format) -> PathBuf {
    let ext = fingerwalk_core::session::FILE_EXTENSION;
    let file_stem = session.and_then(Path::file_name).map(|n| {
        let n = n.to_string_lossy();
        n.strip_suffix(ext).unwrap_or(&n).to_owned()
    });
    let base = match session.filter(|p| !is_shipped_sample(p)) {
        Some(p) => p.with_file_name(file_stem.unwrap_or_else(|| safe_stem(take_name))),
        None => takes_dir().join(file_stem.map_or_else(|| safe_stem(take_name), |s| safe_stem(&s))),
    };
    format.output_path(&base)
}

/// `dir/stem.fwalk.json`, or `stem-2`, `stem-3`, ... when that exists.
fn unused_name(dir: &Path, stem: &str) -> PathBuf {
    let ext = fingerwalk_core::session::FILE_EXTENSION;
    let first = dir.join(format!("{stem}{ext}"));
    if !first.exists() {
        return first;
    }
    (2..)
        .map(|n| dir.join(format!("{stem}-{n}{ext}")))
        .find(|p| !p.exists())
        .unwrap_or(first)
}

/// What a file dialog is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DialogPurpose {
    Open,
    SaveAs,
}

/// The in-app file dialog.
pub struct FileDialog {
    pub purpose: DialogPurpose,
    pub dir: String,
    pub name: String,
    entries: Vec<(String, bool)>,
    listed_dir: Option<PathBuf>,
    error: Option<String>,
}

/// What the dialog returned this frame.
pub enum DialogOutcome {
    Open,
    Cancelled,
    Chosen(PathBuf),
}

impl FileDialog {
    pub fn new(purpose: DialogPurpose, start: Option<&Path>) -> Self {
        let (dir, name) = match start {
            Some(p) if p.is_dir() => (p.to_path_buf(), String::new()),
            Some(p) => (
                p.parent()
                    .map_or_else(|| PathBuf::from("."), Path::to_path_buf),
                p.file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default(),
            ),
            None => (
                std::env::current_dir().unwrap_or_else(|_| PathBuf::from(".")),
                String::new(),
            ),
        };
        let name = if name.is_empty() && purpose == DialogPurpose::SaveAs {
            "take.fwalk.json".to_owned()
        } else {
            name
        };
        Self {
            purpose,
            dir: dir.to_string_lossy().into_owned(),
            name,
            entries: Vec::new(),
            listed_dir: None,
            error: None,
        }
    }

    fn refresh(&mut self) {
        let dir = PathBuf::from(&self.dir);
        if self.listed_dir.as_ref() == Some(&dir) {
            return;
        }
        self.listed_dir = Some(dir.clone());
        self.entries.clear();
        match std::fs::read_dir(&dir) {
            Ok(rd) => {
                for e in rd.flatten() {
                    let name = e.file_name().to_string_lossy().into_owned();
                    if name.starts_with('.') {
                        continue;
                    }
                    let is_dir = e.file_type().is_ok_and(|t| t.is_dir());
                    let kind = FileKind::from_path(Path::new(&name));
                    if is_dir || matches!(kind, Some(FileKind::Session | FileKind::Bvh)) {
                        self.entries.push((name, is_dir));
                    }
                }
                self.entries
                    .sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
                self.error = None;
            }
            Err(e) => self.error = Some(format!("{}: {e}", dir.display())),
        }
    }
}

pub fn file_dialog_ui(ctx: &egui::Context, dlg: &mut FileDialog) -> DialogOutcome {
    dlg.refresh();
    let title = match dlg.purpose {
        DialogPurpose::Open => "Open a session or a BVH",
        DialogPurpose::SaveAs => "Save the session as",
    };
    let mut outcome = DialogOutcome::Open;
    let modal = egui::Modal::new(super::ids::file_dialog()).show(ctx, |ui| {
        ui.set_width(520.0);
        ui.heading(title);
        ui.horizontal(|ui| {
            ui.label("Folder");
            ui.add(egui::TextEdit::singleline(&mut dlg.dir).desired_width(380.0));
            if ui.button("Up").clicked()
                && let Some(p) = Path::new(&dlg.dir).parent()
            {
                dlg.dir = p.to_string_lossy().into_owned();
            }
        });
        egui::ScrollArea::vertical()
            .max_height(260.0)
            .show(ui, |ui| {
                let mut go_into = None;
                for (name, is_dir) in &dlg.entries {
                    let label = if *is_dir {
                        format!("[{name}]")
                    } else {
                        name.clone()
                    };
                    let r = ui.selectable_label(!is_dir && *name == dlg.name, label);
                    if r.clicked() {
                        if *is_dir {
                            go_into = Some(name.clone());
                        } else {
                            dlg.name = name.clone();
                        }
                    }
                    if r.double_clicked() && !is_dir {
                        outcome = DialogOutcome::Chosen(Path::new(&dlg.dir).join(name));
                    }
                }
                if let Some(d) = go_into {
                    dlg.dir = Path::new(&dlg.dir).join(d).to_string_lossy().into_owned();
                }
            });
        ui.horizontal(|ui| {
            ui.label("File");
            ui.add(egui::TextEdit::singleline(&mut dlg.name).desired_width(380.0));
        });
        if let Some(e) = &dlg.error {
            ui.colored_label(egui::Color32::RED, e);
        }
        ui.horizontal(|ui| {
            let ok = match dlg.purpose {
                DialogPurpose::Open => "Open",
                DialogPurpose::SaveAs => "Save",
            };
            if ui
                .add_enabled(!dlg.name.trim().is_empty(), egui::Button::new(ok))
                .clicked()
            {
                let mut p = Path::new(&dlg.dir).join(dlg.name.trim());
                if dlg.purpose == DialogPurpose::SaveAs && !FileKind::Session.matches(&p) {
                    p = PathBuf::from(format!("{}.fwalk.json", p.to_string_lossy()));
                }
                outcome = DialogOutcome::Chosen(p);
            }
            if ui.button("Cancel").clicked() {
                outcome = DialogOutcome::Cancelled;
            }
        });
    });
    if modal.should_close() && matches!(outcome, DialogOutcome::Open) {
        outcome = DialogOutcome::Cancelled;
    }
    outcome
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recent_files_are_unique_and_bounded() {
        let mut r = Vec::new();
        for i in 0..15 {
            push_recent(&mut r, Path::new(&format!("/nonexistent/{i}.fwalk.json")));
        }
        push_recent(&mut r, Path::new("/nonexistent/14.fwalk.json"));
        assert_eq!(r.len(), MAX_RECENT);
        assert_eq!(r[0], PathBuf::from("/nonexistent/14.fwalk.json"));
        assert_eq!(r[1], PathBuf::from("/nonexistent/13.fwalk.json"));
    }

    #[test]
    fn the_samples_of_a_checkout_are_shipped_samples_and_copies_are_not() {
        let here = Path::new(env!("CARGO_MANIFEST_DIR")).join("../samples/walk.fwalk.json");
        assert!(is_shipped_sample(&here), "{}", here.display());
        let root = std::env::temp_dir().join(format!("fw-sample-{}", std::process::id()));
        std::fs::create_dir_all(root.join("app/src/editor")).expect("dir");
        std::fs::create_dir_all(root.join("samples")).expect("dir");
        std::fs::create_dir_all(root.join("mine")).expect("dir");
        let sample = root.join("samples/walk.fwalk.json");
        let copy = root.join("mine/walk.fwalk.json");
        std::fs::write(&sample, "{}").expect("write");
        std::fs::write(&copy, "{}").expect("write");
        std::fs::write(root.join("Cargo.toml"), "[package]\n").expect("write");
        assert!(!is_shipped_sample(&sample), "not a workspace");
        std::fs::write(root.join("Cargo.toml"), "[workspace]\n").expect("write");
        assert!(is_shipped_sample(&sample));
        assert!(!is_shipped_sample(&copy), "a copy elsewhere is the user's");
        assert!(!is_shipped_sample(&root.join("samples/none.fwalk.json")));
        // Save As from a sample starts in the user's folder.
        assert_eq!(
            save_as_start(Some(&sample), "walk").parent(),
            Some(takes_dir().as_path())
        );
        std::fs::remove_dir_all(&root).ok();
    }

    #[test]
    fn save_as_never_offers_an_existing_file() {
        let dir = std::env::temp_dir().join(format!("fw-save-as-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let current = dir.join("walk.fwalk.json");
        let first = save_as_start(Some(&current), "take-3");
        assert_eq!(first, dir.join("take-3.fwalk.json"));
        std::fs::write(&first, "{}").expect("write");
        std::fs::write(dir.join("take-3-2.fwalk.json"), "{}").expect("write");
        assert_eq!(
            save_as_start(Some(&current), "take-3"),
            dir.join("take-3-3.fwalk.json")
        );
        // Odd names become safe file names.
        assert_eq!(
            save_as_start(Some(&current), "a/b c"),
            dir.join("a-b-c.fwalk.json")
        );
        assert_eq!(
            save_as_start(Some(&current), ""),
            dir.join("take.fwalk.json")
        );
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn exports_go_beside_the_take_and_are_named_after_it() {
        let dir = std::env::temp_dir().join(format!("fw-export-start-{}", std::process::id()));
        let take = dir.join("my walk.fwalk.json");
        assert_eq!(
            export_start(Some(&take), "take-2", Format::Glb),
            dir.join("my walk.glb")
        );
        assert_eq!(
            export_start(Some(&take), "", Format::Bvh),
            dir.join("my walk.bvh")
        );
        // PNG frames: a folder of that name.
        assert_eq!(
            export_start(Some(&take), "", Format::Png),
            dir.join("my walk")
        );
        // No file yet: the takes folder, named after the take.
        assert_eq!(
            export_start(None, "take-3", Format::Glb),
            takes_dir().join("take-3.glb")
        );
        // A shipped sample is not written beside.
        let sample = Path::new(env!("CARGO_MANIFEST_DIR")).join("../samples/walk.fwalk.json");
        assert_eq!(
            export_start(Some(&sample), "walk", Format::Glb),
            takes_dir().join("walk.glb")
        );
    }

    #[test]
    fn unknown_files_are_a_clear_error() {
        let e = open_path(Path::new("/nonexistent/x.txt"))
            .err()
            .map(|e| e.to_string());
        assert!(e.is_some_and(|m| m.contains("not a session")));
    }
}
