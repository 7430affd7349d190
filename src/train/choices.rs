//! The run configuration's named choices as types: the agent, the network preset, the image
//! input, the kernels, the data and the device. Each is read once, where the TOML (or a
//! command-line flag) is parsed, so that an unknown name is an error naming the key and the line,
//! and no later code matches on strings.

use std::fmt;
use std::path::PathBuf;

use avn_models::{Kernels, Visual};

/// Which agent a configuration trains (`model.agent`).
#[derive(
    Clone,
    Copy,
    Debug,
    Default,
    PartialEq,
    Eq,
    Hash,
    serde::Serialize,
    serde::Deserialize,
    clap::ValueEnum,
)]
#[serde(rename_all = "kebab-case")]
pub enum AgentKind {
    /// AV-NAV: four primitive actions, end to end.
    #[default]
    AvNav,
    /// AV-WaN: 81 waypoints on the 9×9 action map.
    AvWan,
}

/// The size of the network (`model.preset`).
#[derive(
    Clone,
    Copy,
    Debug,
    Default,
    PartialEq,
    Eq,
    Hash,
    serde::Serialize,
    serde::Deserialize,
    clap::ValueEnum,
)]
#[serde(rename_all = "kebab-case")]
pub enum ModelPreset {
    /// The laptop preset (AV-NAV: 64×64 depth, hidden 128; AV-WaN: 100-cell map crops at
    /// 0.2 m, hidden 128).
    #[default]
    Cpu,
    /// The paper's network (AV-NAV: 128×128, hidden 512; AV-WaN: SoundSpaces' maps, hidden 512).
    Paper,
}

/// AV-NAV's image input (`model.visual`); for AV-WaN `blind` means no depth camera, so no
/// geometric map.
#[derive(
    Clone,
    Copy,
    Debug,
    Default,
    PartialEq,
    Eq,
    Hash,
    serde::Serialize,
    serde::Deserialize,
    clap::ValueEnum,
)]
#[serde(rename_all = "kebab-case")]
pub enum VisualInput {
    /// A depth camera.
    #[default]
    Depth,
    /// A colour camera.
    Rgb,
    /// Colour then depth.
    RgbDepth,
    /// No camera (audio only).
    Blind,
}

impl From<VisualInput> for Visual {
    fn from(v: VisualInput) -> Self {
        match v {
            VisualInput::Depth => Visual::Depth,
            VisualInput::Rgb => Visual::Rgb,
            VisualInput::RgbDepth => Visual::RgbDepth,
            VisualInput::Blind => Visual::Blind,
        }
    }
}

/// Which implementation runs the convolutions and the GRU (`model.kernels`).
#[derive(
    Clone,
    Copy,
    Debug,
    Default,
    PartialEq,
    Eq,
    Hash,
    serde::Serialize,
    serde::Deserialize,
    clap::ValueEnum,
)]
#[serde(rename_all = "kebab-case")]
pub enum KernelChoice {
    /// avn's kernels on burn-flex (the fast one).
    #[default]
    Avn,
    /// burn's `conv2d` and tensor operations (for comparison).
    Burn,
}

impl From<KernelChoice> for Kernels {
    fn from(k: KernelChoice) -> Self {
        match k {
            KernelChoice::Avn => Kernels::Avn,
            KernelChoice::Burn => Kernels::Burn,
        }
    }
}

/// Where the world comes from (`world.data`): `embedded` (the procedural homes) or
/// `soundspaces:ROOT` (SoundSpaces' `data/` folder). Written and read as that string.
#[derive(Clone, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(try_from = "String", into = "String")]
pub enum DataSource {
    /// avn's procedural homes and its catalog of sounds.
    #[default]
    Embedded,
    /// SoundSpaces' `data/` folder at this path.
    SoundSpaces(PathBuf),
}

impl std::str::FromStr for DataSource {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        if s == "embedded" {
            return Ok(Self::Embedded);
        }
        match s.strip_prefix("soundspaces:") {
            Some(root) if !root.is_empty() => Ok(Self::SoundSpaces(root.into())),
            _ => Err(format!(
                "{s:?} is not a world: use embedded or soundspaces:ROOT (SoundSpaces' data folder)"
            )),
        }
    }
}

impl TryFrom<String> for DataSource {
    type Error = String;

    fn try_from(s: String) -> Result<Self, String> {
        s.parse()
    }
}

impl From<DataSource> for String {
    fn from(d: DataSource) -> Self {
        d.to_string()
    }
}

impl fmt::Display for DataSource {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Embedded => f.write_str("embedded"),
            Self::SoundSpaces(root) => write!(f, "soundspaces:{}", root.display()),
        }
    }
}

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

/// The name a choice has in the TOML file (`av-nav`, `rgb-depth`, …).
fn choice_name<T: clap::ValueEnum>(v: T) -> String {
    v.to_possible_value()
        .map(|p| p.get_name().to_owned())
        .unwrap_or_default()
}

/// `Display` as the TOML name, for each choice.
macro_rules! display_as_name {
    ($($t:ty),*) => {$(
        impl fmt::Display for $t {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(&choice_name(*self))
            }
        }
    )*};
}
display_as_name!(AgentKind, ModelPreset, VisualInput, KernelChoice);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn choices_read_their_toml_names_and_refuse_others() {
        #[derive(serde::Deserialize, serde::Serialize, PartialEq, Debug)]
        struct T {
            agent: AgentKind,
            visual: VisualInput,
            data: DataSource,
        }
        let t: T =
            toml::from_str("agent = \"av-wan\"\nvisual = \"rgb-depth\"\ndata = \"soundspaces:/d\"")
                .unwrap();
        assert_eq!(
            t,
            T {
                agent: AgentKind::AvWan,
                visual: VisualInput::RgbDepth,
                data: DataSource::SoundSpaces("/d".into()),
            }
        );
        assert_eq!(
            toml::from_str::<T>(&toml::to_string(&t).unwrap()).unwrap(),
            t
        );
        let e = toml::from_str::<T>("agent = \"av-nope\"\nvisual = \"depth\"\ndata = \"embedded\"")
            .unwrap_err()
            .to_string();
        assert!(e.contains("av-nope") && e.contains("av-nav"), "{e}");
        let e = toml::from_str::<T>("agent = \"av-nav\"\nvisual = \"depth\"\ndata = \"s3:x\"")
            .unwrap_err()
            .to_string();
        assert!(e.contains("soundspaces:ROOT"), "{e}");
        assert_eq!(choice_name(VisualInput::RgbDepth), "rgb-depth");
        assert_eq!(AgentKind::AvWan.to_string(), "av-wan");
    }
}
