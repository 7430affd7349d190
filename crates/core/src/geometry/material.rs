//! Surface materials (octave-band absorption) and wall types (transmission loss).

/// Centre frequencies of the six octave bands used throughout, in hertz.
pub const OCTAVE_BANDS_HZ: [f64; 6] = [125.0, 250.0, 500.0, 1_000.0, 2_000.0, 4_000.0];

/// One value per octave band of [`OCTAVE_BANDS_HZ`].
pub type Bands = [f64; 6];

/// Built-in materials: random-incidence energy absorption coefficients per octave band.
///
/// Typical published values, as tabulated in F. A. Everest and K. C. Pohlmann, *Master Handbook
/// of Acoustics* (5th ed., 2009), appendix, and L. L. Beranek, *Acoustics* (1954), tables of
/// absorption coefficients.
pub const MATERIALS: &[(&str, Bands)] = &[
    ("plaster", [0.013, 0.015, 0.02, 0.03, 0.04, 0.05]),
    ("gypsum_board", [0.29, 0.10, 0.05, 0.04, 0.07, 0.09]),
    ("brick_painted", [0.01, 0.01, 0.02, 0.02, 0.02, 0.03]),
    ("concrete", [0.01, 0.01, 0.015, 0.02, 0.02, 0.02]),
    ("wood_floor", [0.15, 0.11, 0.10, 0.07, 0.06, 0.07]),
    ("carpet", [0.02, 0.06, 0.14, 0.37, 0.60, 0.65]),
    ("linoleum", [0.02, 0.03, 0.03, 0.03, 0.03, 0.02]),
    ("tile", [0.01, 0.01, 0.01, 0.01, 0.02, 0.02]),
    ("glass_window", [0.35, 0.25, 0.18, 0.12, 0.07, 0.04]),
    ("acoustic_tile", [0.70, 0.66, 0.72, 0.92, 0.88, 0.75]),
    ("curtain", [0.07, 0.31, 0.49, 0.75, 0.70, 0.60]),
    ("wood_panel", [0.28, 0.22, 0.17, 0.09, 0.10, 0.11]),
];

/// Built-in wall types: `(name, thickness in metres, transmission loss in dB per band)`.
///
/// Typical laboratory values of sound transmission loss for a single-stud gypsum partition
/// (STC ≈ 38) and a 200 mm masonry wall (STC ≈ 50), as tabulated in M. Long, *Architectural
/// Acoustics* (2006), ch. 9.
pub const WALL_TYPES: &[(&str, f64, Bands)] = &[
    ("stud", 0.12, [18.0, 28.0, 36.0, 42.0, 46.0, 40.0]),
    ("masonry", 0.20, [35.0, 40.0, 45.0, 52.0, 58.0, 62.0]),
];

/// The absorption of a built-in material.
pub fn builtin_material(name: &str) -> Option<Bands> {
    MATERIALS.iter().find(|(n, _)| *n == name).map(|(_, a)| *a)
}

/// The thickness (m) and transmission loss (dB per band) of a built-in wall type.
pub fn builtin_wall_type(name: &str) -> Option<(f64, Bands)> {
    WALL_TYPES
        .iter()
        .find(|(n, ..)| *n == name)
        .map(|(_, t, tl)| (*t, *tl))
}
