//! `fingerwalk`: the editor and the command-line subcommands.
//!
//! Exit status: 0 on success, 1 on a user error with a one-line message on
//! stderr. Never a panic for bad input.

mod cli;
mod safetensors;

use std::process::ExitCode;

use clap::Parser as _;

fn main() -> ExitCode {
    let args = cli::Cli::parse();
    match cli::run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // One line: the chain of causes joined, most specific last.
            let msg: Vec<String> = e.chain().map(|c| c.to_string()).collect();
            eprintln!("fingerwalk: error: {}", dedup_chain(&msg));
            ExitCode::FAILURE
        }
    }
}

/// Joins an error chain into one line, skipping causes already contained in
/// the message before them (thiserror messages often embed their source).
fn dedup_chain(parts: &[String]) -> String {
    let mut out = String::new();
    for p in parts {
        if out.contains(p.as_str()) {
            continue;
        }
        if !out.is_empty() {
            out.push_str(": ");
        }
        out.push_str(p.lines().next().unwrap_or_default());
    }
    out
}
