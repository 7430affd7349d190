//! `avn._native.Core`: N environments of one task behind one Python object. Resets and steps
//! run with the GIL released; results come back as one NumPy array per key.

use std::sync::Mutex;

use avn_env::waypoint::WaypointEnv;
use avn_env::{AudioGoalEnv, EpisodeSpec};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::batch::{ObsBatch, StepBatch};
use crate::error::{BindingError, Result};
use crate::fields::{Field, Task};
use crate::options::{EnvOptions, TaskKind};
use crate::slots::{AutoReset, Slots};

/// What [`Core`] needs of its environments, whichever the task.
pub trait Stepper: Send {
    /// Resets every environment (remade with `seeds[i]` first, where given).
    ///
    /// # Errors
    /// See [`Slots::reset`].
    fn reset(&mut self, seeds: Option<&[u64]>) -> Result<ObsBatch>;
    /// Steps every environment with its action index.
    ///
    /// # Errors
    /// See [`Slots::step`]; an action outside the task's actions.
    fn step(&mut self, actions: &[i64]) -> Result<StepBatch>;
    /// Each environment's episode in progress.
    fn episodes(&self) -> Vec<Option<EpisodeSpec>>;
    /// The observation's fields.
    fn fields(&self) -> &[Field];
    /// The number of actions.
    fn num_actions(&self) -> usize;
    /// The number of environments.
    fn num_envs(&self) -> usize;
}

/// [`Slots`] with their fields, for one task.
pub struct TaskSlots<E: Task> {
    slots: Slots<E>,
    fields: Vec<Field>,
}

impl<E: Task> TaskSlots<E> {
    /// `n` environments of `options` seeded `seed`, `seed + 1`, …
    ///
    /// # Errors
    /// See [`Slots::new`].
    pub fn new(options: EnvOptions, n: usize, seed: u64, autoreset: AutoReset) -> Result<Self> {
        let fields = E::fields(&options)?;
        Ok(Self {
            slots: Slots::new(options, n, seed, autoreset)?,
            fields,
        })
    }
}

impl<E: Task> Stepper for TaskSlots<E> {
    fn reset(&mut self, seeds: Option<&[u64]>) -> Result<ObsBatch> {
        let obs = self.slots.reset(seeds)?;
        let refs: Vec<&E::Observation> = obs.iter().collect();
        let mut batch = ObsBatch::gather::<E>(&self.fields, &refs);
        batch.path_heading = self.slots.path_headings();
        Ok(batch)
    }

    fn step(&mut self, actions: &[i64]) -> Result<StepBatch> {
        let options = self.slots.options();
        let actions = actions
            .iter()
            .map(|&a| E::action(options, a))
            .collect::<Result<Vec<_>>>()?;
        let outcomes = self.slots.step(&actions)?;
        let mut batch = StepBatch::gather::<E>(&self.fields, &outcomes);
        batch.obs.path_heading = self.slots.path_headings();
        Ok(batch)
    }

    fn episodes(&self) -> Vec<Option<EpisodeSpec>> {
        self.slots
            .episodes()
            .into_iter()
            .map(|e| e.cloned())
            .collect()
    }

    fn fields(&self) -> &[Field] {
        &self.fields
    }

    fn num_actions(&self) -> usize {
        E::num_actions(self.slots.options())
    }

    fn num_envs(&self) -> usize {
        self.slots.len()
    }
}

/// The environments of `options`' task.
///
/// # Errors
/// See [`Slots::new`].
pub fn stepper(
    options: EnvOptions,
    n: usize,
    seed: u64,
    autoreset: AutoReset,
) -> Result<Box<dyn Stepper>> {
    Ok(match options.kind {
        TaskKind::AudioGoal => {
            Box::new(TaskSlots::<AudioGoalEnv>::new(options, n, seed, autoreset)?)
        }
        TaskKind::Waypoint => Box::new(TaskSlots::<WaypointEnv>::new(options, n, seed, autoreset)?),
    })
}

/// N environments of one task (the engine of `avn.AudioGoalEnv`, `avn.VectorAudioGoalEnv`
/// and their waypoint twins).
#[pyclass(module = "avn._native")]
pub struct Core {
    engine: Mutex<Box<dyn Stepper>>,
    fields: Vec<Field>,
    num_actions: usize,
    num_envs: usize,
}

impl Core {
    fn with_engine<T: Send>(
        &self,
        py: Python<'_>,
        f: impl FnOnce(&mut dyn Stepper) -> Result<T> + Send,
    ) -> PyResult<T> {
        py.detach(|| {
            let mut engine = self
                .engine
                .lock()
                .map_err(|_| PyRuntimeError::new_err("an earlier call panicked"))?;
            f(engine.as_mut()).map_err(PyErr::from)
        })
    }
}

fn array<'py, T: numpy::Element>(
    py: Python<'py>,
    values: Vec<T>,
    shape: Vec<usize>,
) -> PyResult<Bound<'py, PyAny>> {
    Ok(PyArray1::from_vec(py, values).reshape(shape)?.into_any())
}

fn obs_dicts<'py>(
    py: Python<'py>,
    n: usize,
    batch: ObsBatch,
) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyDict>)> {
    let obs = PyDict::new(py);
    for (field, values) in batch.fields {
        let mut shape = vec![n];
        shape.extend_from_slice(&field.shape);
        obs.set_item(field.name, array(py, values, shape)?)?;
    }
    let info = PyDict::new(py);
    info.set_item("node", array(py, batch.node, vec![n])?)?;
    info.set_item("heading", array(py, batch.heading, vec![n])?)?;
    info.set_item("collided", array(py, batch.collided, vec![n])?)?;
    info.set_item("path_heading", array(py, batch.path_heading, vec![n])?)?;
    if let Some(mask) = batch.action_mask {
        let k = mask.len() / n.max(1);
        info.set_item("action_mask", array(py, mask, vec![n, k])?)?;
    }
    Ok((obs, info))
}

#[pymethods]
impl Core {
    /// N environments; see `avn.AudioGoalEnv` for the arguments.
    #[new]
    #[pyo3(signature = (kind, num_envs, preset, scenes, sounds, seed, depth, depth_size,
                        extra_view, pointgoal, max_steps, episodes_per_scene, rir_cache_mb,
                        autoreset))]
    #[allow(clippy::too_many_arguments)] // Python's keyword arguments, one by one.
    fn new(
        py: Python<'_>,
        kind: &str,
        num_envs: usize,
        preset: &str,
        scenes: &str,
        sounds: String,
        seed: u64,
        depth: bool,
        depth_size: usize,
        extra_view: bool,
        pointgoal: bool,
        max_steps: u32,
        episodes_per_scene: usize,
        rir_cache_mb: usize,
        autoreset: bool,
    ) -> PyResult<Self> {
        let options = EnvOptions {
            kind: kind.parse()?,
            preset: preset.parse().map_err(BindingError::from)?,
            scenes: scenes.parse().map_err(BindingError::from)?,
            sounds,
            depth,
            depth_size,
            extra_view,
            pointgoal,
            max_steps,
            episodes_per_scene,
            rir_cache_bytes: rir_cache_mb.saturating_mul(1 << 20),
        };
        let autoreset = if autoreset {
            AutoReset::NextStep
        } else {
            AutoReset::Off
        };
        let engine = py.detach(|| stepper(options, num_envs, seed, autoreset))?;
        Ok(Self {
            fields: engine.fields().to_vec(),
            num_actions: engine.num_actions(),
            num_envs: engine.num_envs(),
            engine: Mutex::new(engine),
        })
    }

    /// The observation's fields: `(name, shape, low)` per key, without the batch axis.
    #[getter]
    fn fields(&self) -> Vec<(&'static str, Vec<usize>, f32)> {
        self.fields
            .iter()
            .map(|f| (f.name, f.shape.clone(), f.low))
            .collect()
    }

    /// The number of discrete actions.
    #[getter]
    fn num_actions(&self) -> usize {
        self.num_actions
    }

    /// The number of environments.
    #[getter]
    fn num_envs(&self) -> usize {
        self.num_envs
    }

    /// Resets every environment; `seeds` (one per environment) first remakes each as if made
    /// with its seed. Returns `(obs, info)`, batched.
    #[pyo3(signature = (seeds=None))]
    fn reset<'py>(
        &self,
        py: Python<'py>,
        seeds: Option<Vec<u64>>,
    ) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyDict>)> {
        let batch = self.with_engine(py, |e| e.reset(seeds.as_deref()))?;
        obs_dicts(py, self.num_envs, batch)
    }

    /// Steps every environment with its action. Returns `(obs, reward, terminated, truncated,
    /// info)`, batched; `info` holds the ended episodes' metrics (NaN elsewhere) and `reset`
    /// (the environments this step reset instead of stepping).
    #[allow(clippy::type_complexity)] // Gymnasium's five-tuple.
    fn step<'py>(
        &self,
        py: Python<'py>,
        actions: PyReadonlyArray1<'py, i64>,
    ) -> PyResult<(
        Bound<'py, PyDict>,
        Bound<'py, PyAny>,
        Bound<'py, PyAny>,
        Bound<'py, PyAny>,
        Bound<'py, PyDict>,
    )> {
        let actions: Vec<i64> = actions.as_array().iter().copied().collect();
        let b = self.with_engine(py, |e| e.step(&actions))?;
        let n = self.num_envs;
        let (obs, info) = obs_dicts(py, n, b.obs)?;
        info.set_item("reset", array(py, b.reset, vec![n])?)?;
        info.set_item("episode_ended", array(py, b.end.ended, vec![n])?)?;
        info.set_item("success", array(py, b.end.success, vec![n])?)?;
        info.set_item("spl", array(py, b.end.spl, vec![n])?)?;
        info.set_item("soft_spl", array(py, b.end.soft_spl, vec![n])?)?;
        info.set_item("sna", array(py, b.end.sna, vec![n])?)?;
        info.set_item(
            "distance_to_goal",
            array(py, b.end.distance_to_goal, vec![n])?,
        )?;
        info.set_item("num_actions", array(py, b.end.num_actions, vec![n])?)?;
        Ok((
            obs,
            array(py, b.reward, vec![n])?,
            array(py, b.terminated, vec![n])?,
            array(py, b.truncated, vec![n])?,
            info,
        ))
    }

    /// Each environment's episode in progress as a dict (`None` before its first reset):
    /// `episode_id`, `scene_id`, `start` and `goal` (node indices), `heading` (0–3), `sound`,
    /// `geodesic_m`, `num_action`.
    fn episodes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let episodes = self.with_engine(py, |e| Ok(e.episodes()))?;
        let out = PyList::empty(py);
        for e in episodes {
            match e {
                None => out.append(py.None())?,
                Some(e) => {
                    let d = PyDict::new(py);
                    d.set_item("episode_id", &e.episode_id)?;
                    d.set_item("scene_id", &e.scene_id)?;
                    d.set_item("start", e.start.index())?;
                    d.set_item("goal", e.goal.index())?;
                    d.set_item("heading", e.heading.index())?;
                    d.set_item("sound", &e.sound)?;
                    d.set_item("geodesic_m", e.geodesic_m)?;
                    d.set_item("num_action", e.num_action)?;
                    let json = serde_json::to_string(&e)
                        .map_err(|err| PyRuntimeError::new_err(err.to_string()))?;
                    d.set_item("json", json)?;
                    out.append(d)?;
                }
            }
        }
        Ok(out)
    }
}
