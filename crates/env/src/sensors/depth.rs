//! Depth images by ray casting walls, door lintels, floors, ceilings and furniture.

use avn_core::Vec3;
use avn_core::geometry::WallAxis;

use crate::scene::{Heading, NodeHandle, Scene};
use crate::{Error, Result};

/// Settings of the depth camera; the defaults are habitat's (`docs/reference/soundspaces.md` §3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DepthConfig {
    /// Image width and height in pixels (square images).
    pub size: usize,
    /// Horizontal (and vertical) field of view, degrees.
    pub hfov_deg: f64,
    /// Camera height above the floor, metres.
    pub camera_height_m: f64,
    /// Depths are clipped here and divided by it, metres.
    pub max_depth_m: f64,
}

impl Default for DepthConfig {
    fn default() -> Self {
        Self {
            size: 128,
            hfov_deg: 90.0,
            camera_height_m: 1.25,
            max_depth_m: 10.0,
        }
    }
}

impl DepthConfig {
    /// The 64 × 64 preset (the CPU preset of the models).
    pub fn small() -> Self {
        Self {
            size: 64,
            ..Self::default()
        }
    }

    /// Validates the settings.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] for a zero size, a field of view outside (0, 180) degrees or a
    /// non-positive height or range.
    pub fn build(&self) -> Result<DepthCamera> {
        if self.size == 0 {
            return Err(Error::InvalidConfig {
                name: "depth size",
                value: "0".into(),
                reason: "must be positive",
            });
        }
        if !(self.hfov_deg > 0.0 && self.hfov_deg < 180.0) {
            return Err(Error::InvalidConfig {
                name: "hfov_deg",
                value: self.hfov_deg.to_string(),
                reason: "must be in (0, 180)",
            });
        }
        if !(self.camera_height_m > 0.0 && self.max_depth_m > 0.0) {
            return Err(Error::InvalidConfig {
                name: "camera_height_m / max_depth_m",
                value: format!("{} / {}", self.camera_height_m, self.max_depth_m),
                reason: "must be positive",
            });
        }
        Ok(DepthCamera { config: *self })
    }
}

/// A planar-depth pinhole camera.
///
/// # Conventions
/// Row 0 is the top of the image, column 0 the left. A pixel holds the depth along the
/// optical axis (planar depth, as habitat's depth sensor), clipped to `max_depth_m` and divided
/// by it, so values are in `[0, 1]`.
#[derive(Clone, Copy, Debug)]
pub struct DepthCamera {
    config: DepthConfig,
}

/// Entry and exit parameters of a ray through an axis-aligned box (slab method), if it hits.
fn slab(o: Vec3, d: Vec3, min: Vec3, max: Vec3) -> Option<(f64, f64, usize)> {
    let (mut t0, mut t1, mut exit_axis) = (f64::NEG_INFINITY, f64::INFINITY, 0);
    for (axis, (oa, da, lo, hi)) in [
        (o.x, d.x, min.x, max.x),
        (o.y, d.y, min.y, max.y),
        (o.z, d.z, min.z, max.z),
    ]
    .into_iter()
    .enumerate()
    {
        if da.abs() < 1e-12 {
            if oa < lo || oa > hi {
                return None;
            }
            continue;
        }
        let (a, b) = ((lo - oa) / da, (hi - oa) / da);
        let (near, far) = if a < b { (a, b) } else { (b, a) };
        t0 = t0.max(near);
        if far < t1 {
            t1 = far;
            exit_axis = axis;
        }
    }
    (t1 >= t0).then_some((t0, t1, exit_axis))
}

impl DepthCamera {
    /// The settings.
    pub fn config(&self) -> &DepthConfig {
        &self.config
    }

    /// The depth image at `node` facing `heading`: `size × size` values, row-major.
    ///
    /// # Errors
    /// [`Error::NoGeometry`] for a scene without a floor plan (read from data).
    pub fn render(&self, scene: &Scene, node: NodeHandle, heading: Heading) -> Result<Vec<f32>> {
        let max = self.config.max_depth_m;
        Ok(self
            .cast(scene, node, heading)?
            .iter()
            .map(|h| (h.t.min(max) / max) as f32)
            .collect())
    }

    /// A flat-shaded colour image at `node` facing `heading`: `size × size × 3` bytes, row-major,
    /// RGB. Each material has a base colour ([`material_colour`]); walls facing x, walls facing
    /// y, floors and ceilings are shaded differently, furniture gets one colour per piece, and
    /// nothing within range is black.
    ///
    /// # Errors
    /// [`Error::NoGeometry`] for a scene without a floor plan (read from data).
    pub fn render_rgb(&self, scene: &Scene, node: NodeHandle, heading: Heading) -> Result<Vec<u8>> {
        let plan = scene.require_plan("a colour camera")?;
        let mut out = Vec::with_capacity(self.config.size * self.config.size * 3);
        for hit in self.cast(scene, node, heading)? {
            let (base, shade) = match hit.surface {
                Surface::Nothing => ([0, 0, 0], 1.0),
                Surface::Furniture(i) => {
                    ([[150, 90, 60], [90, 110, 150], [120, 140, 80]][i % 3], 1.0)
                }
                Surface::Wall(room, axis) => (
                    material_colour(&plan.rooms[room].wall),
                    if axis == 0 { 0.85 } else { 0.7 },
                ),
                Surface::Floor(room) => (material_colour(&plan.rooms[room].floor), 0.9),
                Surface::Ceiling(room) => (material_colour(&plan.rooms[room].ceiling), 1.0),
            };
            out.extend(base.map(|c: u8| (f64::from(c) * shade) as u8));
        }
        Ok(out)
    }

    /// One ray per pixel: the planar depth and what it hit.
    fn cast(&self, scene: &Scene, node: NodeHandle, heading: Heading) -> Result<Vec<Hit>> {
        let c = &self.config;
        let plan = scene.require_plan("a depth camera")?;
        let g = scene.graph();
        let p = g.node(node).position;
        let origin = Vec3::new(p.x, p.y, c.camera_height_m);
        let h = heading.degrees().to_radians();
        let (fwd, right, up) = (
            Vec3::new(h.sin(), h.cos(), 0.0),
            Vec3::new(h.cos(), -h.sin(), 0.0),
            Vec3::new(0.0, 0.0, 1.0),
        );
        let tan = (c.hfov_deg.to_radians() / 2.0).tan();
        let doors: Vec<_> = (0..plan.doors.len())
            .filter_map(|i| {
                plan.door_geometry(i)
                    .ok()
                    .map(|geo| (geo, plan.doors[i].rooms))
            })
            .collect();
        let start_room = g.node(node).room;
        let n = c.size;
        let mut out = Vec::with_capacity(n * n);
        for row in 0..n {
            let y = (1.0 - 2.0 * (row as f64 + 0.5) / n as f64) * tan;
            for col in 0..n {
                let x = (2.0 * (col as f64 + 0.5) / n as f64 - 1.0) * tan;
                // Planar depth: the ray's forward component is 1, so the ray parameter is depth.
                let d = fwd + right * x + up * y;
                let mut hit = Hit {
                    t: c.max_depth_m,
                    surface: Surface::Nothing,
                };
                for (i, f) in plan.furniture.iter().enumerate() {
                    if let Some((t0, _, _)) = slab(origin, d, f.min, f.max)
                        && t0 > 0.0
                        && t0 < hit.t
                    {
                        hit = Hit {
                            t: t0,
                            surface: Surface::Furniture(i),
                        };
                    }
                }
                // Walk through rooms while the ray leaves through a door opening.
                let mut room = start_room;
                for _ in 0..16 {
                    let r = &plan.rooms[room];
                    let Some((_, t_exit, axis)) = slab(
                        origin,
                        d,
                        Vec3::new(r.min[0], r.min[1], 0.0),
                        Vec3::new(r.max[0], r.max[1], r.height_m),
                    ) else {
                        break;
                    };
                    if t_exit >= hit.t {
                        break;
                    }
                    let q = origin + d * t_exit;
                    let through = (axis < 2).then(|| {
                        doors.iter().find(|(geo, rooms)| {
                            let on_axis = (axis == 0) == (geo.axis == WallAxis::X);
                            rooms.contains(&room) && on_axis && geo.contains(q, 0.0)
                        })
                    });
                    match through.flatten() {
                        Some((_, rooms)) => {
                            room = if rooms[0] == room { rooms[1] } else { rooms[0] }
                        }
                        None => {
                            let surface = match axis {
                                2 if d.z > 0.0 => Surface::Ceiling(room),
                                2 => Surface::Floor(room),
                                a => Surface::Wall(room, a),
                            };
                            hit = Hit { t: t_exit, surface };
                            break;
                        }
                    }
                }
                out.push(hit);
            }
        }
        Ok(out)
    }
}

/// What a ray hit.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Surface {
    Nothing,
    Furniture(usize),
    /// A wall of a room, perpendicular to axis 0 (x) or 1 (y).
    Wall(usize, usize),
    Floor(usize),
    Ceiling(usize),
}

#[derive(Clone, Copy, Debug)]
struct Hit {
    t: f64,
    surface: Surface,
}

/// The base colour of a material in [`DepthCamera::render_rgb`] (unknown names are grey).
pub fn material_colour(name: &str) -> [u8; 3] {
    match name {
        "plaster" => [225, 220, 210],
        "gypsum_board" => [210, 210, 200],
        "brick_painted" => [190, 120, 100],
        "concrete" => [160, 160, 160],
        "wood_floor" => [170, 120, 70],
        "carpet" => [120, 60, 60],
        "linoleum" => [180, 190, 150],
        "tile" => [200, 215, 225],
        "glass_window" => [170, 200, 230],
        "acoustic_tile" => [240, 240, 235],
        "curtain" => [110, 90, 140],
        "wood_panel" => [150, 100, 60],
        _ => [128, 128, 128],
    }
}
