//! Rendered frames: golden images of a project-made clip (per-pixel
//! tolerance 8/255 per channel, on at most 0.5 % of the pixels; exact
//! otherwise), the camera maths (the follow camera puts the character at
//! the image centre), determinism, and bad options.
//! Regenerate on purpose with `UPDATE_GOLDEN=1 cargo test -p fingerwalk-tests --test render`.

#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

use fingerwalk_core::bvh;
use fingerwalk_exporters::render::{
    self, Background, CameraPreset, RenderError, RenderOptions, Scene,
};
use fingerwalk_tests::{walking_bvh, workspace_root};

fn clip() -> fingerwalk_core::Motion {
    bvh::parse(&walking_bvh(60), "walk_fixture", Default::default()).unwrap()
}

fn small(camera: CameraPreset) -> RenderOptions {
    RenderOptions {
        width: 320,
        height: 180,
        camera,
        ..Default::default()
    }
}

#[test]
fn frames_match_golden_images() {
    let m = clip();
    let scene = Scene::new(&m, None);
    let dir = workspace_root().join("tests/golden/render");
    let update = std::env::var_os("UPDATE_GOLDEN").is_some();
    for (frame, camera) in [
        (0, CameraPreset::Follow),
        (30, CameraPreset::ThreeQuarter),
        (59, CameraPreset::Side),
    ] {
        let (w, h, px) = render::render_frame(&scene, &m, frame, &small(camera)).unwrap();
        let path = dir.join(format!(
            "walk_fixture_{}_{:04}.png",
            camera.name(),
            frame + 1
        ));
        if update {
            std::fs::create_dir_all(&dir).unwrap();
            std::fs::write(&path, render::encode_png(w, h, &px).unwrap()).unwrap();
            continue;
        }
        let golden = image::open(&path)
            .unwrap_or_else(|e| panic!("{}: {e} (run with UPDATE_GOLDEN=1)", path.display()))
            .to_rgba8();
        assert_eq!((golden.width(), golden.height()), (w, h));
        let off = golden
            .as_raw()
            .chunks_exact(4)
            .zip(px.chunks_exact(4))
            .filter(|(a, b)| a.iter().zip(b.iter()).any(|(x, y)| x.abs_diff(*y) > 8))
            .count();
        assert!(
            off * 200 <= (w * h) as usize,
            "{}: {off} pixels differ",
            path.display()
        );
    }
}

#[test]
fn follow_camera_puts_the_character_at_the_centre() {
    let m = clip();
    let scene = Scene::new(&m, None);
    let opts = RenderOptions {
        background: Background::Transparent,
        show_path: false,
        ..small(CameraPreset::Follow)
    };
    let (w, h, px) = render::render_frame(&scene, &m, 20, &opts).unwrap();
    let alpha = |x: u32, y: u32| px[((y * w + x) * 4 + 3) as usize];
    // The follow camera looks at the hips: opaque body pixels at the centre.
    let centre = (w / 2 - 2..w / 2 + 3).flat_map(|x| (h / 2 - 2..h / 2 + 3).map(move |y| (x, y)));
    let opaque = centre.filter(|&(x, y)| alpha(x, y) == 255).count();
    assert!(
        opaque >= 12,
        "only {opaque} of 25 centre pixels are the character"
    );
    // And not a quarter of the image to the side (only floor there: the
    // transparent floor has no opaque pixels away from grid lines).
    let side = (w / 4 - 2..w / 4 + 3).flat_map(|x| (h / 2 - 2..h / 2 + 3).map(move |y| (x, y)));
    assert_eq!(side.filter(|&(x, y)| alpha(x, y) == 255).count(), 0);
    // The sky in the top corners is transparent.
    assert_eq!(alpha(0, 0), 0);
    assert_eq!(alpha(w - 1, 0), 0);
}

#[test]
fn rendering_is_deterministic() {
    let m = clip();
    let scene = Scene::new(&m, None);
    let a = render::render_frame(&scene, &m, 10, &small(CameraPreset::Follow)).unwrap();
    let b = render::render_frame(&scene, &m, 10, &small(CameraPreset::Follow)).unwrap();
    assert_eq!(
        render::encode_png(a.0, a.1, &a.2).unwrap(),
        render::encode_png(b.0, b.1, &b.2).unwrap()
    );
}

#[test]
fn bad_options_are_refused() {
    let m = clip();
    let scene = Scene::new(&m, None);
    let bad = |o: RenderOptions| render::render_frame(&scene, &m, 0, &o).unwrap_err();
    assert_eq!(
        bad(RenderOptions {
            width: 0,
            ..Default::default()
        }),
        RenderError::Size(0, 720)
    );
    assert_eq!(
        bad(RenderOptions {
            height: 100_000,
            ..Default::default()
        }),
        RenderError::Size(1280, 100_000)
    );
    assert!(matches!(
        bad(RenderOptions {
            focal_mm: 0.0,
            ..Default::default()
        }),
        RenderError::Focal(_)
    ));
    assert!(matches!(
        bad(RenderOptions {
            supersample: 9,
            ..Default::default()
        }),
        RenderError::Supersample(9)
    ));
    // Full HD works.
    let (w, h, _) = render::render_frame(
        &scene,
        &m,
        0,
        &RenderOptions {
            width: 1920,
            height: 1080,
            supersample: 1,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!((w, h), (1920, 1080));
    assert_eq!(
        render::frame_path(std::path::Path::new("out"), "walk", 0),
        std::path::Path::new("out/walk_0001.png")
    );
}
