//! `fingerwalk generate [--gait walk|run] [--seconds S] ... -o OUT.fwalk.json`:
//! a procedural finger-walk session (for samples, tests and stress runs).

use std::path::Path;

use fingerwalk_core::generator::{self, Gait, GeneratorParams, TurnSegment};

pub struct Args<'a> {
    pub output: &'a Path,
    pub run: bool,
    pub seconds: Option<f32>,
    pub turn_deg_per_s: f32,
    pub turn_from_secs: f32,
    pub turn_to_secs: Option<f32>,
    pub style: Option<String>,
    pub seed: u64,
}

pub fn run(a: Args<'_>) -> anyhow::Result<()> {
    let mut p = if a.run {
        GeneratorParams::run()
    } else {
        GeneratorParams::walk()
    };
    if let Some(s) = a.seconds {
        if !(s.is_finite() && s > 0.0 && s <= 86_400.0) {
            anyhow::bail!("--seconds must be in (0, 86400], got {s}");
        }
        p.duration_secs = s;
    }
    if !a.turn_deg_per_s.is_finite() {
        anyhow::bail!("--turn must be a number of degrees per second");
    }
    if a.turn_deg_per_s != 0.0 {
        p.turns = vec![TurnSegment {
            start_secs: a.turn_from_secs,
            end_secs: a.turn_to_secs.unwrap_or(p.duration_secs),
            rate_deg_per_s: a.turn_deg_per_s,
        }];
    }
    if let Some(style) = a.style {
        fingerwalk_core::session::check_style(&style)
            .map_err(|e| anyhow::anyhow!("--style {style}: {e}"))?;
        p.style = if style == "none" { None } else { Some(style) };
    }
    p.seed = a.seed;
    let mut session = generator::generate(&p);
    let stem = a
        .output
        .file_name()
        .map(|n| {
            n.to_string_lossy()
                .trim_end_matches(".fwalk.json")
                .to_string()
        })
        .unwrap_or_default();
    session.metadata_mut().name = stem;
    session.save(a.output)?;
    eprintln!(
        "wrote {} ({} {:.1} s, {} contacts)",
        a.output.display(),
        if p.gait == Gait::Run { "run" } else { "walk" },
        session.duration_secs(),
        session.all_contacts().left.len() + session.all_contacts().right.len()
    );
    Ok(())
}
