//! Procedural homes: an outline split into rectangular rooms, doors so that every room is
//! reachable, furniture, materials by room type.

use avn_core::geometry::{Door, Furniture, Room};
use avn_core::{FloorPlan, Vec3};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

use super::nav_graph::NavGraph;
use super::preset::PresetParams;
use crate::{Error, Result};

/// A room rectangle in grid cells: `[x0, x1) × [y0, y1)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Cells {
    x0: u32,
    y0: u32,
    x1: u32,
    y1: u32,
}

impl Cells {
    fn w(&self) -> u32 {
        self.x1 - self.x0
    }
    fn h(&self) -> u32 {
        self.y1 - self.y0
    }
}

/// Room types with their materials `(name, floor, wall, ceiling)`.
const ROOM_TYPES: &[(&str, &str, &str, &str)] = &[
    ("living", "carpet", "gypsum_board", "plaster"),
    ("kitchen", "tile", "plaster", "plaster"),
    ("bedroom", "wood_floor", "gypsum_board", "plaster"),
    ("bathroom", "tile", "tile", "plaster"),
    ("office", "carpet", "gypsum_board", "acoustic_tile"),
    ("hallway", "wood_floor", "plaster", "plaster"),
    ("dining", "wood_floor", "wood_panel", "plaster"),
];

/// Generates the floor plan of the home of `seed` (deterministic: same seed, same plan).
///
/// The outline is split recursively (binary space partitioning) into rooms whose sides are
/// whole grid cells; the rooms that share a wall form a graph, and a random spanning tree of it
/// plus a few extra edges get doors, so every room is reachable. Doors are centred on a grid
/// cell of the shared wall, so the straight move between the two cell centres passes through the
/// middle of the opening.
///
/// # Errors
/// [`Error::Generation`] if the preset's numbers cannot make a home (not for the built-in
/// presets).
pub(crate) fn generate(seed: u64, p: &PresetParams) -> Result<FloorPlan> {
    let mut rng = StdRng::seed_from_u64(avn_core::seed::derive(seed, 0x5CE4E));
    let w = rng.random_range(p.outline_cells.0.0..=p.outline_cells.0.1);
    let h = rng.random_range(p.outline_cells.1.0..=p.outline_cells.1.1);
    let target = rng.random_range(p.rooms.0..=p.rooms.1) as usize;
    let m = p.min_room_cells;
    let mut rooms = vec![Cells {
        x0: 0,
        y0: 0,
        x1: w,
        y1: h,
    }];
    while rooms.len() < target {
        // Split the largest room that can still be split.
        let Some(idx) = (0..rooms.len())
            .filter(|&i| rooms[i].w() >= 2 * m || rooms[i].h() >= 2 * m)
            .max_by_key(|&i| rooms[i].w() * rooms[i].h())
        else {
            break;
        };
        let r = rooms[idx];
        let along_x = if r.w() >= 2 * m && r.h() >= 2 * m {
            r.w() >= r.h()
        } else {
            r.w() >= 2 * m
        };
        let (a, b) = if along_x {
            let cut = rng.random_range(r.x0 + m..=r.x1 - m);
            (Cells { x1: cut, ..r }, Cells { x0: cut, ..r })
        } else {
            let cut = rng.random_range(r.y0 + m..=r.y1 - m);
            (Cells { y1: cut, ..r }, Cells { y0: cut, ..r })
        };
        rooms[idx] = a;
        rooms.push(b);
    }
    if rooms.len() < 2 {
        return Err(Error::Generation {
            seed,
            reason: "the outline is too small for two rooms",
        });
    }
    let g = p.grid_m;
    let height = rng.random_range(p.height_m.0..=p.height_m.1);
    let plan_rooms: Vec<Room> = rooms
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let (kind, floor, wall, ceiling) = ROOM_TYPES[rng.random_range(0..ROOM_TYPES.len())];
            Room {
                name: format!("{kind}_{i}"),
                min: [f64::from(c.x0) * g, f64::from(c.y0) * g],
                max: [f64::from(c.x1) * g, f64::from(c.y1) * g],
                height_m: height,
                wall: wall.into(),
                floor: floor.into(),
                ceiling: ceiling.into(),
            }
        })
        .collect();
    let doors = place_doors(&rooms, &mut rng, p, height);
    let mut plan = FloorPlan {
        rooms: plan_rooms,
        doors,
        furniture: Vec::new(),
        materials: Default::default(),
        wall_type: "stud".into(),
    };
    plan.furniture = place_furniture(&plan, &rooms, &mut rng, p);
    plan.validate()?;
    // Furniture must not cut a room off: drop the last piece until every room has a node in
    // the navigation graph's (largest) component.
    loop {
        let graph = NavGraph::build("generated", &plan, p.grid_m, p.agent_radius_m)?;
        let reached: std::collections::HashSet<usize> =
            graph.handles().map(|n| graph.node(n).room).collect();
        if reached.len() == plan.rooms.len() {
            return Ok(plan);
        }
        if plan.furniture.pop().is_none() {
            return Err(Error::Generation {
                seed,
                reason: "a room cannot be reached even without furniture",
            });
        }
    }
}

/// For each pair of rooms sharing a wall of at least one cell: the cells along the wall where a
/// door can go (`(axis_is_x, wall coordinate in cells, cell index along the wall)`).
fn shared_walls(rooms: &[Cells]) -> Vec<(usize, usize, bool, u32, Vec<u32>)> {
    let mut out = Vec::new();
    for i in 0..rooms.len() {
        for j in i + 1..rooms.len() {
            let (a, b) = (rooms[i], rooms[j]);
            if a.x1 == b.x0 || b.x1 == a.x0 {
                let at = if a.x1 == b.x0 { a.x1 } else { a.x0 };
                let (lo, hi) = (a.y0.max(b.y0), a.y1.min(b.y1));
                if hi > lo {
                    out.push((i, j, true, at, (lo..hi).collect()));
                }
            } else if a.y1 == b.y0 || b.y1 == a.y0 {
                let at = if a.y1 == b.y0 { a.y1 } else { a.y0 };
                let (lo, hi) = (a.x0.max(b.x0), a.x1.min(b.x1));
                if hi > lo {
                    out.push((i, j, false, at, (lo..hi).collect()));
                }
            }
        }
    }
    out
}

fn place_doors(rooms: &[Cells], rng: &mut StdRng, p: &PresetParams, height: f64) -> Vec<Door> {
    let walls = shared_walls(rooms);
    // A random spanning tree (Kruskal on shuffled walls), then each remaining wall with
    // probability 0.25, for loops.
    let mut order: Vec<usize> = (0..walls.len()).collect();
    for i in (1..order.len()).rev() {
        order.swap(i, rng.random_range(0..=i));
    }
    let mut parent: Vec<usize> = (0..rooms.len()).collect();
    fn find(parent: &mut [usize], mut x: usize) -> usize {
        while parent[x] != x {
            parent[x] = parent[parent[x]];
            x = parent[x];
        }
        x
    }
    let g = p.grid_m;
    let mut doors = Vec::new();
    for &k in &order {
        let (i, j, axis_x, at, ref cells) = walls[k];
        let (ri, rj) = (find(&mut parent, i), find(&mut parent, j));
        let joins = ri != rj;
        if joins {
            parent[ri] = rj;
        } else if rng.random::<f64>() >= 0.25 {
            continue;
        }
        // Prefer cells away from the wall's ends.
        let inner: Vec<u32> = if cells.len() > 2 {
            cells[1..cells.len() - 1].to_vec()
        } else {
            cells.clone()
        };
        let cell = inner[rng.random_range(0..inner.len())];
        let along = (f64::from(cell) + 0.5) * g;
        // The opening must stay on the shared stretch of wall.
        let (lo, hi) = (
            f64::from(cells[0]) * g,
            f64::from(cells[cells.len() - 1] + 1) * g,
        );
        let room_left = 2.0 * (along - lo).min(hi - along);
        let width = rng
            .random_range(p.door_width_m.0..=p.door_width_m.1)
            .min(room_left);
        let center = if axis_x {
            [f64::from(at) * g, along]
        } else {
            [along, f64::from(at) * g]
        };
        doors.push(Door {
            rooms: [i, j],
            center,
            width_m: width,
            height_m: (height - 0.3).min(2.1),
        });
    }
    doors
}

/// Furniture kinds: `(footprint range in metres, height range in metres)`.
/// A range of metres, inclusive.
type Span = (f64, f64);

const FURNITURE: &[(Span, Span)] = &[
    ((0.8, 1.6), (0.4, 0.8)), // tables, beds, sofas
    ((0.5, 0.9), (1.6, 2.1)), // wardrobes, shelves
    ((0.4, 0.7), (0.8, 1.1)), // cabinets
];

fn place_furniture(
    plan: &FloorPlan,
    rooms: &[Cells],
    rng: &mut StdRng,
    p: &PresetParams,
) -> Vec<Furniture> {
    let g = p.grid_m;
    let mut out = Vec::new();
    for (idx, (room, cells)) in plan.rooms.iter().zip(rooms).enumerate() {
        let n = rng
            .random_range(0..=2 + (cells.w() * cells.h() / 30) as usize)
            .min(4);
        for _ in 0..n {
            let ((s0, s1), (h0, h1)) = FURNITURE[rng.random_range(0..FURNITURE.len())];
            let (sx, sy, sz) = (
                rng.random_range(s0..=s1),
                rng.random_range(s0..=s1),
                rng.random_range(h0..=h1),
            );
            if sx > room.size_x() - 0.2 || sy > room.size_y() - 0.2 {
                continue;
            }
            // Against a wall or free-standing, anywhere that keeps door fronts clear.
            let x = rng.random_range(room.min[0] + 0.05..=room.max[0] - sx - 0.05);
            let y = rng.random_range(room.min[1] + 0.05..=room.max[1] - sy - 0.05);
            let min = Vec3::new(x, y, 0.0);
            let max = Vec3::new(x + sx, y + sy, sz);
            let blocks_door = plan.doors.iter().any(|d| {
                let (cx, cy) = (d.center[0], d.center[1]);
                cx > min.x - g && cx < max.x + g && cy > min.y - g && cy < max.y + g
            });
            if !blocks_door {
                out.push(Furniture {
                    room: idx,
                    min,
                    max,
                });
            }
        }
    }
    out
}
