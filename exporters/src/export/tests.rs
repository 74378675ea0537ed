//! The pipeline's formats and options, each written and read back.

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::OnceLock;

use fingerwalk_core::Motion;
use fingerwalk_core::generator::{GeneratorParams, generate};
use fingerwalk_core::synth::{self, Model};

use super::*;
use crate::gltf_reader;

/// A synthesized two-second walk (raw, cleaned, the session's contacts),
/// made once per test run.
fn walk() -> &'static (Motion, Motion, [Vec<bool>; 2]) {
    static WALK: OnceLock<(Motion, Motion, [Vec<bool>; 2])> = OnceLock::new();
    WALK.get_or_init(|| {
        let session = generate(&GeneratorParams {
            duration_secs: 2.0,
            ..GeneratorParams::walk()
        });
        let model = Model::builtin().expect("built-in model");
        let r = synth::synthesize(&model, &synth::SynthRequest::new(&session)).expect("synthesis");
        let contacts = r.contacts();
        (r.raw, r.cleaned, contacts)
    })
}

fn take() -> Take<'static> {
    let (raw, cleaned, contacts) = walk();
    Take::synthesized(raw, cleaned, Some(contacts))
}

/// A fresh folder for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("fw-export-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

fn no_progress(_: Progress) {}

fn read_back(path: &Path) -> Motion {
    match Format::from_path(path).expect("format") {
        Format::Bvh => fingerwalk_core::bvh::read_file(path, Default::default()).expect("bvh"),
        _ => gltf_reader::read_file(path).expect("gltf"),
    }
}

fn hips_world(m: &Motion, frame: usize) -> Vec3 {
    let hips = Rig::detect(m.skeleton()).expect("rig").hips;
    let mut world = Vec::new();
    m.world_transforms(frame, &mut world);
    world[hips].translation
}

#[test]
fn formats_are_read_from_the_name_in_any_case() {
    let f = |p: &str| Format::from_path(Path::new(p)).ok();
    assert_eq!(f("a/take.glb"), Some(Format::Glb));
    assert_eq!(f("take.GLB"), Some(Format::Glb));
    assert_eq!(f("take.gltf"), Some(Format::Gltf));
    assert_eq!(f("take.Bvh"), Some(Format::Bvh));
    assert_eq!(f("out/frames"), Some(Format::Png));
    assert_eq!(f("take.fbx"), None);
    assert_eq!(f("plot.png"), None, "one image is not a frame folder");
    assert_eq!(f("take.fwalk.json"), None, "a session is not an export");
    let e = Format::from_path(Path::new("x.fbx")).expect_err("unknown");
    assert_eq!(
        e.to_string(),
        "x.fbx: unknown output format (expected .glb, .gltf or .bvh)"
    );
    assert_eq!(
        Format::motion_file_from_path(Path::new("t.gltf")).ok(),
        Some(Format::Gltf)
    );
    assert!(Format::motion_file_from_path(Path::new("frames")).is_err());
    for format in Format::ALL {
        assert_eq!(Format::from_name(format.name()), Some(format));
        assert!(!format.label().is_empty());
    }
    assert_eq!(Format::from_name("fbx"), None);
}

#[test]
fn output_paths_and_renames_follow_the_format() {
    assert_eq!(
        Format::Glb.output_path(Path::new("a/take")),
        PathBuf::from("a/take.glb")
    );
    assert_eq!(
        Format::Glb.output_path(Path::new("a/take.GLB")),
        PathBuf::from("a/take.GLB")
    );
    assert_eq!(
        Format::Bvh.output_path(Path::new("x.glb")),
        PathBuf::from("x.glb.bvh")
    );
    assert_eq!(
        Format::Png.output_path(Path::new("x.glb")),
        PathBuf::from("x.glb")
    );
    assert_eq!(
        Format::Bvh.rename_for(Path::new("d/take.glb")),
        PathBuf::from("d/take.bvh")
    );
    assert_eq!(
        Format::Png.rename_for(Path::new("d/take.glb")),
        PathBuf::from("d/take_frames")
    );
    assert_eq!(
        Format::Gltf.rename_for(Path::new("take_frames")),
        PathBuf::from("take_frames.gltf")
    );
}

#[test]
fn each_motion_format_is_written_and_reads_back() {
    let dir = scratch("formats");
    let (_, cleaned, _) = walk();
    for format in Format::MOTION_FILES {
        let options = ExportOptions {
            format,
            ..Default::default()
        };
        let w = write_motion(&take(), &dir.join("take"), &options).expect("export");
        assert_eq!(w.path, dir.join(format!("take.{}", format.name())));
        assert_eq!(w.frames, cleaned.frame_count());
        assert_eq!(w.fps, cleaned.fps());
        assert_eq!(w.first_frame_file, None);
        let back = read_back(&w.path);
        assert_eq!(back.frame_count(), cleaned.frame_count(), "{format:?}");
        let d = hips_world(&back, 40).distance(hips_world(cleaned, 40));
        assert!(d < 1e-3, "{format:?}: hips {d} m off");
    }
    assert!(dir.join("take.bin").exists(), ".gltf writes its buffer");
    // The pipeline writes what the writers write: the same bytes.
    assert_eq!(
        std::fs::read(dir.join("take.glb")).expect("glb"),
        gltf_writer::to_glb(cleaned).expect("to_glb")
    );
    let e = write_motion(
        &take(),
        &dir.join("f"),
        &ExportOptions {
            format: Format::Png,
            ..Default::default()
        },
    )
    .expect_err("frames are not a motion file");
    assert!(matches!(e, Error::UnknownFormat { .. }), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn raw_or_cleaned_is_chosen() {
    let dir = scratch("raw");
    let (raw, cleaned, _) = walk();
    let options = ExportOptions {
        format: Format::Bvh,
        raw: true,
        ..Default::default()
    };
    let w = write_motion(&take(), &dir.join("raw.bvh"), &options).expect("raw");
    let back = read_back(&w.path);
    let frame = raw.frame_count() / 2;
    let to_raw = hips_world(&back, frame).distance(hips_world(raw, frame));
    assert!(
        to_raw < 1e-3,
        "raw export is {to_raw} m from the raw motion"
    );
    // The two motions differ (the foot lock moved something), so the test
    // tells them apart.
    let differs = (0..raw.frame_count()).any(|f| {
        raw.translations(f)
            .iter()
            .zip(cleaned.translations(f))
            .any(|(a, b)| a.distance(*b) > 1e-4)
            || raw
                .rotations(f)
                .iter()
                .zip(cleaned.rotations(f))
                .any(|(a, b)| a.angle_between(*b) > 1e-4)
    });
    assert!(differs, "raw and cleaned are the same motion");
    let e = write_motion(&Take::new(cleaned), &dir.join("m.bvh"), &options)
        .expect_err("mocap has no raw motion");
    assert!(matches!(e, Error::NoRawMotion), "{e}");
    assert!(!dir.join("m.bvh").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn frame_rates_resample_and_bad_ones_write_nothing() {
    let dir = scratch("fps");
    let (_, cleaned, _) = walk();
    let options = ExportOptions {
        format: Format::Bvh,
        fps: Some(24.0),
        ..Default::default()
    };
    let w = write_motion(&take(), &dir.join("t24"), &options).expect("24 fps");
    let back = read_back(&w.path);
    assert!((back.fps() - 24.0).abs() < 1e-3, "{}", back.fps());
    assert_eq!(
        back.frame_count(),
        resample::frame_count(cleaned.frame_count(), 30.0, 24.0)
    );
    assert_eq!(w.frames, back.frame_count());
    assert!((back.duration_secs() - cleaned.duration_secs()).abs() < 1.0 / 24.0);
    let bad = ExportOptions {
        fps: Some(5000.0),
        ..options
    };
    let e = write_motion(&take(), &dir.join("bad"), &bad).expect_err("bad fps");
    assert!(e.to_string().contains("frame rate"), "{e}");
    assert!(!dir.join("bad.bvh").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn frame_ranges_cut_the_take_or_the_written_frames() {
    let dir = scratch("range");
    let (_, cleaned, _) = walk();
    let frames = cleaned.frame_count();
    let take_range = ExportOptions {
        format: Format::Bvh,
        frames: FrameRange::Take {
            first: 10,
            last: 29,
        },
        ..Default::default()
    };
    let w = write_motion(&take(), &dir.join("a"), &take_range).expect("take range");
    let back = read_back(&w.path);
    assert_eq!(back.frame_count(), 20);
    assert!(hips_world(&back, 0).distance(hips_world(cleaned, 10)) < 1e-3);
    // A take range is cut before resampling: 20 frames at 30 fps are
    // 19/30 s, 38 frames at 60.
    let at_60 = ExportOptions {
        fps: Some(60.0),
        ..take_range.clone()
    };
    let w = write_motion(&take(), &dir.join("b"), &at_60).expect("take range at 60");
    assert_eq!(w.frames, 39);
    // A written range counts frames at the export rate.
    let written = ExportOptions {
        fps: Some(60.0),
        frames: FrameRange::Written {
            first: 10,
            last: 29,
        },
        ..take_range.clone()
    };
    let w = write_motion(&take(), &dir.join("c"), &written).expect("written range");
    let back = read_back(&w.path);
    assert_eq!(back.frame_count(), 20);
    // Written frame 10 at 60 fps is take frame 5.
    assert!(hips_world(&back, 0).distance(hips_world(cleaned, 5)) < 1e-3);
    for frames_opt in [
        FrameRange::Take {
            first: 5,
            last: frames,
        },
        FrameRange::Take { first: 8, last: 7 },
        FrameRange::Written {
            first: 0,
            last: 2 * frames,
        },
    ] {
        let o = ExportOptions {
            frames: frames_opt,
            ..take_range.clone()
        };
        let e = write_motion(&take(), &dir.join("bad"), &o).expect_err("outside the take");
        assert!(matches!(e, Error::FrameRange { .. }), "{e}");
        assert!(e.to_string().contains("is empty"), "{e}");
    }
    assert!(!dir.join("bad.bvh").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn in_place_keeps_the_hips_over_the_first_frame() {
    let dir = scratch("in-place");
    let (_, cleaned, _) = walk();
    let options = ExportOptions {
        format: Format::Bvh,
        frames: FrameRange::Take {
            first: 5,
            last: cleaned.frame_count() - 1,
        },
        in_place: true,
        ..Default::default()
    };
    let w = write_motion(&take(), &dir.join("p"), &options).expect("in place");
    let back = read_back(&w.path);
    let start = hips_world(cleaned, 5);
    let travelled = hips_world(cleaned, cleaned.frame_count() - 1).distance(start);
    assert!(travelled > 0.5, "the walk goes somewhere ({travelled} m)");
    for f in 0..back.frame_count() {
        let p = hips_world(&back, f);
        let horizontal = Vec3::new(p.x - start.x, 0.0, p.z - start.z).length();
        assert!(horizontal < 1e-3, "frame {f}: hips moved {horizontal} m");
        let y = hips_world(cleaned, f + 5).y;
        assert!((p.y - y).abs() < 1e-3, "frame {f}: the height is kept");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_empty_clip_is_an_error() {
    let (_, cleaned, _) = walk();
    let empty = Motion::new("empty", 30.0, cleaned.skeleton().clone(), vec![], vec![])
        .expect("empty motion");
    let e = write_motion(
        &Take::new(&empty),
        Path::new("never.glb"),
        &ExportOptions::default(),
    )
    .expect_err("no frames");
    assert_eq!(
        e.to_string(),
        "clip 'empty' has no frames: nothing to export"
    );
    assert!(!Path::new("never.glb").exists());
}

/// Small, fast frames.
fn tiny_frames() -> ExportOptions {
    ExportOptions {
        format: Format::Png,
        render: RenderOptions {
            width: 48,
            height: 32,
            supersample: 1,
            ..RenderOptions::default()
        },
        threads: Some(2),
        ..Default::default()
    }
}

fn png_names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .expect("folder")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn frames_are_numbered_from_one_or_as_in_the_whole_sequence() {
    let dir = scratch("frames");
    let (_, cleaned, _) = walk();
    let seen = Mutex::new(Vec::new());
    let record = |p: Progress| seen.lock().expect("lock").push(p);
    let options = ExportOptions {
        frames: FrameRange::Take { first: 4, last: 6 },
        ..tiny_frames()
    };
    let w = export(&take(), &dir.join("a"), &options, &record).expect("frames");
    let stem = frame_file_stem(cleaned.name());
    let file = |n: usize| format!("{stem}_{n:04}.png");
    assert_eq!(w.frames, 3);
    assert_eq!(w.first_frame_file, Some(dir.join("a").join(file(1))));
    assert_eq!(png_names(&dir.join("a")), [file(1), file(2), file(3)]);
    let mut seen = seen.into_inner().expect("lock");
    seen.sort_by_key(|p| p.done);
    assert_eq!(
        seen,
        (1..=3)
            .map(|done| Progress { done, total: 3 })
            .collect::<Vec<_>>()
    );
    let options = ExportOptions {
        frames: FrameRange::Written { first: 4, last: 5 },
        ..tiny_frames()
    };
    write_frames(&take(), &dir.join("b"), &options, &no_progress).expect("frames");
    assert_eq!(png_names(&dir.join("b")), [file(5), file(6)]);
    // The character moves from frame to frame.
    assert_ne!(
        std::fs::read(dir.join("a").join(file(1))).expect("a"),
        std::fs::read(dir.join("a").join(file(3))).expect("a"),
    );
    let img = image::open(dir.join("b").join(file(5))).expect("png");
    assert_eq!((img.width(), img.height()), (48, 32));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn frames_follow_the_orbit_camera_and_check_their_options() {
    let dir = scratch("orbit");
    let one = ExportOptions {
        frames: FrameRange::Written { first: 0, last: 0 },
        ..tiny_frames()
    };
    let orbit = ExportOptions {
        orbit: Some(Orbit {
            yaw_deg: 0.0,
            pitch_deg: 60.0,
            distance: 3.0,
            pan: Vec3::ZERO,
            focal_mm: 35.0,
        }),
        ..one.clone()
    };
    let first = |d: &str| {
        let w = write_frames(
            &take(),
            &dir.join(d),
            if d == "orbit" { &orbit } else { &one },
            &no_progress,
        )
        .expect("frames");
        std::fs::read(w.first_frame_file.expect("a frame file")).expect("frame")
    };
    assert_ne!(
        first("preset"),
        first("orbit"),
        "the orbit moved the camera"
    );
    let bad = ExportOptions {
        render: RenderOptions {
            width: 0,
            ..one.render
        },
        ..one.clone()
    };
    let e = write_frames(&take(), &dir.join("bad"), &bad, &no_progress).expect_err("size 0");
    assert!(matches!(e, Error::Render(_)), "{e}");
    assert!(
        !dir.join("bad").exists(),
        "checked before the folder is made"
    );
    // A folder that cannot be made is named.
    let e = write_frames(&take(), Path::new("/proc/fw-frames"), &one, &no_progress)
        .expect_err("not writable");
    assert!(e.to_string().contains("/proc/fw-frames"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn what_was_written_reads_as_one_line() {
    let w = Written {
        path: PathBuf::from("out/take.glb"),
        frames: 120,
        fps: 29.97,
        first_frame_file: None,
    };
    assert_eq!(w.to_string(), "out/take.glb (120 frames at 29.97 fps)");
    assert_eq!(fps_text(24.0), "24");
    assert_eq!(fps_text(23.976), "23.976");
}

#[test]
fn frame_file_stems_are_safe() {
    assert_eq!(frame_file_stem("walk"), "walk");
    assert_eq!(frame_file_stem(""), "take");
    assert_eq!(frame_file_stem("../a b"), "___a_b");
    assert_eq!(frame_file_stem("Walk-2_x"), "Walk-2_x");
}
