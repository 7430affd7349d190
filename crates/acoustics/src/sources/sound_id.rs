//! Sound identities: which signal a source played, exactly enough to re-make it.

use std::fmt;

use super::SoundSet;
use crate::Result;

/// A named clip, possibly time-reversed.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ClipRef {
    /// The clip's name in its [`SoundSet`].
    pub name: String,
    /// Whether the clip is played backwards.
    pub reversed: bool,
}

/// What a source played: one clip, or a mix `λ·a + (1 − λ)·b` of two (AFSO's mix-up).
///
/// Rendering an id with the same [`SoundSet`] gives the same bits, so observations can be
/// re-made from the id alone (the environment reports it in every step's audio key).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum SoundId {
    /// A single clip.
    Clip(ClipRef),
    /// `λ·a + (1 − λ)·b`.
    Mix {
        /// First clip.
        a: ClipRef,
        /// Second clip.
        b: ClipRef,
        /// Weight of `a`, in `[0, 1]`.
        lambda: f32,
    },
}

impl SoundId {
    /// A plain, forward clip.
    pub fn named(name: impl Into<String>) -> Self {
        Self::Clip(ClipRef {
            name: name.into(),
            reversed: false,
        })
    }

    /// The names of the clips this id uses.
    pub fn clip_names(&self) -> Vec<&str> {
        match self {
            Self::Clip(c) => vec![&c.name],
            Self::Mix { a, b, .. } => vec![&a.name, &b.name],
        }
    }

    /// Renders the signal (the set's clip length).
    ///
    /// # Errors
    /// [`crate::Error::UnknownSound`] when a clip is not in `set`.
    pub fn render(&self, set: &SoundSet) -> Result<Vec<f32>> {
        let clip = |c: &ClipRef| -> Result<Vec<f32>> {
            let mut x = set.get(&c.name)?.to_vec();
            if c.reversed {
                x.reverse();
            }
            Ok(x)
        };
        match self {
            Self::Clip(c) => clip(c),
            Self::Mix { a, b, lambda } => {
                let (mut x, y) = (clip(a)?, clip(b)?);
                mix_into(&mut x, &y, *lambda);
                Ok(x)
            }
        }
    }
}

/// `x ← λ·x + (1 − λ)·y`, elementwise.
///
/// # Panics
/// If the lengths differ.
pub(crate) fn mix_into(x: &mut [f32], y: &[f32], lambda: f32) {
    assert_eq!(x.len(), y.len(), "mixed signals must have the same length");
    for (a, &b) in x.iter_mut().zip(y) {
        *a = lambda * *a + (1.0 - lambda) * b;
    }
}

impl fmt::Display for ClipRef {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.reversed {
            write!(f, "~{}", self.name)
        } else {
            f.write_str(&self.name)
        }
    }
}

impl fmt::Display for SoundId {
    /// `telephone`, `~telephone` (reversed), or `0.372*bird_trill+0.628*~fan_desk`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Clip(c) => c.fmt(f),
            Self::Mix { a, b, lambda } => write!(f, "{lambda:.3}*{a}+{:.3}*{b}", 1.0 - lambda),
        }
    }
}
