//! The observation's fields as Python sees them: names, shapes (SoundSpaces' names and layouts)
//! and how each task's observation fills them.

use avn_env::waypoint::{WaypointEnv, WaypointObservation};
use avn_env::{Action, AudioGoalEnv, Environment, Observation};

use crate::error::{BindingError, Result};
use crate::options::EnvOptions;
use crate::world::{Buildable, map_config};

/// One field of the observation: a float32 array of `shape` (without the batch axis).
#[derive(Clone, Debug, PartialEq)]
pub struct Field {
    /// The observation key (`spectrogram`, `depth`, …).
    pub name: &'static str,
    /// Its shape.
    pub shape: Vec<usize>,
    /// Its smallest value (the largest is unbounded except for `depth`, which is in `[0, 1]`).
    pub low: f32,
}

impl Field {
    /// The number of values.
    pub fn len(&self) -> usize {
        self.shape.iter().product()
    }

    /// True for a field of no values.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// The spectrogram's `[2, freq, time]` at `options`' sample rate (SoundSpaces' recipe).
///
/// # Errors
/// A sample rate the recipe refuses.
pub fn spectrogram_shape(options: &EnvOptions) -> Result<Vec<usize>> {
    let rate = options.preset.params().sample_rate;
    let plan = avn_acoustics::SpectrogramConfig::default().build(rate.0 as usize)?;
    Ok(plan.shape(2).to_vec())
}

/// A binaural log1p spectrogram field (non-negative) of `shape`.
fn log_spectrogram(name: &'static str, shape: Vec<usize>) -> Field {
    Field {
        name,
        shape,
        low: 0.0,
    }
}

/// A task the bindings step: its simulator, its actions and its observation's fields.
pub trait Task: Buildable + Environment<Observation: Send, Action: Send + Sync> + Send {
    /// The number of discrete actions.
    fn num_actions(options: &EnvOptions) -> usize;

    /// The action of a Python integer.
    ///
    /// # Errors
    /// An index outside `0..num_actions`.
    fn action(options: &EnvOptions, index: i64) -> Result<Self::Action>;

    /// The observation's fields.
    ///
    /// # Errors
    /// A sample rate the spectrogram recipe refuses.
    fn fields(options: &EnvOptions) -> Result<Vec<Field>>;

    /// The values of the field `name` of `obs` (empty for a name the task does not have or a
    /// sensor the environment lacks; [`Task::fields`] lists only those it has).
    fn field<'a>(obs: &'a Self::Observation, name: &str) -> &'a [f32];

    /// The action mask of `obs` (1 where the action may be taken), if the task has one.
    fn action_mask(obs: &Self::Observation) -> Option<&[f32]>;

    /// Where the agent stands (node index) and faces (0 north, 1 east, 2 south, 3 west).
    fn pose(obs: &Self::Observation) -> (u32, u8);

    /// The last FORWARD hit something (false where the task does not say).
    fn collided(obs: &Self::Observation) -> bool;
}

/// An index checked against `n` actions.
fn check_action(index: i64, n: usize) -> Result<usize> {
    usize::try_from(index)
        .ok()
        .filter(|&i| i < n)
        .ok_or_else(|| BindingError::invalid("action", index, "outside the action space"))
}

impl Task for AudioGoalEnv {
    fn num_actions(_: &EnvOptions) -> usize {
        Action::ALL.len()
    }

    fn action(_: &EnvOptions, index: i64) -> Result<Action> {
        Ok(Action::ALL[check_action(index, Action::ALL.len())?])
    }

    fn fields(options: &EnvOptions) -> Result<Vec<Field>> {
        let spec = spectrogram_shape(options)?;
        let mut out = vec![log_spectrogram("spectrogram", spec.clone())];
        if options.depth {
            out.push(Field {
                name: "depth",
                shape: vec![options.depth_size, options.depth_size, 1],
                low: 0.0,
            });
        }
        if options.pointgoal {
            out.push(Field {
                name: "pointgoal",
                shape: vec![2],
                low: f32::NEG_INFINITY,
            });
        }
        if options.extra_view {
            out.push(log_spectrogram("extra_view", spec));
        }
        Ok(out)
    }

    fn field<'a>(obs: &'a Observation, name: &str) -> &'a [f32] {
        match name {
            "spectrogram" => obs.spectrogram.as_slice(),
            "depth" => obs.depth.as_deref().unwrap_or(&[]),
            "pointgoal" => &obs.pointgoal,
            "extra_view" => obs.extra_view.as_ref().map_or(&[], |(s, _)| s.as_slice()),
            _ => &[],
        }
    }

    fn action_mask(_: &Observation) -> Option<&[f32]> {
        None
    }

    fn pose(obs: &Observation) -> (u32, u8) {
        (obs.node.index() as u32, obs.heading.index() as u8)
    }

    fn collided(obs: &Observation) -> bool {
        obs.collided
    }
}

impl Task for WaypointEnv {
    fn num_actions(options: &EnvOptions) -> usize {
        let a = map_config(options).action_size;
        a * a
    }

    fn action(options: &EnvOptions, index: i64) -> Result<usize> {
        check_action(index, Self::num_actions(options))
    }

    fn fields(options: &EnvOptions) -> Result<Vec<Field>> {
        let spec = spectrogram_shape(options)?;
        let m = map_config(options);
        let mut out = vec![
            log_spectrogram("spectrogram", spec.clone()),
            Field {
                name: "geometric_map",
                shape: vec![2, m.crop_size, m.crop_size],
                low: 0.0,
            },
            Field {
                name: "acoustic_map",
                shape: vec![m.acoustic_crop, m.acoustic_crop],
                low: 0.0,
            },
        ];
        if options.extra_view {
            out.push(log_spectrogram("extra_view", spec));
        }
        Ok(out)
    }

    fn field<'a>(obs: &'a WaypointObservation, name: &str) -> &'a [f32] {
        match name {
            "spectrogram" => obs.spectrogram.as_slice(),
            "geometric_map" => &obs.geometric,
            "acoustic_map" => &obs.acoustic,
            "extra_view" => obs.extra_view.as_ref().map_or(&[], |(s, _)| s.as_slice()),
            _ => &[],
        }
    }

    fn action_mask(obs: &WaypointObservation) -> Option<&[f32]> {
        Some(&obs.action_mask)
    }

    fn pose(obs: &WaypointObservation) -> (u32, u8) {
        (obs.node.index() as u32, obs.heading.index() as u8)
    }

    fn collided(_: &WaypointObservation) -> bool {
        false
    }
}
