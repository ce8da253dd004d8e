//! The PUMA 560's link meshes (roboticstoolbox's `rtb-data`, MIT): found, read and made
//! compact for the recording.
//!
//! `rtbdata/meshes/UNIMATE/puma560/link{0..6}.stl` are the meshes rtb's DH `Puma560` draws:
//! link j's mesh is expressed in DH frame j (link 0's in the base frame). Six of the seven are
//! ASCII STL (2.2 MB together). Each is read into an indexed triangle mesh (shared vertices
//! welded, smooth normals where faces meet at less than [`CREASE_DEG`], split where they
//! meet at more), which is a third of the binary STL's size and looks the same.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use thiserror::Error;

/// Where the meshes sit inside a Python environment's `site-packages`.
pub const RTB_DATA_SUBDIR: &str = "rtbdata/meshes/UNIMATE/puma560";
/// Faces meeting at a larger angle keep separate normals (a visible edge).
pub const CREASE_DEG: f32 = 35.0;

/// One link's mesh.
#[derive(Debug, Clone)]
pub struct LinkMesh {
    /// Vertex positions, m, in the link's DH frame.
    pub positions: Vec<[f32; 3]>,
    /// Unit vertex normals.
    pub normals: Vec<[f32; 3]>,
    /// Triangles as vertex indices.
    pub triangles: Vec<[u32; 3]>,
}

/// Why the meshes could not be read.
#[derive(Debug, Error)]
pub enum MeshError {
    /// A file is missing or unreadable.
    #[error("cannot read {path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A file is not an STL file.
    #[error("{path} is not an STL mesh: {why}")]
    Format {
        /// The file.
        path: PathBuf,
        /// Why.
        why: String,
    },
}

/// The mesh directory of the project's Python environment: `$VIRTUAL_ENV`, then `.venv`
/// in the current directory and in the directories above the executable (the checkout of
/// `target/release/puma-logger`).
pub fn find_dir() -> Option<PathBuf> {
    let mut envs: Vec<PathBuf> = Vec::new();
    if let Some(v) = std::env::var_os("VIRTUAL_ENV") {
        envs.push(v.into());
    }
    envs.push(PathBuf::from(".venv"));
    if let Ok(exe) = std::env::current_exe() {
        envs.extend(exe.ancestors().skip(1).take(4).map(|d| d.join(".venv")));
    }
    envs.iter().find_map(|env| {
        let lib = std::fs::read_dir(env.join("lib")).ok()?;
        lib.flatten()
            .map(|e| e.path().join("site-packages").join(RTB_DATA_SUBDIR))
            .find(|d| d.join("link0.stl").is_file())
    })
}

/// Reads `link0.stl` … `link6.stl` from `dir`.
pub fn load(dir: &Path) -> Result<Vec<LinkMesh>, MeshError> {
    (0..7)
        .map(|j| {
            let path = dir.join(format!("link{j}.stl"));
            let bytes = std::fs::read(&path).map_err(|source| MeshError::Read {
                path: path.clone(),
                source,
            })?;
            let tris = parse_stl(&bytes).map_err(|why| MeshError::Format { path, why })?;
            Ok(indexed(&tris))
        })
        .collect()
}

/// The triangles of an STL file, ASCII or binary.
pub fn parse_stl(bytes: &[u8]) -> Result<Vec<[[f32; 3]; 3]>, String> {
    if let Some(n) = binary_count(bytes) {
        return Ok((0..n)
            .map(|i| {
                let at = 84 + 50 * i + 12;
                let f = |k: usize| {
                    let b = &bytes[at + 4 * k..at + 4 * k + 4];
                    f32::from_le_bytes([b[0], b[1], b[2], b[3]])
                };
                [0, 1, 2].map(|v| [f(3 * v), f(3 * v + 1), f(3 * v + 2)])
            })
            .collect());
    }
    let text = std::str::from_utf8(bytes).map_err(|_| "neither binary nor ASCII STL")?;
    let mut tris = Vec::new();
    let mut corner = Vec::with_capacity(3);
    for (n, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        if words.next() != Some("vertex") {
            continue;
        }
        let v: Vec<f32> = words
            .map(str::parse)
            .collect::<Result<_, _>>()
            .map_err(|e| format!("line {}: {e}", n + 1))?;
        let [x, y, z] = v[..] else {
            return Err(format!("line {}: a vertex needs 3 coordinates", n + 1));
        };
        corner.push([x, y, z]);
        if corner.len() == 3 {
            tris.push([corner[0], corner[1], corner[2]]);
            corner.clear();
        }
    }
    if tris.is_empty() {
        return Err("no triangles".into());
    }
    Ok(tris)
}

/// The triangle count of a binary STL file (its size must match), else None.
fn binary_count(bytes: &[u8]) -> Option<usize> {
    let n = u32::from_le_bytes(bytes.get(80..84)?.try_into().ok()?) as usize;
    (bytes.len() == 84 + 50 * n && n > 0).then_some(n)
}

fn sub(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn unit(a: [f32; 3]) -> [f32; 3] {
    let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    if n > 0.0 {
        [a[0] / n, a[1] / n, a[2] / n]
    } else {
        [0.0, 0.0, 1.0]
    }
}

fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Welds equal corner positions into shared vertices, one per position and smoothing group:
/// a corner joins the first vertex at its position whose (first) face normal is within the
/// crease angle of its own face's.
pub fn indexed(tris: &[[[f32; 3]; 3]]) -> LinkMesh {
    let cos_crease = CREASE_DEG.to_radians().cos();
    let mut at: HashMap<[u32; 3], Vec<u32>> = HashMap::new();
    let mut positions = Vec::new();
    let mut sums: Vec<[f32; 3]> = Vec::new();
    let mut firsts: Vec<[f32; 3]> = Vec::new();
    let mut triangles = Vec::with_capacity(tris.len());
    for t in tris {
        let area_normal = cross(sub(t[1], t[0]), sub(t[2], t[0]));
        let n = unit(area_normal);
        let idx = t.map(|p| {
            let key = p.map(f32::to_bits);
            let cands = at.entry(key).or_default();
            let found = cands
                .iter()
                .copied()
                .find(|&v| dot(firsts[v as usize], n) >= cos_crease);
            let v = found.unwrap_or_else(|| {
                let v = positions.len() as u32;
                positions.push(p);
                sums.push([0.0; 3]);
                firsts.push(n);
                cands.push(v);
                v
            });
            let s = &mut sums[v as usize];
            for k in 0..3 {
                s[k] += area_normal[k];
            }
            v
        });
        triangles.push(idx);
    }
    LinkMesh {
        positions,
        normals: sums.into_iter().map(unit).collect(),
        triangles,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const CUBE_FACE: &str = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 1 1 0\nendloop\nendfacet\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 1 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";

    #[test]
    fn ascii_and_binary_stl_give_the_same_triangles() {
        let ascii = parse_stl(CUBE_FACE.as_bytes()).unwrap();
        let mut bin = vec![0u8; 80];
        bin.extend((ascii.len() as u32).to_le_bytes());
        for t in &ascii {
            bin.extend([0u8; 12]);
            for p in t {
                for c in p {
                    bin.extend(c.to_le_bytes());
                }
            }
            bin.extend([0u8; 2]);
        }
        assert_eq!(parse_stl(&bin).unwrap(), ascii);
        assert!(parse_stl(b"solid x\nendsolid x\n").is_err());
        assert!(parse_stl(b"solid x\nvertex 1 2\n").is_err());
    }

    #[test]
    fn a_flat_square_welds_into_four_vertices_and_an_edge_keeps_its_crease() {
        let square = parse_stl(CUBE_FACE.as_bytes()).unwrap();
        let m = indexed(&square);
        assert_eq!((m.positions.len(), m.triangles.len()), (4, 2));
        assert!(m.normals.iter().all(|n| *n == [0.0, 0.0, 1.0]));
        // A second square folded 90° along the x axis shares two positions but no vertex.
        let folded: Vec<_> = square
            .iter()
            .map(|t| t.map(|p| [p[0], 0.0, -p[1]]))
            .collect();
        let both: Vec<_> = square.iter().chain(&folded).copied().collect();
        assert_eq!(indexed(&both).positions.len(), 8);
    }
}
