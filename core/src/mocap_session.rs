//! The session a finger-walker would have made for a mocap clip: contacts
//! and pad positions (each contact's world spot, as a finger stays put:
//! [`MotionFeatures::contact_pad`]) from the contact detector, steering from the smoothed
//! facing, style from the file name. With [`session_inputs`], the other
//! path to the network inputs: mocap -> session -> inputs must equal
//! mocap -> features -> inputs (one definition, two paths).

use glam::Vec2;

use crate::features::{InputFrame, MotionFeatures, runs};
use crate::labels::parse_clip_name;
use crate::session::pauses::stand_through_pauses;
use crate::session::{
    Contact, ContactId, Contacts, Foot, Interpolation, Metadata, PadSample, Session, SessionParts,
    SteeringKey, check_style,
};
use crate::{Error, Motion, Result};

/// Steering keys are placed every this many frames (and at the last frame);
/// the smooth (monotone cubic) curve through them follows the facing within
/// a fraction of a degree.
pub const STEERING_KEY_EVERY_FRAMES: usize = 5;

/// Builds the session of a clip from its features.
pub fn session_from_motion(motion: &Motion, feats: &MotionFeatures) -> Result<Session> {
    let fps = motion.fps();
    let n = feats.frame_count();
    if n < 2 {
        return Err(Error::Motion(format!(
            "clip '{}' has {n} frame(s); a session needs at least 2",
            motion.name()
        )));
    }
    let mut parts = SessionParts::empty((n - 1) as f32 / fps);
    parts.fps = fps;
    parts.pad_to_ground_scale = 1.0;
    let mut next_id = 1u64;
    let mut lists: [Vec<Contact>; 2] = Default::default();
    for foot in Foot::BOTH {
        let k = foot.index();
        for (a, b) in runs(&feats.contacts[k], true) {
            let samples = (a..b)
                .map(|i| PadSample {
                    time_secs: i as f32 / fps,
                    pad_position: feats.contact_pad[k][i],
                })
                .collect();
            lists[k].push(Contact {
                id: ContactId(next_id),
                start_secs: a as f32 / fps,
                end_secs: (b - 1) as f32 / fps,
                samples,
            });
            next_id += 1;
        }
    }
    let [left, right] = lists;
    parts.contacts = Contacts { left, right };
    let mut frames: Vec<usize> = (0..n).step_by(STEERING_KEY_EVERY_FRAMES).collect();
    if frames.last() != Some(&(n - 1)) {
        frames.push(n - 1);
    }
    parts.steering = frames
        .into_iter()
        .map(|i| SteeringKey::new(i as f32 / fps, feats.yaw[i], Interpolation::Smooth))
        .collect();
    parts.style = parse_clip_name(motion.name())
        .map(|l| l.style)
        .filter(|s| check_style(s).is_ok());
    parts.metadata = Metadata {
        name: motion.name().to_string(),
        created_by: format!("fingerwalk {} session-from-bvh", env!("CARGO_PKG_VERSION")),
        notes: String::new(),
        ..Default::default()
    };
    Session::from_parts(parts)
        .map_err(|e| Error::Motion(format!("session of '{}': {e}", motion.name())))
}

/// The network inputs of every frame of a session: contact flags and pad
/// positions (ground metres) per foot, and the target facing. Pauses longer
/// than a flight phase are standing ([`crate::session::pauses`]).
pub fn session_inputs(session: &Session) -> Vec<InputFrame> {
    let mut inputs = contact_inputs(session);
    stand_through_pauses(&mut inputs, session.fps());
    inputs
}

/// The network inputs as the session's contacts say, pauses as they are.
fn contact_inputs(session: &Session) -> Vec<InputFrame> {
    (0..session.frame_count())
        .map(|i| {
            let t = session.time_of_frame(i);
            let mut f = InputFrame {
                target_yaw: session.facing_at(t),
                ..Default::default()
            };
            for foot in Foot::BOTH {
                if let Some(p) = session.contact_at(foot, t) {
                    f.contact[foot.index()] = true;
                    f.pad[foot.index()] = p;
                } else {
                    f.pad[foot.index()] = Vec2::ZERO;
                }
            }
            f
        })
        .collect()
}
