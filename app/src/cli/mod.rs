//! The command line of DESIGN.md: the contract other tools and tests rely on.

mod convert;
mod dataset;
mod export;
mod plot_contacts;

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
    /// Draws foot heights, speeds and the detected contacts of a BVH to a PNG.
    PlotContacts {
        input: PathBuf,
        #[arg(short, long)]
        output: PathBuf,
    },
    /// Network inputs and targets of every frame of a folder of BVH takes.
    Dataset {
        /// Folder of .bvh files.
        #[arg(long)]
        bvh: PathBuf,
        /// Output: OUT.safetensors and OUT.json are written.
        #[arg(short, long)]
        output: PathBuf,
        /// Fraction of takes held out for validation (by take, not frame).
        #[arg(long, default_value_t = 0.1)]
        val_fraction: f32,
    },
}

pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Some(Command::Convert { input, output }) => convert::run(&input, &output),
        Some(Command::PlotContacts { input, output }) => plot_contacts::run(&input, &output),
        Some(Command::Dataset { bvh, output, val_fraction }) => dataset::run(&bvh, &output, val_fraction),
        None => anyhow::bail!(
            "the editor is not built yet; use a subcommand (see `fingerwalk --help`)"
        ),
    }
}
