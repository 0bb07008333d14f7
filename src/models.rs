//! Every model kind a problem file can name, and the loading of problem
//! files: the one place that knows both the generic problem layer
//! ([`crate::problem`]: the file's header, the `ode` kind) and the models
//! above it (the railway vehicle of [`crate::rail`]). It also reads the data
//! files a model names (profiles, irregularities) before the model is
//! assembled, so that the models themselves do no file input.

use crate::field::{deserialize_tagged, from_nested, FieldError};
use crate::io::series::read_series;
use crate::io::FileError;
use crate::problem::file::{parse_problem, OdeModelSpec, ProblemFile};
use crate::problem::{ode_model, Problem, ProblemError};
use crate::rail::irregularity::{Irregularities, COLUMNS};
use crate::rail::profile::{Profile, ProfileKind, ProfileOptions};
use crate::rail::vehicle::spec::{ContactSpec, RailwaySpec};
use crate::rail::vehicle::{build_vehicle, VehicleFiles};
use crate::system::System;
use serde::{Deserialize, Deserializer};
use std::path::Path;

/// The model inside a problem file, by `"kind"`.
#[derive(Clone, Debug)]
pub enum ModelSpec {
    /// `ode`: equations written as expressions.
    Ode(OdeModelSpec),
    /// `railway`: a railway vehicle assembled from bodies, suspension and
    /// contact.
    Railway(Box<RailwaySpec>),
}

impl<'de> Deserialize<'de> for ModelSpec {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserialize_tagged(deserializer, &["ode", "railway"], |kind, rest| {
            Ok(match kind {
                0 => ModelSpec::Ode(from_nested(rest)?),
                _ => ModelSpec::Railway(Box::new(from_nested(rest)?)),
            })
        })
    }
}

/// Read and check a problem file.
pub fn load_problem(path: &Path) -> Result<Problem, ProblemError> {
    let text = crate::io::input::read_text(path, crate::io::input::DESCRIPTION_LIMIT)
        .map_err(|e| ProblemError::unreadable(path, &e))?;
    problem_from_text(&text, path)
}

/// Check a problem given as text; `path` is used in messages and as the
/// folder data files are read relative to.
pub fn problem_from_text(text: &str, path: &Path) -> Result<Problem, ProblemError> {
    let file: ProblemFile<ModelSpec> =
        parse_problem(text).map_err(|e| ProblemError::unparsable(path, e))?;
    let build = || -> Result<Problem, FieldError> {
        file.check_header()?;
        let system = build_system(&file, path.parent().unwrap_or(Path::new(".")))?;
        Problem::from_parts(file, system, path)
    };
    let mut problem = build().map_err(|e| ProblemError::in_field(path, e))?;
    problem.content_hash = content_hash(text);
    Ok(problem)
}

/// The system of a problem file's model; data files are read relative to
/// `base`.
fn build_system(
    file: &ProblemFile<ModelSpec>,
    base: &Path,
) -> Result<Box<dyn System + Send + Sync>, FieldError> {
    let parameters: Vec<(String, f64)> = file.parameters.0.clone();
    Ok(match &file.model {
        ModelSpec::Ode(spec) => Box::new(ode_model::build_ode_system(spec, &parameters)?),
        ModelSpec::Railway(spec) => {
            Box::new(build_vehicle(spec, &parameters, vehicle_files(spec, base))?)
        }
    })
}

/// Read every data file a vehicle description names (relative to `base`),
/// keeping each error for its field.
fn vehicle_files(spec: &RailwaySpec, base: &Path) -> VehicleFiles {
    let mut files = VehicleFiles::default();
    if let ContactSpec::Table(table) = &spec.contact {
        files.wheel = Some(read_profile(
            base,
            &table.wheel,
            ProfileKind::Wheel,
            "wheel",
        ));
        files.rail = Some(read_profile(base, &table.rail, ProfileKind::Rail, "rail"));
    }
    if let Some(irregularities) = &spec.irregularities {
        files.irregularities = Some(
            read_irregularities(&base.join(&irregularities.file))
                .map_err(|e| FieldError::new("model.irregularities.file", e)),
        );
    }
    files
}

/// One profile of a table contact, the error at `model.contact.KEY`.
fn read_profile(
    base: &Path,
    name: &str,
    kind: ProfileKind,
    key: &str,
) -> Result<Profile, FieldError> {
    let field = format!("model.contact.{key}");
    let path = base.join(name);
    let text = crate::io::input::read_text(&path, crate::io::input::DATA_LIMIT)
        .map_err(|e| FieldError::new(&field, format!("{}: {e}", path.display())))?;
    Profile::from_text(&text, kind, &ProfileOptions::default())
        .map_err(|e| FieldError::new(&field, format!("{}: {e}", path.display())))
}

/// Read an irregularity file (CSV or `bifur.series/1`: a column `x` and
/// any of [`COLUMNS`]); the message names the file and the fault.
pub fn read_irregularities(path: &Path) -> Result<Irregularities, FileError> {
    let table = read_series(path)?;
    let x = table.column("x").ok_or_else(|| {
        FileError::new(
            path,
            format!(
                "no column 'x' (position along the track [m]); columns: {}",
                table.columns.join(", ")
            ),
        )
    })?;
    if let Some(unknown) = table
        .columns
        .iter()
        .find(|c| *c != "x" && !COLUMNS.contains(&c.as_str()))
    {
        return Err(FileError::new(
            path,
            format!("column '{unknown}' is not x, {}", COLUMNS.join(", ")),
        ));
    }
    let values: [Vec<f64>; 4] =
        COLUMNS.map(|c| table.column(c).unwrap_or_else(|| vec![0.0; x.len()]));
    Irregularities::new(x, values).map_err(|e| FileError::new(path, e))
}

/// FNV-1a (64 bits) of `text`, as 16 hex digits: a fingerprint of a
/// problem file, not a security measure.
pub fn content_hash(text: &str) -> String {
    let hash = text.bytes().fold(0xcbf2_9ce4_8422_2325u64, |hash, byte| {
        (hash ^ u64::from(byte)).wrapping_mul(0x0000_0100_0000_01b3)
    });
    format!("{hash:016x}")
}
