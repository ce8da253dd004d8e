//! The control law term by term, against values derived by hand and Pinocchio's rnea:
//! conditional-integration anti-windup, derivative on the measurement or the error, the
//! inverse-dynamics feed-forward and gravity compensation.

mod support;

use puma::control::{
    Compensation, ControlLaw, Controller, DerivativeOn, Gain, Mode, PidGains, Preset,
};
use puma::fault::Fault;
use puma::plant::{Plant, PlantSettings};
use puma::trajectory::{Order, Trajectory};
use puma::{Model, Vec6};
use support::{Fields, read_npy};

fn v6(a: [f64; 6]) -> Vec6 {
    Vec6::from_row_slice(&a)
}

fn pid_law(
    pid: PidGains,
    derivative: DerivativeOn,
    compensation: Compensation,
    tau_max: Vec6,
    anti_windup: bool,
) -> ControlLaw {
    ControlLaw {
        mode: Mode::Pid,
        pid,
        feedback: Gain::zeros(),
        feedback_ki: Vec6::zeros(),
        derivative,
        compensation,
        tau_max,
        anti_windup,
    }
}

fn assert_close(what: &str, got: &Vec6, want: &Vec6, tol: f64) {
    let d = (got - want).amax();
    assert!(
        d <= tol * want.amax().max(1.0),
        "{what}: got {got:?}, want {want:?} (|Δ| = {d:.2e})"
    );
}

/// Runs the anti-windup scenario below and returns (u_k, z_k) after each update.
fn windup_run(anti_windup: bool) -> Vec<(Vec6, Vec6)> {
    // Constant setpoint q_d = 0, so e = −q. Kp = 100, Ki = 10, Kd = 100 on joint 3 only
    // (on the measurement), deliberately small limits so that the boundary case is exact.
    let law = pid_law(
        PidGains {
            kp: Vec6::repeat(100.0),
            ki: Vec6::repeat(10.0),
            kd: v6([0.0, 0.0, 100.0, 0.0, 0.0, 0.0]),
        },
        DerivativeOn::Measurement,
        Compensation::None,
        v6([200.0, 100.0, 200.0, 50.0, 50.0, 50.0]),
        anti_windup,
    );
    let z = Vec6::zeros();
    let traj = Trajectory::new(z, z, 0.0, 1.0, Order::Quintic).unwrap();
    let mut c = Controller::new(law, traj, Model::puma560(), 0.0).unwrap();
    // Joints 5 and 6 start with an integral of 10 (Ki z = 100 N·m).
    let mut s = c.state();
    s.integral = v6([0.0, 0.0, 0.0, 0.0, 10.0, 10.0]);
    c.set_state(&s);
    let calls = [
        (
            0.0,
            [-3.0, -1.0, -1.0, 1.0, 0.2, -0.1],
            [0.0, 0.0, 5.0, 0.0, 0.0, 0.0],
        ),
        (0.1, [-1.0, -1.0, -1.0, 1.0, 0.2, -0.1], [0.0; 6]),
        (0.3, [-1.0, -1.0, -1.0, 0.5, 0.2, -0.1], [0.0; 6]),
        (0.4, [-1.0, -1.0, -1.0, 0.5, 0.2, -0.1], [0.0; 6]),
    ];
    calls
        .iter()
        .map(|(t, q, qd)| {
            let u = c.update(*t, &v6(*q), &v6(*qd)).unwrap();
            (u, *c.integral())
        })
        .collect()
}

#[test]
fn anti_windup_freezes_only_while_saturated_towards_the_error() {
    // By hand, e_k = −q_k, u = 100 e + 10 z − Kd q̇, limits (200, 100, 200, 50, 50, 50):
    //
    // t = 0:   e = (3, 1, 1, −1, −0.2, 0.1), z = (0, 0, 0, 0, 10, 10)
    //          u = (300, 100, 100 − 500, −100, −20 + 100, 10 + 100)
    //          joint 1: 300 > 200 towards e            → frozen
    //          joint 2: |u| = 100 is not above 100      → integrates
    //          joint 3: |−400| > 200 but against e > 0  → integrates
    //          joint 4: −100 < −50 towards e < 0        → frozen
    //          joint 5: 80 > 50 against e < 0 (unwinds) → integrates
    //          joint 6: 110 > 50 towards e > 0          → frozen
    // t = 0.1: z = (0, 0.1, 0.1, 0, 10 − 0.02, 10)
    //          e = (1, 1, 1, −1, −0.2, 0.1), u = (100, 101, 101, −100, 79.8, 110)
    //          joint 1 back within its limit → integrates again; joint 2 now 101 > 100
    //          → frozen; joints 4 and 6 stay frozen
    // t = 0.3: z = (0.2, 0.1, 0.3, 0, 9.98 − 0.04, 10)     (dt = 0.2)
    //          e = (1, 1, 1, −0.5, −0.2, 0.1), u = (102, 101, 103, −50, 79.4, 110)
    //          joint 4: |−50| is not above 50 → integrates again
    // t = 0.4: z = (0.3, 0.1, 0.4, −0.05, 9.92, 10)
    //          u = (103, 101, 104, −50.5, 79.2, 110)
    let want = [
        (
            [300.0, 100.0, -400.0, -100.0, 80.0, 110.0],
            [0.0, 0.0, 0.0, 0.0, 10.0, 10.0],
        ),
        (
            [100.0, 101.0, 101.0, -100.0, 79.8, 110.0],
            [0.0, 0.1, 0.1, 0.0, 9.98, 10.0],
        ),
        (
            [102.0, 101.0, 103.0, -50.0, 79.4, 110.0],
            [0.2, 0.1, 0.3, 0.0, 9.94, 10.0],
        ),
        (
            [103.0, 101.0, 104.0, -50.5, 79.2, 110.0],
            [0.3, 0.1, 0.4, -0.05, 9.92, 10.0],
        ),
    ];
    for (k, ((u, z), (wu, wz))) in windup_run(true).iter().zip(&want).enumerate() {
        assert_close(&format!("u at update {k}"), u, &v6(*wu), 1e-13);
        assert_close(&format!("z at update {k}"), z, &v6(*wz), 1e-13);
    }
    // Without anti-windup every joint integrates e at every step (left Riemann sum):
    // z1 = z0 + 0.1 e0, z2 = z1 + 0.2 e1, z3 = z2 + 0.1 e2.
    let free = [
        [0.0, 0.0, 0.0, 0.0, 10.0, 10.0],
        [0.3, 0.1, 0.1, -0.1, 9.98, 10.01],
        [0.5, 0.3, 0.3, -0.3, 9.94, 10.03],
        [0.6, 0.4, 0.4, -0.35, 9.92, 10.04],
    ];
    for (k, ((_, z), wz)) in windup_run(false).iter().zip(&free).enumerate() {
        assert_close(&format!("z without anti-windup at {k}"), z, &v6(*wz), 1e-13);
    }
}

#[test]
fn anti_windup_in_the_closed_loop_with_a_saturating_step() {
    // The paper's move made in 0.2 s instead of 5 s, tuned PID with gravity compensation
    // and Table 1 limits: the command leaves the actuators' range on several joints. Check
    // at every step that the integral moved by exactly e_{k−1}·h except on the joints whose
    // command exceeded τ_max towards e_{k−1}, and that every frozen joint integrates again
    // once its command is back in range.
    let model = Model::puma560();
    let tau_max = Vec6::from_row_slice(&model.limits().torque);
    let traj = Trajectory::new(
        Vec6::repeat(1.0),
        v6([1.5, 3.0, 4.0, 1.5, 1.5, 1.5]),
        0.0,
        0.2,
        Order::Septic,
    )
    .unwrap();
    let v = Preset::Tuned.values(Mode::Pid).unwrap();
    let run = |anti_windup: bool| {
        let law = pid_law(v.pid, v.derivative, v.compensation, tau_max, anti_windup);
        let mut ctrl = Controller::new(law, traj, model.clone(), 0.0).unwrap();
        let mut plant = Plant::new(
            model.clone(),
            Fault::none(),
            PlantSettings::default(),
            traj.start(),
            Vec6::zeros(),
        )
        .unwrap();
        let h = 1e-3;
        let mut frozen = 0usize;
        // Per joint: frozen at some step, and integrating again after its last freeze.
        let mut was_frozen = [false; 6];
        let mut resumed = [false; 6];
        let mut max_z = Vec6::zeros();
        let mut prev: Option<(Vec6, Vec6, Vec6)> = None; // (u, e, z) of the last update
        for k in 0..=3000 {
            let t = k as f64 * h;
            let u = ctrl.update(t, plant.q(), plant.qd()).unwrap();
            let (e, z) = (*ctrl.error(), *ctrl.integral());
            if let Some((pu, pe, pz)) = prev {
                for i in 0..6 {
                    let sat = pu[i].abs() > tau_max[i] && pu[i] * pe[i] > 0.0;
                    let step = z[i] - pz[i];
                    if anti_windup && sat {
                        assert_eq!(step, 0.0, "joint {} integrated at t = {t}", i + 1);
                        frozen += 1;
                        was_frozen[i] = true;
                        resumed[i] = false;
                    } else {
                        let want = pe[i] * h;
                        assert!(
                            (step - want).abs() <= 1e-15 * (1.0 + pz[i].abs()),
                            "joint {} at t = {t}: dz = {step:e}, e·h = {want:e}",
                            i + 1
                        );
                        if was_frozen[i] && step != 0.0 {
                            resumed[i] = true;
                        }
                    }
                }
            }
            max_z = max_z.sup(&z.abs());
            prev = Some((u, e, z));
            plant.step(t, h, &u).unwrap();
        }
        let final_e = (traj.goal() - plant.q()).amax();
        (frozen, was_frozen, resumed, max_z, final_e)
    };
    let (frozen, was_frozen, resumed, z_aw, e_aw) = run(true);
    let (none, _, _, z_free, _) = run(false);
    eprintln!(
        "saturating step: {frozen} joint-steps frozen (joints {was_frozen:?}); max |z| with anti-windup {:.4}, without {:.4} rad·s; |e(3 s)| {e_aw:.1e} rad",
        z_aw.amax(),
        z_free.amax()
    );
    assert!(frozen >= 20, "the step saturated only {frozen} joint-steps");
    assert!(
        was_frozen.iter().filter(|x| **x).count() >= 2,
        "frozen joints: {was_frozen:?}"
    );
    assert_eq!(resumed, was_frozen, "every frozen joint integrates again");
    assert_eq!(none, 0);
    // Freezing limits the wind-up on every joint that saturated.
    assert!(z_aw.amax() < z_free.amax());
    assert!(e_aw < 1e-2, "the loop converges: |e(3 s)| = {e_aw}");
}

#[test]
fn pid_terms_by_hand_with_derivative_on_measurement_and_on_error() {
    // Quintic 0 → δ over 1 s. By hand, s(τ) = 10τ³ − 15τ⁴ + 6τ⁵:
    //   τ = 1/4: s = 0.103515625, s′ = 1.0546875, s″ = 5.625
    //   τ = 1/2: s = 0.5,         s′ = 1.875,     s″ = 0
    let delta = v6([1.0, 2.0, -1.0, 0.5, 4.0, -2.0]);
    let traj = Trajectory::new(Vec6::zeros(), delta, 0.0, 1.0, Order::Quintic).unwrap();
    let (s_a, ds_a, dds_a) = (0.103515625, 1.0546875, 5.625);
    let (s_b, ds_b) = (0.5, 1.875);
    let sp = traj.at(0.25);
    assert_close("q_d(1/4)", &sp.q, &(delta * s_a), 1e-15);
    assert_close("q̇_d(1/4)", &sp.qd, &(delta * ds_a), 1e-15);
    assert_close("q̈_d(1/4)", &sp.qdd, &(delta * dds_a), 1e-15);

    let kp = v6([100.0, 200.0, 50.0, 20.0, 10.0, 5.0]);
    let ki = v6([10.0, 20.0, 30.0, 40.0, 50.0, 60.0]);
    let kd = v6([5.0, 10.0, 2.0, 1.0, 0.5, 0.25]);
    let (q_a, qd_a) = (
        v6([0.1, 0.2, -0.1, 0.05, 0.4, -0.2]),
        v6([1.0, 2.0, -1.0, 0.5, 4.0, -2.0]),
    );
    let (q_b, qd_b) = (
        v6([0.45, 1.1, -0.55, 0.2, 2.1, -0.9]),
        v6([1.9, 3.5, -2.0, 1.0, 7.0, -3.5]),
    );
    let e_a = delta * s_a - q_a;
    let e_b = delta * s_b - q_b;
    let z_b = e_a * 0.25; // left Riemann sum over [1/4, 1/2]
    let expected = |d_a: Vec6, d_b: Vec6| {
        (
            kp.component_mul(&e_a) + kd.component_mul(&d_a),
            kp.component_mul(&e_b) + ki.component_mul(&z_b) + kd.component_mul(&d_b),
        )
    };
    for (derivative, (want_a, want_b)) in [
        // u = Kp e + Ki z − Kd q̇: the reference velocity never enters.
        (DerivativeOn::Measurement, expected(-qd_a, -qd_b)),
        // u = Kp e + Ki z + Kd (q̇_d − q̇).
        (
            DerivativeOn::Error,
            expected(delta * ds_a - qd_a, delta * ds_b - qd_b),
        ),
    ] {
        let law = pid_law(
            PidGains { kp, ki, kd },
            derivative,
            Compensation::None,
            Vec6::repeat(1e6),
            true,
        );
        let mut c = Controller::new(law, traj, Model::puma560(), 0.0).unwrap();
        let u_a = c.update(0.25, &q_a, &qd_a).unwrap();
        assert_close(&format!("{derivative:?}: u(1/4)"), &u_a, &want_a, 1e-14);
        assert_close("e(1/4)", c.error(), &e_a, 1e-15);
        assert_eq!(*c.integral(), Vec6::zeros());
        let u_b = c.update(0.5, &q_b, &qd_b).unwrap();
        assert_close(&format!("{derivative:?}: u(1/2)"), &u_b, &want_b, 1e-14);
        assert_close("z(1/2)", c.integral(), &z_b, 1e-15);
    }
}

#[test]
fn feedforward_and_gravity_compensation_match_pinocchio() {
    // Rows: trajectories (5th and 7th degree) evaluated by the script, Pinocchio's rnea at
    // the setpoint (q_d, q̇_d, q̈_d) and its gravity at the measured q, payloads 0, 2.5, 4.
    let t = read_npy("control_reference.npy");
    assert!(t.rows >= 36, "{} rows", t.rows);
    let kp = v6([450.0, 1200.0, 200.0, 120.0, 120.0, 120.0]);
    let ki = v6([300.0, 1200.0, 500.0, 500.0, 500.0, 500.0]);
    let kd = v6([20.0, 200.0, 20.0, 50.0, 50.0, 50.0]);
    let z = v6([0.01, -0.02, 0.03, -0.04, 0.05, -0.06]);
    let mut worst_sp = 0.0f64;
    let mut worst_u = 0.0f64;
    let mut moving = 0;
    for r in 0..t.rows {
        let mut f = Fields::new(t.row(r));
        let payload = f.take(1)[0];
        let order = Order::from_degree(f.take(1)[0]).unwrap();
        let (start, goal) = (f.vec6(), f.vec6());
        let (t0, duration, time) = (f.take(1)[0], f.take(1)[0], f.take(1)[0]);
        let (q, qd) = (f.vec6(), f.vec6());
        let (q_des, qd_des, qdd_des) = (f.vec6(), f.vec6(), f.vec6());
        let (rnea_des, gravity) = (f.vec6(), f.vec6());
        let traj = Trajectory::new(start, goal, t0, duration, order).unwrap();
        let sp = traj.at(time);
        for (x, y) in [(sp.q, q_des), (sp.qd, qd_des), (sp.qdd, qdd_des)] {
            worst_sp = worst_sp.max((x - y).amax() / y.amax().max(1.0));
        }
        if qdd_des.amax() > 0.1 && qd_des.amax() > 0.1 {
            moving += 1;
        }
        let model = Model::puma560().with_payload(payload).unwrap();
        let e = q_des - q;
        let pid_err =
            kp.component_mul(&e) + ki.component_mul(&z) + kd.component_mul(&(qd_des - qd));
        let pid_meas = kp.component_mul(&e) + ki.component_mul(&z) - kd.component_mul(&qd);
        for (derivative, compensation, want) in [
            (DerivativeOn::Error, Compensation::None, pid_err),
            (
                DerivativeOn::Error,
                Compensation::Feedforward,
                pid_err + rnea_des,
            ),
            (
                DerivativeOn::Measurement,
                Compensation::Feedforward,
                pid_meas + rnea_des,
            ),
            (
                DerivativeOn::Error,
                Compensation::Gravity,
                pid_err + gravity,
            ),
        ] {
            let law = pid_law(
                PidGains { kp, ki, kd },
                derivative,
                compensation,
                Vec6::repeat(1e6),
                true,
            );
            let mut c = Controller::new(law, traj, model.clone(), 0.0).unwrap();
            let mut s = c.state();
            s.integral = z;
            c.set_state(&s);
            let u = c.update(time, &q, &qd).unwrap();
            let err = (u - want).amax() / want.amax();
            worst_u = worst_u.max(err);
            assert!(
                err <= 1e-12,
                "row {r} ({payload} kg, {order:?}, t = {time}), {derivative:?} + {compensation:?}: \
                 u = {u:?}, want {want:?} (relative {err:.2e})"
            );
        }
    }
    eprintln!(
        "setpoints vs Python: max relative error {worst_sp:.1e}; u vs PID + pin.rnea / pin gravity: {worst_u:.1e}"
    );
    assert!(worst_sp <= 1e-13);
    assert!(moving >= 12, "only {moving} rows with a moving setpoint");
}
