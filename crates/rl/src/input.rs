//! What the trainer needs of an environment's observations and actions, for the primitive
//! AudioGoal environment (AV-NAV) and AV-WaN's waypoint environment alike.

use avn_acoustics::Spectrogram;
use avn_env::waypoint::WaypointObservation;
use avn_env::{Action, Observation};

use crate::Result;

/// AV-WaN's map inputs of one observation.
#[derive(Clone, Copy, Debug)]
pub struct MapInputs<'a> {
    /// The egocentric geometric crop, `[2][g][g]`.
    pub geometric: &'a [f32],
    /// The egocentric acoustic crop, `[a][a]`.
    pub acoustic: &'a [f32],
    /// 1 where an action is allowed, per action.
    pub action_mask: &'a [f32],
}

/// An observation a policy can take: the spectrogram always, the other inputs when the
/// environment makes them.
pub trait PolicyInput {
    /// The binaural spectrogram `[2, freq, time]`.
    fn spectrogram(&self) -> &Spectrogram;
    /// The depth image (`size²` values in `[0, 1]`).
    fn depth(&self) -> Option<&[f32]> {
        None
    }
    /// The colour image (`size² · 3` bytes, RGB).
    fn rgb(&self) -> Option<&[u8]> {
        None
    }
    /// The point goal `[ρ, −φ]`.
    fn pointgoal(&self) -> Option<[f32; 2]> {
        None
    }
    /// AFSO's positive view.
    fn extra_view(&self) -> Option<&Spectrogram>;
    /// AV-WaN's maps and action mask.
    fn maps(&self) -> Option<MapInputs<'_>> {
        None
    }
}

impl PolicyInput for Observation {
    fn spectrogram(&self) -> &Spectrogram {
        &self.spectrogram
    }
    fn depth(&self) -> Option<&[f32]> {
        self.depth.as_deref()
    }
    fn rgb(&self) -> Option<&[u8]> {
        self.rgb.as_deref()
    }
    fn pointgoal(&self) -> Option<[f32; 2]> {
        Some(self.pointgoal)
    }
    fn extra_view(&self) -> Option<&Spectrogram> {
        self.extra_view.as_ref().map(|(s, _)| s)
    }
}

impl PolicyInput for WaypointObservation {
    fn spectrogram(&self) -> &Spectrogram {
        &self.spectrogram
    }
    fn extra_view(&self) -> Option<&Spectrogram> {
        self.extra_view.as_ref().map(|(s, _)| s)
    }
    fn maps(&self) -> Option<MapInputs<'_>> {
        Some(MapInputs {
            geometric: &self.geometric,
            acoustic: &self.acoustic,
            action_mask: &self.action_mask,
        })
    }
}

/// An environment action made from a policy's action index.
pub trait PolicyAction: Sized {
    /// The action of index `i`.
    ///
    /// # Errors
    /// [`crate::Error::Env`] for an index the environment has no action for.
    fn from_index(i: usize) -> Result<Self>;
}

impl PolicyAction for Action {
    fn from_index(i: usize) -> Result<Self> {
        Ok(Action::from_index(i)?)
    }
}

/// A waypoint index (the environment checks its range).
impl PolicyAction for usize {
    fn from_index(i: usize) -> Result<Self> {
        Ok(i)
    }
}
