//! A named set of source sounds at one sample rate.

use std::collections::HashMap;
use std::sync::Arc;

use avn_core::SampleRate;

use crate::{Error, Result};

/// Named mono source signals, all of one length, at one sample rate. Cheap to clone.
#[derive(Clone, Debug)]
pub struct SoundSet {
    sample_rate: SampleRate,
    n_samples: usize,
    names: Vec<String>,
    signals: Vec<Arc<[f32]>>,
    index: HashMap<String, usize>,
}

impl SoundSet {
    /// Makes a set from `(name, signal)` pairs, in that order.
    ///
    /// # Errors
    /// [`Error::EmptySoundSet`] for no sounds, [`Error::DuplicateSound`] for a repeated name,
    /// [`Error::SoundLength`] when a signal's length differs from the first one's.
    pub fn new(sample_rate: SampleRate, sounds: Vec<(String, Vec<f32>)>) -> Result<Self> {
        let n_samples = sounds.first().ok_or(Error::EmptySoundSet)?.1.len();
        let mut set = Self {
            sample_rate,
            n_samples,
            names: Vec::new(),
            signals: Vec::new(),
            index: HashMap::new(),
        };
        for (name, signal) in sounds {
            if signal.len() != n_samples {
                return Err(Error::SoundLength {
                    name,
                    expected: n_samples,
                    got: signal.len(),
                });
            }
            if set.index.insert(name.clone(), set.names.len()).is_some() {
                return Err(Error::DuplicateSound { name });
            }
            set.names.push(name);
            set.signals.push(signal.into());
        }
        Ok(set)
    }

    /// The sample rate of every signal.
    pub fn sample_rate(&self) -> SampleRate {
        self.sample_rate
    }

    /// The length of every signal, in samples.
    pub fn n_samples(&self) -> usize {
        self.n_samples
    }

    /// The number of sounds (at least 1).
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Always false: a set holds at least one sound.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// The names, in order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Whether `name` is in the set.
    pub fn contains(&self, name: &str) -> bool {
        self.index.contains_key(name)
    }

    /// The signal of `name`.
    ///
    /// # Errors
    /// [`Error::UnknownSound`] when the set has no such sound.
    pub fn get(&self, name: &str) -> Result<&Arc<[f32]>> {
        self.index
            .get(name)
            .map(|&i| &self.signals[i])
            .ok_or_else(|| Error::UnknownSound {
                name: name.into(),
                source_desc: format!("this set of {} sounds", self.len()),
            })
    }

    /// The `idx`-th sound's name and signal.
    ///
    /// # Panics
    /// If `idx >= self.len()`.
    pub fn at(&self, idx: usize) -> (&str, &Arc<[f32]>) {
        (&self.names[idx], &self.signals[idx])
    }

    /// The sounds of `names`, in that order, sharing the signals.
    ///
    /// # Errors
    /// [`Error::UnknownSound`] for a name not in the set, [`Error::EmptySoundSet`] for no names.
    pub fn subset<S: AsRef<str>>(&self, names: &[S]) -> Result<Self> {
        if names.is_empty() {
            return Err(Error::EmptySoundSet);
        }
        let mut out = Self {
            sample_rate: self.sample_rate,
            n_samples: self.n_samples,
            names: Vec::new(),
            signals: Vec::new(),
            index: HashMap::new(),
        };
        for n in names {
            let signal = Arc::clone(self.get(n.as_ref())?);
            if out
                .index
                .insert(n.as_ref().to_owned(), out.names.len())
                .is_some()
            {
                return Err(Error::DuplicateSound {
                    name: n.as_ref().to_owned(),
                });
            }
            out.names.push(n.as_ref().to_owned());
            out.signals.push(signal);
        }
        Ok(out)
    }
}
