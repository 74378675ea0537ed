//! `fingerwalk`: the editor and the command-line subcommands.
//!
//! Exit status: 0 on success, 1 on a user error with a one-line message on
//! stderr. Never a panic for bad input.

mod cli;

use std::process::ExitCode;

use clap::Parser as _;

fn main() -> ExitCode {
    let args = cli::Cli::parse();
    match cli::run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("fingerwalk: error: {}", cli::one_line(&e));
            ExitCode::FAILURE
        }
    }
}
