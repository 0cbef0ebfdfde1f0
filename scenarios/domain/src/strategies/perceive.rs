//! The depth observation: objects found in a top-down depth image by segmentation, without
//! the renderer's per-pixel body labels (those are ground truth, for tests only).
//!
//! A robot knows which object type it is picking, so the perception gets an `ObjectHint`
//! computed from the catalogue shape: its size, top height and silhouette area (the
//! footprint) at its natural rest (`objects::geometry::natural_rest`), and, over 128 sampled
//! orientations, its largest silhouette, its largest width, and how its top rises above its
//! centre as its silhouette grows when tilted (a least-squares slope; for a box the two grow
//! in proportion exactly). Everything else comes from the image:
//!
//! 1. **Height map.** Every pixel with a return is unprojected to a world point. Points over
//!    the bin's inner floor, shrunk by `WALL_MARGIN` (which drops the walls' inner faces), fall
//!    into a square grid in the floor plane whose cell is 1.05 pixel footprints on the floor
//!    (3.3 mm with the default camera), so no cell of an object is left empty. A cell keeps how
//!    many points fell in it, how many lie above the floor margin (z = 0 is the floor of both
//!    bins; the margin is four noise deviations plus a millimetre, at most 30% of the object's
//!    height), and the highest of those. Its weight is that share: a cell half covered by an
//!    object counts half, so areas and centroids are those of the orthographic silhouette, not
//!    of the perspective image (side faces seen obliquely add nothing).
//! 2. **Regions.** Object cells are joined to their 8 neighbours when their heights differ by
//!    less than the jump threshold: 12% of the object's height, at least four noise
//!    deviations, and at least 1.5 cells of the steepest slope of its top at rest (a standing
//!    cone's flank is steep everywhere). A step down to a lower layer or to the floor
//!    separates. Within what is joined a persistence watershed splits at valleys: cells are
//!    visited from the highest down; a cell with no visited joined neighbour starts a region
//!    at its height (its peak); a cell touching several regions joins the one with the
//!    highest peak, and each other one merges into it when its peak stands less than the dip
//!    threshold (25% of the object's height, at least four noise deviations) above this cell.
//!    Noise on a flat top merges; the valley between two touching spheres does not.
//! 3. **Splits.** Flat tops of touching objects in one layer show neither a step nor a
//!    valley. A region that covers more than `SPLIT_AREA` footprints and cannot be one object
//!    (larger than 1.1 of the largest silhouette or wider than 1.05 of the largest width) is
//!    split by weighted k-means on (x, y, 2 height) into k = round(area / footprint) parts,
//!    seeded deterministically (the cell farthest from the centroid, then each next seed the
//!    cell farthest from the seeds so far), at most 30 Lloyd iterations. A tilted object in a
//!    pile shows more than a footprint, so while two parts together could be one object the
//!    narrowest such pair merges, and k-means runs again with the parts that are left.
//!    Regions and parts under `MIN_AREA` footprints are dropped: noise, slivers of objects
//!    mostly hidden under others.
//! 4. **Estimates per part.** Centre in the plane: the weighted centroid of its cells. Top:
//!    the 90th percentile of its cells' heights less one noise deviation (a cell keeps the
//!    highest of its points, which noise lifts; a pointed top is underestimated by a few
//!    millimetres). Centre height: the top less the
//!    hint's top at rest, less the tilt slope times the silhouette's excess over the
//!    footprint (beyond a 5% dead band), never below its height at rest on the floor. Yaw:
//!    the principal axis of the cells' second moments when clearly elongated (eigenvalue
//!    ratio above 1.5), otherwise the turn in [0, 90) degrees, in 3 degree steps, whose
//!    bounding rectangle of the cells is smallest (a square's edges). Extents: the part's
//!    length along and across that axis.
//!
//! The `ObservedObject` of a part: that centre, the rotation yaw about z times the hint's rest
//! rotation, and the half extents of the nominal object at rest turned by the yaw (the
//! planner's swept-volume model wants the object's size, which the robot knows; the measured
//! extents are in `Segment`, for diagnosis).
//!
//! Limits (measured in `tests/perceive.rs` and the README): on a surface the count is exact
//! and centres are within about 2 mm for every catalogue object except the lying cones, whose
//! silhouette centre (reported) lies up to 10 mm from their shape frame's origin towards the
//! base. In a pile, objects mostly hidden under others are not reported, touching objects
//! whose visible parts together could be one tilted object are reported as one, k-means
//! boundaries between touching objects of one layer are straight lines, and centre heights
//! of tilted objects are off by a few millimetres; flat cuboids and the standing cone
//! `cone_s_r` in piles are segmented poorly. The floor is taken to be at z = 0.

use engine::{Quat, ShapeDef, Vec3};
use glam::Vec2;

use super::{Observation, ObservedObject};
use crate::camera::{DepthCamera, DepthImage};
use crate::objects::geometry::{bounds, natural_rest, support};
use crate::params::Word;
use crate::scenes::BinDef;

/// how far inside the bin's inner walls the height map ends [m]
pub const WALL_MARGIN: f32 = 0.002;
/// smallest part reported, as a share of one footprint
pub const MIN_AREA: f32 = 0.5;
/// a region larger than this many footprints is split, unless it could be one tilted object
pub const SPLIT_AREA: f32 = 1.5;
/// weight of height against the plane in the k-means split
const HEIGHT_WEIGHT: f32 = 2.0;
/// silhouette area beyond the footprint, as a share of it, read as no tilt (measurement)
const TILT_DEADBAND: f32 = 0.05;

/// What a strategy observes: the depth camera's image, segmented by `perceive`, or a pose
/// estimator's poses (`observe`).
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq, Hash)]
pub enum ObservationKind {
    Depth,
    #[default]
    Poses,
}

impl Word for ObservationKind {
    const ALL: &'static [ObservationKind] = &[ObservationKind::Depth, ObservationKind::Poses];
    /// "depth" or "poses", as records say
    fn name(self) -> &'static str {
        match self {
            ObservationKind::Depth => "depth",
            ObservationKind::Poses => "poses",
        }
    }
}

/// What the robot knows of the object type it picks: its size at rest, and how its
/// silhouette and height change when it lies tilted (in a pile).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct ObjectHint {
    /// whether its sides are curved (`super::curved_sides`)
    pub rounded: bool,
    /// the shape of its top at that rest (`super::Crown`)
    pub crown: super::Crown,
    /// half extents of the object at its natural rest, turned so x is the longer side in the
    /// plane [m]
    pub half_extents: Vec3,
    /// the rotation of that rest (before any yaw)
    pub rest: Quat,
    /// area of its silhouette seen from above at that rest [m^2]
    pub footprint: f32,
    /// height of its top above its shape frame's origin at rest [m]
    pub top_at_rest: f32,
    /// height of the shape frame's origin above the floor at rest [m]
    pub origin_at_rest: f32,
    /// the largest silhouette over all orientations [m^2]
    pub max_silhouette: f32,
    /// the widest the object is in any direction [m]
    pub max_width: f32,
    /// how much higher its top stands above its origin per footprint of extra silhouette
    /// area, a least-squares line through the rest over sampled orientations [m]
    pub tilt_slope: f32,
    /// the steepest slope of its top surface at rest over the middle 60% of its footprint
    /// box (0 for a flat top, about 1 for a sphere, height over radius for a standing cone)
    pub steepest: f32,
}

/// The steepest slope of a convex shape's top surface at `rotation` over the middle 60% of its
/// silhouette (the silhouette shrunk to 60% about its box centre). The top's height over a
/// point (x, y) is the least, over upward unit normals n, of (h(n) - n_x x - n_y y) / n_z (the
/// lowest supporting plane there), with 256 normals; slopes between neighbours of a 9 x 9 grid
/// over the box, both inside.
fn steepest_top(shape: &ShapeDef, rotation: Quat) -> f32 {
    const NORMALS: usize = 256;
    let normals: [Vec3; NORMALS] = std::array::from_fn(|i| {
        // a Fibonacci cap down to 87 degrees from up
        let z = 1.0 - (i as f32 + 0.5) / NORMALS as f32 * 0.95;
        let r = (1.0 - z * z).sqrt();
        let phi = i as f32 * 2.399_963;
        Vec3::new(r * phi.cos(), r * phi.sin(), z)
    });
    let h: [f32; NORMALS] = std::array::from_fn(|i| support(shape, rotation, normals[i]));
    let (lo, hi) = bounds(shape, rotation);
    let (centre, half) = (0.5 * (lo + hi), 0.5 * (hi - lo));
    let top = |x: f32, y: f32| (0..NORMALS).map(|i| (h[i] - normals[i].x * x - normals[i].y * y) / normals[i].z).fold(f32::INFINITY, f32::min);
    const GRID: usize = 9;
    let at = |i: usize, j: usize| {
        let f = |k: usize| -0.6 + 1.2 * k as f32 / (GRID - 1) as f32;
        Vec2::new(centre.x + f(i) * half.x, centre.y + f(j) * half.y)
    };
    let z: Vec<f32> = (0..GRID * GRID).map(|k| at(k % GRID, k / GRID)).map(|p| top(p.x, p.y)).collect();
    // inside the shrunk silhouette: within 60% of the support in 32 directions of the plane
    let inside = |p: Vec2| {
        (0..32).all(|i| {
            let d = Vec2::from_angle(i as f32 * std::f32::consts::TAU / 32.0);
            (p - centre.truncate()).dot(d) <= 0.6 * (support(shape, rotation, d.extend(0.0)) - centre.truncate().dot(d)) + 1e-6
        })
    };
    let ok: Vec<bool> = (0..GRID * GRID).map(|k| inside(at(k % GRID, k / GRID))).collect();
    let mut steepest = 0f32;
    for j in 0..GRID {
        for i in 0..GRID {
            if !ok[j * GRID + i] {
                continue;
            }
            if i + 1 < GRID && ok[j * GRID + i + 1] {
                steepest = steepest.max((z[j * GRID + i + 1] - z[j * GRID + i]).abs() / (at(i + 1, j).x - at(i, j).x));
            }
            if j + 1 < GRID && ok[(j + 1) * GRID + i] {
                steepest = steepest.max((z[(j + 1) * GRID + i] - z[j * GRID + i]).abs() / (at(i, j + 1).y - at(i, j).y));
            }
        }
    }
    steepest
}

/// Area of a convex shape's projection along `axis` (unit), from its support function: the
/// polygon of support lines in `N` directions of the plane across `axis` [m^2].
fn projected_area<const N: usize>(shape: &ShapeDef, rotation: Quat, axis: Vec3) -> f32 {
    let e1 = axis.any_orthonormal_vector();
    let e2 = axis.cross(e1);
    let dirs: [Vec2; N] = std::array::from_fn(|i| Vec2::from_angle(i as f32 * std::f32::consts::TAU / N as f32));
    let h: [f32; N] = std::array::from_fn(|i| support(shape, rotation, dirs[i].x * e1 + dirs[i].y * e2));
    // the corner where d_i . q = h_i meets d_j . q = h_j
    let vertices: [Vec2; N] = std::array::from_fn(|i| {
        let j = (i + 1) % N;
        let (a, b) = (dirs[i], dirs[j]);
        Vec2::new(h[i] * b.y - h[j] * a.y, a.x * h[j] - b.x * h[i]) / a.perp_dot(b)
    });
    0.5 * (0..N).map(|i| vertices[i].perp_dot(vertices[(i + 1) % N])).sum::<f32>()
}

impl ObjectHint {
    /// The hint of a catalogue shape (`ObjectDef::shape`).
    pub fn of(shape: &ShapeDef) -> ObjectHint {
        let rest = natural_rest(shape);
        let (lo, hi) = bounds(shape, rest.rotation);
        let half = 0.5 * (hi - lo);
        // longer side along x
        let (rotation, half) = if half.x >= half.y {
            (rest.rotation, half)
        } else {
            (Quat::from_rotation_z(std::f32::consts::FRAC_PI_2) * rest.rotation, Vec3::new(half.y, half.x, half.z))
        };
        let footprint = projected_area::<128>(shape, rotation, Vec3::Z);
        let top_at_rest = hi.z;
        // orientations: the world's up in the shape's frame, a Fibonacci sphere of 128
        let n = 128;
        let (mut max_silhouette, mut max_width, mut sxy, mut sxx) = (footprint, 0f32, 0f32, 0f32);
        for i in 0..n {
            let z = 1.0 - (2 * i + 1) as f32 / n as f32;
            let phi = i as f32 * 2.399_963;
            let r = (1.0 - z * z).sqrt();
            let up = Vec3::new(r * phi.cos(), r * phi.sin(), z);
            let area = projected_area::<32>(shape, Quat::IDENTITY, up);
            let top = support(shape, Quat::IDENTITY, up);
            max_silhouette = max_silhouette.max(area);
            max_width = max_width.max(top + support(shape, Quat::IDENTITY, -up));
            let x = area / footprint - 1.0;
            if x > 0.0 {
                sxx += x * x;
                sxy += x * (top - top_at_rest);
            }
        }
        let tilt_slope = if sxx > 0.0 { (sxy / sxx).max(0.0) } else { 0.0 };
        ObjectHint {
            rounded: super::curved_sides(shape),
            crown: super::Crown::of(shape, rotation),
            steepest: steepest_top(shape, rotation),
            half_extents: half,
            rest: rotation,
            footprint,
            top_at_rest,
            origin_at_rest: rest.origin_height,
            max_silhouette,
            max_width,
            tilt_slope,
        }
    }

    /// height of the object at rest [m]
    pub fn height(&self) -> f32 {
        2.0 * self.half_extents.z
    }

    /// Whether a set of cells of this area [m^2] and width [m] can be one object.
    fn could_be_one(&self, area: f32, width: f32) -> bool {
        area <= 1.1 * self.max_silhouette && width <= 1.05 * self.max_width
    }
}

/// One object found in the image.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Segment {
    /// estimated centre of the object [m]
    pub centre: Vec3,
    /// estimated height of its top [m]
    pub top: f32,
    /// heading of its principal axis about world z [rad]
    pub yaw: f32,
    /// its length along and across that axis, as seen [m]
    pub extents: Vec2,
    /// its area in the height map [m^2]
    pub area: f32,
    /// height-map cells it covers
    pub cells: u32,
}

/// The height map of step 1 at the top of this file.
struct HeightMap {
    origin: Vec2,
    cell: f32,
    nx: usize,
    ny: usize,
    /// share of a cell's points above the floor margin, 0 for no object
    weight: Vec<f32>,
    /// highest point above the margin [m]
    height: Vec<f32>,
}

impl HeightMap {
    fn build(image: &DepthImage, camera: &DepthCamera, bin: &BinDef, margin: f32) -> HeightMap {
        let k = camera.intrinsics();
        // one pixel's footprint on the floor, a little more so that no cell is left empty
        let cell = 1.05 * camera.position.z / k.fx;
        let origin = bin.inner_min() + Vec2::splat(WALL_MARGIN);
        let size = bin.inner - Vec2::splat(2.0 * WALL_MARGIN);
        let (nx, ny) = ((size.x / cell).ceil().max(1.0) as usize, (size.y / cell).ceil().max(1.0) as usize);
        let mut points = vec![0u32; nx * ny];
        let mut above = vec![0u32; nx * ny];
        let mut height = vec![0f32; nx * ny];
        let (w, h) = (image.width(), image.height());
        for v in 0..h {
            for u in 0..w {
                let d = image.depth[v * w + u];
                if d <= 0.0 {
                    continue;
                }
                let p = camera.position + d * camera.pixel_dir(&k, u as f32, v as f32);
                let q = (p.truncate() - origin) / cell;
                if q.x < 0.0 || q.y < 0.0 || q.x >= nx as f32 || q.y >= ny as f32 || p.x > origin.x + size.x || p.y > origin.y + size.y {
                    continue;
                }
                let c = q.y as usize * nx + q.x as usize;
                points[c] += 1;
                if p.z > margin {
                    above[c] += 1;
                    height[c] = height[c].max(p.z);
                }
            }
        }
        let weight = points.iter().zip(&above).map(|(&n, &a)| if n == 0 { 0.0 } else { a as f32 / n as f32 }).collect();
        HeightMap { origin, cell, nx, ny, weight, height }
    }

    fn centre(&self, c: usize) -> Vec2 {
        self.origin + self.cell * Vec2::new((c % self.nx) as f32 + 0.5, (c / self.nx) as f32 + 0.5)
    }

    /// the 8 neighbours of a cell
    fn neighbours(&self, c: usize) -> impl Iterator<Item = usize> + '_ {
        let (x, y) = ((c % self.nx) as i64, (c / self.nx) as i64);
        (-1i64..=1).flat_map(move |dy| (-1i64..=1).map(move |dx| (x + dx, y + dy))).filter_map(move |(i, j)| {
            let inside = i >= 0 && j >= 0 && (i as usize) < self.nx && (j as usize) < self.ny && (i, j) != (x, y);
            inside.then(|| j as usize * self.nx + i as usize)
        })
    }
}

fn find(parent: &mut [usize], mut a: usize) -> usize {
    while parent[a] != a {
        parent[a] = parent[parent[a]];
        a = parent[a];
    }
    a
}

/// The regions of step 2 at the top of this file, as lists of cells.
fn regions(map: &HeightMap, jump: f32, dip: f32) -> Vec<Vec<usize>> {
    let n = map.weight.len();
    let mut order: Vec<usize> = (0..n).filter(|&c| map.weight[c] > 0.0).collect();
    // highest first, index as the tie-break
    order.sort_by(|&a, &b| map.height[b].total_cmp(&map.height[a]).then(a.cmp(&b)));
    const NONE: usize = usize::MAX;
    let mut parent: Vec<usize> = (0..n).collect();
    let mut peak = vec![0f32; n];
    let mut region = vec![NONE; n];
    for &c in &order {
        let h = map.height[c];
        // the roots of the visited, joined neighbours
        let (mut roots, mut count) = ([NONE; 8], 0);
        for m in map.neighbours(c) {
            if region[m] != NONE && (map.height[m] - h).abs() < jump {
                let r = find(&mut parent, region[m]);
                if !roots[..count].contains(&r) {
                    roots[count] = r;
                    count += 1;
                }
            }
        }
        let roots = &roots[..count];
        let Some(&first) = roots.iter().max_by(|&&a, &&b| peak[a].total_cmp(&peak[b]).then(b.cmp(&a))) else {
            // a new peak
            region[c] = c;
            peak[c] = h;
            continue;
        };
        region[c] = first;
        for &r in roots {
            if r != first && peak[r] - h < dip {
                parent[r] = first;
            }
        }
    }
    // the cells of each root, roots in index order
    let mut slot = vec![NONE; n];
    let mut roots: Vec<usize> = order.iter().map(|&c| find(&mut parent, region[c])).collect();
    let mut sorted = roots.clone();
    sorted.sort_unstable();
    sorted.dedup();
    for (k, &r) in sorted.iter().enumerate() {
        slot[r] = k;
    }
    let mut out = vec![Vec::new(); sorted.len()];
    for (&c, r) in order.iter().zip(roots.iter_mut()) {
        out[slot[*r]].push(c);
    }
    out
}

/// Weighted k-means of cells in the plane (step 3), seeded by farthest points.
fn split(map: &HeightMap, cells: &[usize], k: usize) -> Vec<Vec<usize>> {
    let at: Vec<Vec3> = cells.iter().map(|&c| map.centre(c).extend(HEIGHT_WEIGHT * map.height[c])).collect();
    let w: Vec<f32> = cells.iter().map(|&c| map.weight[c]).collect();
    let total: f32 = w.iter().sum();
    let centroid = at.iter().zip(&w).map(|(p, w)| *p * *w).sum::<Vec3>() / total;
    // seeds: farthest from the centroid, then farthest from the seeds so far
    let farthest = |from: &dyn Fn(Vec3) -> f32| (0..at.len()).max_by(|&a, &b| from(at[a]).total_cmp(&from(at[b])).then(b.cmp(&a))).unwrap_or(0);
    let mut centres = vec![at[farthest(&|p| p.distance_squared(centroid))]];
    while centres.len() < k {
        let next = farthest(&|p| centres.iter().map(|c| c.distance_squared(p)).fold(f32::INFINITY, f32::min));
        centres.push(at[next]);
    }
    let mut label = vec![0usize; at.len()];
    for _ in 0..30 {
        // assign
        let mut changed = false;
        for (i, p) in at.iter().enumerate() {
            let best = (0..k).min_by(|&a, &b| centres[a].distance_squared(*p).total_cmp(&centres[b].distance_squared(*p)).then(a.cmp(&b))).unwrap_or(0);
            changed |= best != label[i];
            label[i] = best;
        }
        // update
        let mut sum = vec![(Vec3::ZERO, 0f32); k];
        for i in 0..at.len() {
            sum[label[i]].0 += at[i] * w[i];
            sum[label[i]].1 += w[i];
        }
        for (c, (s, ws)) in centres.iter_mut().zip(sum) {
            if ws > 0.0 {
                *c = s / ws;
            }
        }
        if !changed {
            break;
        }
    }
    let mut parts = vec![Vec::new(); k];
    for (i, &c) in cells.iter().enumerate() {
        parts[label[i]].push(c);
    }
    parts.retain(|p| !p.is_empty());
    parts
}

/// directions the width of a set of cells is measured along
const WIDTH_DIRECTIONS: usize = 16;

/// The size of a set of cells: its area and its extent along `WIDTH_DIRECTIONS` directions
/// over a half turn, which two sets combine without revisiting their cells.
#[derive(Copy, Clone, Debug)]
struct Size {
    /// [m^2]
    area: f32,
    /// lowest and highest projection of a cell centre per direction [m]
    lo: [f32; WIDTH_DIRECTIONS],
    hi: [f32; WIDTH_DIRECTIONS],
}

impl Size {
    fn of(map: &HeightMap, cells: &[usize]) -> Size {
        let mut size = Size { area: 0.0, lo: [f32::INFINITY; WIDTH_DIRECTIONS], hi: [f32::NEG_INFINITY; WIDTH_DIRECTIONS] };
        let dirs: [Vec2; WIDTH_DIRECTIONS] = std::array::from_fn(|i| Vec2::from_angle(i as f32 * std::f32::consts::PI / WIDTH_DIRECTIONS as f32));
        for &c in cells {
            size.area += map.weight[c] * map.cell * map.cell;
            let p = map.centre(c);
            for (i, d) in dirs.iter().enumerate() {
                let x = p.dot(*d);
                size.lo[i] = size.lo[i].min(x);
                size.hi[i] = size.hi[i].max(x);
            }
        }
        size
    }

    fn union(&self, other: &Size) -> Size {
        Size {
            area: self.area + other.area,
            lo: std::array::from_fn(|i| self.lo[i].min(other.lo[i])),
            hi: std::array::from_fn(|i| self.hi[i].max(other.hi[i])),
        }
    }

    /// the largest extent over the directions, a cell added [m]
    fn width(&self, map: &HeightMap) -> f32 {
        (0..WIDTH_DIRECTIONS).map(|i| self.hi[i] - self.lo[i]).fold(0.0, f32::max) + map.cell
    }
}

/// The parts of a region (step 3): itself when it can be one object; otherwise k-means with
/// k = round(area / footprint); then, while two parts together could be one object (a tilted
/// object cut in two), the closest such pair merges, and k-means runs again with one part per
/// merged set.
fn parts(map: &HeightMap, region: Vec<usize>, hint: &ObjectHint) -> Vec<Vec<usize>> {
    let size = Size::of(map, &region);
    let share = size.area / hint.footprint;
    if share <= SPLIT_AREA || hint.could_be_one(size.area, size.width(map)) {
        return vec![region];
    }
    let k = (share.round() as usize).max(2);
    let mut parts = split(map, &region, k);
    let mut sizes: Vec<Size> = parts.iter().map(|p| Size::of(map, p)).collect();
    let mut merged = false;
    loop {
        // the mergeable pair whose union is narrowest
        let mut best: Option<(f32, usize, usize)> = None;
        for i in 0..parts.len() {
            for j in i + 1..parts.len() {
                let both = sizes[i].union(&sizes[j]);
                let width = both.width(map);
                if hint.could_be_one(both.area, width) && best.is_none_or(|b| width < b.0) {
                    best = Some((width, i, j));
                }
            }
        }
        let Some((_, i, j)) = best else { break };
        let moved = parts.swap_remove(j);
        parts[i].extend(moved);
        sizes[i] = sizes[i].union(&sizes[j]);
        sizes.swap_remove(j);
        merged = true;
    }
    match parts.len() {
        1 => vec![region],
        k if merged => split(map, &region, k),
        _ => parts,
    }
}

/// The estimates of step 4 for one part.
fn estimate(map: &HeightMap, cells: &[usize], hint: &ObjectHint, noise: f32) -> Segment {
    let area = Size::of(map, cells).area;
    let w: f32 = cells.iter().map(|&c| map.weight[c]).sum();
    let centre = cells.iter().map(|&c| map.centre(c) * map.weight[c]).sum::<Vec2>() / w;
    // top: the 90th percentile of the heights, less one noise deviation (what the highest of
    // a cell's points adds on a flat top)
    let mut heights: Vec<f32> = cells.iter().map(|&c| map.height[c]).collect();
    heights.sort_by(|a, b| b.total_cmp(a));
    let top = heights[heights.len() / 10] - noise;
    // a silhouette larger than at rest: tilted, the top further above the centre
    let excess = (area / hint.footprint - 1.0 - TILT_DEADBAND).max(0.0);
    let z = (top - hint.top_at_rest - hint.tilt_slope * excess).max(hint.origin_at_rest);
    // second moments
    let (mut sxx, mut sxy, mut syy) = (0f32, 0f32, 0f32);
    for &c in cells {
        let d = map.centre(c) - centre;
        let wc = map.weight[c];
        sxx += wc * d.x * d.x;
        sxy += wc * d.x * d.y;
        syy += wc * d.y * d.y;
    }
    let (mean, diff) = (0.5 * (sxx + syy), (0.25 * (sxx - syy) * (sxx - syy) + sxy * sxy).sqrt());
    let (l1, l2) = (mean + diff, mean - diff);
    let offsets: Vec<Vec2> = cells.iter().map(|&c| map.centre(c) - centre).collect();
    let extent = |yaw: f32| {
        let (axis, across) = (Vec2::from_angle(yaw), Vec2::from_angle(yaw).perp());
        let (mut a, mut b) = (Vec2::splat(f32::INFINITY), Vec2::splat(f32::NEG_INFINITY));
        for d in &offsets {
            let q = Vec2::new(d.dot(axis), d.dot(across));
            a = a.min(q);
            b = b.max(q);
        }
        b - a + Vec2::splat(map.cell)
    };
    let yaw = if l1 > 1.5 * l2.max(1e-12) {
        0.5 * (2.0 * sxy).atan2(sxx - syy)
    } else {
        // the smallest bounding rectangle over a quarter turn
        let rectangle = |yaw: f32| {
            let e = extent(yaw);
            (e.x * e.y, yaw)
        };
        (0..30).map(|i| rectangle((i as f32 * 3.0).to_radians())).min_by(|a, b| a.0.total_cmp(&b.0)).map_or(0.0, |r| r.1)
    };
    Segment { centre: Vec3::new(centre.x, centre.y, z), top, yaw, extents: extent(yaw), area, cells: cells.len() as u32 }
}

/// The objects of a depth image over `bin`, by the method at the top of this file.
pub fn segment(image: &DepthImage, camera: &DepthCamera, bin: &BinDef, hint: ObjectHint) -> Vec<Segment> {
    let height = hint.height();
    let noise = camera.noise_std;
    let margin = (4.0 * noise + 0.001).min(0.3 * height);
    let map = HeightMap::build(image, camera, bin, margin);
    let jump = (0.12 * height).max(4.0 * noise).max(1.5 * hint.steepest * map.cell).max(0.001);
    let dip = (0.25 * height).max(4.0 * noise).max(0.001);
    let mut found = Vec::new();
    for region in regions(&map, jump, dip) {
        if Size::of(&map, &region).area < MIN_AREA * hint.footprint {
            continue;
        }
        for part in parts(&map, region, &hint) {
            let s = estimate(&map, &part, &hint, noise);
            if s.area >= MIN_AREA * hint.footprint {
                found.push(s);
            }
        }
    }
    found
}

/// The depth observation of a bin: `segment`'s objects as a planner sees them.
pub fn perceive(image: &DepthImage, camera: &DepthCamera, bin: &BinDef, hint: ObjectHint) -> Observation {
    let objects = segment(image, camera, bin, hint)
        .into_iter()
        .enumerate()
        .map(|(id, s)| {
            let turn = Quat::from_rotation_z(s.yaw);
            let (c, sn) = (s.yaw.cos().abs(), s.yaw.sin().abs());
            let h = hint.half_extents;
            let half_extents = Vec3::new(c * h.x + sn * h.y, sn * h.x + c * h.y, h.z);
            ObservedObject {
                id: id as u32,
                position: s.centre,
                rotation: turn * hint.rest,
                half_extents,
                yaw: s.yaw,
                footprint: h.truncate(),
                rounded: hint.rounded,
                crown: hint.crown.turned(s.yaw),
            }
        })
        .collect();
    Observation {
        objects,
        floor_min: bin.inner_min(),
        floor_max: bin.inner_max(),
        rim: bin.wall_height,
        kind: ObservationKind::Depth,
        missed: Vec::new(),
        tcp_yaw: 0.0,
    }
}
