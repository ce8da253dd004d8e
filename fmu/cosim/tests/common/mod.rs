//! Shared helpers of the integration tests: the FMUs (built once per test binary), the
//! `puma-cosim` binary and a CSV reader.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::Once;

/// The workspace root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .expect("workspace root")
}

/// Where `bash fmu/build.sh` puts the FMUs.
pub fn fmu_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join("target"))
        .join("fmu")
}

static BUILD: Once = Once::new();

/// Builds the FMUs with `bash fmu/build.sh` (once per test binary; a no-op rebuild when
/// they are current) and returns (PumaPlant.fmu, PumaController.fmu).
pub fn fmus() -> (PathBuf, PathBuf) {
    BUILD.call_once(|| {
        let out = Command::new("bash")
            .arg("fmu/build.sh")
            .current_dir(root())
            .output()
            .expect("running bash fmu/build.sh");
        assert!(
            out.status.success(),
            "bash fmu/build.sh failed:\n{}\n{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    });
    let dir = fmu_dir();
    let (p, c) = (dir.join("PumaPlant.fmu"), dir.join("PumaController.fmu"));
    assert!(
        p.is_file() && c.is_file(),
        "fmu/build.sh did not write {p:?} and {c:?}"
    );
    (p, c)
}

/// Runs the `puma-cosim` binary in the workspace root.
pub fn cosim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_puma-cosim"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("running puma-cosim")
}

/// Runs `puma-cosim` and insists on success.
pub fn cosim_ok(args: &[&str]) -> String {
    let out = cosim(args);
    assert!(
        out.status.success(),
        "puma-cosim {args:?} failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Runs `puma-cosim`, insists on failure and returns its stderr.
pub fn cosim_err(args: &[&str]) -> String {
    let out = cosim(args);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(
        !out.status.success(),
        "puma-cosim {args:?} should have failed; stdout:\n{}\nstderr:\n{stderr}",
        String::from_utf8_lossy(&out.stdout)
    );
    assert!(stderr.starts_with("error: "), "no error line:\n{stderr}");
    stderr
}

/// A scratch file in the test target folder.
pub fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("puma-cosim");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// A CSV of numbers with a header.
pub struct Csv {
    pub header: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl Csv {
    pub fn read(path: &Path) -> Csv {
        let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path:?}: {e}"));
        let mut lines = text.lines();
        let header: Vec<String> = lines
            .next()
            .expect("header")
            .split(',')
            .map(String::from)
            .collect();
        let rows: Vec<Vec<f64>> = lines
            .map(|l| {
                let r: Vec<f64> = l
                    .split(',')
                    .map(|x| x.parse().unwrap_or_else(|_| panic!("{x:?} in {path:?}")))
                    .collect();
                assert_eq!(r.len(), header.len(), "ragged row in {path:?}");
                r
            })
            .collect();
        Csv { header, rows }
    }

    pub fn col(&self, name: &str) -> usize {
        self.header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name}"))
    }
}
