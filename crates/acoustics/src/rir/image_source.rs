//! The image-source method for a box room (Allen and Berkley 1979).

use avn_core::Vec3;

/// Reflection amplitude per band for the six surfaces, in the order x = 0, x = Lx, y = 0,
/// y = Ly, z = 0 (floor), z = Lz (ceiling); `β = √(1 − α)` of the energy absorption `α`.
pub(super) type SurfaceBetas = [[f64; 6]; 6];

/// One image: its position and per-band reflection product.
pub(super) struct Image {
    pub(super) position: Vec3,
    pub(super) beta: [f64; 6],
}

/// Calls `emit` for every image of `src` (coordinates relative to the room's corner) up to
/// `max_order` reflections, and returns the distance from `rcv` to the nearest image of order
/// `max_order + 1` (where the image set stops being complete).
///
/// Per axis, image `(n, q)` with `n ∈ ℤ`, `q ∈ {0, 1}` sits at `2nL + (1 − 2q)·s` and has
/// `|n − q|` reflections on the wall at 0 and `|n|` on the wall at `L` (Allen and Berkley,
/// "Image method for efficiently simulating small-room acoustics", JASA 65(4), 1979).
pub(super) fn box_images(
    size: Vec3,
    src: Vec3,
    rcv: Vec3,
    betas: &SurfaceBetas,
    max_order: u32,
    mut emit: impl FnMut(&Image),
) -> f64 {
    let n_max = i64::from(max_order) + 1;
    // Per axis: (coordinate, order on this axis, beta product per band).
    let axis = |len: f64, s: f64, lo: &[f64; 6], hi: &[f64; 6]| {
        let mut out = Vec::new();
        for n in -n_max..=n_max {
            for q in 0..2_i64 {
                let (r_lo, r_hi) = ((n - q).unsigned_abs(), n.unsigned_abs());
                let order = r_lo + r_hi;
                if order > n_max as u64 {
                    continue;
                }
                let coord = 2.0 * n as f64 * len + (1 - 2 * q) as f64 * s;
                let mut b = [1.0; 6];
                for k in 0..6 {
                    b[k] = lo[k].powi(r_lo as i32) * hi[k].powi(r_hi as i32);
                }
                out.push((coord, order as u32, b));
            }
        }
        // Sorted by order, so the loops below can stop at the first image of too high an order.
        out.sort_by_key(|e| e.1);
        out
    };
    let xs = axis(size.x, src.x, &betas[0], &betas[1]);
    let ys = axis(size.y, src.y, &betas[2], &betas[3]);
    let zs = axis(size.z, src.z, &betas[4], &betas[5]);
    let mut next_order_min = f64::INFINITY;
    for &(x, ox, bx) in &xs {
        if ox > max_order + 1 {
            break;
        }
        for &(y, oy, by) in &ys {
            if ox + oy > max_order + 1 {
                break;
            }
            for &(z, oz, bz) in &zs {
                let order = ox + oy + oz;
                if order > max_order + 1 {
                    break;
                }
                let position = Vec3::new(x, y, z);
                if order == max_order + 1 {
                    next_order_min = next_order_min.min(position.distance(rcv));
                    continue;
                }
                let mut beta = [0.0; 6];
                for k in 0..6 {
                    beta[k] = bx[k] * by[k] * bz[k];
                }
                emit(&Image { position, beta });
            }
        }
    }
    next_order_min
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_and_first_order_positions() {
        let size = Vec3::new(5.0, 4.0, 3.0);
        let src = Vec3::new(1.0, 1.5, 1.2);
        let betas = [[0.5; 6]; 6];
        for order in 0..5_u32 {
            let mut n = 0;
            box_images(size, src, src, &betas, order, |_| n += 1);
            // 1 + Σ_{k=1..N} (4k² + 2) images of order ≤ N in a box.
            let want = 1 + (1..=order).map(|k| 4 * k * k + 2).sum::<u32>();
            assert_eq!(n, want, "order {order}");
        }
        let mut first = Vec::new();
        box_images(size, src, src, &betas, 1, |im| {
            first.push((im.position, im.beta[0]))
        });
        for p in [
            Vec3::new(-1.0, 1.5, 1.2),
            Vec3::new(9.0, 1.5, 1.2),
            Vec3::new(1.0, -1.5, 1.2),
            Vec3::new(1.0, 6.5, 1.2),
            Vec3::new(1.0, 1.5, -1.2),
            Vec3::new(1.0, 1.5, 4.8),
        ] {
            assert!(
                first
                    .iter()
                    .any(|(q, b)| q.distance(p) < 1e-12 && (*b - 0.5).abs() < 1e-12),
                "missing image {p}"
            );
        }
        assert!(
            first
                .iter()
                .any(|(q, b)| q.distance(src) < 1e-12 && *b == 1.0)
        );
    }
}
