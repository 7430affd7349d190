//! How sound from a source reaches the receiver's room: directly, through door openings
//! (diffracted around their edges), and through walls (transmission loss).

use avn_core::geometry::{DoorGeometry, OCTAVE_BANDS_HZ, WallAxis};
use avn_core::{FloorPlan, Vec3};

use crate::Result;

/// A source as seen from inside the receiver's room: the real source (when it is in that room),
/// or the point where sound enters the room (a door opening, a wall), carrying the path length
/// before that point and the losses on the way.
#[derive(Clone, Debug)]
pub(super) struct PathSource {
    /// Where the sound (re-)radiates from, in plan coordinates.
    pub(super) position: Vec3,
    /// Path length before `position`, metres (0 for the real source).
    pub(super) pre_len_m: f64,
    /// Amplitude factor per band for the losses on the way (1 for the real source).
    pub(super) gain: [f64; 6],
    /// The receiver-room surface the sound enters through (index as in
    /// `image_source::SurfaceBetas`); it does not reflect this source's sound back.
    pub(super) open_surface: Option<usize>,
}

/// Attenuation (dB per band) of the diffraction around an edge with path detour `delta_m`, by
/// Maekawa's chart as fitted by `10·log10(3 + 20 N)`, `N = 2δ/λ` (Z. Maekawa, "Noise reduction
/// by screens", Applied Acoustics 1, 1968).
fn edge_loss_db(delta_m: f64, c: f64) -> [f64; 6] {
    OCTAVE_BANDS_HZ.map(|f| 10.0 * (3.0 + 20.0 * 2.0 * delta_m.max(0.0) * f / c).log10())
}

fn surface_of(plan: &FloorPlan, room: usize, axis: WallAxis, at: f64) -> Option<usize> {
    let r = &plan.rooms[room];
    let near = |a: f64, b: f64| (a - b).abs() < 1e-6;
    match axis {
        WallAxis::X if near(at, r.min[0]) => Some(0),
        WallAxis::X if near(at, r.max[0]) => Some(1),
        WallAxis::Y if near(at, r.min[1]) => Some(2),
        WallAxis::Y if near(at, r.max[1]) => Some(3),
        _ => None,
    }
}

/// The path sources for a source in room `rs` and a receiver in room `rr`.
pub(super) fn path_sources(
    plan: &FloorPlan,
    rs: usize,
    rr: usize,
    src: Vec3,
    rcv: Vec3,
    c: f64,
) -> Result<Vec<PathSource>> {
    if rs == rr {
        return Ok(vec![PathSource {
            position: src,
            pre_len_m: 0.0,
            gain: [1.0; 6],
            open_surface: None,
        }]);
    }
    let doors: Vec<DoorGeometry> = (0..plan.doors.len())
        .map(|i| plan.door_geometry(i))
        .collect::<avn_core::Result<_>>()?;
    let mut out = Vec::new();
    if let Some(chain) = door_chain(plan, &doors, rs, rr, src, rcv) {
        out.push(through_doors(plan, &doors, &chain, rr, src, rcv, c));
    }
    if let Some(t) = through_walls(plan, &doors, rr, src, rcv)? {
        out.push(t);
    }
    Ok(out)
}

/// The sequence of doors from room `rs` to room `rr` with the shortest path between door
/// centres (Dijkstra over doors), if the rooms are connected.
fn door_chain(
    plan: &FloorPlan,
    doors: &[DoorGeometry],
    rs: usize,
    rr: usize,
    src: Vec3,
    rcv: Vec3,
) -> Option<Vec<usize>> {
    let centre = |i: usize| {
        let d = &plan.doors[i];
        Vec3::new(d.center[0], d.center[1], doors[i].height_m / 2.0)
    };
    let n = plan.doors.len();
    let (mut dist, mut prev) = (vec![f64::INFINITY; n], vec![None; n]);
    let mut done = vec![false; n];
    for (i, d) in dist.iter_mut().enumerate() {
        if plan.doors[i].rooms.contains(&rs) {
            *d = src.distance(centre(i));
        }
    }
    let mut best_end: Option<(f64, usize)> = None;
    while let Some(u) = (0..n)
        .filter(|&i| !done[i] && dist[i].is_finite())
        .min_by(|&a, &b| dist[a].total_cmp(&dist[b]))
    {
        done[u] = true;
        if plan.doors[u].rooms.contains(&rr) {
            let total = dist[u] + centre(u).distance(rcv);
            if best_end.is_none_or(|(d, _)| total < d) {
                best_end = Some((total, u));
            }
        }
        for v in 0..n {
            let shares = plan.doors[u]
                .rooms
                .iter()
                .any(|r| plan.doors[v].rooms.contains(r));
            if !done[v] && v != u && shares {
                let d = dist[u] + centre(u).distance(centre(v));
                if d < dist[v] {
                    dist[v] = d;
                    prev[v] = Some(u);
                }
            }
        }
    }
    let (_, mut last) = best_end?;
    let mut chain = vec![last];
    while let Some(p) = prev[last] {
        chain.push(p);
        last = p;
    }
    chain.reverse();
    Some(chain)
}

fn through_doors(
    plan: &FloorPlan,
    doors: &[DoorGeometry],
    chain: &[usize],
    rr: usize,
    src: Vec3,
    rcv: Vec3,
    c: f64,
) -> PathSource {
    let mut points: Vec<Vec3> = chain
        .iter()
        .map(|&i| doors[i].shortest_crossing(src, rcv))
        .collect();
    // The points before and after crossing `k`.
    let around = |points: &[Vec3], k: usize| {
        let p = if k == 0 { src } else { points[k - 1] };
        let q = if k + 1 == points.len() {
            rcv
        } else {
            points[k + 1]
        };
        (p, q)
    };
    // Refine each crossing given its neighbours; the chain's path length only decreases.
    for _ in 0..4 {
        for k in 0..points.len() {
            let (p, q) = around(&points, k);
            points[k] = doors[chain[k]].shortest_crossing(p, q);
        }
    }
    let mut gain = [1.0; 6];
    let mut pre = 0.0;
    for k in 0..points.len() {
        let (p, q) = around(&points, k);
        pre += p.distance(points[k]);
        if !doors[chain[k]].is_interior(points[k]) {
            let delta = p.distance(points[k]) + points[k].distance(q) - p.distance(q);
            for (g, l) in gain.iter_mut().zip(edge_loss_db(delta, c)) {
                *g *= 10_f64.powf(-l / 20.0);
            }
        }
    }
    let last = *chain.last().expect("a chain has a door");
    PathSource {
        position: points[points.len() - 1],
        pre_len_m: pre,
        gain,
        open_surface: surface_of(plan, rr, doors[last].axis, doors[last].at),
    }
}

/// The sound transmitted straight through the walls between source and receiver, if the
/// segment crosses at least one wall (door openings are not walls).
fn through_walls(
    plan: &FloorPlan,
    doors: &[DoorGeometry],
    rr: usize,
    src: Vec3,
    rcv: Vec3,
) -> Result<Option<PathSource>> {
    let (_, tl) = plan.wall()?;
    let mut crossings: Vec<(f64, WallAxis, f64)> = Vec::new();
    let d = rcv - src;
    for r in &plan.rooms {
        for (axis, at, lo, hi) in [
            (WallAxis::X, r.min[0], r.min[1], r.max[1]),
            (WallAxis::X, r.max[0], r.min[1], r.max[1]),
            (WallAxis::Y, r.min[1], r.min[0], r.max[0]),
            (WallAxis::Y, r.max[1], r.min[0], r.max[0]),
        ] {
            let (s0, ds, u0, du) = match axis {
                WallAxis::X => (src.x, d.x, src.y, d.y),
                WallAxis::Y => (src.y, d.y, src.x, d.x),
            };
            if ds.abs() < 1e-12 {
                continue;
            }
            let t = (at - s0) / ds;
            let u = u0 + t * du;
            if t > 0.0
                && t < 1.0
                && u >= lo
                && u <= hi
                && !crossings.iter().any(|&(t2, a2, at2)| {
                    (t - t2).abs() < 1e-9 && a2 == axis && (at - at2).abs() < 1e-9
                })
            {
                crossings.push((t, axis, at));
            }
        }
    }
    let walls: Vec<(f64, WallAxis, f64)> = crossings
        .into_iter()
        .filter(|&(t, axis, at)| {
            let p = src + d * t;
            !doors
                .iter()
                .any(|g| g.axis == axis && (g.at - at).abs() < 1e-9 && g.contains(p, 0.0))
        })
        .collect();
    let Some(&(t_last, axis, at)) = walls.iter().max_by(|a, b| a.0.total_cmp(&b.0)) else {
        return Ok(None);
    };
    let n = walls.len() as f64;
    let gain = tl.map(|l| 10_f64.powf(-n * l / 20.0));
    let entry = src + d * t_last;
    Ok(Some(PathSource {
        position: entry,
        pre_len_m: src.distance(entry),
        gain,
        open_surface: surface_of(plan, rr, axis, at),
    }))
}
