//! Training runs of the AV-NAV agent on the embedded world: the configuration file, the
//! composition of environments and model, the run directory and its curves. The CLI's
//! `avn train` and `examples/av_nav.rs` are thin callers of [`train`].

mod agent;
mod bench;
mod build;
mod choices;
mod config;
mod curves;
mod error;
mod run;
mod trace;

pub use agent::{RunAgent, agent_scene_env, map_config, wan_config};
pub use bench::{TrainBench, bench_train};
pub use build::{
    EvalEnvs, MAX_EPISODES, SceneEpisodes, World, WorldData, episodes, eval_envs, eval_episodes,
    layout, model_config, primitive_env, scene_env, source_sampler, spectrogram_shape, task,
    training_envs, with_cameras,
};
pub use choices::{AgentKind, DataSource, KernelChoice, ModelPreset, VisualInput};
pub use config::{
    AfsoSettings, AugmentSettings, ConfigError, EvalSettings, ModelConfig, RunConfig, TrainConfig,
    WorldConfig,
};
pub use curves::draw_curves;
pub(crate) use curves::{aux_loss_keys, metric_rows};
pub(crate) use error::{Context, invalid, io};
pub use error::{Result, TrainError};
pub use run::{
    AgentTrainer, EvalRecord, Progress, RunOptions, RunSummary, build_trainer, check_unheard,
    checkpoint_config, checkpoints, evaluate_checkpoint, evaluate_model, load_checkpoint_model,
    tested_checkpoint, train,
};
pub use trace::{WaypointTrace, draw_waypoint_episode, trace_waypoint_episode};
