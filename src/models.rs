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

/// A number of a vehicle description made a parameter, for sensitivities:
/// the field now reads `VALUE * PARAMETER` with `PARAMETER = 1`, so a
/// derivative with respect to the parameter is one with respect to the
/// number's relative change.
#[derive(Clone, Debug, PartialEq)]
pub struct ExposedNumber {
    /// Where the number stands, by element names where the file gives them
    /// (`suspension.yaw_damper.damping.x`, `bodies.ws.mass`).
    pub field: String,
    /// Its value in the file, in the field's SI unit.
    pub value: f64,
    /// The parameter it was made (`number_1`, …).
    pub parameter: String,
}

/// The problem of `path` with every non-zero number of its railway
/// vehicle that may be an expression (masses, inertias, stiffnesses,
/// dampings, loads, adhesion, contact stiffness; not positions, profile
/// files or table settings, which are fixed geometry) made a parameter of
/// value 1 (see [`ExposedNumber`]). The problem's own parameters keep their
/// names and come first; an `ode` problem gains none. Load the problem as
/// written first ([`load_problem`]), so that a fault is reported against
/// the file as the user wrote it.
pub fn load_with_numbers_as_parameters(
    path: &Path,
) -> Result<(Problem, Vec<ExposedNumber>), ProblemError> {
    let text = crate::io::input::read_text(path, crate::io::input::DESCRIPTION_LIMIT)
        .map_err(|e| ProblemError::unreadable(path, &e))?;
    let mut file: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| ProblemError::in_field(path, FieldError::new(".", e.to_string())))?;
    if file["model"]["kind"] != "railway" {
        let problem = problem_from_text(&text, path)?;
        return Ok((problem, Vec::new()));
    }
    let taken: Vec<String> = file["parameters"]
        .as_object()
        .map(|o| o.keys().cloned().collect())
        .unwrap_or_default();
    let mut leaves = Vec::new();
    number_leaves(&file["model"], &mut Vec::new(), &mut leaves);
    let mut exposed = Vec::new();
    let mut counter = 0;
    for (pointer, field, value) in leaves {
        let mut trial = file["model"].clone();
        let name = loop {
            counter += 1;
            let name = format!("number_{counter}");
            if !taken.contains(&name) {
                break name;
            }
        };
        *trial.pointer_mut(&pointer).expect("a leaf found there") =
            format!("{value:?} * {name}").into();
        if serde_json::from_value::<ModelSpec>(trial).is_ok() {
            let leaf = file["model"]
                .pointer_mut(&pointer)
                .expect("a leaf found there");
            *leaf = format!("{value:?} * {name}").into();
            exposed.push(ExposedNumber {
                field,
                value,
                parameter: name,
            });
        }
    }
    if let Some(parameters) = file["parameters"].as_object_mut() {
        for number in &exposed {
            parameters.insert(number.parameter.clone(), 1.0.into());
        }
    } else {
        let parameters: serde_json::Map<String, serde_json::Value> = exposed
            .iter()
            .map(|n| (n.parameter.clone(), 1.0.into()))
            .collect();
        file["parameters"] = parameters.into();
    }
    let problem = problem_from_text(&file.to_string(), path)?;
    Ok((problem, exposed))
}

/// Every finite, non-zero number under `value`: its JSON pointer, its
/// readable field name (array members by their `name` where they have
/// one) and its value.
fn number_leaves(
    value: &serde_json::Value,
    path: &mut Vec<(String, String)>,
    out: &mut Vec<(String, String, f64)>,
) {
    match value {
        serde_json::Value::Number(number) => {
            if let Some(v) = number.as_f64().filter(|v| v.is_finite() && *v != 0.0) {
                let pointer: String = path.iter().map(|(p, _)| format!("/{p}")).collect();
                let field: Vec<&str> = path.iter().map(|(_, f)| f.as_str()).collect();
                out.push((pointer, field.join("."), v));
            }
        }
        serde_json::Value::Object(map) => {
            for (key, member) in map {
                path.push((key.replace('~', "~0").replace('/', "~1"), key.clone()));
                number_leaves(member, path, out);
                path.pop();
            }
        }
        serde_json::Value::Array(items) => {
            for (i, item) in items.iter().enumerate() {
                let label = item["name"]
                    .as_str()
                    .map_or_else(|| i.to_string(), str::to_string);
                path.push((i.to_string(), label));
                number_leaves(item, path, out);
                path.pop();
            }
        }
        _ => {}
    }
}
