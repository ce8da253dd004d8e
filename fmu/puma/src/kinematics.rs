//! Forward kinematics: the pose of every DH link frame and of the end effector.

use nalgebra::{Isometry3, Rotation3, Translation3, UnitQuaternion};

use crate::model::{Model, NJ};
use crate::{Mat3, Vec3, Vec6};

/// A rigid pose: rotation and translation of a frame in the base frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Orientation (columns are the frame's x, y, z axes in base coordinates).
    pub rotation: Mat3,
    /// Origin in base coordinates, m.
    pub translation: Vec3,
}

impl Pose {
    /// The base frame.
    pub const IDENTITY: Pose = Pose {
        rotation: Mat3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        translation: Vec3::new(0.0, 0.0, 0.0),
    };

    /// Composition `self · (rotation, translation)`.
    #[inline(always)]
    pub fn then(&self, rotation: &Mat3, translation: &Vec3) -> Pose {
        Pose {
            rotation: self.rotation * rotation,
            translation: self.translation + self.rotation * translation,
        }
    }

    /// The same pose as an nalgebra isometry (for viewers and users).
    pub fn to_isometry(&self) -> Isometry3<f64> {
        let rot = Rotation3::from_matrix_unchecked(self.rotation);
        Isometry3::from_parts(
            Translation3::from(self.translation),
            UnitQuaternion::from_rotation_matrix(&rot),
        )
    }
}

/// Rz(q).
#[inline(always)]
pub(crate) fn rot_z(q: f64) -> Mat3 {
    let (s, c) = q.sin_cos();
    Mat3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// Poses of the joint frames (DH frame i−1 rotated by q_i; joint axis = local z).
pub fn joint_frames(model: &Model, q: &Vec6) -> [Pose; NJ] {
    let mut frames = [Pose::IDENTITY; NJ];
    let mut parent = Pose::IDENTITY;
    for (i, body) in model.bodies().iter().enumerate() {
        let placed = parent.then(&body.placement_rot, &body.placement_pos);
        frames[i] = placed.then(&rot_z(q[i]), &Vec3::zeros());
        parent = frames[i];
    }
    frames
}

/// Poses of the DH link frames 0…6 (frame 0 is the base, frame 6 the flange).
pub fn link_frames(model: &Model, q: &Vec6) -> [Pose; NJ + 1] {
    let joints = joint_frames(model, q);
    let mut frames = [Pose::IDENTITY; NJ + 1];
    for i in 0..NJ {
        // DH frame i = joint frame i · Tz(d_i)·Tx(a_i)·Rx(α_i) = the next joint's placement.
        let (rot, pos) = if i + 1 < NJ {
            let b = &model.bodies()[i + 1];
            (b.placement_rot, b.placement_pos)
        } else {
            model.tool()
        };
        frames[i + 1] = joints[i].then(&rot, &pos);
    }
    frames
}

/// Pose of the end effector (DH frame 6).
pub fn end_effector(model: &Model, q: &Vec6) -> Pose {
    link_frames(model, q)[NJ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_pose_by_hand() {
        // At q = 0 the DH chain gives the flange at (a2 + a3, −d3, d1 + d4).
        let ee = end_effector(&Model::puma560(), &Vec6::zeros());
        let want = Vec3::new(0.4318 + 0.0203, -0.15005, 0.67183 + 0.4318);
        assert!((ee.translation - want).amax() < 1e-15, "{}", ee.translation);
        // Frame 6 axes: Rx(90)·Rx(0)·Rx(−90)·Rx(90)·Rx(−90)·Rx(0) = identity.
        assert!((ee.rotation - Mat3::identity()).amax() < 1e-15);
        // The base joint turns the whole arm about z.
        let q = Vec6::new(core::f64::consts::FRAC_PI_2, 0.0, 0.0, 0.0, 0.0, 0.0);
        let t = end_effector(&Model::puma560(), &q).translation;
        assert!(
            (t - Vec3::new(0.15005, 0.4521, 1.10363)).amax() < 1e-14,
            "{t}"
        );
    }

    #[test]
    fn link_frames_are_rigid_motions() {
        let q = Vec6::new(0.3, -1.2, 2.0, 0.7, -0.4, 1.1);
        for f in link_frames(&Model::puma560(), &q) {
            assert!((f.rotation.transpose() * f.rotation - Mat3::identity()).amax() < 1e-14);
            assert!((f.rotation.determinant() - 1.0).abs() < 1e-14);
        }
    }
}
