//! The binaural audio observation: RIR spectra cached, convolution, spectrogram.

use std::collections::HashMap;
use std::sync::Arc;

use avn_acoustics::{
    ConvScratch, Convolver, FirstNPlan, RirSpectrum, SourceSpectrum, Spectrogram,
    SpectrogramConfig, SpectrogramPlan, SpectrogramScratch,
};

use super::{Listening, RirSource};
use crate::Result;
use crate::scene::Scene;

/// What made an observation's audio: enough to render it again with any source signal.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AudioKey {
    /// The scene's id.
    pub scene: String,
    /// Where the source stands and where the agent stands and faces (flattened: the same
    /// fields as before it was one value).
    #[serde(flatten)]
    pub at: Listening,
    /// What the source played.
    pub sound: avn_acoustics::SoundId,
}

type CacheKey = (String, Listening);

struct Cached {
    plan: Arc<FirstNPlan>,
    spectrum: Arc<RirSpectrum>,
    last_used: u64,
}

/// Renders binaural spectrograms (SoundSpaces' recipe) for a source signal heard at a pose,
/// with the RIR spectra of recent (source, receiver, heading) triples kept in an LRU cache
/// bounded in bytes.
pub struct AudioSensor {
    rirs: Arc<dyn RirSource>,
    n_samples: usize,
    convolver: Convolver,
    plans: HashMap<usize, Arc<FirstNPlan>>,
    cache: HashMap<CacheKey, Cached>,
    cache_bytes: usize,
    cap_bytes: usize,
    clock: u64,
    spectrogram: SpectrogramPlan,
    spec_scratch: SpectrogramScratch,
    /// Per FFT length: convolution buffers and the source-spectrum buffer.
    conv_scratch: HashMap<usize, (ConvScratch, SourceSpectrum)>,
    ears: [Vec<f32>; 2],
}

impl std::fmt::Debug for AudioSensor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("AudioSensor")
            .field("cached", &self.cache.len())
            .field("cache_bytes", &self.cache_bytes)
            .finish_non_exhaustive()
    }
}

impl AudioSensor {
    /// A sensor for one-second sources (the RIR source's sample rate), caching at most
    /// `cap_bytes` of RIR spectra (an entry is about 256 KB at 16 kHz).
    ///
    /// # Errors
    /// Spectrogram settings errors (none for the default recipe).
    pub fn new(rirs: Arc<dyn RirSource>, cap_bytes: usize) -> Result<Self> {
        let n = rirs.sample_rate().0 as usize;
        let spectrogram = SpectrogramConfig::default().build(n)?;
        Ok(Self {
            n_samples: n,
            spec_scratch: spectrogram.make_scratch(),
            spectrogram,
            rirs,
            convolver: Convolver::default(),
            plans: HashMap::new(),
            cache: HashMap::new(),
            cache_bytes: 0,
            cap_bytes,
            clock: 0,
            conv_scratch: HashMap::new(),
            ears: [vec![0.0; n], vec![0.0; n]],
        })
    }

    /// The length of source signals, in samples (one second).
    pub fn n_samples(&self) -> usize {
        self.n_samples
    }

    /// The output shape `[2, freq, time]`.
    pub fn shape(&self) -> [usize; 3] {
        self.spectrogram.shape(2)
    }

    /// The binaural waveform (`[left, right]`, one second each) of the last observation: the
    /// raw audio SoundSpaces' `AudioGoalSensor` returns.
    pub fn last_waveform(&self) -> &[Vec<f32>; 2] {
        &self.ears
    }

    /// Bytes of RIR spectra held.
    pub fn cache_bytes(&self) -> usize {
        self.cache_bytes
    }

    fn spectrum(
        &mut self,
        scene: &Scene,
        at: Listening,
    ) -> Result<(Arc<FirstNPlan>, Arc<RirSpectrum>)> {
        self.clock += 1;
        let key = (scene.id().to_owned(), at);
        if let Some(c) = self.cache.get_mut(&key) {
            c.last_used = self.clock;
            return Ok((Arc::clone(&c.plan), Arc::clone(&c.spectrum)));
        }
        let rir = self.rirs.rir(scene, at)?;
        let len = rir.n_frames();
        let plan = match self.plans.get(&len) {
            Some(p) => Arc::clone(p),
            None => {
                let p = Arc::new(self.convolver.first_n_plan(self.n_samples, len)?);
                self.plans.insert(len, Arc::clone(&p));
                p
            }
        };
        let spectrum = Arc::new(plan.rir_spectrum(rir.channels()));
        self.cache_bytes += spectrum.size_bytes();
        self.cache.insert(
            key,
            Cached {
                plan: Arc::clone(&plan),
                spectrum: Arc::clone(&spectrum),
                last_used: self.clock,
            },
        );
        while self.cache_bytes > self.cap_bytes && self.cache.len() > 1 {
            let oldest = self
                .cache
                .iter()
                .min_by_key(|(_, c)| c.last_used)
                .map(|(k, _)| k.clone())
                .expect("the cache is not empty");
            if let Some(c) = self.cache.remove(&oldest) {
                self.cache_bytes -= c.spectrum.size_bytes();
            }
        }
        Ok((plan, spectrum))
    }

    /// The spectrogram of `signal` (one second, mono) heard `at` a listening pose of `scene`,
    /// written into `out` (shape [`AudioSensor::shape`]).
    ///
    /// # Errors
    /// Errors of the RIR source.
    ///
    /// # Panics
    /// If `signal` is not [`AudioSensor::n_samples`] long or `out` has another shape.
    pub fn observe_into(
        &mut self,
        scene: &Scene,
        at: Listening,
        signal: &[f32],
        out: &mut Spectrogram,
    ) -> Result<()> {
        let (plan, spectrum) = self.spectrum(scene, at)?;
        let fft_len = plan.fft_len();
        let (scratch, src) = self
            .conv_scratch
            .entry(fft_len)
            .or_insert_with(|| (plan.make_scratch(), plan.make_source_spectrum()));
        plan.process(signal, &spectrum, &mut self.ears, src, scratch);
        self.spectrogram
            .process_into(&self.ears, out, &mut self.spec_scratch);
        Ok(())
    }

    /// The allocating form of [`AudioSensor::observe_into`].
    ///
    /// # Errors
    /// Errors of the RIR source.
    pub fn observe(&mut self, scene: &Scene, at: Listening, signal: &[f32]) -> Result<Spectrogram> {
        let mut out = self.spectrogram.make_output(2);
        self.observe_into(scene, at, signal, &mut out)?;
        Ok(out)
    }
}
