//! Geometry of homes: floor plans of rectangular rooms, doors, furniture, materials.
//!
//! Coordinates are metres, x and y horizontal, z up with 0 at the floor.

mod floor_plan;
mod material;
mod vec3;

pub use floor_plan::{Door, DoorGeometry, FloorPlan, Furniture, GEOMETRY_EPS_M, Room, WallAxis};
pub use material::{
    Bands, MATERIALS, OCTAVE_BANDS_HZ, WALL_TYPES, builtin_material, builtin_wall_type,
};
pub use vec3::Vec3;

#[cfg(test)]
mod tests;
