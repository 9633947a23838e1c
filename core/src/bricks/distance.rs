//! The chessboard (L∞) distance, in bricks, from every brick to the nearest occupied one, capped
//! at [`MAX_DISTANCE`]: a brick at distance d > 0 is the centre of a (2d − 1)³ cube of empty
//! bricks, which a ray can cross in one leap. Two raster passes with the 26-neighbour unit mask
//! (Rosenfeld & Pfaltz's sequential transform, exact for the chessboard metric); bricks outside
//! the grid count as empty.

/// The largest distance stored (it fits the renderer's `r8uint` texture).
pub const MAX_DISTANCE: u8 = u8::MAX;

/// The distance of every brick of a grid of `counts` (x fastest) to the nearest `occupied`
/// one: 0 for an occupied brick, [`MAX_DISTANCE`] when none is nearer.
///
/// # Panics
/// If `occupied` does not hold `counts` flags.
pub fn chessboard(occupied: &[bool], counts: [usize; 3]) -> Vec<u8> {
    let [nx, ny, nz] = counts;
    assert_eq!(occupied.len(), nx * ny * nz, "flags of {counts:?}");
    let mut d: Vec<u8> = occupied
        .iter()
        .map(|&o| if o { 0 } else { MAX_DISTANCE })
        .collect();
    let index = |x: usize, y: usize, z: usize| (z * ny + y) * nx + x;
    // The 13 neighbours before a brick in raster order (x fastest), as offsets.
    let mut before = Vec::with_capacity(13);
    for dz in -1i64..=1 {
        for dy in -1i64..=1 {
            for dx in -1i64..=1 {
                if (dz, dy, dx) < (0, 0, 0) {
                    before.push([dx, dy, dz]);
                }
            }
        }
    }
    let relax = |d: &mut Vec<u8>, x: usize, y: usize, z: usize, sign: i64| {
        let here = index(x, y, z);
        if d[here] == 0 {
            return;
        }
        let mut best = d[here];
        for [dx, dy, dz] in &before {
            let (qx, qy, qz) = (
                x as i64 + sign * dx,
                y as i64 + sign * dy,
                z as i64 + sign * dz,
            );
            if qx < 0 || qy < 0 || qz < 0 || qx >= nx as i64 || qy >= ny as i64 || qz >= nz as i64 {
                continue;
            }
            let q = d[index(qx as usize, qy as usize, qz as usize)];
            best = best.min(q.saturating_add(1));
        }
        d[here] = best;
    };
    for z in 0..nz {
        for y in 0..ny {
            for x in 0..nx {
                relax(&mut d, x, y, z, 1);
            }
        }
    }
    for z in (0..nz).rev() {
        for y in (0..ny).rev() {
            for x in (0..nx).rev() {
                relax(&mut d, x, y, z, -1);
            }
        }
    }
    d
}
