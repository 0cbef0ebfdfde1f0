//! The workspace: the ground, the source bin the objects start in and the target bin they
//! are carried to (SPEC section 1: both in reach, placed as the user likes).
//!
//! Default layout, z up, the ground plane z = 0 a static half-space that is also both bins'
//! floor:
//!
//! - source bin: inner floor 0.30 m (x) by 0.20 m (y) centred at the origin, walls 0.10 m
//!   tall and 0.01 m thick standing just outside the inner floor (the two walls across x run
//!   the full outer depth and close the corners), as in the standard pile scenes;
//! - target bin: the same bin centred at (0, 0.45) m, its inner floor 0.25 m beyond the
//!   source bin's in +y (0.23 m beyond its wall): far enough that a hand over one bin does
//!   not touch the other, near enough for a short transfer;
//! - the camera looks down on the source bin (`camera::DepthCamera::over`).
//!
//! Bins are axis-aligned boxes of four walls; a `BinDef` is a plain value, so a user moves or
//! resizes a bin by changing its fields. A sweep resizes both bins with the `bin_width`,
//! `bin_depth` and `bin_wall_height` settings (`Layout::with_bins`).

use engine::{BodyDef, BodyId, BodyKind, MaterialId, ModelBuilder, Quat, ShapeDef, Vec3};
use glam::Vec2;

use crate::params::SceneOverrides;

/// An open bin of four walls on the ground plane.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct BinDef {
    /// centre of the inner floor in the ground plane (x, y) [m]
    pub centre: Vec2,
    /// inner floor width (x) and depth (y) [m]
    pub inner: Vec2,
    /// wall height above the ground: the rim [m]
    pub wall_height: f32,
    /// wall thickness [m]
    pub wall_thickness: f32,
}

/// The four wall bodies of a bin: +x, -x, +y, -y.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct BinBodies {
    pub walls: [BodyId; 4],
}

impl BinDef {
    /// The default bin: 0.30 x 0.20 m inside, walls 0.10 m tall and 0.01 m thick.
    pub fn standard(centre: Vec2) -> BinDef {
        BinDef { centre, inner: Vec2::new(0.30, 0.20), wall_height: 0.10, wall_thickness: 0.01 }
    }

    /// corner of the inner floor with the smallest x and y [m]
    pub fn inner_min(&self) -> Vec2 {
        self.centre - 0.5 * self.inner
    }

    /// corner of the inner floor with the largest x and y [m]
    pub fn inner_max(&self) -> Vec2 {
        self.centre + 0.5 * self.inner
    }

    /// inner floor area [m^2]
    pub fn floor_area(&self) -> f32 {
        self.inner.x * self.inner.y
    }

    /// inner volume up to the rim [m^3]
    pub fn volume(&self) -> f32 {
        self.floor_area() * self.wall_height
    }

    /// Whether a point is over the inner floor (any height).
    pub fn over_floor(&self, p: Vec3) -> bool {
        let (lo, hi) = (self.inner_min(), self.inner_max());
        p.x > lo.x && p.x < hi.x && p.y > lo.y && p.y < hi.y
    }

    /// Whether a point is inside the bin: over the inner floor and below the rim.
    pub fn contains(&self, p: Vec3) -> bool {
        self.over_floor(p) && p.z < self.wall_height
    }

    /// Centres and half extents of the four walls, in the order of `BinBodies::walls`.
    pub fn walls(&self) -> [(Vec3, Vec3); 4] {
        let (t, hz) = (self.wall_thickness, 0.5 * self.wall_height);
        let (w, d) = (self.inner.x, self.inner.y);
        let c = self.centre;
        // the x walls run the outer depth and close the corners; the y walls fit between them
        let x_half = Vec3::new(0.5 * t, 0.5 * d + t, hz);
        let y_half = Vec3::new(0.5 * w, 0.5 * t, hz);
        let (xo, yo) = (0.5 * w + 0.5 * t, 0.5 * d + 0.5 * t);
        [
            (Vec3::new(c.x + xo, c.y, hz), x_half),
            (Vec3::new(c.x - xo, c.y, hz), x_half),
            (Vec3::new(c.x, c.y + yo, hz), y_half),
            (Vec3::new(c.x, c.y - yo, hz), y_half),
        ]
    }

    /// Adds the four walls as static boxes named `{name}_wall_px` ... `{name}_wall_ny`.
    pub fn add_to(&self, builder: &mut ModelBuilder, name: &str, material: MaterialId) -> BinBodies {
        let suffix = ["px", "nx", "py", "ny"];
        let mut walls = [0; 4];
        for (k, (centre, half)) in self.walls().into_iter().enumerate() {
            let def = BodyDef::new(format!("{name}_wall_{}", suffix[k]), BodyKind::Static, ShapeDef::Box { half_extents: half })
                .at(centre, Quat::IDENTITY)
                .with_material(material);
            walls[k] = builder.add_body(def);
        }
        BinBodies { walls }
    }

    /// Positive sizes, walls at least as tall as thick.
    pub fn check(&self, name: &str) -> Result<(), String> {
        let ok = |v: f32| v.is_finite() && v > 0.0;
        if !(ok(self.inner.x) && ok(self.inner.y)) {
            return Err(format!("{name} bin: inner: must be positive [m], got {:?}", self.inner.to_array()));
        }
        if !(ok(self.wall_height) && ok(self.wall_thickness)) {
            return Err(format!("{name} bin: wall_height and wall_thickness must be positive [m], got {} and {}", self.wall_height, self.wall_thickness));
        }
        if !self.centre.is_finite() {
            return Err(format!("{name} bin: centre must be finite, got {:?}", self.centre.to_array()));
        }
        Ok(())
    }

    /// Whether the outer footprints of two bins overlap.
    fn overlaps(&self, other: &BinDef) -> bool {
        let grow = |b: &BinDef| Vec2::splat(b.wall_thickness);
        let (a_lo, a_hi) = (self.inner_min() - grow(self), self.inner_max() + grow(self));
        let (b_lo, b_hi) = (other.inner_min() - grow(other), other.inner_max() + grow(other));
        a_lo.x < b_hi.x && b_lo.x < a_hi.x && a_lo.y < b_hi.y && b_lo.y < a_hi.y
    }
}

/// Where everything stands.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Layout {
    pub source: BinDef,
    pub target: BinDef,
    /// Coulomb friction of the bins and the ground (objects against them use the objects'
    /// friction, see `scenes::add_scene`; this value is what a hand's pads meet)
    pub bin_friction: f32,
}

impl Default for Layout {
    fn default() -> Self {
        Layout { source: BinDef::standard(Vec2::ZERO), target: BinDef::standard(Vec2::new(0.0, 0.45)), bin_friction: 0.5 }
    }
}

impl Layout {
    /// How far the target bin's inner floor starts beyond the source bin's in +y [m]: the
    /// default layout's gap (0.45 m between centres of 0.20 m deep bins).
    pub const FLOOR_GAP: f32 = 0.25;

    /// Both bins resized, the source's floor still centred at the origin and the target's
    /// `FLOOR_GAP` beyond it.
    pub fn with_bins(mut self, inner: Vec2, wall_height: f32) -> Layout {
        for bin in [&mut self.source, &mut self.target] {
            bin.inner = inner;
            bin.wall_height = wall_height;
        }
        self.target.centre = Vec2::new(self.source.centre.x, self.source.centre.y + inner.y + Layout::FLOOR_GAP);
        self
    }

    /// This layout with a trial's bin overrides; unchanged when it sets none.
    pub fn with_overrides(self, overrides: &SceneOverrides) -> Layout {
        let (inner, wall) = (self.source.inner, self.source.wall_height);
        let width = overrides.bin_width.map_or(inner.x, |w| w as f32);
        let depth = overrides.bin_depth.map_or(inner.y, |d| d as f32);
        let wall_height = overrides.bin_wall_height.map_or(wall, |h| h as f32);
        match (overrides.bin_width, overrides.bin_depth, overrides.bin_wall_height) {
            (None, None, None) => self,
            _ => self.with_bins(Vec2::new(width, depth), wall_height),
        }
    }

    pub fn check(&self) -> Result<(), String> {
        self.source.check("source")?;
        self.target.check("target")?;
        if self.source.overlaps(&self.target) {
            return Err("the source and target bins overlap".into());
        }
        if !(self.bin_friction.is_finite() && self.bin_friction >= 0.0) {
            return Err(format!("bin_friction: must be zero or positive, got {}", self.bin_friction));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bin_overrides_resize_both_bins_and_keep_the_gap_between_floors() {
        let default = Layout::default();
        assert_eq!(default.with_overrides(&SceneOverrides { n_objects: Some(3), ..SceneOverrides::default() }), default);
        // the default target bin already stands FLOOR_GAP beyond the source bin's floor
        assert_eq!(default.with_bins(default.source.inner, default.source.wall_height), default);
        let wide = default.with_overrides(&SceneOverrides { n_objects: None, bin_width: Some(0.6), bin_depth: Some(0.4), bin_wall_height: Some(0.15) });
        for bin in [wide.source, wide.target] {
            assert_eq!((bin.inner, bin.wall_height), (Vec2::new(0.6, 0.4), 0.15));
        }
        assert_eq!(wide.source.centre, Vec2::ZERO);
        assert!((wide.target.inner_min().y - wide.source.inner_max().y - Layout::FLOOR_GAP).abs() < 1e-6);
        assert!(wide.check().is_ok());
    }
}
