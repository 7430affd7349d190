//! A trained policy as a [`ListeningAgent`]: one observation in, one action out, the GRU state
//! carried between steps (for rendering episodes and for one-environment loops).

use avn_core::seed::SplitMixRng;
use avn_env::listening::ListeningAgent;
use avn_env::{Action, Observation};
use avn_models::Policy;
use burn::prelude::*;
use burn::tensor::activation::log_softmax;

use crate::obs::{ObsLayout, ObsSlots};
use crate::sample::sample_actions;

/// A policy (on a plain device) acting on one environment's observations.
#[derive(Debug)]
pub struct PolicyAgent<A> {
    policy: A,
    layout: ObsLayout,
    hidden: Vec<f32>,
    first: bool,
    sample: bool,
    rng: SplitMixRng,
    device: Device,
}

impl<A: Policy> PolicyAgent<A> {
    /// An agent drawing its actions with `seed` (`sample`) or taking the argmax.
    pub fn new(policy: A, layout: ObsLayout, sample: bool, seed: u64, device: Device) -> Self {
        let h = policy.hidden_size();
        Self {
            policy,
            layout: ObsLayout {
                extra_views: false,
                ..layout
            },
            hidden: vec![0.0; h],
            first: true,
            sample,
            rng: SplitMixRng::new(seed),
            device,
        }
    }
}

impl<A: Policy> ListeningAgent for PolicyAgent<A> {
    fn reset(&mut self, _: &Observation) {
        self.first = true;
        self.hidden.fill(0.0);
    }

    /// # Panics
    /// If the observation does not fit the layout (an environment without the sensors the
    /// model takes).
    fn act(&mut self, obs: &Observation) -> Action {
        let l = self.layout;
        let mut spec = vec![0.0; l.spec_len()];
        let mut visual = vec![0.0; l.visual_len()];
        let mut pg = vec![0.0; if l.pointgoal { 2 } else { 0 }];
        l.write(
            obs,
            ObsSlots {
                spec: &mut spec,
                visual: &mut visual,
                pointgoal: &mut pg,
                extra: &mut [],
            },
        )
        .expect("the observation fits the model's layout");
        let dev = &self.device;
        let h = self.hidden.len();
        let out = self.policy.forward(
            l.batch(&spec, &visual, &pg, 1, dev),
            Tensor::from_data(TensorData::new(self.hidden.clone(), [1, h]), dev),
            Tensor::from_data(
                TensorData::new(vec![if self.first { 0.0f32 } else { 1.0 }], [1, 1]),
                dev,
            ),
            1,
        );
        self.first = false;
        self.hidden = out
            .hidden
            .into_data()
            .try_to_vec::<f32>()
            .expect("the model computes in f32");
        let lp: Vec<f32> = log_softmax(out.logits, 1)
            .into_data()
            .try_to_vec::<f32>()
            .expect("the model computes in f32");
        let a = sample_actions(&lp, self.policy.n_actions(), !self.sample, &mut self.rng)[0];
        Action::from_index(a).expect("the policy has four actions")
    }
}
