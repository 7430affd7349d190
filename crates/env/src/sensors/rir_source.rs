//! The `RirSource` seam: where binaural impulse responses come from.

use std::sync::Mutex;

use avn_acoustics::{RirConfig, RirRenderer};
use avn_core::{AudioBuffer, SampleRate, Vec3};

use crate::Result;
use crate::scene::{Heading, NodeHandle, Scene};

/// Where a sound is heard in a scene: the node the source stands on, the node the listener
/// stands on and the way the listener faces. With the scene it names one binaural impulse
/// response (SoundSpaces names its files by it, `{heading}/{receiver}_{source}.wav`), so the
/// [`RirSource`], the audio sensor's cache and an observation's
/// [`AudioKey`](super::AudioKey) share this one value.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub struct Listening {
    /// Where the source stands.
    pub source: NodeHandle,
    /// Where the listener stands.
    pub receiver: NodeHandle,
    /// Where the listener faces.
    pub heading: Heading,
}

impl Listening {
    /// The pose of a listener at `receiver` facing `heading`, the source at `source`.
    pub fn new(source: NodeHandle, receiver: NodeHandle, heading: Heading) -> Self {
        Self {
            source,
            receiver,
            heading,
        }
    }
}

/// Binaural impulse responses for a [`Listening`] of a scene: rendered
/// from the geometry here, read from SoundSpaces' files by the data readers.
pub trait RirSource: Send + Sync {
    /// The response heard `at` a listening pose of `scene`.
    ///
    /// # Errors
    /// Implementation-specific (a file that cannot be read, a position the renderer rejects).
    fn rir(&self, scene: &Scene, at: Listening) -> Result<AudioBuffer>;

    /// The sample rate of every response.
    fn sample_rate(&self) -> SampleRate;

    /// Files that could not be decoded and were heard as silence, for a source backed by files
    /// (SoundSpaces' behaviour, reported rather than hidden); none for rendered responses.
    fn unreadable(&self) -> Vec<std::path::PathBuf> {
        Vec::new()
    }
}

/// Renders responses with [`RirRenderer`]: the source and the ears both 1.5 m above their
/// nodes, as SoundSpaces' impulse responses go from grid point to grid point at one height
/// (its points sit 1.5 m above the floor). On the goal node the source is where the listener
/// is, so the renderer's near-field minimum ([`avn_acoustics::rir::MIN_SOURCE_DISTANCE_M`])
/// sets how much louder the goal is than its neighbours.
///
/// Renderers are pooled, one per thread that renders at the same time: environments stepped in
/// parallel share one source without waiting for each other's renders. A renderer holds only
/// tables that are functions of its settings, so which one renders does not change the bits.
#[derive(Debug)]
pub struct RenderedRirs {
    config: RirConfig,
    /// Idle renderers; a call takes one (or builds one) and puts it back.
    idle: Mutex<Vec<RirRenderer>>,
}

/// Height of the ears above the floor, metres.
pub const EAR_HEIGHT_M: f64 = 1.5;
/// Height of the source above the floor, metres: the ears' height, as in SoundSpaces (until
/// 2026-12 avn rendered it at 1.0 m, a phone on a table, which put the source 0.5 m below the
/// ears even on the goal node and weakened the "I am on the goal" cue).
pub const SOURCE_HEIGHT_M: f64 = EAR_HEIGHT_M;

impl RenderedRirs {
    /// A source rendering with `config` (its receiver model should be binaural).
    ///
    /// # Errors
    /// Invalid renderer settings.
    pub fn new(config: RirConfig) -> Result<Self> {
        Ok(Self {
            idle: Mutex::new(vec![config.build()?]),
            config,
        })
    }
}

impl RirSource for RenderedRirs {
    fn rir(&self, scene: &Scene, at: Listening) -> Result<AudioBuffer> {
        let Listening {
            source,
            receiver,
            heading,
        } = at;
        let g = scene.graph();
        let lift = |p: Vec3, h: f64| Vec3::new(p.x, p.y, h);
        let (s, r) = (
            lift(g.node(source).position, SOURCE_HEIGHT_M),
            lift(g.node(receiver).position, EAR_HEIGHT_M),
        );
        let plan = scene.require_plan("rendered impulse responses")?;
        // A poisoned lock only means another thread panicked while it held the list, which
        // holds whole renderers only.
        let idle = || {
            self.idle
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner)
        };
        let taken = idle().pop();
        let mut renderer = match taken {
            Some(r) => r,
            None => self.config.build()?,
        };
        let out = renderer.render(plan, s, r, heading.degrees());
        idle().push(renderer);
        Ok(out?)
    }

    fn sample_rate(&self) -> SampleRate {
        self.config.sample_rate
    }
}
