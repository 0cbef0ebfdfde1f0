//! The tables `mog scene run` writes. Poses are the shape frame's (what a scene file gives);
//! velocities are the centre of mass's, in the world frame.

use super::table::table;

table! {
    /// One row per body per sample: the body's pose and velocity. Samples are taken at step 0,
    /// every `--every` steps, and at the last step.
    pub struct TrajectoryRow<'a> in "trajectory" {
        /// simulated time of the sample
        time: f64 ["s"],
        /// body name, as in the scene file
        body: &'a str [""],
        /// shape frame position, world x
        x: f32 ["m"],
        /// shape frame position, world y
        y: f32 ["m"],
        /// shape frame position, world z
        z: f32 ["m"],
        /// shape frame orientation, unit quaternion x
        qx: f32 [""],
        /// shape frame orientation, unit quaternion y
        qy: f32 [""],
        /// shape frame orientation, unit quaternion z
        qz: f32 [""],
        /// shape frame orientation, unit quaternion w
        qw: f32 [""],
        /// centre of mass velocity, world x
        vx: f32 ["m/s"],
        /// centre of mass velocity, world y
        vy: f32 ["m/s"],
        /// centre of mass velocity, world z
        vz: f32 ["m/s"],
        /// angular velocity, world x
        wx: f32 ["rad/s"],
        /// angular velocity, world y
        wy: f32 ["rad/s"],
        /// angular velocity, world z
        wz: f32 ["rad/s"],
    }
}

table! {
    /// One row per step, taken after the step.
    pub struct FrameRow in "frames" {
        /// simulated time after the step
        time: f64 ["s"],
        /// contact points touching (separation <= 0)
        contacts: u32 [""],
        /// deepest overlap over all contacts, zero when nothing overlaps
        max_penetration: f32 ["m"],
        /// kinetic energy of the dynamic bodies
        kinetic_energy: f64 ["J"],
    }
}

table! {
    /// One row per joint per sample, taken with the trajectory (step 0, every `--every`
    /// steps, the last step); written only when the scene has joints (hands). Units follow
    /// the joint: radians for revolute joints, metres for prismatic ones.
    pub struct JointRow<'a> in "joints" {
        /// simulated time of the sample
        time: f64 ["s"],
        /// joint name: `<hand>/<joint>` for a hand's joints (`hand/slide_left`)
        joint: &'a str [""],
        /// joint coordinate: angle (revolute) or slide (prismatic)
        position: f32 ["rad or m"],
        /// its rate
        velocity: f32 ["rad/s or m/s"],
        /// motor plus spring effort in the last sub-step: torque (revolute) or force (prismatic)
        effort: f32 ["N m or N"],
    }
}
