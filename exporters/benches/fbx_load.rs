//! The time an FBX character takes to load, best of 5: converted to glTF
//! in memory (`character_fbx::read`); read as a character, its rig and
//! the converted glTF a `.glb` output is written into
//! (`LoadedCharacter::load`: what `synth`, `cycle` and the locomotion set
//! read); and read with its meshes to draw (`LoadedCharacter::load_with_look`:
//! the editor and `render`). Each converts the file itself. The very
//! first read, in a fresh process (as one command run reads it: every
//! page of memory new), is printed too; `FBX_BENCH_FIRST=meshes` makes it
//! a read with the meshes. The file is `FBX_BENCH_FILE` (with
//! `FBX_BENCH_MAP`, a bone map, when its bones need one), such as the
//! large one that `tests/tests/fbx.rs::a_10_mb_fbx_loads_in_the_time_printed`
//! makes with Blender: RobotExpressive's meshes subdivided.

use std::path::PathBuf;
use std::time::Instant;

use fingerwalk_exporters::character_export::{CharacterTarget, LoadedCharacter};
use fingerwalk_exporters::character_fbx;

fn main() {
    let Some(path) = std::env::var_os("FBX_BENCH_FILE").map(PathBuf::from) else {
        eprintln!(
            "fbx_load: set FBX_BENCH_FILE to an FBX character (and FBX_BENCH_MAP to its bone map if it needs one)"
        );
        return;
    };
    let map = std::env::var_os("FBX_BENCH_MAP").map(PathBuf::from);
    let size = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
    let target = CharacterTarget {
        path: path.clone(),
        map,
        ..Default::default()
    };
    let first_with_meshes = std::env::var("FBX_BENCH_FIRST").is_ok_and(|v| v == "meshes");
    let first = if first_with_meshes {
        LoadedCharacter::load_with_look(&target)
            .expect("load with meshes")
            .0
    } else {
        LoadedCharacter::load(&target).expect("load")
    }
    .load_time();
    let (mut convert, mut rig, mut look) = (f64::INFINITY, f64::INFINITY, f64::INFINITY);
    for _ in 0..5 {
        let start = Instant::now();
        let file = character_fbx::read(&path).expect("convert");
        convert = convert.min(start.elapsed().as_secs_f64());
        std::hint::black_box(file);
        let c = LoadedCharacter::load(&target).expect("load");
        rig = rig.min(c.load_time().as_secs_f64());
        std::hint::black_box(c);
        let (c, drawn) = LoadedCharacter::load_with_look(&target).expect("load with meshes");
        look = look.min(c.load_time().as_secs_f64());
        std::hint::black_box(drawn);
    }
    println!(
        "{} ({:.1} MB): first read as a character{} in a fresh process {:.0} ms; best of 5: converted to glTF in {:.0} ms, read as a character in {:.0} ms, with its meshes to draw in {:.0} ms",
        path.display(),
        size as f64 / 1e6,
        if first_with_meshes {
            " with its meshes"
        } else {
            ""
        },
        first.as_secs_f64() * 1e3,
        convert * 1e3,
        rig * 1e3,
        look * 1e3
    );
}
