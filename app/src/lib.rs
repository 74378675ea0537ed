//! The `fingerwalk` editor as a library, so that integration tests
//! (egui_kittest) can drive its panels. The command-line subcommands stay
//! private to the binary.

pub mod editor;
