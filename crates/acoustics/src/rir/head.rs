//! The binaural receiver: a spherical head (Brown and Duda 1998) with a small pinna cue.

use avn_core::Vec3;
use avn_core::geometry::OCTAVE_BANDS_HZ;

/// Which ear.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Ear {
    Left,
    Right,
}

/// A spherical head of radius `a` facing `facing` (horizontal unit vector), with the left ear on
/// the `left` axis.
#[derive(Clone, Copy, Debug)]
pub(super) struct Head {
    radius_m: f64,
    c: f64,
    facing: Vec3,
    left: Vec3,
}

impl Head {
    /// `heading_deg` is clockwise from +y (SoundSpaces' azimuth convention): 0 faces +y,
    /// 90 faces +x.
    pub(super) fn new(heading_deg: f64, radius_m: f64, c: f64) -> Self {
        let h = heading_deg.to_radians();
        let facing = Vec3::new(h.sin(), h.cos(), 0.0);
        // The left ear is the facing direction turned 90° counter-clockwise.
        let left = Vec3::new(-h.cos(), h.sin(), 0.0);
        Self {
            radius_m,
            c,
            facing,
            left,
        }
    }

    /// The extra delay (s, relative to the head centre) and band gains of an arrival from
    /// direction `dir` (unit vector from the head towards the sound) at `ear`.
    ///
    /// Delay: Brown and Duda's `T(θ) = −(a/c)·cos θ` for `θ < π/2` and `(a/c)(θ − π/2)` beyond,
    /// with `θ` the angle between the arrival and the ear's axis, so the ITD of a source at
    /// lateral angle `φ` is Woodworth's `(a/c)(φ + sin φ)`. Shadow: the one-pole, one-zero filter
    /// `H = (1 + jαω/2ω₀)/(1 + jω/2ω₀)`, `ω₀ = c/a`, `α(θ) = (1 + α_min/2) + (1 − α_min/2)·
    /// cos(π θ/θ_min)` with `α_min = 0.1`, `θ_min = 150°`, evaluated at the band centres.
    /// Pinna: sources behind the listener lose up to 1.5 dB at 2 kHz and 3 dB at 4 kHz.
    pub(super) fn ear(&self, dir: Vec3, ear: Ear) -> (f64, [f64; 6]) {
        let axis = match ear {
            Ear::Left => self.left,
            Ear::Right => self.left * -1.0,
        };
        let theta = dir.dot(axis).clamp(-1.0, 1.0).acos();
        let a_over_c = self.radius_m / self.c;
        let delay = if theta < std::f64::consts::FRAC_PI_2 {
            -a_over_c * theta.cos()
        } else {
            a_over_c * (theta - std::f64::consts::FRAC_PI_2)
        };
        let (alpha_min, theta_min) = (0.1, 150_f64.to_radians());
        let alpha = (1.0 + alpha_min / 2.0)
            + (1.0 - alpha_min / 2.0) * (std::f64::consts::PI * theta / theta_min).cos();
        let w0 = self.c / self.radius_m;
        let behind = (-dir.dot(self.facing)).max(0.0);
        let mut gains = [0.0; 6];
        for (g, &f) in gains.iter_mut().zip(&OCTAVE_BANDS_HZ) {
            let x = std::f64::consts::TAU * f / (2.0 * w0);
            *g = (1.0 + (alpha * x).powi(2)).sqrt() / (1.0 + x * x).sqrt();
        }
        gains[4] *= 10_f64.powf(-1.5 * behind / 20.0);
        gains[5] *= 10_f64.powf(-3.0 * behind / 20.0);
        (delay, gains)
    }
}
