//! Training runs of AV-NAV and AV-WaN, on the embedded world or SoundSpaces' data: the typed
//! configuration file, the world, the agents behind [`RunAgent`], the environments, the
//! trainer (with the auxiliary losses the config asks for), evaluation and the run directory
//! with its curves. `avn train`, `avn eval`, `avn experiment` and the examples are thin callers
//! of [`train`], [`evaluate_checkpoint`] and [`build_trainer`].

mod agents;
mod bench;
mod choices;
mod config;
mod curves;
mod device;
mod envs;
mod error;
mod evaluate;
mod fingerprint;
mod lock;
mod metrics_line;
mod record;
mod run;
mod run_checks;
mod run_dir;
mod sets;
mod stop;
mod tensorboard;
mod trace;
mod trainer;
mod world;

pub use agents::{
    ForAgent, Heard, OccupancyCells, RunAgent, StepNote, agent_scene_env, eval_action_choice,
    layout, map_config, model_config, wan_config, with_cameras,
};
pub use bench::{TrainBench, bench_train};
pub use choices::{
    AgentKind, DataSource, DeviceChoice, KernelChoice, ModelPreset, VisualInput, WgpuAdapter,
};
pub use config::{
    AfsoSettings, AugmentSettings, ConfigError, EvalSettings, ModelConfig, RunConfig, TrainConfig,
    WorldConfig,
};
pub use curves::draw_curves;
pub(crate) use curves::{aux_loss_keys, metric_rows};
pub use device::Devices;
pub use envs::{
    EvalEnvs, SceneEpisode, eval_envs, eval_episode_ids, eval_episodes, first_eval_episodes,
    source_sampler, training_envs,
};
pub(crate) use error::{Context, invalid, io};
pub use error::{Result, TrainError};
pub use evaluate::{
    CheckpointOverrides, check_unheard, checkpoint_config, evaluate_checkpoint, evaluate_model,
    load_checkpoint_model, load_checkpoint_model_on,
};
pub use fingerprint::{FINGERPRINT_UPDATES, fingerprints};
pub use lock::{FolderLock, LOCK_FILE};
pub use record::{BuildInfo, EpisodeId, EvalRecord};
pub use run::{LAST_ERROR_FILE, Progress, RunOptions, RunSummary, train};
pub(crate) use run_checks::check_eval_sets;
pub use run_checks::check_run_settings;
pub use run_dir::{checkpoints, tested_checkpoint};
pub use sets::SetKeys;
pub use stop::{EXIT_STOPPED, StopRequest, signal_name};
pub use tensorboard::{TensorBoardLog, tag_of};
pub use trace::{
    EpisodeTrace, StepView, TraceStep, draw_trace, path_of, trace_checkpoint_episode,
    trace_policy_episode,
};
pub use trainer::{AgentTrainer, aux_losses, build_trainer, build_trainer_on, init_on};
pub use world::{
    MAX_EPISODES, SceneEpisodes, World, WorldData, episodes, primitive_env, spectrogram_shape, task,
};
