//! Polygon geometry in the normalized plane: inside test, distance to the boundary, and the
//! radius of the largest inscribed circle (the polygon's "radius" for its soft edge).

use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// Squared distance from `p` to the segment `a`–`b`.
#[inline]
fn segment_distance2(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let ab = [b[0] - a[0], b[1] - a[1]];
    let ap = [p[0] - a[0], p[1] - a[1]];
    let len2 = ab[0] * ab[0] + ab[1] * ab[1];
    let t = if len2 > 0.0 {
        ((ap[0] * ab[0] + ap[1] * ab[1]) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (x, y) = (ap[0] - t * ab[0], ap[1] - t * ab[1]);
    x * x + y * y
}

/// Signed distance from `p` to the boundary of the closed polygon `points`: positive inside,
/// negative outside, by the even-odd rule (so a self-intersecting polygon has holes where it
/// overlaps itself, as a vector-graphics fill would draw it). 0 for fewer than two points.
pub(super) fn signed_distance(points: &[[f64; 2]], p: [f64; 2]) -> f64 {
    let Some(&last) = points.last() else {
        return f64::NEG_INFINITY;
    };
    // Squared, so that one square root serves all edges.
    let mut distance2 = f64::INFINITY;
    let mut inside = false;
    let mut a = last;
    for &b in points {
        distance2 = distance2.min(segment_distance2(p, a, b));
        // Crossing test with the half-open rule on the gradient axis, so a ray through a vertex
        // is counted once.
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x_cross = a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1]);
            if p[0] < x_cross {
                inside = !inside;
            }
        }
        a = b;
    }
    let distance = distance2.sqrt();
    if inside { distance } else { -distance }
}

/// A square cell of the inscribed-circle search.
struct Cell {
    center: [f64; 2],
    half_size: f64,
    /// Signed distance at the centre.
    distance: f64,
    /// The best distance any point of the cell can have: centre distance plus half-diagonal.
    potential: f64,
}

impl Cell {
    fn new(points: &[[f64; 2]], center: [f64; 2], half_size: f64) -> Self {
        let distance = signed_distance(points, center);
        Self {
            center,
            half_size,
            distance,
            potential: distance + half_size * std::f64::consts::SQRT_2,
        }
    }
}

impl PartialEq for Cell {
    fn eq(&self, other: &Self) -> bool {
        self.potential.total_cmp(&other.potential) == Ordering::Equal
    }
}

impl Eq for Cell {}

impl PartialOrd for Cell {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Cell {
    fn cmp(&self, other: &Self) -> Ordering {
        self.potential.total_cmp(&other.potential)
    }
}

/// Relative precision of the inscribed radius: the search stops when no cell can beat the best
/// radius found by more than this fraction of it.
const INRADIUS_RELATIVE_PRECISION: f64 = 1e-3;

/// Cells examined at most, so degenerate (zero-area, sliver) polygons cannot make the search
/// run away; ordinary polygons need a few hundred.
const INRADIUS_MAX_CELLS: usize = 20_000;

/// The radius of the largest circle inside the polygon (its pole of inaccessibility), found by
/// Mapbox's *polylabel* search: the bounding box is covered by square cells, the cell with the
/// highest possible distance (centre distance + half-diagonal) is split into four until no cell
/// can improve the best centre distance by more than 0.1 % of it. The result is a lower bound
/// within 0.1 % of the true inradius (or the best found after 20 000 cells); 0 for polygons
/// without interior.
pub(super) fn inradius(points: &[[f64; 2]]) -> f64 {
    if points.len() < 3 {
        return 0.0;
    }
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for p in points {
        for axis in 0..2 {
            lo[axis] = lo[axis].min(p[axis]);
            hi[axis] = hi[axis].max(p[axis]);
        }
    }
    let size = [hi[0] - lo[0], hi[1] - lo[1]];
    let cell_size = size[0].min(size[1]);
    if !(cell_size > 0.0 && cell_size.is_finite()) {
        return 0.0;
    }
    let half = cell_size / 2.0;
    let mut heap = BinaryHeap::new();
    let mut y = lo[1];
    while y < hi[1] {
        let mut x = lo[0];
        while x < hi[0] {
            heap.push(Cell::new(points, [x + half, y + half], half));
            x += cell_size;
        }
        y += cell_size;
    }
    // Seed with the bounding-box centre so that convex shapes start close to the answer.
    let mut best = signed_distance(points, [lo[0] + size[0] / 2.0, lo[1] + size[1] / 2.0]).max(0.0);
    let mut examined = heap.len();
    while let Some(cell) = heap.pop() {
        best = best.max(cell.distance);
        // The heap is ordered by potential: once the best candidate cannot improve enough,
        // none can.
        let precision = (best * INRADIUS_RELATIVE_PRECISION).max(cell_size * 1e-9);
        if cell.potential - best <= precision || examined >= INRADIUS_MAX_CELLS {
            break;
        }
        let h = cell.half_size / 2.0;
        for (dx, dy) in [(-h, -h), (h, -h), (-h, h), (h, h)] {
            let child = Cell::new(points, [cell.center[0] + dx, cell.center[1] + dy], h);
            best = best.max(child.distance);
            if child.potential > best {
                heap.push(child);
            }
        }
        examined += 4;
    }
    best.max(0.0)
}
