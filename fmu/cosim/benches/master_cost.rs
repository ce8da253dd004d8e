//! The Rust master's own cost: the paper run measured on the two FMU archives
//! ([`Loop::measure`] of [`Master`], what `puma-cosim batch` runs) against the same run in the
//! native loop ([`Native`]), in interleaved pairs (alternating order) so that both sides
//! of a ratio see the same machine; the summary is the median of the pairs' ratios.
//!
//!     cargo bench -p puma-cosim --bench master_cost [-- ROUNDS]
//!
//! The FMUs come from target/fmu (`bash fmu/build.sh`).

use std::path::PathBuf;
use std::time::Instant;

use puma::metrics::Criterion;
use puma_cosim::assign::Assignment;
use puma_cosim::experiment::Experiment;
use puma_cosim::fmu::Master;
use puma_cosim::measure::Loop;
use puma_cosim::native::Native;

fn fmu_dir() -> PathBuf {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(|t| root.join(t))
        .unwrap_or_else(|| root.join("target"));
    target.join("fmu")
}

fn main() {
    let rounds: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(41);
    let dir = fmu_dir();
    let master = Master::load(dir.join("PumaPlant.fmu"), dir.join("PumaController.fmu"))
        .expect("the FMUs (bash fmu/build.sh)");
    let native = Native::new();
    let exp = Experiment::new(6.0, 1e-3).unwrap();
    let parse = |v: &[&str]| -> Vec<Assignment> {
        v.iter().map(|s| Assignment::parse(s).unwrap()).collect()
    };
    // The paper's fault case 1 under the tuned PID: tolerated, so both run the whole 6 s.
    let mut ps = parse(&["fault.kind=constant", "fault.joint=2", "fault.amplitude=40"]);
    let mut cs = parse(&["mode=pid", "preset=tuned"]);
    // More parameters: `plant:NAME=VALUE`, `controller:NAME=VALUE`.
    for a in std::env::args().skip(1) {
        if let Some(x) = a.strip_prefix("plant:") {
            ps.push(Assignment::parse(x).unwrap());
        } else if let Some(x) = a.strip_prefix("controller:") {
            cs.push(Assignment::parse(x).unwrap());
        }
    }
    let crit = Criterion::default();
    let fmu = || {
        let t0 = Instant::now();
        let m = master.measure(&exp, &ps, &cs, crit, false).unwrap();
        assert!(m.metrics.tolerated() && m.metrics.points == 6001);
        t0.elapsed().as_secs_f64()
    };
    let nat = || {
        let t0 = Instant::now();
        let m = native.measure(&exp, &ps, &cs, crit, false).unwrap();
        assert!(m.metrics.tolerated() && m.metrics.points == 6001);
        t0.elapsed().as_secs_f64()
    };
    // `profile`: the master's runs only, then a pause (the FMUs stay extracted, so that a
    // profiler attached to the process finds their symbols); `profile-native`: the native
    // loop's runs only, for the same profiler.
    if std::env::args().any(|a| a == "profile") {
        for _ in 0..rounds {
            fmu();
        }
        eprintln!("profile: done");
        std::thread::sleep(std::time::Duration::from_secs(60));
        return;
    }
    if std::env::args().any(|a| a == "profile-native") {
        for _ in 0..rounds {
            nat();
        }
        return;
    }
    let (mut a, mut b, mut r) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..=rounds {
        let (x, y) = if k % 2 == 0 {
            let x = fmu();
            (x, nat())
        } else {
            let y = nat();
            (fmu(), y)
        };
        if k > 0 {
            // Round 0 warms the caches.
            a.push(x);
            b.push(y);
            r.push(x / y);
        }
    }
    // The cost of a run of one step: instantiation, parameters, initialization, gain design.
    let one = Experiment::new(1e-3, 1e-3).unwrap();
    let (mut fa, mut na) = (Vec::new(), Vec::new());
    for _ in 0..rounds {
        let t0 = Instant::now();
        master.measure(&one, &ps, &cs, crit, false).unwrap();
        fa.push(t0.elapsed().as_secs_f64());
        let t0 = Instant::now();
        native.measure(&one, &ps, &cs, crit, false).unwrap();
        na.push(t0.elapsed().as_secs_f64());
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let (fm, nm, rm) = (median(&mut a), median(&mut b), median(&mut r));
    println!(
        "master_cost ({rounds} interleaved pairs, the paper run, 6 s at 1 ms): Rust master on the FMU archives {:.2} ms, native loop {:.2} ms; ratio (median of the pairs) {rm:.3} x (quartiles {:.3} … {:.3}; aim <= 1.1)",
        1e3 * fm,
        1e3 * nm,
        r[rounds / 4],
        r[3 * rounds / 4],
    );
    let (f1, n1) = (median(&mut fa), median(&mut na));
    println!(
        "of which a run of one step (instantiate, parameters, initialization, design): master {:.2} ms, native {:.2} ms; per step: master {:.2} us, native {:.2} us ({:.3} x)",
        1e3 * f1,
        1e3 * n1,
        1e6 * (fm - f1) / 6000.0,
        1e6 * (nm - n1) / 6000.0,
        (fm - f1) / (nm - n1),
    );
}
