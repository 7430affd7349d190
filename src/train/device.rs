//! Where the networks run (`model.device`, `--device`): burn-flex on the CPU (the default, where
//! avn's own kernels run), or a GPU through burn's wgpu or CUDA backend when avn was built with
//! the `wgpu` or `cuda` feature. Environments always step on the CPU's rayon pool.

use std::fmt;

use burn::prelude::*;
use burn::store::ModuleRecord;
use burn::tensor::Bytes;

use super::agents::RunAgent;
use super::config::RunConfig;
use super::error::{Result, invalid};
use super::world::World;

/// A device choice, written `cpu`, `wgpu`, `wgpu:cpu`, `wgpu:N`, `cuda` or `cuda:N`.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(try_from = "String", into = "String")]
pub enum DeviceChoice {
    /// burn-flex on the CPU, with avn's kernels.
    #[default]
    Cpu,
    /// A wgpu adapter (Vulkan, Metal, DX12).
    Wgpu(WgpuAdapter),
    /// The CUDA device with this index.
    Cuda(usize),
}

/// Which wgpu adapter [`DeviceChoice::Wgpu`] takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum WgpuAdapter {
    /// wgpu's own pick (a high-power GPU first; `CUBECL_WGPU_DEFAULT_DEVICE` overrides).
    Default,
    /// The discrete GPU with this index.
    Discrete(usize),
    /// An adapter that runs on the CPU, such as Mesa's lavapipe (for tests without a GPU).
    Cpu,
}

impl DeviceChoice {
    /// Whether this is the default, flex on the CPU.
    pub fn is_cpu(&self) -> bool {
        *self == Self::Cpu
    }
}

impl std::str::FromStr for DeviceChoice {
    type Err = String;

    fn from_str(s: &str) -> std::result::Result<Self, String> {
        let bad =
            || format!("{s:?} is not a device: use cpu, wgpu, wgpu:cpu, wgpu:N, cuda or cuda:N");
        let (kind, index) = match s.split_once(':') {
            Some((k, i)) => (k, Some(i)),
            None => (s, None),
        };
        let number = |i: &str| i.parse::<usize>().map_err(|_| bad());
        Ok(match (kind, index) {
            ("cpu", None) => Self::Cpu,
            ("wgpu", None) => Self::Wgpu(WgpuAdapter::Default),
            ("wgpu", Some("cpu")) => Self::Wgpu(WgpuAdapter::Cpu),
            ("wgpu", Some(i)) => Self::Wgpu(WgpuAdapter::Discrete(number(i)?)),
            ("cuda", None) => Self::Cuda(0),
            ("cuda", Some(i)) => Self::Cuda(number(i)?),
            _ => return Err(bad()),
        })
    }
}

impl TryFrom<String> for DeviceChoice {
    type Error = String;

    fn try_from(s: String) -> std::result::Result<Self, String> {
        s.parse()
    }
}

impl From<DeviceChoice> for String {
    fn from(d: DeviceChoice) -> Self {
        d.to_string()
    }
}

impl fmt::Display for DeviceChoice {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Cpu => f.write_str("cpu"),
            Self::Wgpu(WgpuAdapter::Default) => f.write_str("wgpu"),
            Self::Wgpu(WgpuAdapter::Cpu) => f.write_str("wgpu:cpu"),
            Self::Wgpu(WgpuAdapter::Discrete(i)) => write!(f, "wgpu:{i}"),
            Self::Cuda(i) => write!(f, "cuda:{i}"),
        }
    }
}

/// The devices a trainer uses.
#[derive(Clone, Debug)]
pub struct Devices {
    /// What they were made from.
    pub choice: DeviceChoice,
    /// Where the model learns (an autodiff device).
    pub train: Device,
    /// Where rollouts and evaluations are inferred.
    pub infer: Device,
}

impl Devices {
    /// burn-flex on the CPU, where avn's own kernels run.
    pub fn cpu() -> Self {
        Self {
            choice: DeviceChoice::Cpu,
            train: Device::flex().autodiff(),
            infer: Device::flex(),
        }
    }

    /// The devices of `choice`.
    ///
    /// # Errors
    /// A GPU backend this build of avn does not have (built without its cargo feature).
    pub fn of(choice: DeviceChoice) -> Result<Self> {
        let infer = match choice {
            DeviceChoice::Cpu => return Ok(Self::cpu()),
            DeviceChoice::Wgpu(adapter) => wgpu_device(adapter)?,
            DeviceChoice::Cuda(index) => cuda_device(index)?,
        };
        Ok(Self {
            choice,
            train: infer.clone().autodiff(),
            infer,
        })
    }
}

/// Agent `A`'s network for `cfg` with weights from `seed`, on `devices.train`. The weights are
/// drawn on flex whatever the device (burn draws them from the device's own generator) and
/// moved through the model's record, so that a run starts from the same weights on every
/// backend.
///
/// # Errors
/// Invalid model settings.
pub fn init_on<A: RunAgent>(
    cfg: &RunConfig,
    world: &World,
    seed: u64,
    devices: &Devices,
) -> Result<A> {
    let on_flex = A::init(cfg, world, seed, &Device::flex().autodiff())?;
    if devices.choice.is_cpu() {
        return Ok(on_flex);
    }
    let bytes = on_flex
        .into_record()
        .into_bytes()
        .map_err(|e| invalid("model", "record", e.to_string()))?;
    move_record(bytes, A::init(cfg, world, seed, &devices.train)?)
}

/// `model` with the weights of a record's `bytes` (they land on `model`'s device).
///
/// # Errors
/// A record of another network.
pub(crate) fn move_record<A: RunAgent>(bytes: Bytes, model: A) -> Result<A> {
    let record =
        ModuleRecord::from_bytes(bytes).map_err(|e| invalid("model", "record", e.to_string()))?;
    model
        .try_load_record(record)
        .map_err(|e| invalid("model", "record", e.to_string()))
}

#[cfg(feature = "wgpu")]
fn wgpu_device(adapter: WgpuAdapter) -> Result<Device> {
    use burn::tensor::DeviceKind;
    Ok(Device::wgpu(match adapter {
        WgpuAdapter::Default => DeviceKind::DefaultDevice,
        WgpuAdapter::Discrete(i) => DeviceKind::DiscreteGpu(i),
        WgpuAdapter::Cpu => DeviceKind::Cpu,
    }))
}

#[cfg(not(feature = "wgpu"))]
fn wgpu_device(adapter: WgpuAdapter) -> Result<Device> {
    Err(not_built(DeviceChoice::Wgpu(adapter), "wgpu"))
}

#[cfg(feature = "cuda")]
fn cuda_device(index: usize) -> Result<Device> {
    Ok(Device::cuda(index))
}

#[cfg(not(feature = "cuda"))]
fn cuda_device(index: usize) -> Result<Device> {
    Err(not_built(DeviceChoice::Cuda(index), "cuda"))
}

#[allow(dead_code)] // Unused when both GPU features are on.
fn not_built(choice: DeviceChoice, feature: &str) -> super::error::TrainError {
    invalid(
        "model.device",
        choice,
        format!(
            "this avn was built without the `{feature}` feature: \
             cargo build --release --features {feature}"
        ),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn device_choices_read_and_write_their_names() {
        for s in ["cpu", "wgpu", "wgpu:cpu", "wgpu:1", "cuda:0", "cuda:3"] {
            let d: DeviceChoice = s.parse().unwrap();
            assert_eq!(d.to_string(), s);
        }
        assert_eq!("cuda".parse::<DeviceChoice>(), Ok(DeviceChoice::Cuda(0)));
        for s in ["gpu", "cuda:x", "wgpu:", "cpu:0", ""] {
            let e = s.parse::<DeviceChoice>().unwrap_err();
            assert!(e.contains("cuda:N"), "{s}: {e}");
        }
        assert!(Devices::of(DeviceChoice::Cpu).is_ok());
    }

    #[cfg(not(feature = "wgpu"))]
    #[test]
    fn a_backend_not_built_in_is_an_error_that_says_how_to_build_it() {
        let e = Devices::of(DeviceChoice::Wgpu(WgpuAdapter::Default))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("--features wgpu") && e.contains("model.device"),
            "{e}"
        );
    }
}
