//! Checkpoints: one file with the model, the optimizer, the RNG, the counters, every
//! environment's episode in progress and iterator, the GRU states and masks of the current
//! observations; written atomically (a temporary file renamed over the target), read back with
//! a length and checksum check, so that a truncated file is an error and never a silent
//! half-load.
//!
//! Layout: the 8-byte magic `AVNCKPT1`, then four little-endian `u64`s (JSON length, model
//! length, optimizer length, FNV-1a 64 of the three parts), then the JSON state, the model's
//! burnpack bytes and the optimizer's burnpack bytes.

use std::path::Path;

use avn_core::seed::SplitMixRng;
use avn_env::{Resumable, VecEnvSlot};
use avn_models::Policy;
use burn::optim::AdamConfig;
use burn::store::ModuleRecord;
use burn::tensor::Bytes;

use crate::files::write_atomic;
use crate::input::{PolicyAction, PolicyInput};
use crate::obs::ObsField;
use crate::trainer::Trainer;
use crate::window::EpisodeWindow;
use crate::{Error, Result};

const MAGIC: &[u8; 8] = b"AVNCKPT1";
const HEADER: usize = 8 + 4 * 8;

/// The JSON part of a checkpoint.
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(bound = "S: serde::Serialize + serde::de::DeserializeOwned")]
struct State<S> {
    update: u64,
    frames: u64,
    rng: u64,
    n_envs: usize,
    num_steps: usize,
    hidden_size: usize,
    /// f32 bits of the GRU state before the next rollout's first step.
    hidden0: Vec<u32>,
    masks0: Vec<f32>,
    episode_return: Vec<u32>,
    window: EpisodeWindow,
    envs: Vec<VecEnvSlot<S>>,
    /// The caller's own state (best validation SPL and the like).
    extra: serde_json::Value,
}

/// A checkpoint file's bytes from its three parts: the magic, the lengths and checksum, then
/// the JSON state, the model's and the optimizer's burnpack bytes (the module docs' layout).
pub fn frame_checkpoint(json: &[u8], model: &[u8], optim: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(HEADER + json.len() + model.len() + optim.len());
    out.extend_from_slice(MAGIC);
    for l in [json.len(), model.len(), optim.len()] {
        out.extend_from_slice(&(l as u64).to_le_bytes());
    }
    out.extend_from_slice(&fnv1a(&[json, model, optim]).to_le_bytes());
    out.extend_from_slice(json);
    out.extend_from_slice(model);
    out.extend_from_slice(optim);
    out
}

fn fnv1a(parts: &[&[u8]]) -> u64 {
    let mut h: u64 = 0xCBF2_9CE4_8422_2325;
    for p in parts {
        for &b in *p {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01B3);
        }
    }
    h
}

fn bad(path: &Path, reason: impl Into<String>) -> Error {
    Error::Checkpoint {
        path: path.to_owned(),
        reason: reason.into(),
    }
}

/// Splits a checkpoint file into its JSON, model and optimizer parts, checking lengths and the
/// checksum.
fn read_parts(path: &Path) -> Result<(Vec<u8>, Vec<u8>, Vec<u8>)> {
    let data = std::fs::read(path).map_err(Error::io(path))?;
    if data.len() < HEADER || &data[..8] != MAGIC {
        return Err(bad(
            path,
            "not an avn checkpoint (bad magic or shorter than its header)",
        ));
    }
    let word = |i: usize| {
        let mut b = [0u8; 8];
        b.copy_from_slice(&data[8 + 8 * i..16 + 8 * i]);
        u64::from_le_bytes(b)
    };
    let lens = [word(0), word(1), word(2)];
    let want = lens
        .iter()
        .try_fold(HEADER as u64, |a, &l| a.checked_add(l))
        .ok_or_else(|| bad(path, "corrupt header"))?;
    if data.len() as u64 != want {
        return Err(bad(
            path,
            format!(
                "truncated or corrupt: {} bytes, the header says {want}",
                data.len()
            ),
        ));
    }
    let (j, m) = (lens[0] as usize, lens[1] as usize);
    let json = &data[HEADER..HEADER + j];
    let model = &data[HEADER + j..HEADER + j + m];
    let optim = &data[HEADER + j + m..];
    if fnv1a(&[json, model, optim]) != word(3) {
        return Err(bad(path, "checksum mismatch (the file is corrupt)"));
    }
    Ok((json.to_vec(), model.to_vec(), optim.to_vec()))
}

fn bits(v: &[f32]) -> Vec<u32> {
    v.iter().map(|x| x.to_bits()).collect()
}

fn floats(v: &[u32]) -> Vec<f32> {
    v.iter().map(|&b| f32::from_bits(b)).collect()
}

impl<A, E> Trainer<A, E>
where
    A: Policy + 'static,
    E: Resumable + Send,
    E::Observation: PolicyInput + Send,
    E::Action: PolicyAction + Sync,
    E::Snapshot: Send + Sync,
{
    /// Writes a checkpoint of the run as it stands (between updates), with the caller's
    /// `extra` state.
    ///
    /// # Errors
    /// [`Error::Io`]; [`Error::Checkpoint`] when the model cannot be serialised.
    pub fn save_checkpoint(&self, path: &Path, extra: serde_json::Value) -> Result<()> {
        let state = State {
            update: self.update,
            frames: self.frames,
            rng: self.rng.state(),
            n_envs: self.envs.len(),
            num_steps: self.config.num_steps,
            hidden_size: self.rollout.hidden_size,
            hidden0: bits(&self.rollout.hidden0),
            masks0: self.rollout.masks[..self.envs.len()].to_vec(),
            episode_return: bits(&self.episode_return),
            window: self.window.clone(),
            envs: self.envs.snapshot()?,
            extra,
        };
        let json = serde_json::to_vec(&state).map_err(|e| bad(path, e.to_string()))?;
        let model = self
            .ppo
            .model
            .clone()
            .into_record()
            .into_bytes()
            .map_err(|e| bad(path, format!("model: {e}")))?;
        let optim = self
            .ppo
            .optim
            .into_bytes()
            .map_err(|e| bad(path, format!("optimizer: {e}")))?;
        write_atomic(path, &frame_checkpoint(&json, &model, &optim))
    }

    /// Continues the run saved in `path`: the model, the optimizer, the RNG, the counters, the
    /// environments (restored to the same observations) and the GRU states. Returns the
    /// caller's `extra` state.
    ///
    /// # Errors
    /// [`Error::Checkpoint`] for a truncated or corrupt file or one of another run shape
    /// (environments, rollout length, model); [`Error::Io`]; environment errors.
    pub fn load_checkpoint(&mut self, path: &Path) -> Result<serde_json::Value> {
        let (json, model, optim) = read_parts(path)?;
        if optim.is_empty() {
            return Err(bad(
                path,
                "holds the weights alone, without the optimizer's state (a file for \
                 evaluation, made by `avn weights`): resume from the run's own checkpoint",
            ));
        }
        let state: State<E::Snapshot> =
            serde_json::from_slice(&json).map_err(|e| bad(path, format!("state: {e}")))?;
        let n = self.envs.len();
        if state.n_envs != n
            || state.num_steps != self.config.num_steps
            || state.hidden_size != self.rollout.hidden_size
            || state.hidden0.len() != n * state.hidden_size
            || state.masks0.len() != n
            || state.episode_return.len() != n
        {
            return Err(bad(
                path,
                format!(
                    "made by another run shape ({} envs × {} steps, hidden {}), this run has {} × {}, hidden {}",
                    state.n_envs,
                    state.num_steps,
                    state.hidden_size,
                    n,
                    self.config.num_steps,
                    self.rollout.hidden_size
                ),
            ));
        }
        let record = ModuleRecord::from_bytes(Bytes::from_bytes_vec(model))
            .map_err(|e| bad(path, format!("model: {e}")))?;
        let loaded = self
            .ppo
            .model
            .clone()
            .try_load_record(record)
            .map_err(|e| bad(path, format!("model does not fit this config: {e}")))?;
        let optim = AdamConfig::new()
            .with_epsilon(self.ppo.config.adam_eps)
            .init()
            .from_bytes(Bytes::from_bytes_vec(optim))
            .map_err(|e| bad(path, format!("optimizer: {e}")))?;
        let observations = self.envs.restore(&state.envs)?;
        for (i, obs) in observations.iter().enumerate() {
            self.rollout.insert_obs(0, i, obs, state.masks0[i])?;
        }
        self.ppo.model = loaded;
        self.ppo.optim = optim;
        // Data-parallel replicas compute with the loaded weights from the first minibatch on.
        self.ppo.sync_replicas();
        self.rollout.hidden0 = floats(&state.hidden0);
        self.rng = SplitMixRng::from_state(state.rng);
        self.update = state.update;
        self.frames = state.frames;
        self.episode_return = floats(&state.episode_return);
        self.window = state.window;
        Ok(state.extra)
    }

    /// The digest of the state a checkpoint saves, and of what it rebuilds on load (the first
    /// slot's observations).
    ///
    /// # Errors
    /// [`Error::Checkpoint`] when the environments cannot be serialised.
    pub fn state_digest(&self) -> Result<StateDigest> {
        let f32s = |v: &[f32]| v.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>();
        let model: Vec<u8> = avn_models::parameter_bits(&self.ppo.model)
            .iter()
            .flat_map(|b| b.to_le_bytes())
            .collect();
        let (rows, masks) = self.rollout.slot(0);
        let mut observations: Vec<Vec<u8>> = ObsField::ALL.map(|f| f32s(rows.field(f))).to_vec();
        observations.push(f32s(masks));
        let envs = serde_json::to_vec(&(
            self.rng.state(),
            self.update,
            self.frames,
            self.envs.snapshot()?,
        ))
        .map_err(|e| bad(Path::new("<digest>"), e.to_string()))?;
        Ok(StateDigest {
            model: fnv1a(&[&model]),
            observations: fnv1a(&observations.iter().map(Vec::as_slice).collect::<Vec<_>>()),
            recurrent: fnv1a(&[&f32s(&self.rollout.hidden0), &f32s(&self.episode_return)]),
            counters_and_envs: fnv1a(&[&envs]),
        })
    }
}

/// The bytes of checkpoint `path` without its optimizer state: the same JSON state and model,
/// an empty optimizer part (Adam's two moments are twice the model's size, so this is about a
/// third of the file). [`load_model`] reads it as it reads the full checkpoint (evaluation,
/// probes, reports); [`Trainer::load_checkpoint`] refuses it, as a run cannot continue without
/// its optimizer.
///
/// # Errors
/// [`Error::Checkpoint`] for a truncated or corrupt file; [`Error::Io`].
pub fn weights_only(path: &Path) -> Result<Vec<u8>> {
    let (json, model, _) = read_parts(path)?;
    Ok(frame_checkpoint(&json, &model, &[]))
}

/// The number of updates a checkpoint was saved after (its state's `update`), read without
/// loading the model.
///
/// # Errors
/// [`Error::Checkpoint`] for a truncated or corrupt file; [`Error::Io`].
pub fn checkpoint_update(path: &Path) -> Result<u64> {
    let (json, _, _) = read_parts(path)?;
    #[derive(serde::Deserialize)]
    struct Update {
        update: u64,
    }
    let u: Update = serde_json::from_slice(&json).map_err(|e| bad(path, format!("state: {e}")))?;
    Ok(u.update)
}

/// Loads only the model of a checkpoint into `model` (for evaluation), with the caller's extra
/// state.
///
/// # Errors
/// [`Error::Checkpoint`] for a truncated or corrupt file or a model of another config.
pub fn load_model<A: Policy>(path: &Path, model: A) -> Result<(A, serde_json::Value)> {
    let (json, bytes, _) = read_parts(path)?;
    #[derive(serde::Deserialize)]
    struct Extra {
        extra: serde_json::Value,
    }
    let extra: Extra =
        serde_json::from_slice(&json).map_err(|e| bad(path, format!("state: {e}")))?;
    let record = ModuleRecord::from_bytes(Bytes::from_bytes_vec(bytes))
        .map_err(|e| bad(path, format!("model: {e}")))?;
    let model = model
        .try_load_record(record)
        .map_err(|e| bad(path, format!("model does not fit this config: {e}")))?;
    Ok((model, extra.extra))
}

/// FNV-1a 64 hashes of the parts of a trainer's state that decide the rest of its run, for
/// checking that a resumed run stands exactly where the uninterrupted one stood. The optimizer
/// is left out: burn serialises its per-parameter states in hash-map order, so its bytes differ
/// between equal states (a difference there shows in the model one update later).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StateDigest {
    /// The model's parameters (f32 bits).
    pub model: u64,
    /// The observations and masks of the next rollout's first slot.
    pub observations: u64,
    /// The GRU states before the next rollout, and the episode returns so far.
    pub recurrent: u64,
    /// The RNG, the counters and the environments' snapshots (episodes and iterators).
    pub counters_and_envs: u64,
}
