//! A trained policy as a [`NavAgent`]: one observation in, one action out, the GRU state
//! carried between steps (for rendering episodes and for one-environment loops).

use avn_core::seed::SplitMixRng;
use avn_env::Action;
use avn_env::agents::{AgentView, NavAgent};
use avn_models::Policy;
use burn::prelude::*;

use crate::Result;
use crate::input::PolicyInput;
use crate::obs::ObsLayout;
use crate::policy_step::policy_step;
use crate::sample::{ActionChoice, sample_actions};

/// A policy (on a plain device) acting on one environment's observations.
#[derive(Debug)]
pub struct PolicyAgent<A> {
    policy: A,
    layout: ObsLayout,
    hidden: Vec<f32>,
    first: bool,
    actions: ActionChoice,
    rng: SplitMixRng,
    device: Device,
}

impl<A: Policy> PolicyAgent<A> {
    /// An agent picking its actions by `actions` (draws seeded by `seed`).
    pub fn new(
        policy: A,
        layout: ObsLayout,
        actions: ActionChoice,
        seed: u64,
        device: Device,
    ) -> Self {
        let h = policy.hidden_size();
        Self {
            policy,
            layout,
            hidden: vec![0.0; h],
            first: true,
            actions,
            rng: SplitMixRng::new(seed),
            device,
        }
    }
}

impl<A: Policy> PolicyAgent<A> {
    /// Forgets the recurrent state: the next observation starts an episode.
    pub fn start_episode(&mut self) {
        self.first = true;
        self.hidden.fill(0.0);
    }

    /// The action index for one observation of any environment (a primitive action or a
    /// waypoint), carrying the GRU state to the next call.
    ///
    /// # Errors
    /// An observation that does not fit the layout (an environment without the sensors the
    /// model takes).
    pub fn act_index<O: PolicyInput>(&mut self, obs: &O) -> Result<usize> {
        let batch = self.layout.host_batch(std::iter::once(obs))?;
        let mask = [if self.first { 0.0 } else { 1.0 }];
        let out = policy_step(
            &self.policy,
            &self.layout,
            batch.all(),
            &self.hidden,
            &mask,
            &self.device,
        )?;
        self.first = false;
        self.hidden = out.hidden;
        let lp = out.log_probs;
        Ok(sample_actions(&lp, self.policy.n_actions(), self.actions, &mut self.rng)[0])
    }
}

impl<A: Policy> NavAgent for PolicyAgent<A> {
    fn listens(&self) -> bool {
        true
    }

    fn reset(&mut self, _: &AgentView<'_>) {
        self.start_episode();
    }

    /// # Errors
    /// [`avn_env::Error::Agent`] when the observation does not fit the layout (an environment
    /// without the sensors the model takes) or the policy's action is not a primitive one (a
    /// waypoint policy: it acts through `act_index` on its waypoint environment).
    fn act(&mut self, view: &AgentView<'_>) -> avn_env::Result<Action> {
        let obs = view.require_observation("policy")?;
        let a = self
            .act_index(obs)
            .map_err(|e| avn_env::Error::Agent(Box::new(e)))?;
        // An index past the four primitive actions is the env's own `InvalidConfig`.
        Action::from_index(a)
    }
}
