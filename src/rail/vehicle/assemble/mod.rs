//! From the description to a [`RailwayVehicle`], in stages that each check
//! their part with field paths: the bodies and their state layout
//! ([`bodies`]), the suspension elements ([`suspension`]), the wheel/rail
//! contact ([`contact`], with the geometry tables of [`tables`]), the track
//! ([`track`]), the curve ([`curve`]), the values at the default
//! parameters, and the left/right symmetry ([`symmetry`]).

mod bodies;
mod breakpoints;
mod contact;
mod curve;
mod defaults;
mod suspension;
mod symmetry;
mod tables;
mod track;

use super::spec::{Quantity, RailwaySpec, SensorSpec};
use super::{Body, Contact, Element, RailwayVehicle, Sensor, VehicleFiles};
use crate::expr::compile_parameter_expressions;
use crate::expr::parse::{parse, Ast};
use crate::field::FieldError;

/// Every number of the description, collected for one compiled tape.
struct Quantities<'a> {
    parameters: &'a [String],
    expressions: Vec<(String, Ast)>,
}

impl Quantities<'_> {
    /// The id of `quantity` (a number or an expression of parameters) at
    /// `field`.
    fn add(&mut self, quantity: &Quantity, field: &str) -> Result<usize, FieldError> {
        let ast = self.parsed(quantity, field)?;
        self.expressions.push((field.to_string(), ast));
        Ok(self.expressions.len() - 1)
    }

    /// The id of −`quantity` at `field` (a mirrored element's y).
    fn add_negated(&mut self, quantity: &Quantity, field: &str) -> Result<usize, FieldError> {
        let ast = match self.parsed(quantity, field)? {
            Ast::Number(v) => Ast::Number(-v),
            other => Ast::Neg(Box::new(other)),
        };
        self.expressions.push((field.to_string(), ast));
        Ok(self.expressions.len() - 1)
    }

    /// `quantity` at `field` parsed, its names checked against the
    /// parameters.
    fn parsed(&self, quantity: &Quantity, field: &str) -> Result<Ast, FieldError> {
        let ast = match quantity {
            Quantity::Number(v) if v.is_finite() => Ast::Number(*v),
            Quantity::Number(v) => {
                return Err(FieldError::new(field, format!("{v} is not finite")))
            }
            Quantity::Expression(text) => parse(text).map_err(|e| {
                FieldError::new(field, format!("'{text}' is not a valid expression: {e}"))
            })?,
        };
        for (name, column) in ast.names() {
            if !self.parameters.iter().any(|p| p == name) {
                return Err(FieldError::new(
                    field,
                    format!(
                        "unknown name '{name}' at column {column} (parameters: {})",
                        self.parameters.join(", ")
                    ),
                ));
            }
        }
        Ok(ast)
    }

    fn optional(
        &mut self,
        quantity: &Option<Quantity>,
        field: &str,
    ) -> Result<Option<usize>, FieldError> {
        quantity.as_ref().map(|q| self.add(q, field)).transpose()
    }

    fn directions(
        &mut self,
        spec: &super::spec::DirectionalSpec,
        field: &str,
    ) -> Result<[Option<usize>; 3], FieldError> {
        Ok([
            self.optional(&spec.x, &format!("{field}.x"))?,
            self.optional(&spec.y, &format!("{field}.y"))?,
            self.optional(&spec.z, &format!("{field}.z"))?,
        ])
    }
}

/// What a value must be at the default parameters.
enum Requirement {
    Positive,
    NonNegative,
    NonZero,
    /// Finite with |v| below the bound.
    Below(f64),
}

impl Requirement {
    fn holds(&self, v: f64) -> bool {
        match self {
            Requirement::Positive => v > 0.0 && v.is_finite(),
            Requirement::NonNegative => v >= 0.0 && v.is_finite(),
            Requirement::NonZero => v != 0.0 && v.is_finite(),
            Requirement::Below(limit) => v.abs() < *limit,
        }
    }

    fn describe(&self) -> String {
        match self {
            Requirement::Positive => "positive".to_string(),
            Requirement::NonNegative => "zero or positive".to_string(),
            Requirement::NonZero => "finite and not zero".to_string(),
            Requirement::Below(limit) => format!("smaller in size than {limit}"),
        }
    }
}

/// The vehicle as it is being assembled: what each stage adds to.
struct Assembly<'a> {
    quantities: Quantities<'a>,
    /// Values to check at the default parameters: (id, field, requirement).
    checks: Vec<(usize, String, Requirement)>,
    bodies: Vec<Body>,
    state_names: Vec<String>,
    /// Per made body: the index of its mirror partner.
    partners: Vec<Option<usize>>,
    /// Names of the mirrored pairs of bodies, as written.
    mirrored_names: Vec<String>,
    elements: Vec<Element>,
    /// Elements that the mirror maps onto each other (an element on the
    /// centre plane maps onto itself).
    mirror_pairs: Vec<(usize, usize)>,
    /// False once something breaks the left/right mirror.
    symmetric: bool,
}

impl Assembly<'_> {
    /// The elements named in `model.displacements`, each once.
    fn displacements(&self, names: &[String]) -> Result<Vec<usize>, FieldError> {
        let mut found: Vec<usize> = Vec::new();
        for (k, name) in names.iter().enumerate() {
            let field = format!("model.displacements[{k}]");
            let e = self
                .elements
                .iter()
                .position(|e| &e.name == name)
                .ok_or_else(|| {
                    let known: Vec<&str> = self.elements.iter().map(|e| e.name.as_str()).collect();
                    FieldError::new(
                        &field,
                        format!(
                            "no suspension element '{name}' (elements: {})",
                            known.join(", ")
                        ),
                    )
                })?;
            if found.contains(&e) {
                return Err(FieldError::new(field, format!("'{name}' is listed twice")));
            }
            found.push(e);
        }
        Ok(found)
    }

    /// The accelerometers, each on a free body named in the description.
    fn sensors(&self, specs: &[SensorSpec]) -> Result<Vec<Sensor>, FieldError> {
        let mut sensors: Vec<Sensor> = Vec::new();
        for (k, spec) in specs.iter().enumerate() {
            let field = format!("model.sensors[{k}]");
            if spec.name.trim().is_empty()
                || spec.name.contains('.')
                || self.bodies.iter().any(|b| b.name == spec.name)
                || sensors.iter().any(|s| s.name == spec.name)
            {
                return Err(FieldError::new(
                    format!("{field}.name"),
                    format!(
                        "'{}' cannot name a sensor (empty, containing '.', or the name of a body or another sensor)",
                        spec.name
                    ),
                ));
            }
            let body = self.body_index(&spec.body, &format!("{field}.body"), "")?;
            if self.bodies[body].link.is_some() {
                return Err(FieldError::new(
                    format!("{field}.body"),
                    format!(
                        "'{}' is linked to another body; fix the sensor to its host",
                        spec.body
                    ),
                ));
            }
            if let Some(c) = spec.at.iter().position(|v| !v.is_finite()) {
                return Err(FieldError::new(
                    format!("{field}.at[{c}]"),
                    "is not a finite number",
                ));
            }
            sensors.push(Sensor {
                name: spec.name.clone(),
                body,
                at: spec.at,
            });
        }
        Ok(sensors)
    }

    /// Add the quantity at `field` and check it at the default parameters.
    fn checked(
        &mut self,
        quantity: &Quantity,
        field: String,
        requirement: Requirement,
    ) -> Result<usize, FieldError> {
        let id = self.quantities.add(quantity, &field)?;
        self.checks.push((id, field, requirement));
        Ok(id)
    }
}

/// Build the vehicle of `spec`; `parameters` are the problem's names and
/// defaults, `files` the data files the description names, already read.
/// Errors name the field of the problem file.
pub fn build_vehicle(
    spec: &RailwaySpec,
    parameters: &[(String, f64)],
    mut files: VehicleFiles,
) -> Result<RailwayVehicle, FieldError> {
    let parameter_names: Vec<String> = parameters.iter().map(|(n, _)| n.clone()).collect();
    let defaults: Vec<f64> = parameters.iter().map(|(_, v)| *v).collect();
    let mut assembly = Assembly {
        quantities: Quantities {
            parameters: &parameter_names,
            expressions: Vec::new(),
        },
        checks: Vec::new(),
        bodies: Vec::new(),
        state_names: Vec::new(),
        partners: Vec::new(),
        mirrored_names: Vec::new(),
        elements: Vec::new(),
        mirror_pairs: Vec::new(),
        symmetric: true,
    };
    let speed = assembly.checked(&spec.speed, "model.speed".into(), Requirement::Positive)?;
    assembly.bodies(&spec.bodies)?;
    assembly.suspension(&spec.suspension)?;
    let contact = assembly.contact(&spec.contact, &mut files)?;
    assembly.wheelsets_present()?;
    let rails = assembly.moving_track(&spec.track, &contact)?;
    let curve = match &spec.curve {
        None => None,
        Some(c) => Some(assembly.curve(c)?),
    };
    let beam = assembly.beam_track(&spec.track, &contact)?;
    let sensors = assembly.sensors(&spec.sensors)?;
    let displacements = assembly.displacements(&spec.displacements)?;
    let count = assembly.quantities.expressions.len();
    let tape = compile_parameter_expressions(&parameter_names, &assembly.quantities.expressions)
        .map_err(|e| FieldError::new(e.field.clone(), e.message.clone()))?;
    let mut values = vec![0.0; count];
    tape.evaluate(0.0, &[], &defaults, &mut values);
    if curve.is_some() {
        assembly.element_ends_meet(&values)?;
    }
    for (id, field, requirement) in &assembly.checks {
        let v = values[*id];
        if !requirement.holds(v) {
            return Err(FieldError::new(
                field,
                format!(
                    "is {v} at the default parameters; it must be {}",
                    requirement.describe()
                ),
            ));
        }
    }
    // Irregularities make the right-hand side depend on time and, unless
    // both rails deviate alike, break the left/right symmetry: the mirror is
    // then not declared at all.
    let irregularities = match &spec.irregularities {
        None => None,
        Some(irr) => {
            let table = files.irregularities.take().unwrap_or_else(|| {
                Err(FieldError::new(
                    "model.irregularities.file",
                    "the irregularity file was not read before assembly",
                ))
            })?;
            Some((table, irr.start.unwrap_or(0.0)))
        }
    };
    // A curve turns one way: no left/right mirror; nor is one declared for
    // the beam track (its rails' states would have to swap too).
    assembly.symmetric &= irregularities.is_none() && curve.is_none() && beam.is_none();
    let symmetry = assembly.symmetric.then(|| assembly.symmetry());
    let Assembly {
        bodies,
        state_names,
        elements,
        ..
    } = assembly;
    let hosts: Vec<bool> = (0..bodies.len())
        .map(|b| {
            bodies
                .iter()
                .any(|l| l.link.as_ref().is_some_and(|k| k.host == b))
        })
        .collect();
    let breakpoints = match &contact {
        Contact::Table(table) => breakpoints::table_breakpoints(
            table,
            &bodies,
            &rails,
            irregularities.is_some() || beam.is_some(),
        ),
        Contact::Conical(_) => Vec::new(),
    };
    Ok(RailwayVehicle {
        breakpoints,
        state_names,
        parameter_names,
        defaults,
        quantities: tape,
        quantity_count: count,
        speed,
        bodies,
        hosts,
        elements,
        contact,
        rails,
        irregularities,
        curve,
        beam,
        symmetry,
        sensors,
        displacements,
    })
}
