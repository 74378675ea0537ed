//! One feature definition, two paths: mocap -> features -> inputs must equal
//! mocap -> session (saved and loaded) -> inputs.

#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

use fingerwalk_core::features::{self, InputFrame, wrap_angle};
use fingerwalk_core::mocap_session::{session_from_motion, session_inputs};
use fingerwalk_core::session::Session;
use fingerwalk_core::session::pauses::stand_through_pauses;
use fingerwalk_core::{Motion, bvh};
use fingerwalk_tests::{dataset_train_dir, scratch_dir, walking_bvh};

fn assert_same_inputs(a: &[InputFrame], b: &[InputFrame], what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: frame counts");
    let mut worst_yaw = 0f32;
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert_eq!(x.contact, y.contact, "{what}: contacts at frame {i}");
        for k in 0..2 {
            assert!(
                (x.pad[k] - y.pad[k]).length() < 1e-6,
                "{what}: pad {k} at frame {i}: {} vs {}",
                x.pad[k],
                y.pad[k]
            );
        }
        worst_yaw = worst_yaw.max(wrap_angle(x.target_yaw - y.target_yaw).abs());
    }
    // The steering curve is keyed every few frames (smooth interpolation
    // between keys): within 1 degree (the facing metric allows 10).
    assert!(
        worst_yaw.to_degrees() < 1.0,
        "{what}: target facing differs by {} deg",
        worst_yaw.to_degrees()
    );
}

fn check(motion: &Motion, what: &str) {
    let feats = features::compute(motion).unwrap();
    // The session path reads a pause longer than a flight phase as standing
    // (core::session::pauses); the same rule on the direct path. Mocap has
    // no such pause (the longest flight in the dataset is 10 frames), but
    // the fixture's lead-in is one.
    let mut direct = feats.inputs();
    stand_through_pauses(&mut direct, motion.fps());
    let session = session_from_motion(motion, &feats).unwrap();
    let path = scratch_dir("mocap-session").join(format!("{what}.fwalk.json"));
    session.save(&path).unwrap();
    let loaded = Session::load(&path).unwrap();
    assert_eq!(loaded, session, "{what}: session round trip");
    assert_same_inputs(&direct, &session_inputs(&loaded), what);
    assert!(
        feats.contacts.iter().any(|c| c.iter().any(|&x| x)),
        "{what}: has contacts"
    );
}

#[test]
fn fixture_session_gives_the_same_inputs() {
    let m = bvh::parse(
        &walking_bvh(120),
        "dataset-2_walk_normal_999",
        Default::default(),
    )
    .unwrap();
    check(&m, "fixture");
    let s = session_from_motion(&m, &features::compute(&m).unwrap()).unwrap();
    assert_eq!(s.style(), Some("normal"), "style from the file name");
}

#[test]
fn dataset_sessions_give_the_same_inputs() {
    let Some(dir) = dataset_train_dir("dataset_sessions_give_the_same_inputs") else {
        return;
    };
    for name in [
        "dataset-2_walk_normal_001.bvh",
        "dataset-2_run_active_001.bvh",
        "dataset-2_walk-turn-left_elderly_001.bvh",
        "dataset-1_walk-back_happy_001.bvh",
    ] {
        let p = dir.join(name);
        if !p.exists() {
            fingerwalk_tests::skip(
                "dataset_sessions_give_the_same_inputs",
                &format!("{name} is not in the dataset folder"),
                Some(fingerwalk_tests::REQUIRE_DATA_ENV),
            );
            continue;
        }
        let m = bvh::read_file(&p, Default::default()).unwrap();
        check(&m, name);
    }
}
