//! Creep-force surfaces, `bifur.creep-surface/1` (or CSV): the forces of
//! one contact over a grid of longitudinal and lateral creepage at a fixed
//! spin, as `bifur creep` computes them and `bifur plot` draws them.

use super::formats;
use super::partial::PartialFile;
use serde::{Deserialize, Serialize};
use std::io::{self, Write};
use std::path::Path;

/// The contact a surface was computed for.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SurfaceContact {
    /// Semi-axes [m].
    pub a: f64,
    /// Semi-axes a (rolling direction) and b (lateral) [m].
    pub b: f64,
    /// Normal force [N].
    pub normal_force: f64,
    /// Coefficient of friction [-].
    pub friction: f64,
    /// Factors on Kalker's C11, C22 and C23/C33, where not 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coefficient_factors: Option<[f64; 3]>,
}

/// A creep-force surface.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CreepSurface {
    /// The format name and version (`bifur.creep/1`).
    pub format: String,
    /// The command line that wrote the file.
    pub command: String,
    /// The bifur version that wrote the file.
    pub version: String,
    /// The creep law's name (`she`, `fastsim`, …).
    pub law: String,
    /// The contact the surface was computed for.
    pub contact: SurfaceContact,
    /// Spin creepage [1/m].
    pub spin: f64,
    /// The grid's longitudinal and lateral creepages [-].
    pub xi_x: Vec<f64>,
    /// Lateral creepages of the grid [-].
    pub xi_y: Vec<f64>,
    /// Column names of `points`.
    pub columns: Vec<String>,
    /// `[ξx, ξy, Tx, Ty, Mz]` per grid point [-, -, N, N, N m].
    pub points: Vec<[f64; 5]>,
}

impl CreepSurface {
    /// A surface of `points` over the creepages `xi_x` × `xi_y`.
    pub fn new(
        command: String,
        law: String,
        contact: SurfaceContact,
        spin: f64,
        (xi_x, xi_y): (Vec<f64>, Vec<f64>),
        points: Vec<[f64; 5]>,
    ) -> Self {
        Self {
            format: formats::CREEP_SURFACE.into(),
            command,
            version: crate::VERSION.into(),
            law,
            contact,
            spin,
            xi_x,
            xi_y,
            columns: ["xi_x", "xi_y", "Tx", "Ty", "Mz"]
                .map(String::from)
                .to_vec(),
            points,
        }
    }

    /// Write the surface to `path`: CSV (with Ty/μN) for `.csv`, the JSON
    /// document otherwise.
    pub fn write(&self, path: &Path) -> io::Result<()> {
        let mut file = PartialFile::create(path)?;
        let csv = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("csv"));
        if csv {
            let limit = self.contact.friction * self.contact.normal_force;
            writeln!(file, "xi_x,xi_y,Tx,Ty,Mz,Ty_over_muN")?;
            for [xi_x, xi_y, tx, ty, mz] in &self.points {
                writeln!(
                    file,
                    "{xi_x:e},{xi_y:e},{tx:e},{ty:e},{mz:e},{:e}",
                    ty / limit
                )?;
            }
        } else {
            serde_json::to_writer(&mut file, self)?;
            writeln!(file)?;
        }
        file.commit()
    }
}
