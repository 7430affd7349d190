//! Observations and step results of N environments gathered into flat arrays, one per field,
//! environment-major (what becomes one NumPy array per key, with no per-environment Python
//! object).

use avn_env::EpisodeMetrics;

use crate::fields::{Field, Task};
use crate::slots::Outcome;

/// One array per observation field, `[n, field shape…]` flattened.
#[derive(Debug)]
pub struct ObsBatch {
    /// The fields and their values.
    pub fields: Vec<(Field, Vec<f32>)>,
    /// The action masks `[n, actions]`, for a task with one.
    pub action_mask: Option<Vec<f32>>,
    /// The node each agent stands on.
    pub node: Vec<i64>,
    /// The heading each agent faces (0 north, 1 east, 2 south, 3 west).
    pub heading: Vec<i64>,
    /// The last FORWARD hit something.
    pub collided: Vec<bool>,
    /// Where a shortest path to the goal starts (a heading index, −1 on the goal): filled by
    /// the caller, which knows the graph.
    pub path_heading: Vec<i64>,
}

impl ObsBatch {
    /// The observations `obs` (one per environment) of task `E`.
    pub fn gather<E: Task>(fields: &[Field], obs: &[&E::Observation]) -> Self {
        let n = obs.len();
        let mut bufs: Vec<Vec<f32>> = fields.iter().map(|f| vec![0.0; n * f.len()]).collect();
        let mut mask: Option<Vec<f32>> = None;
        for (i, o) in obs.iter().enumerate() {
            for (b, f) in bufs.iter_mut().zip(fields) {
                b[i * f.len()..(i + 1) * f.len()].copy_from_slice(E::field(o, f.name));
            }
            if let Some(m) = E::action_mask(o) {
                mask.get_or_insert_with(|| Vec::with_capacity(n * m.len()))
                    .extend_from_slice(m);
            }
        }
        let (node, heading) = obs
            .iter()
            .map(|o| {
                let (n, h) = E::pose(o);
                (i64::from(n), i64::from(h))
            })
            .unzip();
        Self {
            fields: fields.iter().cloned().zip(bufs).collect(),
            action_mask: mask,
            node,
            heading,
            collided: obs.iter().map(|o| E::collided(o)).collect(),
            path_heading: Vec::new(),
        }
    }
}

/// The metrics of the episodes that ended on a step, NaN (and −1 actions) where none did.
#[derive(Debug)]
pub struct EndBatch {
    /// An episode ended here (terminated or truncated).
    pub ended: Vec<bool>,
    /// 1 if the agent stopped on the goal.
    pub success: Vec<f64>,
    /// Success weighted by path length.
    pub spl: Vec<f64>,
    /// Soft SPL.
    pub soft_spl: Vec<f64>,
    /// Success weighted by the number of actions.
    pub sna: Vec<f64>,
    /// Geodesic distance to the goal at the end, metres.
    pub distance_to_goal: Vec<f64>,
    /// Primitive actions taken, STOP included.
    pub num_actions: Vec<i64>,
}

impl EndBatch {
    /// The metrics of `metrics` (one entry per environment).
    pub fn gather(metrics: &[Option<EpisodeMetrics>]) -> Self {
        let pick = |f: fn(&EpisodeMetrics) -> f64| -> Vec<f64> {
            metrics
                .iter()
                .map(|m| m.as_ref().map_or(f64::NAN, f))
                .collect()
        };
        Self {
            ended: metrics.iter().map(Option::is_some).collect(),
            success: pick(|m| m.success),
            spl: pick(|m| m.spl),
            soft_spl: pick(|m| m.soft_spl),
            sna: pick(|m| m.sna),
            distance_to_goal: pick(|m| m.distance_to_goal),
            num_actions: metrics
                .iter()
                .map(|m| m.as_ref().map_or(-1, |m| i64::from(m.num_actions)))
                .collect(),
        }
    }
}

/// A vector step: the observations, rewards, flags and ended episodes' metrics.
#[derive(Debug)]
pub struct StepBatch {
    /// The observations after the step.
    pub obs: ObsBatch,
    /// Rewards.
    pub reward: Vec<f32>,
    /// Ended by STOP.
    pub terminated: Vec<bool>,
    /// Ended by the step limit.
    pub truncated: Vec<bool>,
    /// This step reset the environment (its action was ignored).
    pub reset: Vec<bool>,
    /// The ended episodes' metrics.
    pub end: EndBatch,
}

impl StepBatch {
    /// The outcomes of one step of every environment of task `E`.
    pub fn gather<E: Task>(fields: &[Field], outcomes: &[Outcome<E::Observation>]) -> Self {
        let obs: Vec<&E::Observation> = outcomes.iter().map(|o| &o.observation).collect();
        let metrics: Vec<Option<EpisodeMetrics>> = outcomes.iter().map(|o| o.metrics).collect();
        Self {
            obs: ObsBatch::gather::<E>(fields, &obs),
            reward: outcomes.iter().map(|o| o.reward).collect(),
            terminated: outcomes.iter().map(|o| o.terminated).collect(),
            truncated: outcomes.iter().map(|o| o.truncated).collect(),
            reset: outcomes.iter().map(|o| o.reset).collect(),
            end: EndBatch::gather(&metrics),
        }
    }
}
