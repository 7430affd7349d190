//! The waypoint environment over an [`AudioGoalEnv`].

use avn_acoustics::{SoundId, Spectrogram};

use super::ActionMap;
use crate::env::{AudioGoalEnv, AudioGoalSnapshot, Environment, Observation, Resumable, Step};
use crate::mapping::{AcousticMap, GeometricMap, MapConfig, MapPose, Planner, ego_map, ego_to_map};
use crate::metrics::WaypointCounts;
use crate::scene::{Heading, NodeHandle};
use crate::sensors::{AudioKey, DepthConfig};
use crate::task::{Action, EpisodeSpec};
use crate::{Error, Result};

/// Settings of the waypoint layer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WaypointConfig {
    /// The maps (their grid must be the scene's).
    pub maps: MapConfig,
    /// Primitive steps per waypoint at most (`PREDICTION_INTERVAL`, 10).
    pub max_primitive_steps: u32,
    /// The depth camera the inner environment has (its intrinsics project depth to the map).
    pub camera: DepthConfig,
    /// Seed of the planner's random turns (each episode's draws derive from it, the episode id
    /// and the inner environment's RNG state at the reset).
    pub seed: u64,
}

/// What the AV-WaN agent perceives after each reset and waypoint.
#[derive(Clone, Debug)]
pub struct WaypointObservation {
    /// The binaural spectrogram `[2, freq, time]` where the agent stands.
    pub spectrogram: Spectrogram,
    /// The egocentric geometric crop `[2][crop][crop]` (obstacle, explored), agent facing up.
    pub geometric: Vec<f32>,
    /// The egocentric acoustic crop `[acoustic_crop][acoustic_crop]`.
    pub acoustic: Vec<f32>,
    /// Per action (`size²`): 1 where the action map's cell is not a mapped obstacle, else 0; the
    /// centre (STOP) is always 1.
    pub action_mask: Vec<f32>,
    /// Where the agent stands.
    pub node: NodeHandle,
    /// Where it faces.
    pub heading: Heading,
    /// How the audio was made.
    pub audio_key: AudioKey,
    /// AFSO's positive view, when the inner environment has a sampler.
    pub extra_view: Option<(Spectrogram, SoundId)>,
}

/// Counts over the current episode's waypoints.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct WaypointStats {
    /// Waypoint actions taken (STOP included).
    pub waypoints: u32,
    /// Waypoints the agent stood on when their primitive loop ended.
    pub reached: u32,
    /// Waypoints given up because the planner had no path any more (SoundSpaces'
    /// `cant_reach_waypoint`).
    pub unreachable: u32,
    /// Primitive steps taken.
    pub primitive_steps: u32,
    /// Waypoints other than STOP after which the agent stands on the map node it started the
    /// waypoint from: picks that achieved nothing (a masked or walled-off cell asked for, a
    /// turn in place). A policy collapsed onto one bad argmax repeats these until the step limit.
    #[serde(default)]
    pub stalled: u32,
    /// Waypoints other than STOP equal to the one just before.
    #[serde(default)]
    pub repeated: u32,
    /// Waypoints other than STOP whose target was not mapped free space when chosen.
    #[serde(default)]
    pub outside: u32,
    /// STOP decisions.
    #[serde(default)]
    pub stops: u32,
    /// Σ over waypoints other than STOP of the angle to the goal's direction, 1/100 degree
    /// ([`WaypointCounts::goal_angle_centideg`]).
    #[serde(default)]
    pub goal_angle_centideg: u64,
    /// The waypoints in `goal_angle_centideg`.
    #[serde(default)]
    pub goal_angles: u32,
}

/// A [`WaypointEnv`]'s episode in progress: the inner episode's start (its RNG state at the
/// reset, from which the planner's draws are derived too) and the waypoint actions since;
/// restoring replays them.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WaypointSnapshot {
    /// The inner environment at the reset (no primitive actions).
    pub inner: AudioGoalSnapshot,
    /// The waypoint actions since the reset.
    pub actions: Vec<usize>,
}

/// AV-WaN's environment: a waypoint action is one of `size²` cells of the egocentric action
/// map; the planner walks toward it on the mapped grid for up to `max_primitive_steps` primitive
/// actions, ending early on arrival, at the episode's end, or (from the second step on) when no
/// path is left. The reward is the sum of the primitive rewards (configure the inner task with
/// `distance_reward_scale = 0.25`, AV-WaN's value); the episode limit counts primitive steps.
/// The maps are updated after every primitive step, the pose dead-reckoned from the actions.
#[derive(Debug)]
pub struct WaypointEnv {
    inner: AudioGoalEnv,
    config: WaypointConfig,
    actions: ActionMap,
    geometric: GeometricMap,
    acoustic: AcousticMap,
    planner: Planner,
    pose: MapPose,
    stats: WaypointStats,
    taken: Vec<usize>,
    last: Option<Observation>,
}

impl WaypointEnv {
    /// The waypoint layer over `inner` (which should have a depth camera of `config.camera`;
    /// without one the geometric map stays unexplored, as on data without meshes).
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] for map settings that do not fit together, a map grid other
    /// than the scene's, or no primitive steps per waypoint.
    pub fn new(inner: AudioGoalEnv, config: WaypointConfig) -> Result<Self> {
        config.maps.validate()?;
        if config.max_primitive_steps == 0 {
            return Err(Error::InvalidConfig {
                name: "max_primitive_steps",
                value: "0".into(),
                reason: "a waypoint needs at least one primitive step",
            });
        }
        let grid = inner.scene().graph().grid_m();
        if (grid - config.maps.grid_m).abs() > 1e-9 {
            return Err(Error::InvalidConfig {
                name: "map grid_m",
                value: config.maps.grid_m.to_string(),
                reason: "must equal the scene's navigation grid",
            });
        }
        let (row, col) = config.maps.origin();
        Ok(Self {
            actions: ActionMap::new(config.maps.action_size)?,
            geometric: GeometricMap::for_config(&config.maps),
            acoustic: AcousticMap::new(config.maps.grid_cells(), config.maps.stride()),
            planner: Planner::new(&config.maps, config.seed),
            pose: MapPose {
                row,
                col,
                heading: Heading::North,
            },
            stats: WaypointStats::default(),
            taken: Vec::new(),
            last: None,
            inner,
            config,
        })
    }

    /// The inner (primitive) environment.
    pub fn inner(&self) -> &AudioGoalEnv {
        &self.inner
    }

    /// The settings.
    pub fn config(&self) -> &WaypointConfig {
        &self.config
    }

    /// The action map.
    pub fn action_map(&self) -> ActionMap {
        self.actions
    }

    /// The current episode's waypoint counts.
    pub fn stats(&self) -> WaypointStats {
        self.stats
    }

    /// The current episode's decisions as its metrics report them.
    fn counts(&self) -> WaypointCounts {
        WaypointCounts {
            decisions: self.stats.waypoints,
            stalled: self.stats.stalled,
            repeated: self.stats.repeated,
            outside: self.stats.outside,
            stops: self.stats.stops,
            goal_angle_centideg: self.stats.goal_angle_centideg,
            goal_angles: self.stats.goal_angles,
        }
    }

    /// Counts a decision before it is walked: STOP, or whether its target cell is mapped free
    /// space and how far its direction (`(Δrow, Δcol)` on the map, whose rows run south and
    /// columns east) turns from the straight line to the goal.
    fn record_decision(&mut self, is_stop: bool, target: (i32, i32), (dr, dc): (i32, i32)) {
        if is_stop {
            self.stats.stops += 1;
            return;
        }
        let s = self.config.maps.stride() as i32;
        let cell = (target.0 * s, target.1 * s);
        let free = self.geometric.is_explored(cell.0, cell.1)
            && !self.geometric.is_obstacle(cell.0, cell.1);
        if !free {
            self.stats.outside += 1;
        }
        let Some(task) = self.inner.task() else {
            return;
        };
        let graph = self.inner.scene().graph();
        let (at, goal) = (
            graph.node(task.node()).position,
            graph.node(task.episode().goal).position,
        );
        // The map's (row, col) is the world's (−y, x).
        let (wx, wy) = (f64::from(dc), -f64::from(dr));
        let (gx, gy) = (goal.x - at.x, goal.y - at.y);
        let norms = (wx * wx + wy * wy).sqrt() * (gx * gx + gy * gy).sqrt();
        if norms > 0.0 {
            let cos = ((wx * gx + wy * gy) / norms).clamp(-1.0, 1.0);
            self.stats.goal_angle_centideg += (cos.acos().to_degrees() * 100.0).round() as u64;
            self.stats.goal_angles += 1;
        }
    }

    /// The agent's pose on the internal map.
    pub fn pose(&self) -> MapPose {
        self.pose
    }

    /// The geometric map built so far.
    pub fn geometric_map(&self) -> &GeometricMap {
        &self.geometric
    }

    /// The planner.
    pub fn planner(&self) -> &Planner {
        &self.planner
    }

    /// Folds one primitive observation into the maps (the pose must already be updated).
    fn map(&mut self, obs: &Observation) {
        if let Some(depth) = &obs.depth {
            let ego = ego_map(depth, &self.config.camera, &self.config.maps);
            let bbox = self.geometric.update(&ego, self.pose);
            self.planner.update(&self.geometric, bbox);
        }
        self.acoustic.update(self.pose, obs.intensity);
    }

    /// The observation the policy sees, from the last primitive one.
    fn observe(&self, obs: &Observation) -> WaypointObservation {
        let m = &self.config.maps;
        let here = self.planner.node_of(self.pose);
        let s = m.stride() as i32;
        let mut action_mask = vec![0.0; self.actions.len()];
        for (k, slot) in action_mask.iter_mut().enumerate() {
            let Ok(t) = self.actions.target(k) else {
                continue;
            };
            let (dr, dc) = ego_to_map(self.pose.heading, t.forward, t.right);
            let cell = ((here.0 + dr) * s, (here.1 + dc) * s);
            let on_map = self.geometric.contains(cell.0, cell.1);
            if k == self.actions.stop() || (on_map && !self.geometric.is_obstacle(cell.0, cell.1)) {
                *slot = 1.0;
            }
        }
        WaypointObservation {
            spectrogram: obs.spectrogram.clone(),
            geometric: self.geometric.crop(self.pose, m.crop_size),
            acoustic: self.acoustic.crop(self.pose, m.acoustic_crop),
            action_mask,
            node: obs.node,
            heading: obs.heading,
            audio_key: obs.audio_key.clone(),
            extra_view: obs.extra_view.clone(),
        }
    }
}

impl Environment for WaypointEnv {
    type Observation = WaypointObservation;
    type Action = usize;

    fn reset(&mut self, episode: &EpisodeSpec) -> Result<WaypointObservation> {
        let rng_at_reset = self.inner.rng_state();
        let obs = self.inner.reset(episode)?;
        let m = self.config.maps;
        let (row, col) = m.origin();
        self.geometric = GeometricMap::for_config(&m);
        self.acoustic = AcousticMap::new(m.grid_cells(), m.stride());
        let seed = avn_core::seed::derive(
            avn_core::seed::derive_named(self.config.seed, &episode.episode_id),
            rng_at_reset,
        );
        self.planner = Planner::new(&m, seed);
        self.pose = MapPose {
            row,
            col,
            heading: obs.heading,
        };
        self.stats = WaypointStats::default();
        self.taken.clear();
        self.map(&obs);
        let out = self.observe(&obs);
        self.last = Some(obs);
        Ok(out)
    }

    fn step(&mut self, action: &usize) -> Result<Step<WaypointObservation>> {
        let target_offset = self.actions.target(*action)?;
        let stop = self.actions.stop();
        if *action != stop && self.taken.last() == Some(action) {
            self.stats.repeated += 1;
        }
        self.taken.push(*action);
        self.stats.waypoints += 1;
        let here = self.planner.node_of(self.pose);
        let is_stop = *action == stop;
        let (dr, dc) = ego_to_map(
            self.pose.heading,
            target_offset.forward,
            target_offset.right,
        );
        let target = (here.0 + dr, here.1 + dc);
        self.record_decision(is_stop, target, (dr, dc));
        let mut reward = 0.0;
        let mut last: Option<Step<Observation>> = None;
        for k in 0..self.config.max_primitive_steps {
            let primitive = if is_stop {
                Action::Stop
            } else {
                match self.planner.plan(self.pose, target) {
                    Some(a) => a,
                    // From the second step on, no path ends the waypoint (SoundSpaces'
                    // `check_navigability`); the first step moves at random.
                    None if k >= 1 => {
                        self.stats.unreachable += 1;
                        break;
                    }
                    None => self.planner.random_action(self.pose),
                }
            };
            let before = self.pose;
            let step = self.inner.step(&primitive)?;
            self.stats.primitive_steps += 1;
            reward += step.reward;
            let collided = step.observation.collided;
            if collided {
                self.planner
                    .remove_edge(self.planner.node_of(before), before.heading);
            }
            self.pose = before.after(primitive, collided, self.config.maps.stride());
            self.map(&step.observation);
            let ended = step.terminated || step.truncated;
            last = Some(step);
            if ended {
                break;
            }
            if self.planner.node_of(self.pose) == target {
                self.stats.reached += 1;
                break;
            }
        }
        if !is_stop && self.planner.node_of(self.pose) == here {
            self.stats.stalled += 1;
        }
        let obs = match &last {
            Some(s) => s.observation.clone(),
            None => self.last.clone().expect("a waypoint step follows a reset"),
        };
        let out = self.observe(&obs);
        self.last = Some(obs);
        let (terminated, truncated, success, metrics) = match last {
            Some(s) => (s.terminated, s.truncated, s.success, s.metrics),
            None => (false, false, false, None),
        };
        let metrics = metrics.map(|m| m.with_waypoints(self.counts()));
        Ok(Step {
            observation: out,
            reward,
            terminated,
            truncated,
            success,
            metrics,
        })
    }

    fn max_steps(&self) -> u32 {
        self.inner.max_steps()
    }
}

impl Resumable for WaypointEnv {
    type Snapshot = WaypointSnapshot;

    fn snapshot(&self) -> Option<WaypointSnapshot> {
        let inner = self.inner.snapshot()?;
        Some(WaypointSnapshot {
            inner: AudioGoalSnapshot {
                actions: Vec::new(),
                ..inner
            },
            actions: self.taken.clone(),
        })
    }

    fn restore(&mut self, snapshot: &WaypointSnapshot) -> Result<WaypointObservation> {
        self.inner.set_rng_state(snapshot.inner.rng_at_reset);
        let mut obs = self.reset(&snapshot.inner.episode)?;
        for a in &snapshot.actions {
            if self.inner.task().is_some_and(crate::AudioGoal::is_done) {
                return Err(Error::InvalidConfig {
                    name: "snapshot actions",
                    value: format!("{} waypoints", snapshot.actions.len()),
                    reason: "the episode ends before the last of them",
                });
            }
            obs = self.step(a)?.observation;
        }
        Ok(obs)
    }
}

impl crate::SceneEnvironment for WaypointEnv {
    fn scene(&self) -> &crate::Scene {
        self.inner.scene()
    }
    fn rng_state(&self) -> u64 {
        self.inner.rng_state()
    }
    fn set_rng_state(&mut self, state: u64) {
        self.inner.set_rng_state(state);
    }
    fn snapshot_episode(snapshot: &WaypointSnapshot) -> &EpisodeSpec {
        &snapshot.inner.episode
    }
    fn task(&self) -> Option<&crate::AudioGoal> {
        self.inner.task()
    }
}
