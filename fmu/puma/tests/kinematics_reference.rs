//! Forward kinematics against roboticstoolbox-python (`fkine_all`, `fkine`) and Pinocchio
//! (joint placements `oMi`) at 256 random configurations spanning Table 1's position
//! ranges; data from tests/reference/make_core_reference.py.

mod support;

use puma::kinematics::{Pose, end_effector, joint_frames, link_frames};
use puma::{Mat3, Model, NJ, Vec3, Vec6};
use support::{Fields, read_npy};

/// Rotation (column-major) then translation, as the script writes a pose.
fn pose(f: &mut Fields) -> Pose {
    let v = f.take(12);
    Pose {
        rotation: Mat3::from_column_slice(&v[..9]),
        translation: Vec3::from_column_slice(&v[9..]),
    }
}

/// Largest entry-wise difference of rotation and translation (frames are within ~1.3 m
/// of the base, so this is also a relative error).
fn distance(a: &Pose, b: &Pose) -> (f64, f64) {
    (
        (a.rotation - b.rotation).amax(),
        (a.translation - b.translation).amax(),
    )
}

struct Case {
    q: Vec6,
    rtb_links: [Pose; NJ],
    rtb_fkine: Pose,
    pin_joints: [Pose; NJ],
    pin_flange: Pose,
}

fn cases() -> Vec<Case> {
    let t = read_npy("kinematics_reference.npy");
    assert!(t.rows >= 200, "need ≥ 200 configurations, got {}", t.rows);
    assert_eq!(t.cols, 6 + 12 * (NJ + 1 + NJ + 1));
    (0..t.rows)
        .map(|i| {
            let mut f = Fields::new(t.row(i));
            let q = f.vec6();
            let rtb_links = core::array::from_fn(|_| pose(&mut f));
            let rtb_fkine = pose(&mut f);
            let pin_joints = core::array::from_fn(|_| pose(&mut f));
            let pin_flange = pose(&mut f);
            Case {
                q,
                rtb_links,
                rtb_fkine,
                pin_joints,
                pin_flange,
            }
        })
        .collect()
}

struct Worst {
    what: &'static str,
    rot: f64,
    pos: f64,
}

impl Worst {
    fn new(what: &'static str) -> Self {
        Worst {
            what,
            rot: 0.0,
            pos: 0.0,
        }
    }
    fn add(&mut self, (r, p): (f64, f64)) {
        self.rot = self.rot.max(r);
        self.pos = self.pos.max(p);
    }
    fn check(&self, tol: f64) {
        eprintln!(
            "{:<38} max |ΔR| {:.1e}, max |Δp| {:.1e} m",
            self.what, self.rot, self.pos
        );
        assert!(
            self.rot <= tol && self.pos <= tol,
            "{}: |ΔR| {:.2e}, |Δp| {:.2e} > {tol:.0e}",
            self.what,
            self.rot,
            self.pos
        );
    }
}

#[test]
fn link_frames_and_end_effector_match_rtb_and_pinocchio() {
    let model = Model::puma560();
    let mut links = Worst::new("link_frames 1..6 vs rtb fkine_all");
    let mut ee_rtb = Worst::new("end_effector vs rtb fkine");
    let mut joints = Worst::new("joint_frames vs pin oMi");
    let mut ee_pin = Worst::new("end_effector vs pin oMi[6]·X6");
    let cases = cases();
    // The configurations cover the joint ranges, beyond ±π where Table 1 allows it.
    let reach = cases.iter().map(|c| c.q.amax()).fold(0.0, f64::max);
    assert!(reach > 7.0, "largest |q| drawn is only {reach}");
    for c in &cases {
        let ours = link_frames(&model, &c.q);
        assert_eq!(ours[0], Pose::IDENTITY, "frame 0 is the base");
        for i in 0..NJ {
            links.add(distance(&ours[i + 1], &c.rtb_links[i]));
        }
        let ee = end_effector(&model, &c.q);
        assert_eq!(ee, ours[NJ]);
        ee_rtb.add(distance(&ee, &c.rtb_fkine));
        ee_pin.add(distance(&ee, &c.pin_flange));
        let jf = joint_frames(&model, &c.q);
        for (f, want) in jf.iter().zip(&c.pin_joints) {
            joints.add(distance(f, want));
        }
    }
    for w in [&links, &ee_rtb, &joints, &ee_pin] {
        w.check(1e-12);
    }
}

#[test]
fn kinematics_do_not_depend_on_payload_or_friction() {
    let q = cases()[17].q;
    let base = link_frames(&Model::puma560(), &q);
    let other = Model::puma560()
        .with_payload_at(4.0, Vec3::new(0.0, 0.0, 0.1))
        .unwrap()
        .with_friction(true);
    assert_eq!(base, link_frames(&other, &q));
}
