//! Where the objects start: drop poses over the source bin for a pile, resting poses on its
//! floor for a surface. Both draw only from the generator they are given and use exact shape
//! bounds (`objects::geometry`), so no two objects overlap at the start.
//!
//! Pile ("rain"): object k gets a uniformly random orientation and `PILE_CANDIDATES` uniformly
//! random x, y over the inner floor such that its box stays `GAP` inside the walls. At each
//! candidate it is dropped, conceptually, onto what is already there: its height there is the
//! lowest at which its box clears the floor by `FLOOR_CLEARANCE` and, by `GAP`, every earlier
//! box it overlaps in x-y. It takes the candidate where that height is lowest (the first on a
//! tie), plus a random extra of up to `DROP_JITTER`. Taking the lowest of several keeps the
//! heap of boxes compact (a few layers, not a tower per column), so the objects fall a short
//! way and stay in the bin; they start at rest. An object that nonetheless ends outside the
//! bin (it bounced over a wall) is dropped again the same way onto the settled pile
//! (`SettleOptions::redrops`), as an experimenter would put it back.
//!
//! Surface: every object takes its natural rest (`geometry::natural_rest`) turned by a
//! uniform random yaw; its footprint is the rested shape's x-y box turned by that yaw (an
//! oriented rectangle), and positions are drawn uniformly (random sequential adsorption)
//! until the footprint lies `GAP` inside the walls and `GAP` away from every earlier
//! footprint (separating-axis test), giving up after `SURFACE_TRIES` draws for one object.
//! Objects start `FLOOR_CLEARANCE_SURFACE` above the floor, so the brief settle only lets
//! them down onto it.

use std::f32::consts::TAU;

use engine::{Quat, ShapeDef, Vec3};
use glam::Vec2;

use super::layout::BinDef;
use super::Pose;
use crate::objects::geometry::{bounds, natural_rest};
use crate::rng::Rng;

/// clearance between an object and the walls or another object at the start [m]
pub const GAP: f32 = 0.002;
/// height of a pile's lowest object above the floor at the start [m]
pub const FLOOR_CLEARANCE: f32 = 0.003;
/// the most extra height a pile object may start at [m]
pub const DROP_JITTER: f32 = 0.010;
/// height of a surface object above its resting height at the start [m]
pub const FLOOR_CLEARANCE_SURFACE: f32 = 0.0005;
/// x-y candidates per pile object
pub const PILE_CANDIDATES: u32 = 12;
/// draws per object before the surface layout gives up
pub const SURFACE_TRIES: u32 = 5000;

/// Drop poses for `n` objects over `bin`.
pub fn pile_poses(shape: &ShapeDef, n: u32, bin: &BinDef, rng: &mut Rng) -> Vec<Pose> {
    // each placed object's world box
    let mut boxes: Vec<(Vec3, Vec3)> = Vec::with_capacity(n as usize);
    let mut poses = Vec::with_capacity(n as usize);
    for _ in 0..n {
        let rotation = rng.rotation();
        let (lo, hi) = bounds(shape, rotation);
        let position = drop_position(lo, hi, bin, &boxes, rng);
        boxes.push((position + lo, position + hi));
        poses.push(Pose { position, rotation });
    }
    poses
}

/// Where an object whose box relative to its frame is (`lo`, `hi`) drops onto the world boxes
/// `boxes` over `bin`, by the rule at the top of this file.
pub fn drop_position(lo: Vec3, hi: Vec3, bin: &BinDef, boxes: &[(Vec3, Vec3)], rng: &mut Rng) -> Vec3 {
    let (lo_bin, hi_bin) = (bin.inner_min(), bin.inner_max());
    // candidates: x and y keep the box inside the walls (a box wider than the floor sits
    // centred); the height clears the floor and every box below
    let mut axis = |lo_b: f32, hi_b: f32, lo_s: f32, hi_s: f32| {
        let (a, b) = (lo_b + GAP - lo_s, hi_b - GAP - hi_s);
        if b > a {
            rng.range_f32(a, b)
        } else {
            0.5 * (lo_b + hi_b)
        }
    };
    let mut best = (f32::INFINITY, 0.0, 0.0);
    for _ in 0..PILE_CANDIDATES {
        let x = axis(lo_bin.x, hi_bin.x, lo.x, hi.x);
        let y = axis(lo_bin.y, hi_bin.y, lo.y, hi.y);
        let mut z = FLOOR_CLEARANCE - lo.z;
        for (blo, bhi) in boxes {
            let overlap_xy = x + lo.x < bhi.x + GAP && blo.x < x + hi.x + GAP && y + lo.y < bhi.y + GAP && blo.y < y + hi.y + GAP;
            if overlap_xy {
                z = z.max(bhi.z + GAP - lo.z);
            }
        }
        if z < best.0 {
            best = (z, x, y);
        }
    }

    // the lowest, plus a random extra
    let (z, x, y) = best;
    Vec3::new(x, y, z + rng.range_f32(0.0, DROP_JITTER))
}

/// An oriented rectangle in the floor plane.
#[derive(Copy, Clone, Debug)]
struct Footprint {
    centre: Vec2,
    /// unit axes
    u: Vec2,
    v: Vec2,
    half: Vec2,
}

impl Footprint {
    /// Half its extent along a unit direction.
    fn reach(&self, d: Vec2) -> f32 {
        self.half.x * self.u.dot(d).abs() + self.half.y * self.v.dot(d).abs()
    }

    /// Whether two rectangles, each grown by `gap / 2`, overlap (separating axes: the four
    /// edge normals).
    fn overlaps(&self, other: &Footprint, gap: f32) -> bool {
        let d = other.centre - self.centre;
        [self.u, self.v, other.u, other.v].into_iter().all(|axis| d.dot(axis).abs() < self.reach(axis) + other.reach(axis) + gap)
    }
}

/// Resting poses for `n` objects on the floor of `bin`, or how many fitted.
pub fn surface_poses(shape: &ShapeDef, n: u32, bin: &BinDef, rng: &mut Rng) -> Result<Vec<Pose>, u32> {
    let rest = natural_rest(shape);
    let (lo, hi) = bounds(shape, rest.rotation);
    let half = 0.5 * Vec2::new(hi.x - lo.x, hi.y - lo.y);
    // the footprint's centre relative to the shape frame's origin, before the yaw
    let offset = 0.5 * Vec2::new(hi.x + lo.x, hi.y + lo.y);
    let (lo_bin, hi_bin) = (bin.inner_min(), bin.inner_max());

    let mut placed: Vec<Footprint> = Vec::with_capacity(n as usize);
    let mut poses = Vec::with_capacity(n as usize);
    for k in 0..n {
        let mut found = None;
        for _ in 0..SURFACE_TRIES {
            let yaw = rng.range_f32(0.0, TAU);
            let (s, c) = yaw.sin_cos();
            let (u, v) = (Vec2::new(c, s), Vec2::new(-s, c));
            let reach = Vec2::new(half.x * u.x.abs() + half.y * v.x.abs(), half.x * u.y.abs() + half.y * v.y.abs());
            let (a, b) = (lo_bin + Vec2::splat(GAP) + reach, hi_bin - Vec2::splat(GAP) - reach);
            if a.x > b.x || a.y > b.y {
                // this yaw does not fit between the walls at all
                continue;
            }
            let centre = Vec2::new(rng.range_f32(a.x, b.x), rng.range_f32(a.y, b.y));
            let candidate = Footprint { centre, u, v, half };
            if placed.iter().all(|p| !p.overlaps(&candidate, GAP)) {
                found = Some((candidate, yaw));
                break;
            }
        }
        let Some((footprint, yaw)) = found else {
            return Err(k);
        };
        let turn = Quat::from_rotation_z(yaw);
        let origin = footprint.centre - (footprint.u * offset.x + footprint.v * offset.y);
        let position = Vec3::new(origin.x, origin.y, rest.origin_height + FLOOR_CLEARANCE_SURFACE);
        placed.push(footprint);
        poses.push(Pose { position, rotation: turn * rest.rotation });
    }
    Ok(poses)
}

/// The x-y area the object covers at its natural rest [m^2] (its footprint rectangle).
pub fn footprint_area(shape: &ShapeDef) -> f32 {
    let rest = natural_rest(shape);
    let (lo, hi) = bounds(shape, rest.rotation);
    (hi.x - lo.x) * (hi.y - lo.y)
}
