//! Linear probes on an agent's frozen audio features: how well a linear read-out of the audio
//! encoder tells "on the goal", the goal's direction quadrant and the hops to the goal, fitted
//! on training sounds and scored on other draws of training sounds (heard) and on the unheard
//! test sounds. A gap between the heard and unheard scores is the representation-level form of
//! the heard–unheard gap AFSO is meant to close (Mao et al. 2022, §3: AFSO makes the audio
//! features of one place similar across sounds).
//!
//! The views: on each scene of a set, goals spread over the graph's nodes; for each goal, the
//! goal node and up to `ring` nodes at each of 1..=`max_hops` hops; 4 headings each. Every view
//! is heard with `sounds_per_view` sounds drawn (seeded) from the fitting set, again from the
//! fitting set with another seed (heard), and from the unheard set. The spectrogram is the
//! environment's (`AudioSensor`), the features the agent's `embed_audio`.

use std::path::Path;
use std::sync::Arc;

use avn_core::seed::{SplitMixRng, derive};
use avn_env::metrics::auroc;
use avn_env::sensors::{AudioSensor, Listening};
use avn_env::{Heading, NodeHandle, SceneSet, sound_set_by_name};
use burn::prelude::*;

use crate::train::{
    Context, ForAgent, Result, RunAgent, World, checkpoint_config, invalid,
    load_checkpoint_model_on,
};

/// What a probe measures on.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ProbeSpec {
    /// The scene set (`val`: scenes neither trained nor tested on).
    pub scenes: String,
    /// The sounds the probes are fitted on (the agent's training sounds).
    pub fit_sounds: String,
    /// The unheard sounds they are scored on.
    pub unheard_sounds: String,
    /// Goals per scene.
    pub goals_per_scene: usize,
    /// Nodes per ring of equal hops.
    pub ring: usize,
    /// The farthest ring, hops.
    pub max_hops: u32,
    /// Sounds per view in each set.
    pub sounds_per_view: usize,
    /// Seed of the goal, ring and sound draws.
    pub seed: u64,
}

impl Default for ProbeSpec {
    fn default() -> Self {
        Self {
            scenes: "val".into(),
            fit_sounds: "train".into(),
            unheard_sounds: "test".into(),
            goals_per_scene: 6,
            ring: 4,
            max_hops: 3,
            sounds_per_view: 2,
            seed: 0,
        }
    }
}

/// One probe's scores: balanced accuracy (the mean recall over classes; chance is
/// `1 / classes`) on each set, and for the binary on-goal probe the AUROC of its score.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ProbeScore {
    /// `on_goal` (2 classes), `quadrant` (front, right, back, left of the heading; views off
    /// the goal only) or `hops` (0..=max_hops).
    pub task: String,
    /// Number of classes.
    pub classes: usize,
    /// On the fitting views themselves.
    pub fit: f64,
    /// On other draws of the fitting sounds.
    pub heard: f64,
    /// On the unheard sounds.
    pub unheard: f64,
    /// AUROC of the on-goal probability, heard and unheard (on-goal probe only).
    pub auroc: Option<[f64; 2]>,
}

/// The probes of one model.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ProbeReport {
    /// What was probed (a checkpoint, or `untrained` for the seed's initial weights).
    pub model: String,
    /// Views per set (× `sounds_per_view` observations).
    pub views: usize,
    /// Feature size.
    pub features: usize,
    /// One per task.
    pub scores: Vec<ProbeScore>,
}

/// A view: where the agent stands relative to the goal.
#[derive(Clone, Copy, Debug)]
struct View {
    scene: usize,
    goal: NodeHandle,
    receiver: NodeHandle,
    heading: Heading,
    hops: u32,
    quadrant: usize,
}

/// The goal's quadrant as the agent faces: 0 front, 1 right, 2 back, 3 left (bearing within
/// ±45° of the heading, clockwise).
fn quadrant(from: avn_core::Vec3, to: avn_core::Vec3, heading: Heading) -> usize {
    let bearing = (to.x - from.x).atan2(to.y - from.y).to_degrees();
    let rel = (bearing - heading.degrees() + 45.0).rem_euclid(360.0);
    ((rel / 90.0) as usize).min(3)
}

/// Probes the checkpoint `ckpt` (its own trained weights), and with `untrained` also, for
/// reference, the same network at its seed's initial weights and the spectrogram's band means
/// (no network).
///
/// # Errors
/// An unreadable checkpoint; unknown scene or sound sets; a spec with nothing to probe.
pub fn probe_checkpoint(
    ckpt: &Path,
    spec: &ProbeSpec,
    untrained: bool,
) -> Result<Vec<ProbeReport>> {
    struct Work<'a> {
        ckpt: &'a Path,
        spec: &'a ProbeSpec,
        untrained: bool,
    }
    impl ForAgent for Work<'_> {
        type Output = Result<Vec<ProbeReport>>;
        fn run<A: RunAgent>(self) -> Self::Output {
            probe_agent::<A>(self.ckpt, self.spec, self.untrained)
        }
    }
    checkpoint_config(ckpt)?.model.agent.dispatch(Work {
        ckpt,
        spec,
        untrained,
    })
}

fn probe_agent<A: RunAgent>(
    ckpt: &Path,
    spec: &ProbeSpec,
    untrained: bool,
) -> Result<Vec<ProbeReport>> {
    if spec.goals_per_scene == 0
        || spec.ring == 0
        || spec.max_hops == 0
        || spec.sounds_per_view == 0
    {
        return Err(invalid(
            "probe",
            format!(
                "goals {} ring {} hops {} sounds {}",
                spec.goals_per_scene, spec.ring, spec.max_hops, spec.sounds_per_view
            ),
            "every count must be at least 1",
        ));
    }
    // The probe reads features on flex, whatever device the run trained on.
    let (cfg, world, model) =
        load_checkpoint_model_on::<A>(ckpt, Some(crate::train::DeviceChoice::Cpu))?;
    let (views, specs, shape) = observations(&world, spec)?;
    let mut models = vec![(ckpt.display().to_string(), model)];
    if untrained {
        let fresh = A::init(&cfg, &world, cfg.train.seed, &Device::flex())?;
        models.push(("untrained".to_owned(), fresh));
    }
    let report = |model: String, feats: Vec<Vec<Vec<f32>>>| ProbeReport {
        model,
        views: views.len(),
        features: feats[0].first().map_or(0, Vec::len),
        scores: score_tasks(&views, spec, &feats),
    };
    let mut out: Vec<ProbeReport> = models
        .into_iter()
        .map(|(name, m)| report(name, specs.iter().map(|s| embed(&m, s, shape)).collect()))
        .collect();
    if untrained {
        let pooled = specs.iter().map(|s| band_means(s, shape)).collect();
        out.push(report("spectrogram band means".to_owned(), pooled));
    }
    Ok(out)
}

/// A model-free reference: each spectrogram's mean over time per channel and frequency bin
/// (`2·freq` features), which holds the level and the interaural level difference per band.
fn band_means(specs: &[Vec<f32>], [f, t]: [usize; 2]) -> Vec<Vec<f32>> {
    specs
        .iter()
        .map(|s| {
            s.chunks(t)
                .take(2 * f)
                .map(|row| row.iter().sum::<f32>() / t as f32)
                .collect()
        })
        .collect()
}

/// The views of [`observations`], each set's spectrograms (fit, heard, unheard; every view ×
/// `sounds_per_view`, view-major) and the spectrogram's `[freq, time]`.
type Observed = (Vec<View>, [Vec<Vec<f32>>; 3], [usize; 2]);

/// The views and their spectrograms.
fn observations(world: &World, spec: &ProbeSpec) -> Result<Observed> {
    let scenes = spec.scenes.parse::<SceneSet>()?.scenes(world.preset)?;
    let rate = world.preset.params().sample_rate;
    let fit = sound_set_by_name(&spec.fit_sounds, rate)
        .context_with(|| format!("sounds {:?}", spec.fit_sounds))?;
    let unheard = sound_set_by_name(&spec.unheard_sounds, rate)
        .context_with(|| format!("sounds {:?}", spec.unheard_sounds))?;
    let signals = |set: &avn_acoustics::SoundSet| -> Result<Vec<Arc<[f32]>>> {
        set.names()
            .iter()
            .map(|n| Ok(set.get(n)?.clone()))
            .collect()
    };
    let (fit_sig, unheard_sig) = (signals(&fit)?, signals(&unheard)?);
    let mut views = Vec::new();
    for (si, scene) in scenes.iter().enumerate() {
        let g = scene.graph();
        for goal in g.spread_nodes(spec.goals_per_scene) {
            for (receiver, k) in g.rings_around(goal, spec.ring, spec.max_hops) {
                for heading in Heading::ALL {
                    views.push(View {
                        scene: si,
                        goal,
                        receiver,
                        heading,
                        hops: k,
                        quadrant: quadrant(
                            g.node(receiver).position,
                            g.node(goal).position,
                            heading,
                        ),
                    });
                }
            }
        }
    }
    let mut sensor = AudioSensor::new(world.rirs.clone(), 256 << 20)?;
    let [_, f, t] = sensor.shape();
    let mut render = |signals: &[Arc<[f32]>], stream: u64| -> Result<Vec<Vec<f32>>> {
        let mut rng = SplitMixRng::new(derive(spec.seed, stream));
        let mut out = Vec::with_capacity(views.len() * spec.sounds_per_view);
        for v in &views {
            for _ in 0..spec.sounds_per_view {
                let signal = &signals[rng.below(signals.len())];
                let s = sensor.observe(
                    &scenes[v.scene],
                    Listening {
                        source: v.goal,
                        receiver: v.receiver,
                        heading: v.heading,
                    },
                    signal,
                )?;
                out.push(s.as_slice().to_vec());
            }
        }
        Ok(out)
    };
    let sets = [
        render(&fit_sig, 1)?,
        render(&fit_sig, 2)?,
        render(&unheard_sig, 3)?,
    ];
    Ok((views, sets, [f, t]))
}

/// The audio features of `specs` (each `[2, f, t]`), in batches.
fn embed<A: RunAgent>(model: &A, specs: &[Vec<f32>], [f, t]: [usize; 2]) -> Vec<Vec<f32>> {
    let dev = Device::flex();
    let mut out = Vec::with_capacity(specs.len());
    for chunk in specs.chunks(256) {
        let flat: Vec<f32> = chunk.iter().flatten().copied().collect();
        let x = Tensor::<4>::from_data(TensorData::new(flat, [chunk.len(), 2, f, t]), &dev);
        let y = model.embed_audio(x);
        let [rows, d] = y.dims();
        let v: Vec<f32> = y.into_data().try_to_vec::<f32>().unwrap_or_default();
        out.extend((0..rows).map(|r| v[r * d..(r + 1) * d].to_vec()));
    }
    out
}

/// The feature rows of the views `label` keeps (each view's `k` sounds), with their labels.
fn pick<'a>(
    set: &'a [Vec<f32>],
    views: &[View],
    k: usize,
    label: impl Fn(&View) -> Option<usize>,
) -> (Vec<&'a [f32]>, Vec<usize>) {
    let mut x = Vec::new();
    let mut y = Vec::new();
    for (i, v) in views.iter().enumerate() {
        if let Some(l) = label(v) {
            for j in 0..k {
                x.push(set[i * k + j].as_slice());
                y.push(l);
            }
        }
    }
    (x, y)
}

/// The three probes' scores.
fn score_tasks(views: &[View], spec: &ProbeSpec, feats: &[Vec<Vec<f32>>]) -> Vec<ProbeScore> {
    let k = spec.sounds_per_view;
    let label_of = |task: &str, v: &View| -> Option<usize> {
        match task {
            "on_goal" => Some(usize::from(v.hops == 0)),
            "quadrant" => (v.hops > 0).then_some(v.quadrant),
            _ => Some(v.hops as usize),
        }
    };
    ["on_goal", "quadrant", "hops"]
        .into_iter()
        .map(|task| {
            let classes = match task {
                "on_goal" => 2,
                "quadrant" => 4,
                _ => spec.max_hops as usize + 1,
            };
            let label = |v: &View| label_of(task, v);
            let (xf, yf) = pick(&feats[0], views, k, label);
            let probe = super::linear_probe::fit(&xf, &yf, classes);
            let scored: Vec<(f64, Option<f64>)> = feats
                .iter()
                .map(|set| {
                    let (x, y) = pick(set, views, k, label);
                    let probs: Vec<Vec<f64>> = x.iter().map(|r| probe.probabilities(r)).collect();
                    let auc = (classes == 2).then(|| {
                        let (mut pos, mut neg) = (Vec::new(), Vec::new());
                        for (p, &l) in probs.iter().zip(&y) {
                            if l == 1 {
                                pos.push(p[1])
                            } else {
                                neg.push(p[1])
                            }
                        }
                        auroc(&pos, &neg).unwrap_or(f64::NAN)
                    });
                    (
                        super::linear_probe::balanced_accuracy(&probs, &y, classes),
                        auc,
                    )
                })
                .collect();
            ProbeScore {
                task: task.to_owned(),
                classes,
                fit: scored[0].0,
                heard: scored[1].0,
                unheard: scored[2].0,
                auroc: scored[1].1.zip(scored[2].1).map(|(a, b)| [a, b]),
            }
        })
        .collect()
}
