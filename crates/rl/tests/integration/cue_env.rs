//! A tiny environment where the right action is visible: the spectrogram lights one of three
//! frequency bands, and the action of that band (FORWARD, LEFT, RIGHT) earns 1. Episodes last
//! `LEN` steps, so the optimal return is `LEN`; uniform random actions earn `LEN / 4`.

use avn_acoustics::{SoundId, Spectrogram};
use avn_core::seed::SplitMixRng;
use avn_env::sensors::AudioKey;
use avn_env::{
    Action, Environment, EpisodeMetrics, EpisodeSpec, Heading, NodeHandle, Observation, Resumable,
    Step,
};

pub(crate) const LEN: u32 = 8;
pub(crate) const SIDE: usize = 20;

pub(crate) struct CueEnv {
    rng: SplitMixRng,
    t: u32,
    target: usize,
    correct: u32,
}

impl CueEnv {
    pub(crate) fn new(seed: u64) -> Self {
        Self {
            rng: SplitMixRng::new(seed),
            t: 0,
            target: 1,
            correct: 0,
        }
    }

    fn observe(&self) -> Observation {
        let band = SIDE / 3;
        let mut data = vec![0.0; 2 * SIDE * SIDE];
        for c in 0..2 {
            for f in (self.target - 1) * band..self.target * band {
                for t in 0..SIDE {
                    data[c * SIDE * SIDE + f * SIDE + t] = 1.0;
                }
            }
        }
        let spectrogram = Spectrogram::from_vec([2, SIDE, SIDE], data.clone());
        // The extra view is the same cue at twice the level (the aux-loss test relies on it).
        let extra = Spectrogram::from_vec([2, SIDE, SIDE], data.iter().map(|v| 2.0 * v).collect());
        Observation {
            spectrogram,
            intensity: 0.0,
            collided: false,
            node: NodeHandle(0),
            heading: Heading::ALL[0],
            audio_key: AudioKey {
                scene: "cue".into(),
                at: avn_env::sensors::Listening {
                    source: NodeHandle(0),
                    receiver: NodeHandle(0),
                    heading: Heading::ALL[0],
                },
                sound: SoundId::named("cue"),
            },
            pointgoal: [0.0, 0.0],
            depth: None,
            rgb: None,
            extra_view: Some((extra, SoundId::named("cue2"))),
        }
    }
}

impl Environment for CueEnv {
    type Observation = Observation;
    type Action = Action;

    fn reset(&mut self, _: &EpisodeSpec) -> avn_env::Result<Observation> {
        self.t = 0;
        self.correct = 0;
        self.target = 1 + self.rng.below(3);
        Ok(self.observe())
    }

    fn step(&mut self, action: &Action) -> avn_env::Result<Step<Observation>> {
        let hit = action.index() == self.target;
        self.correct += u32::from(hit);
        self.t += 1;
        self.target = 1 + self.rng.below(3);
        let truncated = self.t >= LEN;
        let success = truncated && self.correct == LEN;
        Ok(Step {
            observation: self.observe(),
            reward: if hit { 1.0 } else { 0.0 },
            terminated: false,
            truncated,
            success,
            metrics: truncated.then(|| EpisodeMetrics::new(success, 1.0, 1.0, 0.0, LEN, LEN)),
        })
    }

    fn max_steps(&self) -> u32 {
        LEN
    }
}

impl Resumable for CueEnv {
    type Snapshot = (u64, u32, usize, u32);

    fn snapshot(&self) -> Option<Self::Snapshot> {
        Some((self.rng.state(), self.t, self.target, self.correct))
    }

    fn restore(&mut self, s: &Self::Snapshot) -> avn_env::Result<Observation> {
        (self.t, self.target, self.correct) = (s.1, s.2, s.3);
        self.rng = SplitMixRng::from_state(s.0);
        Ok(self.observe())
    }
}
