//! Toe sliding weighted by height: a toe that skims the ground late in the
//! swing (or slides while planted) is what an animator sees as a skate, even
//! where the input does not say contact. Each frame's horizontal toe
//! displacement is weighted by how close the toe is to the take's floor.

use glam::Vec3;

use super::series::{Mean, horizontal};

/// Heights (above the take's lowest toe height) at or above this do not
/// count.
pub const TOE_SLIDE_HEIGHT_CM: f64 = 2.5;

/// Weight of a toe at `h_cm` above the floor: `2 - 2^(h / 2.5 cm)` below
/// 2.5 cm (1 on the floor, falling to 0 at 2.5 cm), else 0.
pub fn weight(h_cm: f64) -> f64 {
    if h_cm < TOE_SLIDE_HEIGHT_CM {
        2.0 - (h_cm.max(0.0) / TOE_SLIDE_HEIGHT_CM).exp2()
    } else {
        0.0
    }
}

/// Weighted horizontal displacement (cm/frame) of each toe between `t` and
/// `t + 1`, the height taken at the middle of the step, pooled over frames
/// and both toes. The floor is the lowest toe height of the take (either
/// toe, any frame).
pub fn toe_slide(toes: [&[Vec3]; 2]) -> Mean {
    let mut m = Mean::default();
    let floor = toes
        .iter()
        .flat_map(|t| t.iter().map(|p| p.y))
        .fold(f32::INFINITY, f32::min);
    for track in toes {
        for w in track.windows(2) {
            let h_cm = ((w[0].y + w[1].y) * 0.5 - floor) as f64 * 100.0;
            let d_cm = horizontal(w[1] - w[0]).length() as f64 * 100.0;
            m.push(weight(h_cm) * d_cm);
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights() {
        assert_eq!(weight(0.0), 1.0);
        assert!((weight(1.0) - (2.0 - 0.4f64.exp2())).abs() < 1e-12);
        assert_eq!(weight(2.5), 0.0);
        assert_eq!(weight(10.0), 0.0);
    }

    #[test]
    fn a_toe_sliding_at_one_cm() {
        // Left toe slides 2 cm/frame at 1 cm above the floor; the right toe
        // stands on the floor (it sets the floor).
        let left: Vec<Vec3> = (0..11)
            .map(|t| Vec3::new(0.02 * t as f32, 0.01, 0.0))
            .collect();
        let right = vec![Vec3::ZERO; 11];
        let m = toe_slide([&left, &right]);
        assert_eq!(m.n, 20.0);
        let want = 2.0 * (2.0 - 0.4f64.exp2()) / 2.0; // half the samples slide
        assert!((m.value().unwrap() - want).abs() < 1e-4, "{m:?}");
        // The same slide 3 cm up does not count.
        let high: Vec<Vec3> = left.iter().map(|p| *p + Vec3::Y * 0.02).collect();
        assert!(toe_slide([&high, &right]).value().unwrap() < 1e-9);
        // Vertical motion is not sliding.
        let lifting: Vec<Vec3> = (0..11).map(|t| Vec3::Y * 0.001 * t as f32).collect();
        assert!(toe_slide([&lifting, &right]).value().unwrap() < 1e-9);
    }
}
