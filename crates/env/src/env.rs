//! The AudioGoal environment: the task with binaural audio observations, and AFSO's hooks.

use std::sync::Arc;

use avn_acoustics::sources::SoundSet;
use avn_acoustics::{SoundId, SourceSampler, Spectrogram};
use avn_core::seed::SplitMixRng;

use crate::metrics::EpisodeMetrics;
use crate::scene::{Heading, NodeHandle, Scene};
use crate::sensors::{AudioKey, AudioSensor, DepthCamera, Listening, RirSource};
use crate::task::{Action, AudioGoal, AudioGoalConfig, EpisodeSpec};
use crate::{Error, Result};

/// An environment: reset to an episode, step with actions.
///
/// `max_steps` is a runtime value (a config), not a constant.
pub trait Environment {
    /// What the agent perceives.
    type Observation;
    /// What the agent does.
    type Action;

    /// Starts `episode`.
    ///
    /// # Errors
    /// An episode that does not fit the environment (another scene, a node off the graph, an
    /// unknown sound), or a sensor error.
    fn reset(&mut self, episode: &EpisodeSpec) -> Result<Self::Observation>;

    /// Applies one action.
    ///
    /// `step` returns a `Result` (not the infallible step of the design sketch) because an
    /// impulse-response source backed by files can fail mid-episode, and SoundSpaces treats a
    /// missing file as an error.
    ///
    /// # Errors
    /// A sensor error (for example an impulse response file that cannot be read).
    ///
    /// # Panics
    /// Implementations may panic when called before the first `reset` (a programming error).
    fn step(&mut self, action: &Self::Action) -> Result<Step<Self::Observation>>;

    /// The episode limit in steps.
    fn max_steps(&self) -> u32;
}

/// An environment whose episode in progress can be saved and restored exactly (for
/// checkpoints that resume a training run bit for bit).
pub trait Resumable: Environment {
    /// The saved state of an episode in progress.
    type Snapshot: Clone + serde::Serialize + serde::de::DeserializeOwned;

    /// The episode in progress, or `None` before the first reset.
    fn snapshot(&self) -> Option<Self::Snapshot>;

    /// Puts the environment back where `snapshot` was taken and returns the observation the
    /// agent saw there.
    ///
    /// # Errors
    /// A snapshot that does not fit the environment; sensor errors.
    fn restore(&mut self, snapshot: &Self::Snapshot) -> Result<Self::Observation>;
}

/// An [`AudioGoalEnv`]'s episode in progress: the episode, the RNG state at its reset and the
/// actions since. Restoring replays them, which re-makes every observation and draw exactly.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AudioGoalSnapshot {
    /// The episode.
    pub episode: EpisodeSpec,
    /// The environment RNG's state just before the episode's reset.
    pub rng_at_reset: u64,
    /// The actions taken since the reset.
    pub actions: Vec<Action>,
}

/// The result of one step.
#[derive(Clone, Debug)]
pub struct Step<O> {
    /// The observation after the action.
    pub observation: O,
    /// The step's reward.
    pub reward: f32,
    /// Ended by STOP.
    pub terminated: bool,
    /// Ended by the step limit.
    pub truncated: bool,
    /// STOP on the goal.
    pub success: bool,
    /// The ended episode's metrics, on the step that ends it (`terminated` or `truncated`).
    pub metrics: Option<EpisodeMetrics>,
}

/// What the agent perceives after each reset and step.
#[derive(Clone, Debug)]
pub struct Observation {
    /// The binaural spectrogram `[2, freq, time]` (SoundSpaces' recipe).
    pub spectrogram: Spectrogram,
    /// The onset intensity of the binaural waveform behind it
    /// ([`crate::mapping::onset_intensity`]: AV-WaN's acoustic memory).
    pub intensity: f32,
    /// The last FORWARD hit something.
    pub collided: bool,
    /// Where the agent stands.
    pub node: NodeHandle,
    /// Where it faces.
    pub heading: Heading,
    /// How the audio was made.
    pub audio_key: AudioKey,
    /// The goal relative to the agent, `[ρ, −φ]` (metres, radians) with `φ = atan2(dx, −dz)` of
    /// habitat's agent frame, for point-goal ablations (habitat's `PointGoalSensor`).
    pub pointgoal: [f32; 2],
    /// The depth image (`size × size`, row-major, in `[0, 1]`), when the environment has a
    /// depth camera.
    pub depth: Option<Arc<[f32]>>,
    /// The flat-shaded colour image (`size × size × 3` bytes, RGB), when the environment has a
    /// colour camera.
    pub rgb: Option<Arc<[u8]>>,
    /// AFSO's positive view: the same impulse response rendered with a fresh source from the
    /// sampler, and that source's id (only when the environment has a sampler).
    pub extra_view: Option<(Spectrogram, SoundId)>,
}

/// Which of AFSO's hooks an environment with a sampler runs ([`AudioGoalEnv::with_sampler`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SamplerHooks {
    /// Render an extra view (the positive) with every observation.
    pub extra_view: bool,
    /// Replace each episode's sound at reset (training only).
    pub swap_sound_at_reset: bool,
}

impl SamplerHooks {
    /// Both hooks, as AFSO's released code trains.
    pub const BOTH: Self = Self {
        extra_view: true,
        swap_sound_at_reset: true,
    };
}

/// Depth images by (node, heading): they depend on nothing else.
type DepthCache = std::collections::HashMap<(NodeHandle, Heading), Arc<[f32]>>;
/// Colour images by (node, heading).
type RgbCache = std::collections::HashMap<(NodeHandle, Heading), Arc<[u8]>>;

/// The AudioGoal task on one scene with binaural spectrogram observations.
pub struct AudioGoalEnv {
    scene: Arc<Scene>,
    sounds: SoundSet,
    sensor: AudioSensor,
    config: AudioGoalConfig,
    task: Option<AudioGoal>,
    signal: Vec<f32>,
    sound: SoundId,
    sampler: Option<(Arc<dyn SourceSampler>, SamplerHooks)>,
    rng: SplitMixRng,
    rng_at_reset: u64,
    actions: Vec<Action>,
    depth: Option<(DepthCamera, DepthCache)>,
    rgb: Option<(DepthCamera, RgbCache)>,
    /// Per pose: the spectrogram and the waveform's onset intensity.
    spectrograms: std::collections::HashMap<(NodeHandle, Heading), (Spectrogram, f32)>,
}

impl std::fmt::Debug for AudioGoalEnv {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("AudioGoalEnv")
            .field("scene", &self.scene.id())
            .field("sensor", &self.sensor)
            .finish_non_exhaustive()
    }
}

impl AudioGoalEnv {
    /// An environment on `scene` whose episodes name sounds of `sounds` (at the RIR source's
    /// rate), caching up to `cache_bytes` of impulse-response spectra. `seed` seeds the AFSO
    /// hooks' draws.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] when the sounds' rate differs from the impulse responses'.
    pub fn new(
        scene: Arc<Scene>,
        sounds: SoundSet,
        rirs: Arc<dyn RirSource>,
        config: AudioGoalConfig,
        cache_bytes: usize,
        seed: u64,
    ) -> Result<Self> {
        if sounds.sample_rate() != rirs.sample_rate() {
            return Err(Error::InvalidConfig {
                name: "sound sample rate",
                value: sounds.sample_rate().to_string(),
                reason: "must equal the impulse responses' rate",
            });
        }
        let sensor = AudioSensor::new(rirs, cache_bytes)?;
        if sounds.n_samples() != sensor.n_samples() {
            return Err(Error::InvalidConfig {
                name: "sound length",
                value: sounds.n_samples().to_string(),
                reason: "sounds must be one second long",
            });
        }
        Ok(Self {
            scene,
            sounds,
            sensor,
            config,
            task: None,
            signal: Vec::new(),
            sound: SoundId::named(""),
            sampler: None,
            rng: SplitMixRng::new(seed),
            rng_at_reset: 0,
            actions: Vec::new(),
            depth: None,
            rgb: None,
            spectrograms: Default::default(),
        })
    }

    /// Turns on AFSO's hooks (`docs/reference/av_wan_and_afso.md` §2.1), each drawing a fresh source from
    /// `sampler` with the environment's seeded RNG: with `hooks.extra_view` every observation
    /// carries the same impulse response rendered with such a source (the positive view), and
    /// with `hooks.swap_sound_at_reset` (training only) each episode's own sound is replaced by
    /// one at reset. With neither, the sampler is not used.
    pub fn with_sampler(mut self, sampler: Arc<dyn SourceSampler>, hooks: SamplerHooks) -> Self {
        self.sampler = Some((sampler, hooks));
        self
    }

    /// Adds a depth camera; images are cached per (node, heading), since they depend on
    /// nothing else.
    pub fn with_depth(mut self, camera: DepthCamera) -> Self {
        self.depth = Some((camera, Default::default()));
        self
    }

    /// Adds a flat-shaded colour camera (the same pinhole geometry as depth), cached per pose.
    pub fn with_rgb(mut self, camera: DepthCamera) -> Self {
        self.rgb = Some((camera, Default::default()));
        self
    }

    /// The binaural waveform of the last rendered observation (`[left, right]`, one second):
    /// the episode's sound through the impulse response, before the spectrogram. Cached poses
    /// re-use their spectrogram, so after a cache hit this is the waveform of the last miss;
    /// use [`AudioGoalEnv::render_key`] for the waveform of a given key.
    pub fn last_waveform(&self) -> &[Vec<f32>; 2] {
        self.sensor.last_waveform()
    }

    /// Renders the audio of `key` with any source `signal` (one second): the spectrogram, with
    /// the waveform then in [`AudioGoalEnv::last_waveform`]. This is how an observation is
    /// re-made from its [`AudioKey`].
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] for a key of another scene; errors of the RIR source.
    pub fn render_key(&mut self, key: &AudioKey, signal: &[f32]) -> Result<Spectrogram> {
        if key.scene != self.scene.id() {
            return Err(Error::InvalidConfig {
                name: "audio key scene",
                value: key.scene.clone(),
                reason: "belongs to another environment's scene",
            });
        }
        self.sensor.observe(&self.scene, key.at, signal)
    }

    /// The state of the RNG behind the sampler hooks (AFSO's draws). [`Resumable::restore`]
    /// sets it for the episode it restores; an environment holding several of these saves the
    /// idle ones' states with this.
    pub fn rng_state(&self) -> u64 {
        self.rng.state()
    }

    /// Sets the state [`AudioGoalEnv::rng_state`] returned.
    pub fn set_rng_state(&mut self, state: u64) {
        self.rng = SplitMixRng::from_state(state);
    }

    /// The scene.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The task's state (after a reset).
    pub fn task(&self) -> Option<&AudioGoal> {
        self.task.as_ref()
    }

    fn observe(&mut self, collided: bool) -> Result<Observation> {
        let task = self.task.as_ref().expect("observe after reset");
        let (node, heading, goal) = (task.node(), task.heading(), task.episode().goal);
        let at = Listening {
            source: goal,
            receiver: node,
            heading,
        };
        // The episode's source and sound are fixed, so its spectrograms depend on the pose only
        // (SoundSpaces' `_spectrogram_cache`); the cache is cleared at every reset.
        let (spectrogram, intensity) = match self.spectrograms.get(&(node, heading)) {
            Some(s) => s.clone(),
            None => {
                let s = self.sensor.observe(&self.scene, at, &self.signal)?;
                let i = crate::mapping::onset_intensity(self.sensor.last_waveform());
                self.spectrograms.insert((node, heading), (s.clone(), i));
                (s, i)
            }
        };
        let extra_view = match &self.sampler {
            Some((sampler, hooks)) if hooks.extra_view => {
                let alt = sampler.sample(&mut self.rng);
                Some((self.sensor.observe(&self.scene, at, &alt.signal)?, alt.id))
            }
            _ => None,
        };
        let audio_key = AudioKey {
            scene: self.scene.id().to_owned(),
            at,
            sound: self.sound.clone(),
        };
        let scene = &self.scene;
        let depth = match self.depth.as_mut() {
            Some((cam, cache)) => Some(match cache.get(&(node, heading)) {
                Some(img) => Arc::clone(img),
                None => {
                    let img: Arc<[f32]> = cam.render(scene, node, heading)?.into();
                    cache.insert((node, heading), Arc::clone(&img));
                    img
                }
            }),
            None => None,
        };
        let rgb = match self.rgb.as_mut() {
            Some((cam, cache)) => Some(match cache.get(&(node, heading)) {
                Some(img) => Arc::clone(img),
                None => {
                    let img: Arc<[u8]> = cam.render_rgb(scene, node, heading)?.into();
                    cache.insert((node, heading), Arc::clone(&img));
                    img
                }
            }),
            None => None,
        };
        let pointgoal = pointgoal(&self.scene, node, heading, goal);
        Ok(Observation {
            spectrogram,
            intensity,
            collided,
            node,
            heading,
            audio_key,
            pointgoal,
            depth,
            rgb,
            extra_view,
        })
    }
}

impl Environment for AudioGoalEnv {
    type Observation = Observation;
    type Action = Action;

    fn reset(&mut self, episode: &EpisodeSpec) -> Result<Observation> {
        self.task = Some(AudioGoal::reset(&self.scene, episode, self.config)?);
        self.rng_at_reset = self.rng.state();
        self.actions.clear();
        self.spectrograms.clear();
        match &self.sampler {
            Some((sampler, hooks)) if hooks.swap_sound_at_reset => {
                let s = sampler.sample(&mut self.rng);
                self.signal = s.signal;
                self.sound = s.id;
            }
            _ => {
                self.signal = self.sounds.get(&episode.sound)?.to_vec();
                self.sound = SoundId::named(episode.sound.clone());
            }
        }
        self.observe(false)
    }

    fn step(&mut self, action: &Action) -> Result<Step<Observation>> {
        let task = self.task.as_mut().expect("step after reset");
        let t = task.step(&self.scene, *action);
        let metrics = (t.terminated || t.truncated).then(|| task.metrics());
        self.actions.push(*action);
        let observation = self.observe(t.collided)?;
        Ok(Step {
            observation,
            reward: t.reward,
            terminated: t.terminated,
            truncated: t.truncated,
            success: t.success,
            metrics,
        })
    }

    fn max_steps(&self) -> u32 {
        self.config.max_steps
    }
}

impl Resumable for AudioGoalEnv {
    type Snapshot = AudioGoalSnapshot;

    fn snapshot(&self) -> Option<AudioGoalSnapshot> {
        self.task.as_ref().map(|t| AudioGoalSnapshot {
            episode: t.episode().clone(),
            rng_at_reset: self.rng_at_reset,
            actions: self.actions.clone(),
        })
    }

    fn restore(&mut self, snapshot: &AudioGoalSnapshot) -> Result<Observation> {
        self.rng = SplitMixRng::from_state(snapshot.rng_at_reset);
        let mut obs = self.reset(&snapshot.episode)?;
        for a in &snapshot.actions {
            if self.task.as_ref().is_some_and(AudioGoal::is_done) {
                return Err(Error::InvalidConfig {
                    name: "snapshot actions",
                    value: format!("{} actions", snapshot.actions.len()),
                    reason: "the episode ends before the last of them",
                });
            }
            obs = self.step(a)?.observation;
        }
        Ok(obs)
    }
}

/// Habitat's polar point goal `[ρ, −φ]` of the goal seen from `node` facing `heading`.
fn pointgoal(scene: &Scene, node: NodeHandle, heading: Heading, goal: NodeHandle) -> [f32; 2] {
    let g = scene.graph();
    let d = g.node(goal).position - g.node(node).position;
    let h = heading.degrees().to_radians();
    // In the agent frame: forward (habitat −z) and right (habitat +x).
    let forward = d.x * h.sin() + d.y * h.cos();
    let right = d.x * h.cos() - d.y * h.sin();
    let rho = (forward * forward + right * right).sqrt();
    // habitat: φ = atan2(dx, −dz) with dx = right and −dz = forward; the sensor returns −φ.
    let phi = right.atan2(forward);
    [rho as f32, -phi as f32]
}
