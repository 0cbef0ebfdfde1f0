//! Solver settings: one value per model, shared by every world built from it.

use glam::Vec3;

#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    /// gravity [m/s^2]
    pub gravity: Vec3,
    /// time step [s]
    pub dt: f32,
    /// sub-steps per step; each runs integrate, warm start, solve and relax
    pub substeps: u32,
    /// sub-steps of a step in which no contact involves a moving body, so only joints and
    /// free flight are solved (a hand moving in free air, objects falling); `None`: as many
    /// as `substeps`. Joints at fewer sub-steps are softer (their stiffness is capped at a
    /// quarter of the sub-step rate), which a hand touching nothing does not feel.
    pub free_substeps: Option<u32>,
    /// contact stiffness between two moving bodies [Hz]
    pub contact_hertz: f32,
    /// contact stiffness against static and kinematic bodies [Hz]; stiffer because the
    /// other side cannot give way
    pub static_contact_hertz: f32,
    /// contact damping ratio (dimensionless; above 1 is over-damped)
    pub contact_damping_ratio: f32,
    /// fastest speed at which the solver pushes overlapping bodies apart [m/s]
    pub contact_push_max_velocity: f32,
    /// overlap left uncorrected so resting contacts stay in touch [m]
    pub allowed_penetration: f32,
    /// contacts are created this far before touching, plus the distance the pair can close
    /// in one step [m]
    pub speculative_distance: f32,
    /// closing speeds below this do not bounce [m/s]
    pub restitution_threshold: f32,
    /// stiffness of the joint locks (anchors, orientations, couplings, limits) [Hz]; capped at a
    /// quarter of the sub-step rate
    pub joint_hertz: f32,
    /// their damping ratio
    pub joint_damping_ratio: f32,
    /// whether islands of resting bodies may fall asleep
    pub sleeping: bool,
    /// a body below this speed counts as resting [m/s]
    pub sleep_linear_velocity: f32,
    /// a body below this angular speed counts as resting [rad/s]
    pub sleep_angular_velocity: f32,
    /// how long every body of an island must rest before the island sleeps [s]
    pub time_to_sleep: f32,
    /// a body faster than this marks its world diverged [m/s]
    pub divergence_speed: f32,
}

/// Defaults for 20–60 mm objects at dt = 2 ms: four sub-steps; contacts as stiff as the
/// sub-step resolves (a spring is resolved up to about a quarter of the sub-step rate, 500 Hz
/// here), which keeps the sag of a ten-cube stack under 1 mm and transient overlap in a
/// falling pile of 100 cubes near 0.3 mm; 4 mm of speculative reach so that contacts exist
/// before a rotating cube's far edge arrives.
impl Default for Settings {
    fn default() -> Self {
        Settings {
            gravity: Vec3::new(0.0, 0.0, -9.81),
            dt: 0.002,
            substeps: 4,
            free_substeps: None,
            contact_hertz: 300.0,
            static_contact_hertz: 500.0,
            contact_damping_ratio: 5.0,
            contact_push_max_velocity: 0.5,
            allowed_penetration: 0.00005,
            speculative_distance: 0.004,
            restitution_threshold: 0.2,
            joint_hertz: 500.0,
            joint_damping_ratio: 2.0,
            sleeping: true,
            sleep_linear_velocity: 0.005,
            sleep_angular_velocity: 0.1,
            time_to_sleep: 0.5,
            divergence_speed: 100.0,
        }
    }
}

impl Settings {
    /// Checks every value; the error names the field and the value.
    pub fn validate(&self) -> Result<(), String> {
        let positive = |name: &str, v: f32| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(format!("{name} must be positive and finite, got {v}"))
            }
        };
        let non_negative = |name: &str, v: f32| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(format!("{name} must be zero or positive, got {v}"))
            }
        };
        if !self.gravity.is_finite() {
            return Err(format!("gravity must be finite, got {:?}", self.gravity.to_array()));
        }
        positive("dt", self.dt)?;
        if self.dt > 0.05 {
            return Err(format!("dt must be at most 0.05 s, got {}", self.dt));
        }
        if self.substeps == 0 || self.substeps > 64 {
            return Err(format!("substeps must be between 1 and 64, got {}", self.substeps));
        }
        if let Some(n) = self.free_substeps {
            if n == 0 || n > self.substeps {
                return Err(format!("free_substeps must be between 1 and substeps ({}), got {n}", self.substeps));
            }
        }
        positive("contact_hertz", self.contact_hertz)?;
        positive("static_contact_hertz", self.static_contact_hertz)?;
        non_negative("contact_damping_ratio", self.contact_damping_ratio)?;
        positive("contact_push_max_velocity", self.contact_push_max_velocity)?;
        non_negative("allowed_penetration", self.allowed_penetration)?;
        non_negative("speculative_distance", self.speculative_distance)?;
        non_negative("restitution_threshold", self.restitution_threshold)?;
        positive("joint_hertz", self.joint_hertz)?;
        non_negative("joint_damping_ratio", self.joint_damping_ratio)?;
        non_negative("sleep_linear_velocity", self.sleep_linear_velocity)?;
        non_negative("sleep_angular_velocity", self.sleep_angular_velocity)?;
        non_negative("time_to_sleep", self.time_to_sleep)?;
        positive("divergence_speed", self.divergence_speed)?;
        Ok(())
    }

    /// sub-steps of a step that solves contacts (`true`) or only joints and free flight
    pub fn substeps_for(&self, contacts: bool) -> u32 {
        if contacts {
            self.substeps
        } else {
            self.free_substeps.unwrap_or(self.substeps)
        }
    }

    /// sub-step length of a step that solves contacts [s]; contact forces are read with it
    pub fn substep_dt(&self) -> f32 {
        self.substep_dt_of(self.substeps)
    }

    /// sub-step length of a step of `substeps` sub-steps [s]
    pub fn substep_dt_of(&self, substeps: u32) -> f32 {
        self.dt / substeps as f32
    }
}
