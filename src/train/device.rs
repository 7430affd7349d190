//! The devices the networks run on, made from `model.device` / `--device`
//! ([`DeviceChoice`]): burn-flex on the CPU (the default, where avn's own kernels run), or a
//! GPU through burn's wgpu or CUDA backend when avn was built with the `wgpu` or `cuda`
//! feature. Environments always step on the CPU's rayon pool.

use burn::prelude::*;

use super::choices::{DeviceChoice, WgpuAdapter};
use super::error::{Result, invalid};

/// The devices a trainer uses.
#[derive(Clone, Debug)]
pub struct Devices {
    /// What they were made from.
    pub choice: DeviceChoice,
    /// Where the model learns (an autodiff device).
    pub train: Device,
    /// Where rollouts and evaluations are inferred.
    pub infer: Device,
    /// Further autodiff devices the learner shards its minibatches over (data parallelism;
    /// none by default).
    pub replicas: Vec<Device>,
}

impl Devices {
    /// burn-flex on the CPU, where avn's own kernels run.
    pub fn cpu() -> Self {
        Self {
            choice: DeviceChoice::Cpu,
            train: Device::flex().autodiff(),
            infer: Device::flex(),
            replicas: Vec::new(),
        }
    }

    /// The devices of a run's `model.device` with its `model.data_parallel` replicas.
    ///
    /// # Errors
    /// As [`Devices::of`], for the device and each replica.
    pub fn of_model(model: &super::config::ModelConfig) -> Result<Self> {
        let mut devices = Self::of(model.device)?;
        for &choice in &model.data_parallel {
            devices.replicas.push(Self::of(choice)?.train);
        }
        Ok(devices)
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
            replicas: Vec::new(),
        })
    }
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
