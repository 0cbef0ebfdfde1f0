//! The top-down RGB-D camera of SPEC section 1, depth only: a pinhole camera looking straight
//! down on the source bin, rendered by casting one ray per pixel against the scene's shapes;
//! and (`pose`) the object poses a pose estimator would report, with noise.
//!
//! Frames and units. The camera sits at `position` and looks along world -z. Its image x runs
//! along world +x and its image y (rows, top to bottom) along world -y, so the image shows the
//! workspace as a plan seen from above with +y up; in OpenCV's camera frame (x right, y down,
//! z forward) that is camera x = world x, camera y = world -y, camera z = world -z. Pixel
//! (u, v) is column u, row v, with its centre at integer coordinates; the principal point is
//! the image centre, `cx = (width - 1) / 2`, `cy = (height - 1) / 2`, and pixels are square,
//! `fx = fy = (width / 2) / tan(fov_x / 2)`. Depth is what an RGB-D camera reports: the
//! distance along the optical axis (camera z), not along the ray, in metres; a pixel whose
//! ray hits nothing within `max_depth` reads 0 ("no return"). The image is row-major f32.
//!
//! Rendering. Per body: its world bounding box is projected into the image and only the
//! pixels inside that rectangle cast rays, each first tested against the body's bounding
//! sphere and against the depth already found there (bodies are visited nearest-top first, so
//! a pile's buried objects are mostly skipped). Cylinders, cones and capsules are cast in
//! closed form (`raycast`, in the shape frame), ellipsoids with `Ellipsoid::cast_ray`, boxes,
//! spheres and convex hulls by parry3d in its local frame (`Shape::parry`, with the engine's
//! `parry_offset`), half-spaces analytically. Noise: each pixel with a return gets independent Gaussian noise
//! of `noise_std`, drawn from the generator passed in (one draw per pixel, hit or not, so the
//! stream does not depend on the scene). Every pixel also carries the id of the body it hit.
//!
//! Default (`DepthCamera::over`): 0.6 m above the bin's floor centre, 160 x 120 pixels, 45
//! degrees horizontal field of view (0.50 x 0.37 m of floor, 3.1 mm per pixel, the whole
//! default bin with a margin), 1 mm depth noise (a structured-light camera at 0.6 m). Over a
//! bin too large for that view it stands higher, so the bin's walls fill at most 80 % of it.

pub mod pose;
pub mod raycast;
mod write;

pub use pose::{observe_poses, yaw_of, ObjectObservation, PoseNoise};

use engine::model::ShapeKind;
use engine::{BodyId, Model, ShapeDef, State, Vec3};
use parry3d::query::Ray;

use crate::rng::Rng;
use crate::scenes::BinDef;

/// label of a pixel whose ray hit nothing
pub const NO_HIT: u32 = u32::MAX;

/// Pinhole intrinsics in pixels.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Intrinsics {
    pub width: u32,
    pub height: u32,
    pub fx: f32,
    pub fy: f32,
    pub cx: f32,
    pub cy: f32,
}

/// A top-down depth camera.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct DepthCamera {
    /// optical centre [m]
    pub position: Vec3,
    pub width: u32,
    pub height: u32,
    /// horizontal field of view [rad]
    pub fov_x: f32,
    /// standard deviation of the Gaussian depth noise [m]
    pub noise_std: f32,
    /// farthest depth reported; beyond it a pixel reads 0 [m]
    pub max_depth: f32,
}

impl DepthCamera {
    /// The default camera over a bin (see the top of this file).
    pub fn over(bin: &BinDef) -> DepthCamera {
        let (width, height, fov_x) = (160, 120, 45f32.to_radians());
        let tan_x = (0.5 * fov_x).tan();
        let tan_y = tan_x * height as f32 / width as f32;
        let outer = 0.5 * bin.inner + glam::Vec2::splat(bin.wall_thickness);
        let fits = (outer.x / tan_x).max(outer.y / tan_y) / 0.8;
        DepthCamera {
            position: Vec3::new(bin.centre.x, bin.centre.y, 0.6f32.max(fits + bin.wall_height)),
            width,
            height,
            fov_x,
            noise_std: 0.001,
            max_depth: 3.0,
        }
    }

    pub fn with_resolution(mut self, width: u32, height: u32) -> DepthCamera {
        self.width = width;
        self.height = height;
        self
    }

    pub fn with_noise(mut self, noise_std: f32) -> DepthCamera {
        self.noise_std = noise_std;
        self
    }

    pub fn check(&self) -> Result<(), String> {
        if self.width == 0 || self.height == 0 || self.width > 8192 || self.height > 8192 {
            return Err(format!("camera: resolution must be 1 to 8192 pixels a side, got {} x {}", self.width, self.height));
        }
        if !(self.fov_x > 0.0 && self.fov_x < 3.0) {
            return Err(format!("camera: fov_x must be in (0, 3) rad, got {}", self.fov_x));
        }
        let noise_ok = self.noise_std.is_finite() && self.noise_std >= 0.0;
        let range_ok = self.max_depth > 0.0;
        if !noise_ok || !range_ok || !self.position.is_finite() {
            return Err(format!(
                "camera: noise_std must be >= 0, max_depth > 0 and position finite, got {} {} {:?}",
                self.noise_std, self.max_depth, self.position
            ));
        }
        Ok(())
    }

    pub fn intrinsics(&self) -> Intrinsics {
        let fx = 0.5 * self.width as f32 / (0.5 * self.fov_x).tan();
        Intrinsics { width: self.width, height: self.height, fx, fy: fx, cx: 0.5 * (self.width as f32 - 1.0), cy: 0.5 * (self.height as f32 - 1.0) }
    }

    /// The world direction of pixel (u, v), scaled so that its component along the optical
    /// axis is 1: `position + depth * dir` is the point at that depth.
    pub fn pixel_dir(&self, k: &Intrinsics, u: f32, v: f32) -> Vec3 {
        Vec3::new((u - k.cx) / k.fx, -(v - k.cy) / k.fy, -1.0)
    }

    /// The world point seen at pixel (u, v) at a depth [m].
    pub fn unproject(&self, u: f32, v: f32, depth: f32) -> Vec3 {
        self.position + depth * self.pixel_dir(&self.intrinsics(), u, v)
    }

    /// Pixel coordinates (u, v) and depth of a world point; none behind the camera.
    pub fn project(&self, p: Vec3) -> Option<(f32, f32, f32)> {
        let k = self.intrinsics();
        let d = p - self.position;
        let depth = -d.z;
        (depth > 0.0).then(|| (k.cx + k.fx * d.x / depth, k.cy - k.fy * d.y / depth, depth))
    }

    /// Renders every body of the model.
    pub fn render(&self, model: &Model, state: &State, rng: &mut Rng) -> DepthImage {
        self.render_filtered(model, state, |_| true, rng)
    }

    /// Renders the bodies for which `include` is true (for example, leaving out a hand).
    pub fn render_filtered(&self, model: &Model, state: &State, include: impl Fn(BodyId) -> bool, rng: &mut Rng) -> DepthImage {
        let k = self.intrinsics();
        let (w, h) = (self.width as usize, self.height as usize);
        let mut depth = vec![f32::INFINITY; w * h];
        let mut labels = vec![NO_HIT; w * h];
        let origin = self.position;

        // the bodies, nearest top first, each with its world box; half-spaces last
        let mut order: Vec<(f32, BodyId, Vec3, Vec3)> = Vec::new();
        for b in 0..model.body_count() as BodyId {
            if !include(b) {
                continue;
            }
            let shape = &model.body_shape()[b as usize];
            let p = state.body_position(model, b);
            if shape.kind == ShapeKind::HalfSpace {
                order.push((f32::NEG_INFINITY, b, p, p));
                continue;
            }
            let half = shape.world_half_extents(state.body_rotation[b as usize]);
            order.push(((p + half).z, b, p - half, p + half));
        }
        order.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));

        for &(top, b, lo, hi) in &order {
            let i = b as usize;
            let shape = &model.body_shape()[i];
            let position = state.body_position(model, b);
            let rotation = state.body_rotation[i];

            // half-spaces: a plane, every pixel
            if shape.kind == ShapeKind::HalfSpace {
                let n = rotation * Vec3::Z;
                let height = n.dot(origin - position);
                for v in 0..h {
                    for u in 0..w {
                        let dir = self.pixel_dir(&k, u as f32, v as f32);
                        let closing = -n.dot(dir);
                        if height > 0.0 && closing > 0.0 {
                            let t = height / closing;
                            let px = v * w + u;
                            if t < depth[px] {
                                depth[px] = t;
                                labels[px] = b;
                            }
                        }
                    }
                }
                continue;
            }

            // the pixel rectangle of the projected box; all of the image if the box reaches
            // behind the camera
            let nearest = origin.z - top;
            let (mut u0, mut u1, mut v0, mut v1) = (0usize, w - 1, 0usize, h - 1);
            if nearest > 1e-3 {
                let (mut umin, mut umax, mut vmin, mut vmax) = (f32::INFINITY, f32::NEG_INFINITY, f32::INFINITY, f32::NEG_INFINITY);
                for c in 0..8 {
                    let corner = Vec3::new(if c & 1 == 0 { lo.x } else { hi.x }, if c & 2 == 0 { lo.y } else { hi.y }, if c & 4 == 0 { lo.z } else { hi.z });
                    let d = corner - origin;
                    let z = -d.z;
                    let (pu, pv) = (k.cx + k.fx * d.x / z, k.cy - k.fy * d.y / z);
                    umin = umin.min(pu);
                    umax = umax.max(pu);
                    vmin = vmin.min(pv);
                    vmax = vmax.max(pv);
                }
                if umax < -0.5 || vmax < -0.5 || umin > w as f32 - 0.5 || vmin > h as f32 - 0.5 {
                    continue;
                }
                u0 = umin.floor().max(0.0) as usize;
                u1 = (umax.ceil() as usize).min(w - 1);
                v0 = vmin.floor().max(0.0) as usize;
                v1 = (vmax.ceil() as usize).min(h - 1);
            }

            // the ray in the shape frame, and in parry's frame for parry's shapes
            let own = matches!(shape.def, ShapeDef::Cylinder { .. } | ShapeDef::Cone { .. } | ShapeDef::Capsule { .. } | ShapeDef::Ellipsoid { .. });
            let local_rotation = if own { rotation.inverse() } else { (rotation * shape.parry_offset).inverse() };
            let local_origin = local_rotation * (origin - position);
            let centre_offset = position - origin;
            // the sphere grown by 0.1 mm: parry's cast of a rounded support map reports hits
            // a few micrometres outside the exact shape, and the test must not be stricter
            let r = shape.bounding_radius + 1e-4;
            let r2 = r * r;
            for v in v0..=v1 {
                for u in u0..=u1 {
                    let px = v * w + u;
                    // this body cannot be nearer than what the pixel already shows
                    if nearest >= depth[px] {
                        continue;
                    }
                    let dir = self.pixel_dir(&k, u as f32, v as f32);
                    // bounding sphere: distance of the centre from the ray
                    let cross = centre_offset.cross(dir);
                    if cross.length_squared() > r2 * dir.length_squared() {
                        continue;
                    }
                    let max_t = depth[px].min(self.max_depth);
                    let local_dir = local_rotation * dir;
                    let hit = match shape.def {
                        ShapeDef::Cylinder { .. } | ShapeDef::Cone { .. } | ShapeDef::Capsule { .. } => {
                            raycast::cast(&shape.def, local_origin, local_dir, max_t)
                        }
                        _ => match (&shape.ellipsoid, &shape.parry) {
                            (Some(e), _) => e.cast_ray(local_origin, local_dir, max_t),
                            (None, Some(s)) => s.cast_local_ray(&Ray::new(local_origin, local_dir), max_t, true),
                            (None, None) => None,
                        },
                    };
                    if let Some(t) = hit {
                        if t < depth[px] {
                            depth[px] = t;
                            labels[px] = b;
                        }
                    }
                }
            }
        }

        // no return beyond the range; noise on every return
        for (d, l) in depth.iter_mut().zip(labels.iter_mut()) {
            let z = rng.normal() as f32;
            if *d > self.max_depth {
                *d = 0.0;
                *l = NO_HIT;
            } else {
                *d = (*d + self.noise_std * z).max(0.0);
            }
        }
        DepthImage { intrinsics: k, camera: *self, depth, labels }
    }
}

/// A rendered depth image.
#[derive(Clone, Debug, PartialEq)]
pub struct DepthImage {
    pub intrinsics: Intrinsics,
    /// the camera that took it
    pub camera: DepthCamera,
    /// depth along the optical axis, row-major, `height` rows of `width` [m]; 0 where the ray
    /// hit nothing
    pub depth: Vec<f32>,
    /// the body each pixel's ray hit, row-major; `NO_HIT` where none
    pub labels: Vec<u32>,
}

impl DepthImage {
    pub fn width(&self) -> usize {
        self.intrinsics.width as usize
    }

    pub fn height(&self) -> usize {
        self.intrinsics.height as usize
    }

    /// depth at column u, row v [m]
    pub fn at(&self, u: usize, v: usize) -> f32 {
        self.depth[v * self.width() + u]
    }

    /// body seen at column u, row v
    pub fn label_at(&self, u: usize, v: usize) -> u32 {
        self.labels[v * self.width() + u]
    }

    /// The world point seen at a pixel; none where there was no return.
    pub fn point(&self, u: usize, v: usize) -> Option<Vec3> {
        let d = self.at(u, v);
        (d > 0.0).then(|| self.camera.unproject(u as f32, v as f32, d))
    }

    /// Pixels showing each body of a list.
    pub fn pixel_counts(&self, bodies: &[BodyId]) -> Vec<u32> {
        let mut counts = vec![0u32; bodies.len()];
        for &l in &self.labels {
            if let Some(k) = bodies.iter().position(|&b| b == l) {
                counts[k] += 1;
            }
        }
        counts
    }
}
