//! FFT plans by length whose bits depend on the length only, never on what was planned before.
//!
//! `rustfft`'s planners (6.4) re-use the FFTs they already hold as steps of a new plan (the AVX
//! planner's `replan_with_cache`): a plan of length 8192 made after one of 2048 may be built on
//! that 2048, while a fresh planner builds it on another base. Both are exact to rounding, but
//! their rounding differs, so an impulse response rendered by a renderer that has rendered other
//! lengths before differed in its last bits from the same response rendered by a fresh one. A
//! run resumed from a checkpoint (fresh renderers and convolvers) then drifted from the
//! uninterrupted run at float level a few updates later. [`FftPlans`] makes every plan with a
//! planner of its own and keeps it, so that equal lengths always get equal plans.

use std::collections::HashMap;
use std::sync::Arc;

use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};
use rustfft::{Fft, FftPlanner};

/// Real and complex FFT plans by length (`f32`), each made by a fresh planner.
#[derive(Default)]
pub struct FftPlans {
    real_forward: HashMap<usize, Arc<dyn RealToComplex<f32>>>,
    real_inverse: HashMap<usize, Arc<dyn ComplexToReal<f32>>>,
    complex_inverse: HashMap<usize, Arc<dyn Fft<f32>>>,
}

impl std::fmt::Debug for FftPlans {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut lens: Vec<usize> = self
            .real_forward
            .keys()
            .chain(self.real_inverse.keys())
            .chain(self.complex_inverse.keys())
            .copied()
            .collect();
        lens.sort_unstable();
        lens.dedup();
        f.debug_struct("FftPlans").field("lengths", &lens).finish()
    }
}

impl FftPlans {
    /// No plans yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// The real-to-complex forward FFT of `len` samples.
    pub fn real_forward(&mut self, len: usize) -> Arc<dyn RealToComplex<f32>> {
        Arc::clone(
            self.real_forward
                .entry(len)
                .or_insert_with(|| RealFftPlanner::new().plan_fft_forward(len)),
        )
    }

    /// The complex-to-real inverse FFT of `len` samples (unnormalised).
    pub fn real_inverse(&mut self, len: usize) -> Arc<dyn ComplexToReal<f32>> {
        Arc::clone(
            self.real_inverse
                .entry(len)
                .or_insert_with(|| RealFftPlanner::new().plan_fft_inverse(len)),
        )
    }

    /// The complex inverse FFT of `len` points (unnormalised).
    pub fn complex_inverse(&mut self, len: usize) -> Arc<dyn Fft<f32>> {
        Arc::clone(
            self.complex_inverse
                .entry(len)
                .or_insert_with(|| FftPlanner::new().plan_fft_inverse(len)),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spectrum_bits(plan: &Arc<dyn RealToComplex<f32>>, len: usize) -> Vec<u32> {
        let mut x: Vec<f32> = (0..len)
            .map(|i| ((i as f32) * 0.37).sin() + 0.25 * ((i as f32) * 1.91).cos())
            .collect();
        let mut y = plan.make_output_vec();
        plan.process(&mut x, &mut y).expect("lengths from the plan");
        y.iter()
            .flat_map(|c| [c.re.to_bits(), c.im.to_bits()])
            .collect()
    }

    #[test]
    fn a_plan_does_not_depend_on_what_was_planned_before() {
        let len = 6 * 4096;
        let mut fresh = FftPlans::new();
        let alone = spectrum_bits(&fresh.real_forward(len), len);
        let mut warm = FftPlans::new();
        for l in [48, 96, 384, 1536, 3072, 6144, 12_288, 512, 2048, 8192] {
            warm.real_forward(l);
            warm.real_inverse(l);
            warm.complex_inverse(l);
        }
        assert_eq!(spectrum_bits(&warm.real_forward(len), len), alone);
    }
}
