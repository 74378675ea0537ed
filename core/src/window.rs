//! Centred moving averages over per-frame series: one definition for the
//! clean-up's smoothing (travel corrections, facing errors) and the
//! retargeting's hips drop.

use std::iter::Sum;
use std::ops::Div;

/// The mean of `values[i - radius ..= i + radius]` for every `i`, the
/// window cut at the ends (fewer values there, no padding).
pub fn centred_mean<T>(values: &[T], radius: usize) -> Vec<T>
where
    T: Copy + Sum<T> + Div<f32, Output = T>,
{
    (0..values.len())
        .map(|i| {
            let (a, b) = (i.saturating_sub(radius), (i + radius + 1).min(values.len()));
            values[a..b].iter().copied().sum::<T>() / (b - a) as f32
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn windows_are_cut_at_the_ends() {
        let m = centred_mean(&[0.0f32, 3.0, 6.0, 9.0], 1);
        assert_eq!(m, vec![1.5, 3.0, 6.0, 7.5]);
        assert_eq!(centred_mean(&[2.0f32], 5), vec![2.0]);
        assert!(centred_mean::<f32>(&[], 2).is_empty());
        let v = centred_mean(&[glam::Vec3::X, glam::Vec3::Y], 1);
        assert_eq!(v, vec![glam::Vec3::new(0.5, 0.5, 0.0); 2]);
    }
}
