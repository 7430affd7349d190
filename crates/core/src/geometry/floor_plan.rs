//! Floor plans: axis-aligned rectangular rooms, doors in shared walls, furniture boxes.

use std::collections::BTreeMap;

use super::material::{Bands, builtin_material, builtin_wall_type};
use super::vec3::Vec3;
use crate::{Error, Result};

/// Tolerance for "on the same wall line" and "touching", in metres.
pub const GEOMETRY_EPS_M: f64 = 1e-6;

/// An axis-aligned rectangular room: `[min.x, max.x] × [min.y, max.y]`, floor at z = 0 and
/// ceiling at `height_m`.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Room {
    /// A name for messages and pictures, e.g. `"kitchen"`.
    pub name: String,
    /// South-west corner `[x, y]`, metres.
    pub min: [f64; 2],
    /// North-east corner `[x, y]`, metres.
    pub max: [f64; 2],
    /// Ceiling height, metres.
    pub height_m: f64,
    /// Material of the four walls.
    pub wall: String,
    /// Material of the floor.
    pub floor: String,
    /// Material of the ceiling.
    pub ceiling: String,
}

impl Room {
    /// A room with plaster walls and ceiling and a wood floor.
    pub fn new(name: impl Into<String>, min: [f64; 2], max: [f64; 2], height_m: f64) -> Self {
        Self {
            name: name.into(),
            min,
            max,
            height_m,
            wall: "plaster".into(),
            floor: "wood_floor".into(),
            ceiling: "plaster".into(),
        }
    }

    /// Width along x, metres.
    pub fn size_x(&self) -> f64 {
        self.max[0] - self.min[0]
    }

    /// Depth along y, metres.
    pub fn size_y(&self) -> f64 {
        self.max[1] - self.min[1]
    }

    /// Volume, cubic metres.
    pub fn volume_m3(&self) -> f64 {
        self.size_x() * self.size_y() * self.height_m
    }

    /// Whether `p` is inside the room's box, with `margin_m` clearance from every surface.
    pub fn contains(&self, p: Vec3, margin_m: f64) -> bool {
        p.x > self.min[0] + margin_m
            && p.x < self.max[0] - margin_m
            && p.y > self.min[1] + margin_m
            && p.y < self.max[1] - margin_m
            && p.z > margin_m
            && p.z < self.height_m - margin_m
    }
}

/// A door opening in the wall two rooms share: centred at `center` (a point on the shared wall
/// line), `width_m` along the wall, from the floor up to `height_m`.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Door {
    /// The indices of the two rooms it joins.
    pub rooms: [usize; 2],
    /// Centre of the opening on the shared wall, `[x, y]`, metres.
    pub center: [f64; 2],
    /// Width along the wall, metres.
    pub width_m: f64,
    /// Height from the floor, metres.
    pub height_m: f64,
}

/// Which axis a wall line is perpendicular to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WallAxis {
    /// A wall at constant x (runs along y).
    X,
    /// A wall at constant y (runs along x).
    Y,
}

/// Where a door sits: its wall line and its extent along the wall.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DoorGeometry {
    /// The axis the wall is perpendicular to.
    pub axis: WallAxis,
    /// The wall line's coordinate on that axis, metres.
    pub at: f64,
    /// The opening's extent along the wall, `(from, to)`, metres.
    pub span: (f64, f64),
    /// The opening's height, metres.
    pub height_m: f64,
}

impl DoorGeometry {
    /// The point of the opening (a rectangle in the wall plane) closest to minimising
    /// `|p − e| + |e − q|`: the shortest path from `p` to `q` through the opening.
    pub fn shortest_crossing(&self, p: Vec3, q: Vec3) -> Vec3 {
        // Coordinates in the wall plane: u along the wall, z up; w across it.
        let (pu, pw, qu, qw) = match self.axis {
            WallAxis::X => (p.y, p.x - self.at, q.y, q.x - self.at),
            WallAxis::Y => (p.x, p.y - self.at, q.x, q.y - self.at),
        };
        let path = |u: f64, z: f64| {
            ((pu - u).powi(2) + (p.z - z).powi(2) + pw * pw).sqrt()
                + ((qu - u).powi(2) + (q.z - z).powi(2) + qw * qw).sqrt()
        };
        // Where the straight segment meets the wall plane (if it does).
        let (mut u, mut z) = if pw * qw < 0.0 {
            let t = pw / (pw - qw);
            (pu + t * (qu - pu), p.z + t * (q.z - p.z))
        } else {
            ((self.span.0 + self.span.1) / 2.0, self.height_m / 2.0)
        };
        u = u.clamp(self.span.0, self.span.1);
        z = z.clamp(0.0, self.height_m);
        // The path length is convex on the rectangle: a few rounds of coordinate-wise golden
        // section search from the clamped start converge to well below a millimetre.
        for _ in 0..4 {
            u = golden_min(|x| path(x, z), self.span.0, self.span.1);
            z = golden_min(|x| path(u, x), 0.0, self.height_m);
        }
        match self.axis {
            WallAxis::X => Vec3::new(self.at, u, z),
            WallAxis::Y => Vec3::new(u, self.at, z),
        }
    }

    /// `p`'s coordinates relative to the wall: `(across, along)`, the coordinate on the wall's
    /// axis (equal to `at` on the wall plane) and the one along the wall.
    pub fn wall_coords(&self, p: Vec3) -> (f64, f64) {
        match self.axis {
            WallAxis::X => (p.x, p.y),
            WallAxis::Y => (p.y, p.x),
        }
    }

    /// Whether `p` is on the wall plane (within [`GEOMETRY_EPS_M`]) inside the opening, at
    /// least `margin_m` from its sides (also within [`GEOMETRY_EPS_M`]) and not above it.
    pub fn contains(&self, p: Vec3, margin_m: f64) -> bool {
        let (across, u) = self.wall_coords(p);
        (across - self.at).abs() < GEOMETRY_EPS_M
            && u - margin_m >= self.span.0 - GEOMETRY_EPS_M
            && u + margin_m <= self.span.1 + GEOMETRY_EPS_M
            && p.z <= self.height_m
    }

    /// Whether `e` lies strictly inside the opening (not on its edge).
    pub fn is_interior(&self, e: Vec3) -> bool {
        let (_, u) = self.wall_coords(e);
        let tol = 1e-4;
        u > self.span.0 + tol && u < self.span.1 - tol && e.z > tol && e.z < self.height_m - tol
    }
}

fn golden_min(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let r = 0.618_033_988_749_895;
    for _ in 0..60 {
        let (c, d) = (b - r * (b - a), a + r * (b - a));
        if f(c) <= f(d) {
            b = d;
        } else {
            a = c;
        }
    }
    (a + b) / 2.0
}

/// A furniture box, for navigation and depth; the acoustics ignores it.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Furniture {
    /// The room it stands in.
    pub room: usize,
    /// Lower corner, metres.
    pub min: Vec3,
    /// Upper corner, metres.
    pub max: Vec3,
}

fn default_wall_type() -> String {
    "stud".into()
}

/// A home: rooms, the doors between them, furniture, and the materials they use.
///
/// Rooms are axis-aligned boxes that may touch but not overlap; the wall between two touching
/// rooms lies on their common boundary (its thickness matters for depth and transmission, not for
/// the room boxes). Materials are looked up in `materials` first, then in the built-in table
/// ([`super::material::MATERIALS`]).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FloorPlan {
    /// The rooms.
    pub rooms: Vec<Room>,
    /// Doors between rooms.
    #[cfg_attr(feature = "serde", serde(default))]
    pub doors: Vec<Door>,
    /// Furniture boxes.
    #[cfg_attr(feature = "serde", serde(default))]
    pub furniture: Vec<Furniture>,
    /// Extra materials: name → energy absorption per octave band.
    #[cfg_attr(feature = "serde", serde(default))]
    pub materials: BTreeMap<String, Bands>,
    /// The wall type of every interior wall (built-in: `stud`, `masonry`).
    #[cfg_attr(feature = "serde", serde(default = "default_wall_type"))]
    pub wall_type: String,
}

impl FloorPlan {
    /// A single box room `[0, size.x] × [0, size.y] × [0, size.z]` with the same frequency-flat
    /// energy absorption on every surface (pyroomacoustics' `ShoeBox` with
    /// `Material(energy_absorption=a)`).
    ///
    /// # Errors
    /// As [`FloorPlan::validate`] (non-positive sizes, absorption outside `[0, 1)`).
    pub fn shoebox(size: Vec3, absorption: f64) -> Result<Self> {
        let plan = Self {
            rooms: vec![Room {
                name: "box".into(),
                min: [0.0, 0.0],
                max: [size.x, size.y],
                height_m: size.z,
                wall: "flat".into(),
                floor: "flat".into(),
                ceiling: "flat".into(),
            }],
            doors: Vec::new(),
            furniture: Vec::new(),
            materials: BTreeMap::from([("flat".to_owned(), [absorption; 6])]),
            wall_type: default_wall_type(),
        };
        plan.validate()?;
        Ok(plan)
    }

    /// The absorption of a material name (plan materials first, then built-ins).
    ///
    /// # Errors
    /// [`Error::UnknownMaterial`].
    pub fn absorption(&self, material: &str) -> Result<Bands> {
        self.materials
            .get(material)
            .copied()
            .or_else(|| builtin_material(material))
            .ok_or_else(|| Error::UnknownMaterial {
                name: material.into(),
            })
    }

    /// The thickness (m) and transmission loss (dB per band) of the plan's walls.
    ///
    /// # Errors
    /// [`Error::UnknownWallType`].
    pub fn wall(&self) -> Result<(f64, Bands)> {
        builtin_wall_type(&self.wall_type).ok_or_else(|| Error::UnknownWallType {
            name: self.wall_type.clone(),
        })
    }

    /// The room whose box holds `p` (with no clearance), if any.
    pub fn room_at(&self, p: Vec3) -> Option<usize> {
        self.rooms.iter().position(|r| r.contains(p, 0.0))
    }

    /// Where door `idx` sits.
    ///
    /// # Errors
    /// [`Error::InvalidDoor`] when the door is not on a wall its two rooms share.
    pub fn door_geometry(&self, idx: usize) -> Result<DoorGeometry> {
        let door = &self.doors[idx];
        let bad = |reason: &'static str| Error::InvalidDoor { idx, reason };
        let [a, b] = door.rooms;
        let (ra, rb) = (
            self.rooms
                .get(a)
                .ok_or(bad("names a room that does not exist"))?,
            self.rooms
                .get(b)
                .ok_or(bad("names a room that does not exist"))?,
        );
        if a == b {
            return Err(bad("joins a room to itself"));
        }
        if !(door.width_m > 0.0
            && door.height_m > 0.0
            && door.width_m.is_finite()
            && door.height_m.is_finite())
        {
            return Err(bad("width and height must be positive"));
        }
        if door.height_m > ra.height_m.min(rb.height_m) + GEOMETRY_EPS_M {
            return Err(bad("is taller than a room it joins"));
        }
        let [cx, cy] = door.center;
        let half = door.width_m / 2.0;
        let near = |p: f64, q: f64| (p - q).abs() <= GEOMETRY_EPS_M;
        let overlap = |lo1: f64, hi1: f64, lo2: f64, hi2: f64| (lo1.max(lo2), hi1.min(hi2));
        for (axis, at, c_along, (lo, hi)) in [
            (
                WallAxis::X,
                ra.max[0],
                cy,
                (ra.min[1], ra.max[1], rb.min[1], rb.max[1]),
            ),
            (
                WallAxis::X,
                ra.min[0],
                cy,
                (ra.min[1], ra.max[1], rb.min[1], rb.max[1]),
            ),
            (
                WallAxis::Y,
                ra.max[1],
                cx,
                (ra.min[0], ra.max[0], rb.min[0], rb.max[0]),
            ),
            (
                WallAxis::Y,
                ra.min[1],
                cx,
                (ra.min[0], ra.max[0], rb.min[0], rb.max[0]),
            ),
        ]
        .map(|(axis, at, c, (a0, a1, b0, b1))| (axis, at, c, overlap(a0, a1, b0, b1)))
        {
            let other_side = match axis {
                WallAxis::X => near(rb.min[0], at) || near(rb.max[0], at),
                WallAxis::Y => near(rb.min[1], at) || near(rb.max[1], at),
            };
            let c_across = match axis {
                WallAxis::X => cx,
                WallAxis::Y => cy,
            };
            if other_side && near(c_across, at) && hi - lo > GEOMETRY_EPS_M {
                if c_along - half < lo - GEOMETRY_EPS_M || c_along + half > hi + GEOMETRY_EPS_M {
                    return Err(bad("is wider than the shared wall"));
                }
                return Ok(DoorGeometry {
                    axis,
                    at,
                    span: (c_along - half, c_along + half),
                    height_m: door.height_m,
                });
            }
        }
        Err(bad("is not on a wall its two rooms share"))
    }

    /// Checks the plan; every loader calls it.
    ///
    /// # Errors
    /// [`Error::InvalidRoom`] (non-positive or non-finite size), [`Error::OverlappingRooms`],
    /// [`Error::InvalidDoor`], [`Error::UnknownMaterial`], [`Error::InvalidMaterial`],
    /// [`Error::UnknownWallType`], [`Error::InvalidFurniture`].
    pub fn validate(&self) -> Result<()> {
        if self.rooms.is_empty() {
            return Err(Error::InvalidRoom {
                idx: 0,
                reason: "a plan needs at least one room",
            });
        }
        for (name, a) in &self.materials {
            if a.iter().any(|&v| !(0.0..1.0).contains(&v)) {
                return Err(Error::InvalidMaterial {
                    name: name.clone(),
                    reason: "absorption must be in [0, 1)",
                });
            }
        }
        for (idx, r) in self.rooms.iter().enumerate() {
            let finite =
                r.min.iter().chain(&r.max).all(|v| v.is_finite()) && r.height_m.is_finite();
            if !finite || r.size_x() <= 0.0 || r.size_y() <= 0.0 || r.height_m <= 0.0 {
                return Err(Error::InvalidRoom {
                    idx,
                    reason: "sizes must be positive and finite",
                });
            }
            for m in [&r.wall, &r.floor, &r.ceiling] {
                self.absorption(m)?;
            }
            for (j, o) in self.rooms.iter().enumerate().skip(idx + 1) {
                let ox = r.max[0].min(o.max[0]) - r.min[0].max(o.min[0]);
                let oy = r.max[1].min(o.max[1]) - r.min[1].max(o.min[1]);
                if ox > GEOMETRY_EPS_M && oy > GEOMETRY_EPS_M {
                    return Err(Error::OverlappingRooms { a: idx, b: j });
                }
            }
        }
        self.wall()?;
        for idx in 0..self.doors.len() {
            self.door_geometry(idx)?;
        }
        for (idx, f) in self.furniture.iter().enumerate() {
            let room = self.rooms.get(f.room).ok_or(Error::InvalidFurniture {
                idx,
                reason: "names a room that does not exist",
            })?;
            let size = f.max - f.min;
            if !(size.x > 0.0 && size.y > 0.0 && size.z > 0.0 && size.is_finite()) {
                return Err(Error::InvalidFurniture {
                    idx,
                    reason: "sizes must be positive and finite",
                });
            }
            let inside = f.min.x >= room.min[0] - GEOMETRY_EPS_M
                && f.max.x <= room.max[0] + GEOMETRY_EPS_M
                && f.min.y >= room.min[1] - GEOMETRY_EPS_M
                && f.max.y <= room.max[1] + GEOMETRY_EPS_M
                && f.min.z >= -GEOMETRY_EPS_M
                && f.max.z <= room.height_m + GEOMETRY_EPS_M;
            if !inside {
                return Err(Error::InvalidFurniture {
                    idx,
                    reason: "must lie inside its room",
                });
            }
        }
        Ok(())
    }

    /// Checks that `p` is a usable position: finite, inside a room, and not within `clearance_m`
    /// of a wall, floor or ceiling. Returns the room's index.
    ///
    /// # Errors
    /// [`Error::NonFinitePosition`], [`Error::PositionInWall`] (within the clearance of a wall),
    /// [`Error::PositionOutside`].
    pub fn locate(&self, what: &'static str, p: Vec3, clearance_m: f64) -> Result<usize> {
        if !p.is_finite() {
            return Err(Error::NonFinitePosition {
                what,
                position: p.to_string(),
            });
        }
        if let Some(i) = self.rooms.iter().position(|r| r.contains(p, clearance_m)) {
            return Ok(i);
        }
        if self
            .rooms
            .iter()
            .any(|r| r.contains(p, -clearance_m.max(0.0) - GEOMETRY_EPS_M))
        {
            return Err(Error::PositionInWall {
                what,
                position: p.to_string(),
                clearance_m,
            });
        }
        Err(Error::PositionOutside {
            what,
            position: p.to_string(),
        })
    }
}

#[cfg(feature = "serde")]
impl FloorPlan {
    /// Parses and validates a plan from JSON.
    ///
    /// # Errors
    /// [`Error::PlanJson`] for malformed JSON, and every error of [`FloorPlan::validate`].
    pub fn from_json(text: &str) -> Result<Self> {
        let plan: Self = serde_json::from_str(text).map_err(|e| Error::PlanJson {
            reason: e.to_string(),
        })?;
        plan.validate()?;
        Ok(plan)
    }

    /// The plan as pretty-printed JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a floor plan always serialises")
    }
}
