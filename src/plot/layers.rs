//! What to draw from each result file: every bifur format becomes a list of
//! plain layers (lines, dot clouds, labelled markers, heat-map cells) in
//! the file's own coordinates, so files of different kinds overlay.

use crate::io::FileError;
use serde_json::Value;
use std::path::Path;

/// One drawable piece.
#[derive(Clone, Debug, PartialEq)]
pub enum Layer {
    /// A polyline; `dashed` for unstable parts of a branch.
    Line {
        points: Vec<(f64, f64)>,
        dashed: bool,
        series: usize,
    },
    /// A cloud of dots (sweep maxima, Poincaré points).
    Dots {
        points: Vec<(f64, f64)>,
        series: usize,
    },
    /// A labelled special point.
    Marker { x: f64, y: f64, label: String },
    /// Heat-map cells: centre, half widths, value.
    Cells {
        cells: Vec<(f64, f64, f64)>,
        half_width: (f64, f64),
        legend: String,
    },
}

/// Everything drawn from one file.
#[derive(Clone, Debug, Default)]
pub struct FileLayers {
    pub layers: Vec<Layer>,
    /// Legend entry for the file's colour.
    pub legend: String,
    pub x_label: String,
    pub y_label: String,
}

/// Which quantities to plot, by name; `None` picks the natural default of
/// each format (documented in docs/cli.md).
#[derive(Clone, Debug, Default)]
pub struct Axes {
    pub x: Option<String>,
    pub y: Option<String>,
}

fn err(path: &Path, message: impl std::fmt::Display) -> FileError {
    FileError::new(path, message)
}

fn names(value: &Value) -> Vec<String> {
    value
        .as_array()
        .map(|a| {
            a.iter()
                .filter_map(|v| v.as_str().map(String::from))
                .collect()
        })
        .unwrap_or_default()
}

fn number(value: &Value) -> Option<f64> {
    value.as_f64()
}

fn pick(
    path: &Path,
    wanted: &Option<String>,
    available: &[String],
    what: &str,
    default: usize,
) -> Result<usize, FileError> {
    match wanted {
        Some(name) => available.iter().position(|n| n == name).ok_or_else(|| {
            err(
                path,
                format!(
                    "'{name}' is not one of its {what} ({})",
                    available.join(", ")
                ),
            )
        }),
        None if available.len() > default => Ok(default),
        None => Err(err(path, format!("it has no {what} to plot"))),
    }
}

/// Read `path` and turn it into layers; `series` is the file's colour index.
pub fn layers_of_file(path: &Path, axes: &Axes, series: usize) -> Result<FileLayers, FileError> {
    let text = std::fs::read_to_string(path).map_err(|e| err(path, e))?;
    let value: Value =
        serde_json::from_str(&text).map_err(|e| err(path, format!("not JSON: {e}")))?;
    let format = value["format"].as_str().unwrap_or("").to_string();
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut out = match format.as_str() {
        "bifur.branch/1" => branch(path, &value, axes, series)?,
        "bifur.curve/1" => curve(path, &value, series)?,
        "bifur.sweep/1" => sweep(path, &value, axes, series)?,
        "bifur.poincare/1" => poincare(path, &value, axes, series)?,
        "bifur.map/1" => map(path, &value, axes)?,
        "bifur.patch/1" => patch(path, &value)?,
        "bifur.creep-surface/1" => creep_surface(path, &value)?,
        "bifur.series/1" => series_file(path, &value, axes, series)?,
        "bifur.lyapunov/1" => lyapunov(&value, series),
        "" => return Err(err(path, "no 'format' field: not a bifur result file")),
        other => return Err(err(path, format!("format '{other}' cannot be plotted"))),
    };
    if out.legend.is_empty() {
        out.legend = name;
    }
    Ok(out)
}

/// Branch: parameter against the maximum of a state over the orbit
/// (periodic) or the state (equilibrium); stable solid, unstable dashed;
/// special points labelled.
fn branch(path: &Path, value: &Value, axes: &Axes, series: usize) -> Result<FileLayers, FileError> {
    let states = names(&value["states"]);
    let k = pick(path, &axes.y, &states, "states", 0)?;
    let state_name = &states[k];
    let periodic = value["kind"] == "periodic";
    let y_of = |point: &Value| -> Option<f64> {
        if periodic {
            number(&point["max"][state_name])
        } else {
            number(&point["state"][k])
        }
    };
    let mut layers = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    let mut current_key: Option<(bool, u64)> = None;
    for point in value["points"].as_array().cloned().unwrap_or_default() {
        let (Some(x), Some(y)) = (number(&point["par"]), y_of(&point)) else {
            continue;
        };
        let key = (point["stable"] == true, point["run"].as_u64().unwrap_or(0));
        if let Some(old) = current_key.filter(|old| *old != key) {
            let previous = current.last().copied();
            layers.push(Layer::Line {
                points: std::mem::take(&mut current),
                dashed: !old.0,
                series,
            });
            // Within one run the next segment starts where this one ended.
            if old.1 == key.1 {
                current.extend(previous);
            }
        }
        current.push((x, y));
        current_key = Some(key);
    }
    if let Some((stable, _)) = current_key {
        layers.push(Layer::Line {
            points: current,
            dashed: !stable,
            series,
        });
    }
    for special in value["special"].as_array().cloned().unwrap_or_default() {
        let label = special["label"].as_str().unwrap_or("?").to_string();
        if let (Some(x), Some(y)) = (number(&special["par"]), y_of(&special)) {
            layers.push(Layer::Marker { x, y, label });
        }
    }
    let parameter = value["parameter"]
        .as_str()
        .unwrap_or("parameter")
        .to_string();
    Ok(FileLayers {
        layers,
        legend: String::new(),
        x_label: parameter,
        y_label: if periodic {
            format!("max {state_name}")
        } else {
            state_name.clone()
        },
    })
}

/// Two-parameter curve: the first parameter (the speed, for a vehicle)
/// against the second, as the thesis draws critical speeds against a
/// design parameter, so a curve overlays the `critical` file of the same
/// pair, which draws both critical values against the second parameter
/// (linear dashed, nonlinear solid).
fn curve(path: &Path, value: &Value, series: usize) -> Result<FileLayers, FileError> {
    let parameters = names(&value["parameters"]);
    if parameters.len() != 2 {
        return Err(err(path, "field 'parameters' must name two parameters"));
    }
    if value["type"] == "critical" {
        let mut rows: Vec<&Value> = value["points"]
            .as_array()
            .map(|a| a.iter().collect())
            .unwrap_or_default();
        rows.sort_by(|a, b| {
            number(&a["par2"])
                .unwrap_or(0.0)
                .total_cmp(&number(&b["par2"]).unwrap_or(0.0))
        });
        let line = |field: &str| -> Vec<(f64, f64)> {
            rows.iter()
                .filter_map(|p| Some((number(&p["par2"])?, number(&p[field])?)))
                .collect()
        };
        return Ok(FileLayers {
            layers: vec![
                Layer::Line {
                    points: line("nonlinear"),
                    dashed: false,
                    series,
                },
                Layer::Line {
                    points: line("linear"),
                    dashed: true,
                    series,
                },
            ],
            legend: "critical values (linear dashed)".into(),
            x_label: parameters[1].clone(),
            y_label: format!("critical {}", parameters[0]),
        });
    }
    // One line per run: both directions leave the start point, so the
    // first run is drawn reversed and the second continues from its end.
    let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
    for p in value["points"].as_array().cloned().unwrap_or_default() {
        let (Some(q), Some(v)) = (number(&p["par"][1]), number(&p["par"][0])) else {
            continue;
        };
        let run = p["run"].as_u64().unwrap_or(0) as usize;
        if runs.len() <= run {
            runs.resize(run + 1, Vec::new());
        }
        runs[run].push((q, v));
    }
    let mut points: Vec<(f64, f64)> = Vec::new();
    for (k, mut run) in runs.into_iter().enumerate() {
        if k == 0 {
            run.reverse();
        }
        points.extend(run);
    }
    let mut layers = vec![Layer::Line {
        points,
        dashed: false,
        series,
    }];
    for special in value["special"].as_array().cloned().unwrap_or_default() {
        if let (Some(x), Some(y)) = (number(&special["par"][1]), number(&special["par"][0])) {
            let label = special["label"].as_str().unwrap_or("?").to_string();
            layers.push(Layer::Marker { x, y, label });
        }
    }
    Ok(FileLayers {
        layers,
        legend: format!("{} curve", value["type"].as_str().unwrap_or("")),
        x_label: parameters[1].clone(),
        y_label: parameters[0].clone(),
    })
}

/// Sweep: every recorded maximum against the parameter, as dots.
fn sweep(path: &Path, value: &Value, axes: &Axes, series: usize) -> Result<FileLayers, FileError> {
    let observed = names(&value["observe"]);
    let k = pick(path, &axes.y, &observed, "observed states", 0)?;
    let state = &observed[k];
    let mut points = Vec::new();
    for point in value["points"].as_array().cloned().unwrap_or_default() {
        let Some(p) = number(&point["par"]) else {
            continue;
        };
        for m in point["maxima"][state]
            .as_array()
            .cloned()
            .unwrap_or_default()
        {
            if let Some(m) = m.as_f64() {
                points.push((p, m));
            }
        }
    }
    Ok(FileLayers {
        layers: vec![Layer::Dots { points, series }],
        legend: String::new(),
        x_label: value["parameter"]
            .as_str()
            .unwrap_or("parameter")
            .to_string(),
        y_label: format!("max {state}"),
    })
}

/// Poincaré section: two states of the section points.
fn poincare(
    path: &Path,
    value: &Value,
    axes: &Axes,
    series: usize,
) -> Result<FileLayers, FileError> {
    let states = names(&value["states"]);
    let section_state = value["section"]["state"].as_str().unwrap_or("");
    let others: Vec<usize> = (0..states.len())
        .filter(|&i| states[i] != section_state)
        .collect();
    let default_x = others.first().copied().unwrap_or(0);
    let default_y = others.get(1).copied().unwrap_or(default_x);
    let ix = match &axes.x {
        Some(_) => pick(path, &axes.x, &states, "states", 0)?,
        None => default_x,
    };
    let iy = match &axes.y {
        Some(_) => pick(path, &axes.y, &states, "states", 0)?,
        None => default_y,
    };
    let points = value["points"]
        .as_array()
        .cloned()
        .unwrap_or_default()
        .iter()
        .filter_map(|p| Some((number(&p["state"][ix])?, number(&p["state"][iy])?)))
        .collect();
    Ok(FileLayers {
        layers: vec![Layer::Dots { points, series }],
        legend: String::new(),
        x_label: states.get(ix).cloned().unwrap_or_default(),
        y_label: states.get(iy).cloned().unwrap_or_default(),
    })
}

/// The spacing of an evenly spaced axis (1 for a single value).
fn spacing(v: &[f64]) -> f64 {
    if v.len() > 1 {
        (v[v.len() - 1] - v[0]).abs() / (v.len() - 1) as f64
    } else {
        1.0
    }
}

/// Grid map: one coloured cell per grid point.
fn map(path: &Path, value: &Value, axes: &Axes) -> Result<FileLayers, FileError> {
    let parameters = names(&value["parameters"]);
    let grid: Vec<Vec<f64>> = value["values"]
        .as_array()
        .map(|a| {
            a.iter()
                .map(|v| {
                    v.as_array()
                        .map(|l| l.iter().filter_map(number).collect())
                        .unwrap_or_default()
                })
                .collect()
        })
        .unwrap_or_default();
    if parameters.len() != 2 || grid.len() != 2 {
        return Err(err(
            path,
            "fields 'parameters' and 'values' must hold two axes",
        ));
    }
    let transient = value["kind"] == "transient";
    type Field = Box<dyn Fn(&Value) -> Option<f64>>;
    let (field, legend): (Field, String) = if transient {
        let observed = names(&value["observe"]);
        let k = pick(path, &axes.y, &observed, "observed states", 0)?;
        let state = observed[k].clone();
        let legend = format!("max |{state}|");
        (Box::new(move |p: &Value| number(&p["max"][&state])), legend)
    } else {
        (
            Box::new(|p: &Value| number(&p["max_real"])),
            "max Re λ".to_string(),
        )
    };
    let cells = value["points"]
        .as_array()
        .cloned()
        .unwrap_or_default()
        .iter()
        .filter_map(|p| Some((number(&p["par"][0])?, number(&p["par"][1])?, field(p)?)))
        .collect();
    Ok(FileLayers {
        layers: vec![Layer::Cells {
            cells,
            half_width: (spacing(&grid[0]) / 2.0, spacing(&grid[1]) / 2.0),
            legend: legend.clone(),
        }],
        legend,
        x_label: parameters[0].clone(),
        y_label: parameters[1].clone(),
    })
}

/// Contact patch: the loaded elements coloured by pressure over the
/// contact plane (lateral t across, longitudinal x up), and Hertz's
/// ellipse dashed (thesis fig. 5.9).
fn patch(path: &Path, value: &Value) -> Result<FileLayers, FileError> {
    let grid = &value["grid"];
    let field =
        |key: &str| number(&grid[key]).ok_or_else(|| err(path, format!("grid.{key} is missing")));
    let (x0, x1, t0, t1) = (field("x0")?, field("x1")?, field("t0")?, field("t1")?);
    let (nx, nt) = (field("nx")?, field("nt")?);
    if !(nx >= 1.0 && nt >= 1.0) {
        return Err(err(path, "grid.nx and grid.nt must be positive"));
    }
    let all: Vec<(f64, f64, f64)> = value["cells"]
        .as_array()
        .ok_or_else(|| err(path, "no 'cells'"))?
        .iter()
        .filter_map(|c| Some((number(&c[1])?, number(&c[0])?, number(&c[3])? * 1e-6)))
        .collect();
    // The loaded elements, as the solver counts them (above 1e-6 of the peak).
    let peak = all.iter().map(|c| c.2).fold(0.0, f64::max);
    let cells = all.into_iter().filter(|c| c.2 > 1e-6 * peak).collect();
    let mut layers = vec![Layer::Cells {
        cells,
        half_width: ((t1 - t0) / (2.0 * nt), (x1 - x0) / (2.0 * nx)),
        legend: "pressure [MPa]".into(),
    }];
    if let (Some(a), Some(b)) = (number(&value["hertz"]["a"]), number(&value["hertz"]["b"])) {
        let points = (0..=120)
            .map(|k| {
                let angle = 2.0 * std::f64::consts::PI * k as f64 / 120.0;
                (b * angle.cos(), a * angle.sin())
            })
            .collect();
        layers.push(Layer::Line {
            points,
            dashed: true,
            series: 0,
        });
    }
    Ok(FileLayers {
        layers,
        legend: "Hertz's ellipse".into(),
        x_label: "t, lateral in the contact plane [m]".into(),
        y_label: "x, longitudinal [m]".into(),
    })
}

/// Creep-force surface: Ty/μN coloured over (ξx, ξy), as thesis figs.
/// 3.13/3.14 show it in relief.
fn creep_surface(path: &Path, value: &Value) -> Result<FileLayers, FileError> {
    let axis = |key: &str| -> Result<Vec<f64>, FileError> {
        let values: Vec<f64> = value[key]
            .as_array()
            .map(|a| a.iter().filter_map(number).collect())
            .unwrap_or_default();
        if values.len() < 2 {
            return Err(err(path, format!("'{key}' needs at least two values")));
        }
        Ok(values)
    };
    let (xs, ys) = (axis("xi_x")?, axis("xi_y")?);
    let contact = &value["contact"];
    let limit = number(&contact["normal_force"]).unwrap_or(f64::NAN)
        * number(&contact["friction"]).unwrap_or(f64::NAN);
    if limit.is_nan() || limit <= 0.0 {
        return Err(err(
            path,
            "contact.normal_force × contact.friction must be positive",
        ));
    }
    let cells = value["points"]
        .as_array()
        .ok_or_else(|| err(path, "no 'points'"))?
        .iter()
        .filter_map(|p| Some((number(&p[0])?, number(&p[1])?, number(&p[3])? / limit)))
        .collect();
    let law = value["law"].as_str().unwrap_or("");
    Ok(FileLayers {
        layers: vec![Layer::Cells {
            cells,
            half_width: (spacing(&xs) / 2.0, spacing(&ys) / 2.0),
            legend: "Ty / μN".into(),
        }],
        legend: format!("{law}, spin {} 1/m", number(&value["spin"]).unwrap_or(0.0)),
        x_label: "longitudinal creepage ξx".into(),
        y_label: "lateral creepage ξy".into(),
    })
}

/// Time series: a state against time, or against another state (`--x`).
fn series_file(
    path: &Path,
    value: &Value,
    axes: &Axes,
    series: usize,
) -> Result<FileLayers, FileError> {
    let columns = names(&value["columns"]);
    let ix = match &axes.x {
        Some(_) => pick(path, &axes.x, &columns, "columns", 0)?,
        None => 0,
    };
    let iy = pick(path, &axes.y, &columns, "columns", 1)?;
    let points = value["rows"]
        .as_array()
        .cloned()
        .unwrap_or_default()
        .iter()
        .filter_map(|r| Some((number(&r[ix])?, number(&r[iy])?)))
        .collect();
    Ok(FileLayers {
        layers: vec![Layer::Line {
            points,
            dashed: false,
            series,
        }],
        legend: String::new(),
        x_label: columns[ix].clone(),
        y_label: columns[iy].clone(),
    })
}

/// Lyapunov trace: each exponent's running estimate against time.
fn lyapunov(value: &Value, series: usize) -> FileLayers {
    let rows: Vec<Vec<f64>> = value["trace"]
        .as_array()
        .cloned()
        .unwrap_or_default()
        .iter()
        .map(|r| {
            r.as_array()
                .map(|r| r.iter().filter_map(number).collect())
                .unwrap_or_default()
        })
        .collect();
    let count = rows
        .first()
        .map_or(0, |r: &Vec<f64>| r.len().saturating_sub(1));
    let layers = (0..count)
        .map(|k| Layer::Line {
            points: rows
                .iter()
                .filter(|r| r.len() > k + 1)
                .map(|r| (r[0], r[k + 1]))
                .collect(),
            dashed: false,
            series: series + k,
        })
        .collect();
    FileLayers {
        layers,
        legend: String::new(),
        x_label: "t".into(),
        y_label: "Lyapunov exponent".into(),
    }
}
