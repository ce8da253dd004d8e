//! The immutable robot model: the Robotics Toolbox PUMA 560 (Corke & Armstrong parameters).
//!
//! The numbers are those of roboticstoolbox-python's `models.DH.Puma560()` (standard DH,
//! link masses, centres of mass, principal inertias, motor armature Jm·G²), so that our
//! dynamics can be checked against rtb and Pinocchio to machine precision. The algorithms
//! in [`crate::dynamics`] never change a [`Model`]; their scratch space lives in
//! [`crate::Data`].

use nalgebra::{Matrix3, Vector3};

use crate::error::{PumaError, Result, finite};
use crate::{Mat3, Vec3, Vec6};

/// Number of joints.
pub const NJ: usize = 6;

/// Standard gravity used by rtb and by the paper, m/s².
pub const GRAVITY: f64 = 9.81;

/// One link as published: standard Denavit–Hartenberg geometry and inertial parameters
/// expressed in the link's own DH frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Link {
    /// DH offset along the previous z axis, m.
    pub d: f64,
    /// DH length along the new x axis, m.
    pub a: f64,
    /// DH twist about the new x axis, rad.
    pub alpha: f64,
    /// Mass, kg.
    pub mass: f64,
    /// Centre of mass in the link frame, m.
    pub com: Vec3,
    /// Rotational inertia about the centre of mass, in link-frame axes, kg·m².
    pub inertia: Mat3,
    /// Motor inertia reflected through the gear: Jm·G², kg·m².
    pub armature: f64,
    /// Viscous friction at the joint (B·G²), N·m·s/rad.
    pub viscous: f64,
    /// Coulomb friction at the joint for positive and negative velocity (Tc·G), N·m.
    /// rtb's convention: the second value is negative.
    pub coulomb: [f64; 2],
}

/// Actuator limits of the paper's Table 1, per joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Symmetric position range ±q_max, rad.
    pub position: [f64; NJ],
    /// Velocity limit, rad/s.
    pub velocity: [f64; NJ],
    /// Acceleration limit, rad/s².
    pub acceleration: [f64; NJ],
    /// Output torque limit, N·m.
    pub torque: [f64; NJ],
}

impl Limits {
    /// Table 1 of the paper (PR090 ×3, PR070, PW0701, PW0702 motors).
    pub const TABLE1: Limits = Limits {
        position: [5.585, 4.363, 4.712, 5.236, 3.491, 9.285],
        velocity: [2.6, 2.6, 2.6, 2.6, 4.33, 5.58],
        acceleration: [10.402, 10.402, 10.402, 10.402, 17.314, 22.340],
        torque: [206.0, 206.0, 206.0, 73.0, 54.0, 28.0],
    };
}

/// A point mass carried by the arm, fixed in the frame of link 6.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Payload {
    /// Mass, kg (the paper uses 2.5, its range is 2.5 to 4).
    pub mass: f64,
    /// Position in the link-6 frame, m. rtb's `payload(m)` puts it at the frame-6 origin
    /// (the wrist centre), which is our default too.
    pub position: Vec3,
}

impl Payload {
    /// The paper's payload: 2.5 kg at the frame-6 origin.
    pub const PAPER: Payload = Payload {
        mass: 2.5,
        position: Vector3::new(0.0, 0.0, 0.0),
    };
    /// No payload.
    pub const NONE: Payload = Payload {
        mass: 0.0,
        position: Vector3::new(0.0, 0.0, 0.0),
    };
}

/// A rigid body in its joint frame, ready for the recursive algorithms.
///
/// The joint frame of joint i is the DH frame i−1 rotated by q_i about its z axis; the
/// joint axis is therefore always +z, which keeps every algorithm specialised and short.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body {
    /// Rotation of this joint frame (at q_i = 0) in the parent joint frame: Rx(α_{i−1}).
    pub placement_rot: Mat3,
    /// (cos α_{i−1}, sin α_{i−1}) of that rotation, for the structured transforms.
    pub twist: (f64, f64),
    /// Origin of this joint frame in the parent joint frame, m.
    pub placement_pos: Vec3,
    /// Mass, kg.
    pub mass: f64,
    /// First moment m·c about the joint-frame origin, kg·m.
    pub first_moment: Vec3,
    /// Rotational inertia about the joint-frame origin, kg·m².
    pub inertia_origin: Mat3,
}

/// The immutable PUMA 560 model: geometry, inertia, payload, gravity, friction and limits.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    links: [Link; NJ],
    payload: Payload,
    gravity: Vec3,
    friction: bool,
    limits: Limits,
    bodies: [Body; NJ],
    tool_rot: Mat3,
    tool_pos: Vec3,
}

fn rot_x(angle: f64) -> Mat3 {
    let (s, c) = angle.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}

/// Skew-symmetric cross-product matrix \[v\]×.
pub fn skew(v: &Vec3) -> Mat3 {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

impl Model {
    /// The rtb `Puma560()` model with the paper's 2.5 kg payload, Table 1 limits, gravity
    /// 9.81 m/s² along −z and no friction.
    pub fn puma560() -> Self {
        Self::puma560_with(Payload::PAPER)
    }

    /// The rtb model with an arbitrary payload.
    ///
    /// # Panics
    /// Never for finite payloads ≥ 0; use [`Model::with_payload`] for validated input.
    pub fn puma560_with(payload: Payload) -> Self {
        let h = core::f64::consts::FRAC_PI_2;
        let diag = |x: f64, y: f64, z: f64| Matrix3::from_diagonal(&Vector3::new(x, y, z));
        // Jm·G² and friction·G exactly as rtb computes them from Jm, G, B, Tc.
        let g = [-62.6111, 107.815, -53.7063, 76.0364, 71.923, 76.686];
        let jm = [200e-6, 200e-6, 200e-6, 33e-6, 33e-6, 33e-6];
        let b = [1.48e-3, 0.817e-3, 1.38e-3, 71.2e-6, 82.6e-6, 36.7e-6];
        let tc = [
            [0.395, -0.435],
            [0.126, -0.071],
            [0.132, -0.105],
            [11.2e-3, -16.9e-3],
            [9.26e-3, -14.5e-3],
            [3.96e-3, -10.5e-3],
        ];
        let geometry = [
            (0.67183, 0.0, h),
            (0.0, 0.4318, 0.0),
            (0.15005, 0.0203, -h),
            (0.4318, 0.0, h),
            (0.0, 0.0, -h),
            (0.0, 0.0, 0.0),
        ];
        let mass = [0.0, 17.4, 4.8, 0.82, 0.34, 0.09];
        let com = [
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(-0.3638, 0.006, 0.2275),
            Vector3::new(-0.0203, -0.0141, 0.070),
            Vector3::new(0.0, 0.019, 0.0),
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(0.0, 0.0, 0.032),
        ];
        let inertia = [
            diag(0.0, 0.35, 0.0),
            diag(0.13, 0.524, 0.539),
            diag(0.066, 0.086, 0.0125),
            diag(1.8e-3, 1.3e-3, 1.8e-3),
            diag(0.3e-3, 0.4e-3, 0.3e-3),
            diag(0.15e-3, 0.15e-3, 0.04e-3),
        ];
        let links = core::array::from_fn(|i| {
            let (d, a, alpha) = geometry[i];
            let gi = g[i];
            Link {
                d,
                a,
                alpha,
                mass: mass[i],
                com: com[i],
                inertia: inertia[i],
                armature: jm[i] * gi * gi,
                viscous: b[i] * gi * gi,
                coulomb: [tc[i][0] * gi.abs(), tc[i][1] * gi.abs()],
            }
        });
        Self::from_links(links, payload, Limits::TABLE1)
    }

    /// Builds a model from DH links, a payload and limits. Gravity is 9.81 m/s² along −z,
    /// friction off.
    pub fn from_links(links: [Link; NJ], payload: Payload, limits: Limits) -> Self {
        let mut model = Model {
            links,
            payload,
            gravity: Vector3::new(0.0, 0.0, -GRAVITY),
            friction: false,
            limits,
            bodies: [Body {
                placement_rot: Mat3::identity(),
                twist: (1.0, 0.0),
                placement_pos: Vec3::zeros(),
                mass: 0.0,
                first_moment: Vec3::zeros(),
                inertia_origin: Mat3::zeros(),
            }; NJ],
            tool_rot: Mat3::identity(),
            tool_pos: Vec3::zeros(),
        };
        model.rebuild();
        model
    }

    /// Derives the joint-frame bodies from the DH links and the payload.
    fn rebuild(&mut self) {
        let mut parent_rot = Mat3::identity();
        let mut parent_pos = Vec3::zeros();
        let mut parent_twist = (1.0, 0.0);
        for (i, link) in self.links.iter().enumerate() {
            // DH: frame_i = frame_{i-1} · Rz(q_i) · Tz(d_i) · Tx(a_i) · Rx(α_i).
            let dh_rot = rot_x(link.alpha);
            let dh_pos = Vector3::new(link.a, 0.0, link.d);
            let mut mass = link.mass;
            let c = dh_rot * link.com + dh_pos;
            let mut first_moment = c * link.mass;
            let sc = skew(&c);
            let mut inertia_origin =
                dh_rot * link.inertia * dh_rot.transpose() - sc * sc * link.mass;
            if i == NJ - 1 && self.payload.mass != 0.0 {
                let p = dh_rot * self.payload.position + dh_pos;
                let sp = skew(&p);
                mass += self.payload.mass;
                first_moment += p * self.payload.mass;
                inertia_origin -= sp * sp * self.payload.mass;
            }
            self.bodies[i] = Body {
                placement_rot: parent_rot,
                twist: parent_twist,
                placement_pos: parent_pos,
                mass,
                first_moment,
                inertia_origin,
            };
            parent_rot = dh_rot;
            parent_pos = dh_pos;
            parent_twist = (link.alpha.cos(), link.alpha.sin());
        }
        self.tool_rot = parent_rot;
        self.tool_pos = parent_pos;
    }

    /// The same model carrying another payload at the frame-6 origin.
    pub fn with_payload(&self, mass: f64) -> Result<Self> {
        self.with_payload_at(mass, Vec3::zeros())
    }

    /// The same model carrying a point mass `mass` at `position` (link-6 frame).
    pub fn with_payload_at(&self, mass: f64, position: Vec3) -> Result<Self> {
        let mass = finite("payload", mass)?;
        if mass < 0.0 {
            return Err(PumaError::OutOfRange {
                name: "payload",
                value: mass,
                expected: "≥ 0 kg",
            });
        }
        for k in 0..3 {
            finite("payload.position", position[k])?;
        }
        let mut m = self.clone();
        m.payload = Payload { mass, position };
        m.rebuild();
        Ok(m)
    }

    /// The same model with viscous + Coulomb friction switched on or off.
    pub fn with_friction(&self, on: bool) -> Self {
        let mut m = self.clone();
        m.friction = on;
        m
    }

    /// The same model with other actuator limits.
    pub fn with_limits(&self, limits: Limits) -> Result<Self> {
        for i in 0..NJ {
            for (name, v) in [
                ("limits.position", limits.position[i]),
                ("limits.velocity", limits.velocity[i]),
                ("limits.acceleration", limits.acceleration[i]),
                ("tau_max", limits.torque[i]),
            ] {
                finite(name, v)?;
                if v <= 0.0 {
                    return Err(PumaError::OutOfRange {
                        name,
                        value: v,
                        expected: "> 0",
                    });
                }
            }
        }
        let mut m = self.clone();
        m.limits = limits;
        Ok(m)
    }

    /// The published links.
    pub fn links(&self) -> &[Link; NJ] {
        &self.links
    }
    /// The bodies in joint frames (payload merged into body 6).
    pub fn bodies(&self) -> &[Body; NJ] {
        &self.bodies
    }
    /// The payload.
    pub fn payload(&self) -> Payload {
        self.payload
    }
    /// Gravity vector in the base frame, m/s².
    pub fn gravity(&self) -> Vec3 {
        self.gravity
    }
    /// Whether friction is included in the dynamics.
    pub fn friction(&self) -> bool {
        self.friction
    }
    /// The actuator limits.
    pub fn limits(&self) -> &Limits {
        &self.limits
    }
    /// Motor armature per joint, kg·m².
    pub fn armature(&self) -> Vec6 {
        Vec6::from_fn(|i, _| self.links[i].armature)
    }
    /// Pose of DH frame 6 in the joint-6 frame (rotation, translation).
    pub fn tool(&self) -> (Mat3, Vec3) {
        (self.tool_rot, self.tool_pos)
    }

    /// Friction torque that the actuators must overcome at velocity `v` (zero when off):
    /// B·G²·q̇ + |G|·Tc±, with Tc± chosen by the sign of the joint velocity. Coulomb friction
    /// is zero at exactly zero velocity, as in rtb.
    ///
    /// Sign: this is **minus** rtb's `friction(q̇)`, which returns the torque the friction
    /// applies (negative for q̇ > 0); rtb's `rne` subtracts its value, [`crate::dynamics::rnea`]
    /// adds this one, so the dynamics agree (tests/friction_reference.rs).
    pub fn friction_torque(&self, v: &Vec6) -> Vec6 {
        if !self.friction {
            return Vec6::zeros();
        }
        Vec6::from_fn(|i, _| {
            let l = &self.links[i];
            let coulomb = if v[i] > 0.0 {
                l.coulomb[0]
            } else if v[i] < 0.0 {
                l.coulomb[1]
            } else {
                0.0
            };
            l.viscous * v[i] + coulomb
        })
    }
}

impl Default for Model {
    fn default() -> Self {
        Self::puma560()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn payload_is_validated() {
        let m = Model::puma560();
        assert!(matches!(
            m.with_payload(-1.0),
            Err(PumaError::OutOfRange {
                name: "payload",
                ..
            })
        ));
        assert!(matches!(
            m.with_payload(f64::NAN),
            Err(PumaError::NotFinite {
                name: "payload",
                ..
            })
        ));
        let heavy = m.with_payload(4.0).unwrap();
        // rtb puts the payload at the frame-6 origin: link 6 gets 0.09 + 4 kg.
        assert_eq!(heavy.bodies()[5].mass, 4.09);
    }

    #[test]
    fn armature_is_jm_g_squared() {
        let a = Model::puma560().armature();
        assert!((a[0] - 0.784029968642).abs() < 1e-12);
        assert!((a[5] - 0.194064505668).abs() < 1e-12);
    }

    #[test]
    fn friction_matches_rtb_conventions() {
        let m = Model::puma560().with_friction(true);
        let v = Vec6::new(1.0, -1.0, 0.0, 0.0, 0.0, 0.0);
        let f = m.friction_torque(&v);
        // Joint 1: B·G² + Tc⁺·|G| = 1.48e-3·62.6111² + 0.395·62.6111.
        assert!((f[0] - (1.48e-3 * 62.6111f64.powi(2) + 0.395 * 62.6111)).abs() < 1e-12);
        assert!((f[1] - (-0.817e-3 * 107.815f64.powi(2) - 0.071 * 107.815)).abs() < 1e-12);
        assert_eq!(f[2], 0.0);
        assert_eq!(Model::puma560().friction_torque(&v), Vec6::zeros());
    }
}
