//! The blend curve the clean-up's fades, the start ease and the
//! retargeting's foot hold share.

/// Smoothstep of `x` clamped to 0..=1: 3x^2 - 2x^3, whose slope is zero at
/// both ends, so that a fade along it starts and stops without a jump in
/// velocity.
pub fn smoothstep(x: f32) -> f32 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn smoothstep_is_flat_at_both_ends_and_clamped() {
        assert_eq!(smoothstep(-1.0), 0.0);
        assert_eq!(smoothstep(0.0), 0.0);
        assert_eq!(smoothstep(0.5), 0.5);
        assert_eq!(smoothstep(1.0), 1.0);
        assert_eq!(smoothstep(2.0), 1.0);
        assert!(smoothstep(0.01) < 0.001 && smoothstep(0.99) > 0.999);
    }
}
