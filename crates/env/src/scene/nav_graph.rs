//! The navigation graph: grid points where the agent fits, 4-neighbour edges where the straight
//! move is clear, geodesic distances by breadth-first search.

use std::collections::{HashMap, VecDeque};

use avn_core::geometry::GEOMETRY_EPS_M;
use avn_core::{FloorPlan, Vec3};

use crate::{Error, Result};

/// A node of a [`NavGraph`]: an index, valid only for the graph that made it.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
#[repr(transparent)]
pub struct NodeHandle(pub u32);

impl NodeHandle {
    /// The index into the graph's node list.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// One of the four headings of the grid, clockwise from +y (SoundSpaces' azimuth convention).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Heading {
    /// 0°: facing +y.
    North,
    /// 90°: facing +x.
    East,
    /// 180°: facing −y.
    South,
    /// 270°: facing −x.
    West,
}

impl Heading {
    /// All four, in clockwise order from north.
    pub const ALL: [Heading; 4] = [Heading::North, Heading::East, Heading::South, Heading::West];

    /// Degrees clockwise from +y.
    pub fn degrees(self) -> f64 {
        90.0 * self.index() as f64
    }

    /// `0..4`, clockwise from north.
    pub fn index(self) -> usize {
        self as usize
    }

    /// The heading after turning left (counter-clockwise) by 90°.
    pub fn left(self) -> Self {
        Self::ALL[(self.index() + 3) % 4]
    }

    /// The heading after turning right (clockwise) by 90°.
    pub fn right(self) -> Self {
        Self::ALL[(self.index() + 1) % 4]
    }

    /// The grid step `(dx, dy)` of a forward move.
    pub fn step(self) -> (i32, i32) {
        [(0, 1), (1, 0), (0, -1), (-1, 0)][self.index()]
    }

    /// The heading nearest to `degrees` (any angle).
    pub fn from_degrees(degrees: f64) -> Self {
        Self::ALL[((degrees / 90.0).round().rem_euclid(4.0)) as usize]
    }
}

/// A navigable point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Node {
    /// Where the agent stands, metres: x east, y north, z up (0 on a generated floor plan; the
    /// floor height of a SoundSpaces point, habitat's y).
    pub position: Vec3,
    /// The grid cell `(i, j)`: on a floor plan the node is at `((i + ½)·grid, (j + ½)·grid)`;
    /// in a graph read from data, the nearest grid point, `(⌊x / grid + ½⌋, ⌊y / grid + ½⌋)`.
    pub cell: (i32, i32),
    /// The room it is in (0 in a graph read from data, which has no rooms).
    pub room: usize,
    /// The node's id in its source: SoundSpaces' graph node id (RIR files are named by it) for
    /// a graph read from data, the node's index for one built from a floor plan.
    pub id: u32,
}

/// What [`NavGraph::from_edges`] did with the edges it was given.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct EdgeReport {
    /// Edges that became moves (each counted once).
    pub used: usize,
    /// Edges whose direction is not within half a degree of a grid heading (SoundSpaces'
    /// forward move rounds the direction to whole degrees), or that join a node to itself:
    /// the agent can never take them, so they are left out.
    pub off_axis: usize,
    /// Edges left out because another edge of the node already goes that way (SoundSpaces
    /// moves along the first one it finds).
    pub duplicate_heading: usize,
}

/// Grid points where an agent of radius `r` fits, with 4-neighbour edges where the straight
/// move is clear; only the largest connected component is kept.
#[derive(Clone, Debug)]
pub struct NavGraph {
    grid_m: f64,
    nodes: Vec<Node>,
    /// `neighbours[node][heading]`: the node one forward step away, if the move is clear.
    neighbours: Vec<[Option<NodeHandle>; 4]>,
    by_cell: HashMap<(i32, i32), NodeHandle>,
    /// Added to `position / grid` before flooring to a cell: 0 for floor-plan graphs (nodes at
    /// cell centres), ½ for graphs from data (nodes near grid points).
    cell_shift: f64,
}

impl NavGraph {
    /// Builds the graph of `plan` for a grid of `grid_m` metres (cell centres at half-cell
    /// offsets) and an agent of radius `agent_radius_m`. `scene` names the scene in errors.
    ///
    /// A point is navigable when its disc of radius `r` lies inside its room and clear of
    /// furniture; an edge when the straight move keeps the disc clear of furniture and, between
    /// rooms, passes through a door opening with `r` to spare on both sides.
    ///
    /// # Errors
    /// [`Error::NoNavigableNode`] when no point is navigable; [`Error::InvalidConfig`] for a
    /// non-positive grid or a negative radius.
    pub fn build(scene: &str, plan: &FloorPlan, grid_m: f64, agent_radius_m: f64) -> Result<Self> {
        if !(grid_m > 0.0 && grid_m.is_finite()) {
            return Err(Error::InvalidConfig {
                name: "grid_m",
                value: grid_m.to_string(),
                reason: "must be positive",
            });
        }
        if !(agent_radius_m >= 0.0 && agent_radius_m < grid_m) {
            return Err(Error::InvalidConfig {
                name: "agent_radius_m",
                value: agent_radius_m.to_string(),
                reason: "must be in [0, grid_m)",
            });
        }
        let r = agent_radius_m;
        let clear_of_furniture = |p: Vec3| {
            plan.furniture.iter().all(|f| {
                let dx = (f.min.x - p.x).max(p.x - f.max.x).max(0.0);
                let dy = (f.min.y - p.y).max(p.y - f.max.y).max(0.0);
                dx * dx + dy * dy > r * r
            })
        };
        let mut nodes = Vec::new();
        for (room_idx, room) in plan.rooms.iter().enumerate() {
            let (i0, i1) = (
                (room.min[0] / grid_m).floor() as i32,
                (room.max[0] / grid_m).ceil() as i32,
            );
            let (j0, j1) = (
                (room.min[1] / grid_m).floor() as i32,
                (room.max[1] / grid_m).ceil() as i32,
            );
            for i in i0..i1 {
                for j in j0..j1 {
                    let p = Vec3::new(
                        (f64::from(i) + 0.5) * grid_m,
                        (f64::from(j) + 0.5) * grid_m,
                        0.0,
                    );
                    let inside = p.x - r >= room.min[0] - GEOMETRY_EPS_M
                        && p.x + r <= room.max[0] + GEOMETRY_EPS_M
                        && p.y - r >= room.min[1] - GEOMETRY_EPS_M
                        && p.y + r <= room.max[1] + GEOMETRY_EPS_M;
                    // A point on a room boundary belongs to the room it is strictly inside of.
                    let strictly = p.x > room.min[0]
                        && p.x < room.max[0]
                        && p.y > room.min[1]
                        && p.y < room.max[1];
                    if inside && strictly && clear_of_furniture(p) {
                        nodes.push(Node {
                            position: p,
                            cell: (i, j),
                            room: room_idx,
                            id: 0,
                        });
                    }
                }
            }
        }
        let by_cell: HashMap<(i32, i32), usize> =
            nodes.iter().enumerate().map(|(k, n)| (n.cell, k)).collect();
        let doors: Vec<_> = (0..plan.doors.len())
            .map(|d| plan.door_geometry(d))
            .collect::<avn_core::Result<_>>()?;
        let move_clear = |a: &Node, b: &Node| {
            let steps = 8;
            let straight = (0..=steps).all(|k| {
                let t = f64::from(k) / f64::from(steps);
                clear_of_furniture(a.position + (b.position - a.position) * t)
            });
            if !straight {
                return false;
            }
            if a.room == b.room {
                return true;
            }
            let mid = (a.position + b.position) * 0.5;
            doors.iter().zip(&plan.doors).any(|(g, d)| {
                d.rooms.contains(&a.room) && d.rooms.contains(&b.room) && g.contains(mid, r)
            })
        };
        let mut neighbours = vec![[None; 4]; nodes.len()];
        for (k, n) in nodes.iter().enumerate() {
            for h in Heading::ALL {
                let (dx, dy) = h.step();
                if let Some(&m) = by_cell.get(&(n.cell.0 + dx, n.cell.1 + dy))
                    && move_clear(n, &nodes[m])
                {
                    neighbours[k][h.index()] = Some(m);
                }
            }
        }
        // Keep the largest connected component (edges are symmetric by construction).
        let mut component = vec![usize::MAX; nodes.len()];
        let mut sizes = Vec::new();
        for start in 0..nodes.len() {
            if component[start] != usize::MAX {
                continue;
            }
            let c = sizes.len();
            let mut queue = VecDeque::from([start]);
            component[start] = c;
            let mut size = 0;
            while let Some(u) = queue.pop_front() {
                size += 1;
                for v in neighbours[u].iter().flatten() {
                    if component[*v] == usize::MAX {
                        component[*v] = c;
                        queue.push_back(*v);
                    }
                }
            }
            sizes.push(size);
        }
        let Some(best) = (0..sizes.len()).max_by_key(|&c| (sizes[c], std::cmp::Reverse(c))) else {
            return Err(Error::NoNavigableNode {
                scene: scene.into(),
            });
        };
        let keep: Vec<usize> = (0..nodes.len()).filter(|&k| component[k] == best).collect();
        let remap: HashMap<usize, u32> = keep
            .iter()
            .enumerate()
            .map(|(new, &old)| (old, new as u32))
            .collect();
        let nodes_kept: Vec<Node> = keep
            .iter()
            .enumerate()
            .map(|(new, &k)| Node {
                id: new as u32,
                ..nodes[k]
            })
            .collect();
        let neighbours_kept = keep
            .iter()
            .map(|&k| neighbours[k].map(|o| o.and_then(|m| remap.get(&m).copied().map(NodeHandle))))
            .collect();
        let by_cell = nodes_kept
            .iter()
            .enumerate()
            .map(|(k, n)| (n.cell, NodeHandle(k as u32)))
            .collect();
        Ok(Self {
            grid_m,
            nodes: nodes_kept,
            neighbours: neighbours_kept,
            by_cell,
            cell_shift: 0.0,
        })
    }

    /// A graph from data: nodes `(id, position)` (plan coordinates: x east, y north, z up) and
    /// undirected `edges` between ids, on a grid of `grid_m` (SoundSpaces' `graph.pkl`).
    ///
    /// Each edge becomes a move in the heading its direction points to; edges that no heading
    /// matches are left out (see [`EdgeReport`]). Every node is kept, connected or not, so that
    /// handles and ids stay in the data's order; [`NavGraph::hops_from`] gives `u32::MAX` across
    /// components. [`NavGraph::node_at`] finds the first node of a cell (floors of a multi-storey
    /// scene share cells).
    ///
    /// # Errors
    /// [`Error::NoNavigableNode`] for no node, [`Error::InvalidConfig`] for a non-positive grid,
    /// a repeated node id, or an edge naming an id that is not a node.
    pub fn from_edges(
        scene: &str,
        grid_m: f64,
        nodes: &[(u32, Vec3)],
        edges: &[(u32, u32)],
    ) -> Result<(Self, EdgeReport)> {
        if !(grid_m > 0.0 && grid_m.is_finite()) {
            return Err(Error::InvalidConfig {
                name: "grid_m",
                value: grid_m.to_string(),
                reason: "must be positive",
            });
        }
        if nodes.is_empty() {
            return Err(Error::NoNavigableNode {
                scene: scene.into(),
            });
        }
        let mut index = HashMap::with_capacity(nodes.len());
        let mut out = Vec::with_capacity(nodes.len());
        for (k, &(id, position)) in nodes.iter().enumerate() {
            if index.insert(id, k).is_some() {
                return Err(Error::InvalidConfig {
                    name: "node id",
                    value: id.to_string(),
                    reason: "appears twice in the graph",
                });
            }
            out.push(Node {
                position,
                cell: (
                    (position.x / grid_m + 0.5).floor() as i32,
                    (position.y / grid_m + 0.5).floor() as i32,
                ),
                room: 0,
                id,
            });
        }
        let lookup = |id: u32| {
            index.get(&id).copied().ok_or(Error::InvalidConfig {
                name: "edge end",
                value: id.to_string(),
                reason: "is not a node of the graph",
            })
        };
        // Half a degree: SoundSpaces compares the direction rounded to whole degrees.
        let tolerance = 0.5_f64.to_radians();
        let mut report = EdgeReport::default();
        let mut neighbours = vec![[None; 4]; out.len()];
        for &(a, b) in edges {
            let (ia, ib) = (lookup(a)?, lookup(b)?);
            let d = out[ib].position - out[ia].position;
            let heading = Heading::ALL.into_iter().find(|h| {
                let (sx, sy) = h.step();
                let (sx, sy) = (f64::from(sx), f64::from(sy));
                let along = d.x * sx + d.y * sy;
                let across = d.x * sy - d.y * sx;
                along > 0.0 && across.abs().atan2(along) < tolerance
            });
            let Some(h) = heading.filter(|_| ia != ib) else {
                report.off_axis += 1;
                continue;
            };
            let back = h.left().left();
            if neighbours[ia][h.index()].is_some() || neighbours[ib][back.index()].is_some() {
                report.duplicate_heading += 1;
                continue;
            }
            neighbours[ia][h.index()] = Some(NodeHandle(ib as u32));
            neighbours[ib][back.index()] = Some(NodeHandle(ia as u32));
            report.used += 1;
        }
        let mut by_cell = HashMap::with_capacity(out.len());
        for (k, n) in out.iter().enumerate() {
            by_cell.entry(n.cell).or_insert(NodeHandle(k as u32));
        }
        Ok((
            Self {
                grid_m,
                nodes: out,
                neighbours,
                by_cell,
                cell_shift: 0.5,
            },
            report,
        ))
    }

    /// The grid spacing (and forward step), metres.
    pub fn grid_m(&self) -> f64 {
        self.grid_m
    }

    /// The number of nodes.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether the graph has no node (never, for a built graph).
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// A node.
    ///
    /// # Panics
    /// If the handle is not from this graph.
    pub fn node(&self, n: NodeHandle) -> &Node {
        &self.nodes[n.index()]
    }

    /// All node handles.
    pub fn handles(&self) -> impl Iterator<Item = NodeHandle> + '_ {
        (0..self.nodes.len() as u32).map(NodeHandle)
    }

    /// The node one forward step from `n` facing `h`, if that move is clear.
    pub fn neighbour(&self, n: NodeHandle, h: Heading) -> Option<NodeHandle> {
        self.neighbours[n.index()][h.index()]
    }

    /// The number of edges (each counted once).
    pub fn n_edges(&self) -> usize {
        self.neighbours
            .iter()
            .map(|ns| ns.iter().flatten().count())
            .sum::<usize>()
            / 2
    }

    /// The node whose cell holds the horizontal position of `p`, if any.
    pub fn node_at(&self, p: Vec3) -> Option<NodeHandle> {
        let cell = (
            (p.x / self.grid_m + self.cell_shift).floor() as i32,
            (p.y / self.grid_m + self.cell_shift).floor() as i32,
        );
        self.by_cell.get(&cell).copied()
    }

    /// Hop counts from `from` to every node (`u32::MAX` for a node it cannot reach: none in a
    /// graph built from a floor plan, which keeps one component).
    pub fn hops_from(&self, from: NodeHandle) -> Vec<u32> {
        let mut dist = vec![u32::MAX; self.nodes.len()];
        let mut queue = VecDeque::from([from.index()]);
        dist[from.index()] = 0;
        while let Some(u) = queue.pop_front() {
            for v in self.neighbours[u].iter().flatten() {
                if dist[v.index()] == u32::MAX {
                    dist[v.index()] = dist[u] + 1;
                    queue.push_back(v.index());
                }
            }
        }
        dist
    }

    /// Up to `n` nodes spread evenly over handle order (all of them when there are fewer):
    /// goals for probes and cue measurements that cover a whole scene.
    pub fn spread_nodes(&self, n: usize) -> Vec<NodeHandle> {
        let all: Vec<NodeHandle> = self.handles().collect();
        spread(&all, n)
    }

    /// `goal` (at 0 hops), then up to `per_ring` nodes at each of 1..=`max_hops` hops from it,
    /// each ring spread evenly over handle order, with their hop counts.
    pub fn rings_around(
        &self,
        goal: NodeHandle,
        per_ring: usize,
        max_hops: u32,
    ) -> Vec<(NodeHandle, u32)> {
        let hops = self.hops_from(goal);
        let mut out = vec![(goal, 0)];
        for k in 1..=max_hops {
            let ring: Vec<NodeHandle> = self.handles().filter(|n| hops[n.index()] == k).collect();
            out.extend(spread(&ring, per_ring).into_iter().map(|n| (n, k)));
        }
        out
    }

    /// Geodesic distance in metres: hops × grid (SoundSpaces' `geodesic_distance`).
    pub fn geodesic_m(&self, a: NodeHandle, b: NodeHandle) -> f64 {
        f64::from(self.hops_from(a)[b.index()]) * self.grid_m
    }

    /// The fewest actions from `(start, heading)` to stand on `goal` and stop: a breadth-first
    /// search over (node, heading) with FORWARD, LEFT and RIGHT at cost 1, plus 1 for STOP
    /// (`docs/reference/soundspaces.md` §1.4: SoundSpaces' `num_action`).
    pub fn num_actions(&self, start: NodeHandle, heading: Heading, goal: NodeHandle) -> u32 {
        let state = |n: NodeHandle, h: Heading| n.index() * 4 + h.index();
        let mut dist = vec![u32::MAX; self.nodes.len() * 4];
        let mut queue = VecDeque::from([(start, heading)]);
        dist[state(start, heading)] = 0;
        while let Some((n, h)) = queue.pop_front() {
            let d = dist[state(n, h)];
            if n == goal {
                return d + 1;
            }
            let next = [
                self.neighbour(n, h).map(|m| (m, h)),
                Some((n, h.left())),
                Some((n, h.right())),
            ];
            for (m, g) in next.into_iter().flatten() {
                if dist[state(m, g)] == u32::MAX {
                    dist[state(m, g)] = d + 1;
                    queue.push_back((m, g));
                }
            }
        }
        u32::MAX
    }
}

/// `n` items spread evenly over `items` (all of them when there are fewer).
fn spread<T: Copy>(items: &[T], n: usize) -> Vec<T> {
    if items.len() <= n {
        return items.to_vec();
    }
    (0..n).map(|i| items[i * items.len() / n]).collect()
}
