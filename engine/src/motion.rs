//! Prescribed motion for kinematic bodies: a path through Cartesian waypoints, each segment
//! timed by a trapezoidal velocity profile (accelerate at the cap, cruise at the speed cap,
//! decelerate), translation and rotation synchronised so both start and stop together. The
//! timing is exact and known in advance, so a protocol can time its phases from it.
//!
//! `drive` sets a kinematic body's velocity so that it reaches the path's pose at the end of
//! the step: the body follows the path exactly at every step boundary.

use glam::{Quat, Vec3};

use crate::model::{BodyId, Model};
use crate::state::State;

/// Speed and acceleration caps of a move.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct MotionLimits {
    /// [m/s]
    pub speed: f32,
    /// [m/s^2]
    pub acceleration: f32,
    /// [rad/s]
    pub angular_speed: f32,
    /// [rad/s^2]
    pub angular_acceleration: f32,
}

impl MotionLimits {
    pub fn validate(&self) -> Result<(), String> {
        for (name, v) in [
            ("speed", self.speed),
            ("acceleration", self.acceleration),
            ("angular_speed", self.angular_speed),
            ("angular_acceleration", self.angular_acceleration),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("{name} must be positive, got {v}"));
            }
        }
        Ok(())
    }
}

/// Time to cover `distance` from rest to rest with speed cap `v` and acceleration cap `a`.
pub fn trapezoid_duration(distance: f32, v: f32, a: f32) -> f32 {
    if distance <= 0.0 {
        return 0.0;
    }
    if distance >= v * v / a {
        distance / v + v / a
    } else {
        2.0 * (distance / a).sqrt()
    }
}

/// Fraction of the distance covered at time t of a rest-to-rest move of duration `total`
/// shaped by caps (v, a) over `distance`.
fn trapezoid_progress(t: f32, total: f32, distance: f32, v: f32, a: f32) -> f32 {
    if total <= 0.0 || distance <= 0.0 {
        return 1.0;
    }
    let t = t.clamp(0.0, total);
    // stretch the caps so that the profile takes exactly `total`: same shape, slower
    let scale = trapezoid_duration(distance, v, a) / total;
    let (v, a) = (v * scale, a * scale * scale);
    let t_acc = (v / a).min(0.5 * total);
    let v_peak = a * t_acc;
    let s = if t < t_acc {
        0.5 * a * t * t
    } else if t <= total - t_acc {
        0.5 * a * t_acc * t_acc + v_peak * (t - t_acc)
    } else {
        let r = total - t;
        distance - 0.5 * a * r * r
    };
    (s / distance).clamp(0.0, 1.0)
}

#[derive(Copy, Clone, Debug, PartialEq)]
struct Segment {
    start: f32,
    duration: f32,
    from: (Vec3, Quat),
    to: (Vec3, Quat),
    limits: MotionLimits,
    /// whether rotation or translation sets the duration
    by_rotation: bool,
}

/// A path for one kinematic body, from its starting pose through waypoints.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Path {
    segments: Vec<Segment>,
    start_pose: Option<(Vec3, Quat)>,
    start_time: f32,
}

impl Path {
    /// A path that starts at `pose` at time `start_time` [s].
    pub fn new(position: Vec3, rotation: Quat, start_time: f32) -> Path {
        Path { segments: Vec::new(), start_pose: Some((position, rotation.normalize())), start_time }
    }

    /// Time at which the path ends [s].
    pub fn end_time(&self) -> f32 {
        self.segments.last().map(|s| s.start + s.duration).unwrap_or(self.start_time)
    }

    /// The final pose.
    pub fn end_pose(&self) -> (Vec3, Quat) {
        self.segments.last().map(|s| s.to).or(self.start_pose).unwrap_or((Vec3::ZERO, Quat::IDENTITY))
    }

    /// Appends a move to a pose, starting when the path ends (or at `not_before`, holding
    /// still until then). Returns the move's (start, end) times.
    pub fn move_to(&mut self, position: Vec3, rotation: Quat, limits: MotionLimits, not_before: f32) -> (f32, f32) {
        let from = self.end_pose();
        let start = self.end_time().max(not_before);
        let to = (position, rotation.normalize());
        let distance = (to.0 - from.0).length();
        let angle = from.1.angle_between(to.1);
        let t_lin = trapezoid_duration(distance, limits.speed, limits.acceleration);
        let t_ang = trapezoid_duration(angle, limits.angular_speed, limits.angular_acceleration);
        let duration = t_lin.max(t_ang);
        if start > self.end_time() {
            // a pause: hold the last pose
            let hold = Segment { start: self.end_time(), duration: start - self.end_time(), from, to: from, limits, by_rotation: false };
            self.segments.push(hold);
        }
        self.segments.push(Segment { start, duration, from, to, limits, by_rotation: t_ang > t_lin });
        (start, start + duration)
    }

    /// Stops the path at time `t` [s]: from then on it holds the pose it has at `t`, and
    /// every move planned after `t` is dropped (an arm's protective stop, at once).
    pub fn stop_at(&mut self, t: f32) {
        let pose = self.pose_at(t);
        let limits = self.segments.last().map(|s| s.limits);
        self.segments.retain(|s| s.start < t);
        if let Some(limits) = limits {
            self.segments.push(Segment { start: t, duration: 0.0, from: pose, to: pose, limits, by_rotation: false });
        }
    }

    /// Pose at time t [s].
    pub fn pose_at(&self, t: f32) -> (Vec3, Quat) {
        let Some(seg) = self.segments.iter().rev().find(|s| t >= s.start) else {
            return self.start_pose.unwrap_or((Vec3::ZERO, Quat::IDENTITY));
        };
        let local = t - seg.start;
        let distance = (seg.to.0 - seg.from.0).length();
        let angle = seg.from.1.angle_between(seg.to.1);
        let l = seg.limits;
        let f = if seg.by_rotation {
            trapezoid_progress(local, seg.duration, angle, l.angular_speed, l.angular_acceleration)
        } else {
            trapezoid_progress(local, seg.duration, distance, l.speed, l.acceleration)
        };
        (seg.from.0.lerp(seg.to.0, f), seg.from.1.slerp(seg.to.1, f))
    }
}

/// Sets a kinematic body's velocity so that its shape frame arrives at the path's pose at the
/// end of the step that starts at `state.time`.
pub fn drive(model: &Model, state: &mut State, body: BodyId, path: &Path) {
    let dt = model.settings.dt;
    let t_next = (state.time + dt as f64) as f32;
    let (p, q) = path.pose_at(t_next);
    let i = body as usize;
    let com_target = p + q * model.body_local_com[i];
    let v = (com_target - state.body_center[i]) / dt;
    let dq = q * state.body_rotation[i].inverse();
    let dq = if dq.w < 0.0 { -dq } else { dq };
    let (axis, angle) = dq.to_axis_angle();
    let w = if angle.abs() > 1e-9 { axis * (angle / dt) } else { Vec3::ZERO };
    state.set_body_velocity(model, body, v, w);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stopped_path_holds_the_pose_it_had_and_drops_later_moves() {
        let limits = MotionLimits { speed: 0.25, acceleration: 1.2, angular_speed: 1.0, angular_acceleration: 1.0 };
        let mut path = Path::new(Vec3::ZERO, Quat::IDENTITY, 0.0);
        let (_, end) = path.move_to(Vec3::new(0.0, 0.0, -0.2), Quat::IDENTITY, limits, 0.0);
        path.move_to(Vec3::new(0.1, 0.0, -0.2), Quat::IDENTITY, limits, 0.0);
        let t = 0.5 * end;
        let at = path.pose_at(t);
        path.stop_at(t);
        for later in [t, t + 0.01, end, end + 5.0] {
            assert_eq!(path.pose_at(later), at, "at {later} s");
        }
        assert_eq!(path.end_time(), t);
        assert_eq!(path.end_pose(), at);
        // before the stop nothing changed
        assert!(path.pose_at(0.5 * t).0.z > at.0.z);
        // a new move starts from where it stopped
        let (start, _) = path.move_to(Vec3::new(0.0, 0.0, 0.0), Quat::IDENTITY, limits, t);
        assert_eq!(start, t);
    }

    #[test]
    fn trapezoid_reaches_cruise_when_long_enough() {
        // 0.2 m at 0.25 m/s and 1.2 m/s^2: 0.2/0.25 + 0.25/1.2
        let t = trapezoid_duration(0.2, 0.25, 1.2);
        assert!((t - (0.8 + 0.25 / 1.2)).abs() < 1e-6);
        // short move: triangle
        let t = trapezoid_duration(0.01, 0.25, 1.2);
        assert!((t - 2.0 * (0.01f32 / 1.2).sqrt()).abs() < 1e-6);
    }

    #[test]
    fn path_is_continuous_and_ends_on_target() {
        let limits = MotionLimits { speed: 0.25, acceleration: 1.2, angular_speed: 1.0, angular_acceleration: 4.0 };
        let mut path = Path::new(Vec3::ZERO, Quat::IDENTITY, 0.0);
        let (s, e) = path.move_to(Vec3::new(0.2, 0.0, 0.0), Quat::from_rotation_z(0.5), limits, 0.0);
        assert_eq!(s, 0.0);
        let (p, q) = path.pose_at(e);
        assert!((p - Vec3::new(0.2, 0.0, 0.0)).length() < 1e-6);
        assert!(q.angle_between(Quat::from_rotation_z(0.5)) < 1e-4);
        // speed never above the cap
        let mut last = path.pose_at(0.0).0;
        let dt = 1e-3;
        let mut t = dt;
        while t <= e {
            let p = path.pose_at(t).0;
            assert!((p - last).length() / dt <= 0.25 * 1.001);
            last = p;
            t += dt;
        }
    }
}
