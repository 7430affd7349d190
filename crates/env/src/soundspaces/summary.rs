//! `avn dataset check`: what a SoundSpaces data root holds, and what is missing or wrong.

use std::collections::BTreeSet;
use std::path::PathBuf;

use avn_acoustics::{ChannelRule, read_wav};
use rayon::prelude::*;

use super::dataset::Layout;
use super::scene::{EdgeSource, load_scene};
use super::{LoadOptions, SoundSpacesData};
use crate::scene::{Heading, NodeHandle, Scene};
use crate::sensors::Listening;

/// One scene's metadata.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SceneSummary {
    /// The scene's name.
    pub name: String,
    /// Nodes of the graph.
    pub nodes: usize,
    /// Edges the agent can move along.
    pub edges: usize,
    /// Edges left out (not along a grid heading, or a second edge the same way).
    pub edges_left_out: usize,
    /// Connected components of the graph.
    pub components: usize,
    /// Why the scene could not be read, if it could not.
    pub error: Option<String>,
}

/// One split's episodes.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SplitSummary {
    /// The split's name.
    pub split: String,
    /// Episodes read (0 when the split could not be read).
    pub episodes: usize,
    /// The scenes they use.
    pub scenes: usize,
    /// The sounds they play.
    pub sounds: usize,
    /// Episodes with `num_action` null (computed).
    pub computed_num_action: usize,
    /// Episodes whose `info.geodesic_distance` differs from the graph's hop count × grid.
    pub geodesic_mismatches: usize,
    /// RIR files the episodes need (every node that reaches a goal × 4 headings × that goal).
    pub rirs_needed: usize,
    /// Of those, how many are missing.
    pub rirs_missing: usize,
    /// The first few missing files.
    pub missing_examples: Vec<PathBuf>,
    /// Of the files present, how many could not be decoded as a finite, non-empty two-channel
    /// WAV (0 when the scan ran with [`RirCheck::Exists`]).
    pub rirs_unreadable: usize,
    /// The first few of those, each with the reader's reason.
    pub unreadable_examples: Vec<(PathBuf, String)>,
    /// Why the split could not be read, if it could not.
    pub error: Option<String>,
}

impl SplitSummary {
    /// A split with nothing read yet.
    fn empty(split: &str) -> Self {
        Self {
            split: split.into(),
            episodes: 0,
            scenes: 0,
            sounds: 0,
            computed_num_action: 0,
            geodesic_mismatches: 0,
            rirs_needed: 0,
            rirs_missing: 0,
            missing_examples: Vec::new(),
            rirs_unreadable: 0,
            unreadable_examples: Vec::new(),
            error: None,
        }
    }
}

/// What [`DatasetSummary::scan`] found.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct DatasetSummary {
    /// The dataset, `mp3d` or `replica`.
    pub dataset: String,
    /// Scenes with metadata.
    pub scenes: Vec<SceneSummary>,
    /// Splits with episode files.
    pub splits: Vec<SplitSummary>,
}

/// How many missing files a summary lists by name.
const EXAMPLES: usize = 5;

/// How far [`DatasetSummary::scan`] checks each binaural RIR file an episode can need.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum RirCheck {
    /// That it exists (fast: one `stat` per file).
    Exists,
    /// That it exists and decodes as a finite, non-empty, two-channel WAV, as the simulator
    /// reads it (reads every byte: hours for the full Matterport3D tree).
    #[default]
    Decode,
}

impl DatasetSummary {
    /// Reads every scene's metadata and every split's episodes, and checks each RIR file an
    /// episode can need as far as `rirs` says (decoded in parallel on rayon's pool). A scene or
    /// split that cannot be read is recorded with its error and the scan goes on. `progress` is
    /// called with a line before each step (a scene, a split, each goal's files).
    ///
    /// # Errors
    /// [`crate::Error::Io`] when the metadata or episode folders cannot be listed.
    pub fn scan(
        layout: &Layout,
        rirs: RirCheck,
        mut progress: impl FnMut(&str),
    ) -> crate::Result<Self> {
        let mut scenes = Vec::new();
        for name in layout.scenes()? {
            progress(&format!("scene {name}"));
            scenes.push(match load_scene(layout, &name, EdgeSource::Pickle) {
                Ok(s) => {
                    let g = s.scene.graph();
                    SceneSummary {
                        name,
                        nodes: g.len(),
                        edges: s.edges.used,
                        edges_left_out: s.edges.off_axis + s.edges.duplicate_heading,
                        components: components(&s.scene),
                        error: None,
                    }
                }
                Err(e) => SceneSummary {
                    name,
                    nodes: 0,
                    edges: 0,
                    edges_left_out: 0,
                    components: 0,
                    error: Some(e.to_string()),
                },
            });
        }
        let mut splits = Vec::new();
        for split in layout.splits()? {
            progress(&format!("split {split}"));
            splits.push(split_summary(layout, &split, rirs, &mut progress));
        }
        // A split folder without its split file is reported, not skipped: it is what a copy
        // that stopped half-way or a misnamed file leaves.
        for split in layout.split_folders_without_file()? {
            let file = layout.split_file(&split);
            splits.push(SplitSummary {
                error: Some(format!("{} is missing", file.display())),
                ..SplitSummary::empty(&split)
            });
        }
        Ok(Self {
            dataset: layout.dataset().as_str().into(),
            scenes,
            splits,
        })
    }

    /// Whether nothing is missing or unreadable.
    pub fn is_clean(&self) -> bool {
        self.scenes.iter().all(|s| s.error.is_none())
            && self
                .splits
                .iter()
                .all(|s| s.error.is_none() && s.rirs_missing == 0 && s.rirs_unreadable == 0)
    }
}

fn split_summary(
    layout: &Layout,
    split: &str,
    check: RirCheck,
    progress: &mut impl FnMut(&str),
) -> SplitSummary {
    let mut out = SplitSummary::empty(split);
    let data = match SoundSpacesData::load(layout, split, &LoadOptions::default()) {
        Ok(d) => d,
        Err(e) => {
            out.error = Some(e.to_string());
            return out;
        }
    };
    out.episodes = data.episodes.len();
    out.scenes = data.scenes.len();
    out.sounds = data.sounds.len();
    out.computed_num_action = data.computed_num_action;
    let rirs = &data.rirs;
    for (scene, episodes) in data.episodes_by_scene() {
        let g = scene.graph();
        for e in &episodes {
            let hops = f64::from(g.hops_from(e.start)[e.goal.index()]) * g.grid_m();
            if (hops - e.geodesic_m).abs() > 1e-6 {
                out.geodesic_mismatches += 1;
            }
        }
        // An episode can put the agent on any node that reaches its goal, facing any heading.
        let goals: BTreeSet<NodeHandle> = episodes.iter().map(|e| e.goal).collect();
        for (k, &goal) in goals.iter().enumerate() {
            progress(&format!(
                "split {split}: scene {} goal {}/{}",
                scene.id(),
                k + 1,
                goals.len()
            ));
            let reach = g.hops_from(goal);
            let mut present = Vec::new();
            for r in g.handles().filter(|r| reach[r.index()] != u32::MAX) {
                for h in Heading::ALL {
                    out.rirs_needed += 1;
                    let at = Listening {
                        source: goal,
                        receiver: r,
                        heading: h,
                    };
                    let path = rirs.path(&scene, at);
                    if path.is_file() {
                        present.push(path);
                    } else {
                        out.rirs_missing += 1;
                        if out.missing_examples.len() < EXAMPLES {
                            out.missing_examples.push(path);
                        }
                    }
                }
            }
            if check == RirCheck::Decode {
                let bad: Vec<(PathBuf, String)> = present
                    .into_par_iter()
                    .filter_map(|path| {
                        let reason = read_wav(&path, ChannelRule::Stereo).err()?.to_string();
                        Some((path, reason))
                    })
                    .collect();
                out.rirs_unreadable += bad.len();
                let room = EXAMPLES.saturating_sub(out.unreadable_examples.len());
                out.unreadable_examples.extend(bad.into_iter().take(room));
            }
        }
    }
    out
}

/// The number of connected components of a scene's graph.
fn components(scene: &Scene) -> usize {
    let g = scene.graph();
    let mut seen = vec![false; g.len()];
    let mut n = 0;
    for start in g.handles() {
        if seen[start.index()] {
            continue;
        }
        n += 1;
        for (k, &d) in g.hops_from(start).iter().enumerate() {
            if d != u32::MAX {
                seen[k] = true;
            }
        }
    }
    n
}
