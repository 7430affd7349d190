//! A third agent, defined here and nowhere else: a blind GRU agent that flattens the
//! spectrogram into one dense layer. It is what `ARCHITECTURE.md`'s "add an agent" promises:
//! one `RunAgent` impl (a new file in `src/train/agents/` for a real agent, plus its
//! `AgentKind` variant and its arm of `AgentKind::dispatch`), and the same builder, trainer and
//! evaluation loop train and test it, with and without AFSO.

use avn::core::seed::{SplitMixRng, derive};
use avn::env::AudioGoalEnv;
use avn::models::init::orthogonal;
use avn::models::inputs::absent;
use avn::models::{AgentOutput, AudioEmbedder, Dense, MaskedGru, ObsBatch, Policy, Visual};
use avn::rl::ObsLayout;
use avn::train::{
    AgentTrainer, RunAgent, RunConfig, World, build_trainer, evaluate_model, spectrogram_shape,
};
use burn::prelude::*;

use super::train::TINY;

const HIDDEN: usize = 16;

#[derive(Module, Debug)]
struct BlindGru {
    embed: Dense,
    gru: MaskedGru,
    actor: Dense,
    critic: Dense,
}

fn dense(d_in: usize, d_out: usize, gain: f32, rng: &mut SplitMixRng, device: &Device) -> Dense {
    Dense::from_torch(
        &orthogonal(d_out, d_in, gain, rng),
        vec![0.0; d_out],
        d_in,
        device,
    )
}

impl AudioEmbedder for BlindGru {
    fn embed_audio(&self, spectrograms: Tensor<4>) -> Tensor<2> {
        let [b, c, f, t] = spectrograms.dims();
        burn::tensor::activation::relu(self.embed.forward(spectrograms.reshape([b, c * f * t])))
    }
}

impl Policy for BlindGru {
    /// The spectrograms: all it reads.
    type Inputs = Tensor<4>;

    fn take_inputs(&self, batch: ObsBatch) -> avn::models::Result<Tensor<4>> {
        absent("blind GRU", "images", &batch.visual)?;
        absent("blind GRU", "maps", &batch.maps)?;
        absent("blind GRU", "point goal", &batch.pointgoal)?;
        Ok(batch.spectrogram)
    }

    fn forward(
        &self,
        spectrogram: Tensor<4>,
        hidden: Tensor<2>,
        masks: Tensor<2>,
        n_envs: usize,
    ) -> AgentOutput {
        let audio = self.embed_audio(spectrogram);
        let (out, hidden) = self.gru.forward(audio.clone(), hidden, masks, n_envs);
        AgentOutput {
            logits: self.actor.forward(out.clone()),
            values: self.critic.forward(out),
            hidden,
            audio_features: audio,
        }
    }

    fn hidden_size(&self) -> usize {
        self.gru.hidden()
    }

    fn n_actions(&self) -> usize {
        4
    }
}

impl RunAgent for BlindGru {
    type SceneEnv = AudioGoalEnv;

    fn init(_: &RunConfig, world: &World, seed: u64, device: &Device) -> avn::train::Result<Self> {
        let [f, t] = spectrogram_shape(world.preset)?;
        let rng = |k| SplitMixRng::new(derive(seed, k));
        Ok(Self {
            embed: dense(2 * f * t, HIDDEN, 1.0, &mut rng(1), device),
            gru: MaskedGru::new(HIDDEN, HIDDEN, &mut rng(2), device),
            actor: dense(HIDDEN, 4, 0.01, &mut rng(3), device),
            critic: dense(HIDDEN, 1, 1.0, &mut rng(4), device),
        })
    }

    fn layout(_: &RunConfig, world: &World, extra_views: bool) -> avn::train::Result<ObsLayout> {
        Ok(ObsLayout {
            visual: Visual::Blind,
            image_size: 0,
            spectrogram: spectrogram_shape(world.preset)?,
            pointgoal: false,
            extra_views,
            maps: None,
        })
    }

    fn with_sensors(
        _: &RunConfig,
        _: &World,
        env: AudioGoalEnv,
    ) -> avn::train::Result<AudioGoalEnv> {
        Ok(env)
    }

    fn wrap(
        _: &RunConfig,
        _: &World,
        env: AudioGoalEnv,
        _: u64,
    ) -> avn::train::Result<AudioGoalEnv> {
        Ok(env)
    }

    fn eval_actions() -> avn::rl::ActionChoice {
        avn::rl::ActionChoice::Sample
    }
}

#[test]
fn a_third_agent_trains_with_and_without_afso_through_the_same_builder() {
    for afso in [false, true] {
        let mut cfg: RunConfig = toml::from_str(TINY).unwrap();
        if afso {
            cfg.enable_afso();
        }
        let world = World::new(&cfg).unwrap();
        let mut t: AgentTrainer<BlindGru> = build_trainer(&cfg, &world).unwrap();
        assert_eq!(t.layout().extra_views, afso);
        let before = avn::models::parameter_bits(t.ppo().model());
        for _ in 0..2 {
            let r = t.update().unwrap();
            assert!(r.stats.policy_loss.is_finite() && r.stats.value_loss.is_finite());
            let names: Vec<&str> = r.stats.aux.iter().map(|a| a.name.as_str()).collect();
            assert_eq!(names, if afso { vec!["afso"] } else { vec![] });
            assert!(r.stats.aux.iter().all(|a| a.loss.is_finite()));
        }
        assert_eq!(t.updates_done(), 2);
        assert_ne!(before, avn::models::parameter_bits(t.ppo().model()));
        let m = evaluate_model(&cfg, &world, &t.inference_model(), "val", "heard", 2, 0).unwrap();
        assert_eq!(m.len(), 2);
        // And `avn render-episode`'s drawing, by the trait's default.
        let scene = std::sync::Arc::new(avn::env::Scene::generate(20_000, world.preset).unwrap());
        let sounds =
            avn::env::sound_set_by_name("heard", world.preset.params().sample_rate).unwrap();
        let ep = avn::env::EpisodeSampling::default()
            .sample(&scene, 1, &["telephone"], 0)
            .unwrap()
            .remove(0);
        let dir = tempfile::tempdir().unwrap();
        let png = dir.path().join("toy.png");
        let trace = avn::train::trace_policy_episode::<BlindGru>(
            &cfg,
            &world,
            t.inference_model(),
            scene.clone(),
            &ep,
            sounds,
            0,
        )
        .unwrap();
        assert!(trace.waypoints.is_none() && trace.final_map.is_none());
        assert_eq!(trace.steps.len(), trace.metrics.num_actions as usize);
        // A blind agent sees nothing; every step is a primitive action it names.
        assert!(trace.steps.iter().all(|s| s.view.is_none()));
        avn::train::draw_trace(&png, &scene, &trace).unwrap();
        assert_eq!(&std::fs::read(&png).unwrap()[..4], b"\x89PNG");
        // The trained policy is a `NavAgent` like the agents without learning: the episode
        // loop through an environment runs it, the loop on the task alone refuses it.
        let mut agent = avn::rl::PolicyAgent::new(
            t.inference_model(),
            t.layout(),
            avn::rl::ActionChoice::Sample,
            0,
            Device::flex(),
        );
        let task = avn::env::AudioGoalConfig::default();
        let sounds =
            avn::env::sound_set_by_name("heard", world.preset.params().sample_rate).unwrap();
        let mut env = avn::train::primitive_env(&world, scene.clone(), sounds, task, 0).unwrap();
        let m = avn::env::listening::run_listening_episode(&mut env, &ep, &mut agent).unwrap();
        assert!(m.num_actions > 0);
        let e = avn::env::agents::run_episode(&scene, &ep, &mut agent, task).unwrap_err();
        assert!(e.to_string().contains("sensors' observations"), "{e}");
    }
}
