//! The instruction-set level avn's SIMD kernels run at: the CPU's widest by default, or the one
//! the `AVN_SIMD` environment variable names, so that the kernel tests can run at every level
//! the CPU offers (scalar, x86-64-v3 = AVX2 + FMA, x86-64-v4 = AVX-512), not only its best.
//!
//! The kernels are written so that every level gives the same bits (their sums run in one fixed
//! order, and pulp's scalar fallback fuses multiply-adds as the vector code does); running their
//! tests at each level checks that claim on the machine at hand.

use std::sync::OnceLock;

/// The environment variable that picks the level: `scalar`, `v3` (or `avx2`), `v4` (or
/// `avx512`), or `best` (the default, also when unset or empty).
pub const SIMD_ENV: &str = "AVN_SIMD";

/// An instruction-set level.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum SimdLevel {
    /// No vector instructions (pulp's scalar fallback).
    Scalar,
    /// x86-64-v3: AVX2 and FMA, 8 × f32 per vector.
    V3,
    /// x86-64-v4: AVX-512, 16 × f32 per vector.
    V4,
    /// The best level of a CPU that is not x86-64 (e.g. NEON on aarch64).
    Native,
}

impl SimdLevel {
    /// The name `AVN_SIMD` takes for this level.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Scalar => "scalar",
            Self::V3 => "v3",
            Self::V4 => "v4",
            Self::Native => "native",
        }
    }

    /// Reads a level's name (case-insensitive); `None` for `best`, empty or unknown names.
    pub fn parse(name: &str) -> Option<Self> {
        match name.trim().to_ascii_lowercase().as_str() {
            "scalar" => Some(Self::Scalar),
            "v3" | "avx2" => Some(Self::V3),
            "v4" | "avx512" => Some(Self::V4),
            "native" => Some(Self::Native),
            _ => None,
        }
    }
}

/// The levels this CPU (and this build of pulp) can run, lowest first.
pub fn available_levels() -> Vec<SimdLevel> {
    let mut levels = vec![SimdLevel::Scalar];
    #[cfg(target_arch = "x86_64")]
    {
        if pulp::x86::V3::try_new().is_some() {
            levels.push(SimdLevel::V3);
        }
        if pulp::x86::V4::try_new().is_some() {
            levels.push(SimdLevel::V4);
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    levels.push(SimdLevel::Native);
    levels
}

/// pulp's dispatcher for `level`, or `None` where the CPU lacks it.
fn arch_for(level: SimdLevel) -> Option<pulp::Arch> {
    match level {
        SimdLevel::Scalar => Some(pulp::Arch::Scalar),
        #[cfg(target_arch = "x86_64")]
        SimdLevel::V3 => pulp::x86::V3::try_new().map(pulp::Arch::V3),
        #[cfg(target_arch = "x86_64")]
        SimdLevel::V4 => pulp::x86::V4::try_new().map(pulp::Arch::V4),
        #[cfg(not(target_arch = "x86_64"))]
        SimdLevel::Native => Some(pulp::Arch::new()),
        #[allow(unreachable_patterns)]
        _ => None,
    }
}

/// The level in use and its dispatcher, chosen once per process.
fn chosen() -> &'static (SimdLevel, pulp::Arch) {
    static CHOSEN: OnceLock<(SimdLevel, pulp::Arch)> = OnceLock::new();
    CHOSEN.get_or_init(|| {
        let best = *available_levels().last().unwrap_or(&SimdLevel::Scalar);
        let request = std::env::var(SIMD_ENV).unwrap_or_default();
        let level = match SimdLevel::parse(&request) {
            Some(level) if arch_for(level).is_some() => level,
            Some(level) => {
                eprintln!(
                    "warning: {SIMD_ENV}={request}: this CPU cannot run {}; using {}",
                    level.as_str(),
                    best.as_str()
                );
                best
            }
            None if request.trim().is_empty() || request.trim().eq_ignore_ascii_case("best") => {
                best
            }
            None => {
                eprintln!(
                    "warning: {SIMD_ENV}={request} is not scalar, v3, v4 or best; using {}",
                    best.as_str()
                );
                best
            }
        };
        let arch = arch_for(level).unwrap_or(pulp::Arch::Scalar);
        (level, arch)
    })
}

/// The level the kernels run at in this process.
pub fn simd_level() -> SimdLevel {
    chosen().0
}

/// pulp's dispatcher for [`simd_level`]: what every SIMD kernel of avn calls instead of
/// `pulp::Arch::new()`.
pub fn arch() -> pulp::Arch {
    chosen().1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_scalar_is_always_available() {
        for level in [
            SimdLevel::Scalar,
            SimdLevel::V3,
            SimdLevel::V4,
            SimdLevel::Native,
        ] {
            assert_eq!(SimdLevel::parse(level.as_str()), Some(level));
        }
        assert_eq!(SimdLevel::parse(" AVX512 "), Some(SimdLevel::V4));
        assert_eq!(SimdLevel::parse("best"), None);
        assert_eq!(available_levels()[0], SimdLevel::Scalar);
        assert!(available_levels().contains(&simd_level()));
    }

    /// Where `AVN_SIMD` names a level the CPU has, that level is the one in use (the kernel
    /// tests' runs at each level rely on it).
    #[test]
    fn the_requested_level_is_the_one_in_use() {
        let request = std::env::var(SIMD_ENV).unwrap_or_default();
        match SimdLevel::parse(&request) {
            Some(level) if available_levels().contains(&level) => {
                assert_eq!(simd_level(), level);
            }
            _ => assert_eq!(Some(&simd_level()), available_levels().last()),
        }
        eprintln!("SIMD level in use: {}", simd_level().as_str());
    }
}
