//! The command line of DESIGN.md: the contract other tools and tests rely on.

mod convert;
mod export;

use std::path::PathBuf;

use clap::{Parser, Subcommand};

#[derive(Parser, Debug)]
#[command(name = "fingerwalk", version, about = "Finger-walking animation authoring")]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Mocap to export, no synthesis: BVH in, .glb, .gltf (+ .bin) or .bvh out.
    Convert {
        /// The BVH file to read.
        input: PathBuf,
        /// Output file; the format follows the extension.
        #[arg(short, long)]
        output: PathBuf,
    },
}

pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Some(Command::Convert { input, output }) => convert::run(&input, &output),
        None => anyhow::bail!(
            "the editor is not built yet; use a subcommand (see `fingerwalk --help`)"
        ),
    }
}
