//! AV-WaN's low-level planner: breadth-first search on the mapped grid (SoundSpaces'
//! `models/planner.py`; `docs/reference/av_wan_and_afso.md` §1.2).

use std::collections::VecDeque;

use avn_core::seed::SplitMixRng;

use super::{GeometricMap, MapConfig, MapPose, map_step};
use crate::scene::Heading;
use crate::task::Action;

/// What [`Planner::next_action`] decided.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlannerStep {
    /// The first move along a shortest path to the waypoint.
    Planned(Action),
    /// No path (or the waypoint is an obstacle): a random action, FORWARD only when the edge
    /// ahead is open.
    NoPath(Action),
}

impl PlannerStep {
    /// The action either way.
    pub fn action(self) -> Action {
        match self {
            Self::Planned(a) | Self::NoPath(a) => a,
        }
    }
}

/// A 4-connected graph over the grid points of the internal map (every
/// [`MapConfig::stride`] cells). Unknown space is free: nodes and edges are removed as obstacles
/// are mapped (a node on an obstacle cell, an edge whose segment crosses one), and an edge is
/// removed when the agent collides moving along it.
#[derive(Clone, Debug)]
pub struct Planner {
    size: usize,
    stride: usize,
    free: Vec<bool>,
    /// `east[k]`: the edge from node k to its east neighbour is open.
    east: Vec<bool>,
    /// `south[k]`: the edge from node k to its south neighbour is open.
    south: Vec<bool>,
    rng: SplitMixRng,
}

/// A grid node `(row, col)` in grid steps.
type GridNode = (i32, i32);

impl Planner {
    /// An all-free grid for `config`, drawing its random turns from `seed`.
    pub fn new(config: &MapConfig, seed: u64) -> Self {
        let size = config.grid_cells();
        Self {
            size,
            stride: config.stride(),
            free: vec![true; size * size],
            east: vec![true; size * size],
            south: vec![true; size * size],
            rng: SplitMixRng::new(seed),
        }
    }

    fn index(&self, (r, c): GridNode) -> Option<usize> {
        (r >= 0 && c >= 0 && (r as usize) < self.size && (c as usize) < self.size)
            .then(|| r as usize * self.size + c as usize)
    }

    /// The grid node of a map pose (poses stay on grid points).
    pub fn node_of(&self, pose: MapPose) -> GridNode {
        let s = self.stride as i32;
        (pose.row.div_euclid(s), pose.col.div_euclid(s))
    }

    /// Whether a node is on the grid and free.
    pub fn is_free(&self, n: GridNode) -> bool {
        self.index(n).is_some_and(|k| self.free[k])
    }

    /// Whether the move from `n` one step along `heading` is open (both ends free).
    pub fn is_open(&self, n: GridNode, heading: Heading) -> bool {
        let (dr, dc) = map_step(heading);
        let m = (n.0 + dr, n.1 + dc);
        if !(self.is_free(n) && self.is_free(m)) {
            return false;
        }
        // Each edge is stored once, at its north or west end.
        match heading {
            Heading::East => self.index(n).is_some_and(|k| self.east[k]),
            Heading::West => self.index(m).is_some_and(|k| self.east[k]),
            Heading::South => self.index(n).is_some_and(|k| self.south[k]),
            Heading::North => self.index(m).is_some_and(|k| self.south[k]),
        }
    }

    /// Removes the edge from `n` along `heading` (a collision there).
    pub fn remove_edge(&mut self, n: GridNode, heading: Heading) {
        let (dr, dc) = map_step(heading);
        let m = (n.0 + dr, n.1 + dc);
        let slot = match heading {
            Heading::East => self.index(n).map(|k| &mut self.east[k]),
            Heading::South => self.index(n).map(|k| &mut self.south[k]),
            Heading::West => self.index(m).map(|k| &mut self.east[k]),
            Heading::North => self.index(m).map(|k| &mut self.south[k]),
        };
        if let Some(open) = slot {
            *open = false;
        }
    }

    /// Removes the nodes and edges that obstacles of `map` now block, for the nodes whose cells
    /// lie in `bbox` (map cells, as [`GeometricMap::update`] returns it) plus one stride around.
    pub fn update(&mut self, map: &GeometricMap, bbox: (i32, i32, i32, i32)) {
        if bbox.0 > bbox.2 {
            return;
        }
        let s = self.stride as i32;
        let (r0, c0) = (
            (bbox.0.div_euclid(s) - 1).max(0),
            (bbox.1.div_euclid(s) - 1).max(0),
        );
        let last = self.size as i32 - 1;
        let (r1, c1) = (
            (bbox.2.div_euclid(s) + 1).min(last),
            (bbox.3.div_euclid(s) + 1).min(last),
        );
        for r in r0..=r1 {
            for c in c0..=c1 {
                let k = r as usize * self.size + c as usize;
                let (mr, mc) = (r * s, c * s);
                if map.is_obstacle(mr, mc) {
                    self.free[k] = false;
                }
                if (1..=s).any(|t| map.is_obstacle(mr, mc + t)) {
                    self.east[k] = false;
                }
                if (1..=s).any(|t| map.is_obstacle(mr + t, mc)) {
                    self.south[k] = false;
                }
            }
        }
    }

    /// The fewest-hop path from `from` to `to` (both included), if there is one.
    pub fn path(&self, from: GridNode, to: GridNode) -> Option<Vec<GridNode>> {
        let (a, b) = (self.index(from)?, self.index(to)?);
        if !(self.free[a] && self.free[b]) {
            return None;
        }
        let mut prev = vec![usize::MAX; self.free.len()];
        prev[a] = a;
        let mut queue = VecDeque::from([from]);
        while let Some(n) = queue.pop_front() {
            if n == to {
                let mut out = vec![to];
                let mut k = b;
                while k != a {
                    k = prev[k];
                    out.push(((k / self.size) as i32, (k % self.size) as i32));
                }
                out.reverse();
                return Some(out);
            }
            for h in Heading::ALL {
                if !self.is_open(n, h) {
                    continue;
                }
                let (dr, dc) = map_step(h);
                let m = (n.0 + dr, n.1 + dc);
                if let Some(k) = self.index(m)
                    && prev[k] == usize::MAX
                {
                    prev[k] = self.index(n).unwrap_or(a);
                    queue.push_back(m);
                }
            }
        }
        None
    }

    /// The primitive action toward `target` from `pose`: along the first hop of a shortest path,
    /// FORWARD when facing it, RIGHT / LEFT for a quarter turn, a random one of the two when it
    /// is behind; with no path, a random action ([`Planner::random_action`]).
    pub fn next_action(&mut self, pose: MapPose, target: GridNode) -> PlannerStep {
        match self.plan(pose, target) {
            Some(a) => PlannerStep::Planned(a),
            None => PlannerStep::NoPath(self.random_action(pose)),
        }
    }

    /// The planned action toward `target` (as [`Planner::next_action`]), or `None` when there
    /// is no path (no random draw then).
    pub fn plan(&mut self, pose: MapPose, target: GridNode) -> Option<Action> {
        let here = self.node_of(pose);
        let next = self.path(here, target)?.get(1).copied()?;
        let want = Heading::ALL
            .into_iter()
            .find(|&h| map_step(h) == (next.0 - here.0, next.1 - here.1))
            .unwrap_or(pose.heading);
        let turn = (want.index() + 4 - pose.heading.index()) % 4;
        Some(match turn {
            0 => Action::Forward,
            1 => Action::Right,
            3 => Action::Left,
            _ => {
                if self.rng.below(2) == 0 {
                    Action::Left
                } else {
                    Action::Right
                }
            }
        })
    }

    /// SoundSpaces' fallback with no path: FORWARD, LEFT or RIGHT at random when the edge ahead
    /// is open, else LEFT or RIGHT.
    pub fn random_action(&mut self, pose: MapPose) -> Action {
        let forward_open = self.is_open(self.node_of(pose), pose.heading);
        let choices: &[Action] = if forward_open {
            &[Action::Forward, Action::Left, Action::Right]
        } else {
            &[Action::Left, Action::Right]
        };
        choices[self.rng.below(choices.len())]
    }
}
