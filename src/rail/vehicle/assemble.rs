//! From the description to a [`RailwayVehicle`]: checks with field paths,
//! the state layout and names, mirrored elements, the compiled numbers and
//! the left/right symmetry.

use super::conical::ConicalContact;
use super::contact_patch::{main_patch, unit_contact, UnitContact};
use super::curving::Curve;
use super::spec::{
    BodyKind, ContactSpec, CreepLawSpec, DirectionalSpec, InterpolationSpec, NormalLawSpec,
    Quantity, RailwaySpec, TrackSpec,
};
use super::table_contact::{NormalLaw, TableContact};
use super::two_point::PatchTracks;
use super::Contact;
use super::VehicleFiles;
use super::{Body, Dof, Element, Link, RailwayVehicle};
use crate::expr::compile_parameter_expressions;
use crate::expr::parse::{parse, Ast};
use crate::field::FieldError;
use crate::system::Symmetry;

/// Every number of the description, collected for one compiled tape.
struct Quantities<'a> {
    parameters: &'a [String],
    expressions: Vec<(String, Ast)>,
}

impl Quantities<'_> {
    fn add(&mut self, quantity: &Quantity, field: &str) -> Result<usize, FieldError> {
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
        self.expressions.push((field.to_string(), ast));
        Ok(self.expressions.len() - 1)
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
        spec: &DirectionalSpec,
        field: &str,
    ) -> Result<[Option<usize>; 3], FieldError> {
        Ok([
            self.optional(&spec.x, &format!("{field}.x"))?,
            self.optional(&spec.y, &format!("{field}.y"))?,
            self.optional(&spec.z, &format!("{field}.z"))?,
        ])
    }
}

/// Checks of values at the default parameters: `(id, field, what is required)`.
enum Requirement {
    Positive,
    NonNegative,
    NonZero,
    /// Finite with |v| below the bound.
    Below(f64),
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
    let mut quantities = Quantities {
        parameters: &parameter_names,
        expressions: Vec::new(),
    };
    let mut checks: Vec<(usize, String, Requirement)> = Vec::new();
    let speed = quantities.add(&spec.speed, "model.speed")?;
    checks.push((speed, "model.speed".into(), Requirement::Positive));

    if spec.bodies.is_empty() {
        return Err(FieldError::new(
            "model.bodies",
            "the vehicle needs at least one body",
        ));
    }
    // Mirrored bodies become a pair (`_r` as written, `_l` at −y); each
    // made body keeps the index of the description it came from, for the
    // error messages' field paths.
    let mut made: Vec<(usize, super::spec::BodySpec)> = Vec::new();
    let mut mirrored_names: Vec<String> = Vec::new();
    for (k, body) in spec.bodies.iter().enumerate() {
        if !body.mirror {
            made.push((k, body.clone()));
            continue;
        }
        let off_centre = body.link.as_ref().is_some_and(|l| l.at[1] != 0.0);
        if !off_centre {
            return Err(FieldError::new(
                format!("model.bodies[{k}].mirror"),
                "only a body linked off the centre line (link.at with y not 0) has a mirror image",
            ));
        }
        mirrored_names.push(body.name.clone());
        let mut right = body.clone();
        right.name = format!("{}_r", body.name);
        let mut left = body.clone();
        left.name = format!("{}_l", body.name);
        if let Some(link) = &mut left.link {
            link.at[1] = -link.at[1];
        }
        made.push((k, right));
        made.push((k, left));
    }
    // Each made body's mirror partner.
    let partners: Vec<Option<usize>> = (0..made.len())
        .map(|b| {
            let (k, _) = made[b];
            made.iter()
                .enumerate()
                .position(|(c, (j, _))| c != b && *j == k)
        })
        .collect();
    let mut bodies = Vec::new();
    let mut state_names = Vec::new();
    for (b, (k, body)) in made.iter().enumerate() {
        let k = *k;
        let field = format!("model.bodies[{k}]");
        if body.name.trim().is_empty() || body.name == "track" || body.name.contains('.') {
            return Err(FieldError::new(
                format!("{field}.name"),
                format!(
                    "'{}' cannot name a body (empty, 'track' or containing '.')",
                    body.name
                ),
            ));
        }
        if made[..b].iter().any(|(_, other)| other.name == body.name) {
            return Err(FieldError::new(
                format!("{field}.name"),
                format!("a second body named '{}'", body.name),
            ));
        }
        let names = body.dofs.clone().unwrap_or_else(|| {
            if body.link.is_some() {
                Vec::new()
            } else {
                vec!["y".into(), "psi".into()]
            }
        });
        let mut dofs = Vec::new();
        for name in &names {
            let dof = Dof::from_name(name).ok_or_else(|| {
                FieldError::new(
                    format!("{field}.dofs"),
                    format!("'{name}' is not a degree of freedom (y, z, phi, psi, theta)"),
                )
            })?;
            if dof == Dof::Spin && body.kind != BodyKind::Wheelset {
                return Err(FieldError::new(
                    format!("{field}.dofs"),
                    "theta (the spin perturbation) exists only for wheelsets",
                ));
            }
            if dofs.contains(&dof) {
                return Err(FieldError::new(
                    format!("{field}.dofs"),
                    format!("'{name}' is listed twice"),
                ));
            }
            if body.link.is_some() && matches!(dof, Dof::Lateral | Dof::Vertical | Dof::Spin) {
                return Err(FieldError::new(
                    format!("{field}.dofs"),
                    format!(
                        "'{name}': a linked body moves with its link point and keeps only its rotations phi, psi"
                    ),
                ));
            }
            dofs.push(dof);
        }
        let mass = quantities.add(&body.mass, &format!("{field}.mass"))?;
        checks.push((mass, format!("{field}.mass"), Requirement::Positive));
        let inertia = [
            quantities.optional(&body.inertia.x, &format!("{field}.inertia.x"))?,
            quantities.optional(&body.inertia.y, &format!("{field}.inertia.y"))?,
            quantities.optional(&body.inertia.z, &format!("{field}.inertia.z"))?,
        ];
        for (dof, axis, k) in [(Dof::Roll, "x", 0), (Dof::Spin, "y", 1), (Dof::Yaw, "z", 2)] {
            if dofs.contains(&dof) {
                let inertia_field = format!("{field}.inertia.{axis}");
                let id = inertia[k].ok_or_else(|| {
                    FieldError::new(
                        &inertia_field,
                        format!("needed for the {} degree of freedom", dof.name()),
                    )
                })?;
                checks.push((id, inertia_field, Requirement::Positive));
            }
        }
        let mut states = [None; 5];
        for dof in [Dof::Lateral, Dof::Vertical, Dof::Roll, Dof::Yaw, Dof::Spin] {
            if dofs.contains(&dof) {
                states[dof.slot()] = Some(state_names.len());
                state_names.push(format!("{}.{}", body.name, dof.name()));
                if dof != Dof::Spin {
                    state_names.push(format!("{}.{}_dot", body.name, dof.name()));
                }
            }
        }
        let x = body.x.unwrap_or(0.0);
        if !x.is_finite() {
            return Err(FieldError::new(
                format!("{field}.x"),
                format!("{x} is not a finite position"),
            ));
        }
        if body.link.is_some() && body.x.is_some() {
            return Err(FieldError::new(
                format!("{field}.x"),
                "a linked body is where its link point is; remove x",
            ));
        }
        bodies.push(Body {
            name: body.name.clone(),
            is_wheelset: body.kind == BodyKind::Wheelset,
            mass,
            inertia,
            states,
            link: None,
            x,
            is_track: false,
        });
    }
    let mut symmetric = true;
    for (b, (k, body)) in made.iter().enumerate() {
        let Some(link) = &body.link else { continue };
        let field = format!("model.bodies[{k}].link");
        if body.kind == BodyKind::Wheelset {
            return Err(FieldError::new(
                &field,
                "a wheelset cannot be linked: its lateral motion is what the contact needs",
            ));
        }
        let host = made
            .iter()
            .position(|(_, h)| h.name == link.to)
            .ok_or_else(|| {
                FieldError::new(format!("{field}.to"), format!("unknown body '{}'", link.to))
            })?;
        if host == b {
            return Err(FieldError::new(
                format!("{field}.to"),
                "a body cannot be linked to itself",
            ));
        }
        if made[host].1.link.is_some() {
            return Err(FieldError::new(
                format!("{field}.to"),
                format!(
                    "'{}' is itself linked; link to the body that carries it",
                    link.to
                ),
            ));
        }
        if !link.at.iter().all(|v| v.is_finite()) {
            return Err(FieldError::new(
                format!("{field}.at"),
                "the link point must be finite",
            ));
        }
        // A linked body off the centre plane needs its mirror partner.
        symmetric &= link.at[1] == 0.0 || partners[b].is_some();
        bodies[b].link = Some(Link {
            host,
            point: link.at,
        });
    }

    let body_index = |name: &str, field: &str| -> Result<Option<usize>, FieldError> {
        if name == "track" {
            return Ok(None);
        }
        bodies
            .iter()
            .position(|b| b.name == name)
            .map(Some)
            .ok_or_else(|| {
                FieldError::new(
                    field,
                    format!(
                        "unknown body '{name}' (bodies: {}, or track)",
                        bodies
                            .iter()
                            .map(|b| b.name.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                )
            })
    };
    let mut elements: Vec<Element> = Vec::new();
    // Elements that the mirror maps onto each other (an element on the
    // centre plane maps onto itself).
    let mut mirror_pairs: Vec<(usize, usize)> = Vec::new();
    for (k, element) in spec.suspension.iter().enumerate() {
        let field = format!("model.suspension[{k}]");
        // A mirrored pair's base name resolves to NAME_r in the element as
        // written and to NAME_l in its mirror copy.
        let resolve = |side: &str| -> Result<[Option<usize>; 2], FieldError> {
            let mut ends = [None; 2];
            for e in 0..2 {
                let name = &element.between[e];
                let key = format!("{field}.between[{e}]");
                ends[e] = if mirrored_names.contains(name) {
                    if !element.mirror {
                        return Err(FieldError::new(
                            key,
                            format!("'{name}' is a mirrored pair: name {name}_r or {name}_l, or mirror the element"),
                        ));
                    }
                    body_index(&format!("{name}{side}"), &key)?
                } else {
                    body_index(name, &key)?
                };
            }
            Ok(ends)
        };
        let ends = resolve("_r")?;
        let mirror_ends = resolve("_l")?;
        if ends[0] == ends[1] {
            return Err(FieldError::new(
                format!("{field}.between"),
                "an element must join two different bodies",
            ));
        }
        let stiffness = quantities.directions(&element.stiffness, &format!("{field}.stiffness"))?;
        let damping = quantities.directions(&element.damping, &format!("{field}.damping"))?;
        let series_stiffness = quantities.directions(
            &element.series_stiffness,
            &format!("{field}.series_stiffness"),
        )?;
        for (d, id) in series_stiffness.iter().enumerate() {
            let axis = ["x", "y", "z"][d];
            if let Some(id) = id {
                let damper = damping[d].ok_or_else(|| {
                    FieldError::new(
                        format!("{field}.series_stiffness.{axis}"),
                        format!("a series stiffness needs a damper in {axis} (damping.{axis})"),
                    )
                })?;
                checks.push((
                    *id,
                    format!("{field}.series_stiffness.{axis}"),
                    Requirement::Positive,
                ));
                checks.push((
                    damper,
                    format!("{field}.damping.{axis}"),
                    Requirement::Positive,
                ));
            }
        }
        for (ids, what) in [(&stiffness, "stiffness"), (&damping, "damping")] {
            for (d, id) in ids.iter().enumerate() {
                if let Some(id) = id {
                    checks.push((
                        *id,
                        format!("{field}.{what}.{}", ["x", "y", "z"][d]),
                        Requirement::NonNegative,
                    ));
                }
            }
        }
        let at = element.at;
        let at2 = element.at2.unwrap_or(at);
        let mirrored = |p: [f64; 3]| [p[0], -p[1], p[2]];
        // Node states of dampers in series with a spring, per element made.
        let series_states = |name: &str, state_names: &mut Vec<String>| {
            let mut series = [None; 3];
            for (d, id) in series_stiffness.iter().enumerate() {
                if let Some(id) = id {
                    series[d] = Some((*id, state_names.len()));
                    state_names.push(format!("{name}.w_{}", ["x", "y", "z"][d]));
                }
            }
            series
        };
        if element.mirror {
            let first = elements.len();
            for (suffix, points, ends) in [
                ("_r", [at, at2], ends),
                ("_l", [mirrored(at), mirrored(at2)], mirror_ends),
            ] {
                let name = format!("{}{suffix}", element.name);
                let series = series_states(&name, &mut state_names);
                elements.push(Element {
                    name,
                    bodies: ends,
                    points,
                    stiffness,
                    damping,
                    series,
                });
            }
            mirror_pairs.push((first, first + 1));
        } else {
            // An element off the centre plane without its mirror breaks the
            // left/right symmetry, and so does one on a body of a mirrored
            // pair (its image would join the partner).
            symmetric &= at[1] == 0.0 && at2[1] == 0.0;
            symmetric &= ends.iter().flatten().all(|&b| partners[b].is_none());
            let series = series_states(&element.name, &mut state_names);
            mirror_pairs.push((elements.len(), elements.len()));
            elements.push(Element {
                name: element.name.clone(),
                bodies: ends,
                points: [at, at2],
                stiffness,
                damping,
                series,
            });
        }
    }
    for (k, a) in elements.iter().enumerate() {
        if elements[..k].iter().any(|b| b.name == a.name) {
            return Err(FieldError::new(
                "model.suspension",
                format!("two elements are named '{}'", a.name),
            ));
        }
    }

    let contact = match &spec.contact {
        ContactSpec::Conical(c) => {
            let field = "model.contact";
            let mut id =
                |q: &Quantity, name: &str, requirement: Requirement| -> Result<usize, FieldError> {
                    let f = format!("{field}.{name}");
                    let id = quantities.add(q, &f)?;
                    checks.push((id, f, requirement));
                    Ok(id)
                };
            let conicity = id(&c.conicity, "conicity", Requirement::NonNegative)?;
            let rolling_radius = id(&c.rolling_radius, "rolling_radius", Requirement::Positive)?;
            let half_gauge = id(&c.half_gauge, "half_gauge", Requirement::Positive)?;
            let f11 = id(&c.f11, "f11", Requirement::NonNegative)?;
            let f22 = id(&c.f22, "f22", Requirement::NonNegative)?;
            let saturation = match &c.saturation {
                Some(s) => Some((
                    id(&s.friction, "saturation.friction", Requirement::Positive)?,
                    id(
                        &s.wheel_load,
                        "saturation.wheel_load",
                        Requirement::Positive,
                    )?,
                )),
                None => None,
            };
            let flange = match &c.flange {
                Some(f) => Some((
                    id(&f.clearance, "flange.clearance", Requirement::NonNegative)?,
                    id(&f.stiffness, "flange.stiffness", Requirement::NonNegative)?,
                    id(
                        f.smoothing.as_ref().unwrap_or(&Quantity::Number(1e-4)),
                        "flange.smoothing",
                        Requirement::NonNegative,
                    )?,
                )),
                None => None,
            };
            lateral_wheelsets_only(
                &bodies,
                "conical contact holds z and phi at the static position",
            )?;
            Contact::Conical(ConicalContact {
                conicity,
                rolling_radius,
                half_gauge,
                f11,
                f22,
                saturation,
                flange,
            })
        }
        ContactSpec::Table(t) => {
            let field = "model.contact";
            let normal = match &t.normal {
                None => {
                    lateral_wheelsets_only(
                        &bodies,
                        "table contact without \"normal\" holds z and phi at the quasi-static position",
                    )?;
                    None
                }
                Some(n) => {
                    vertical_wheelsets_required(&bodies)?;
                    Some(match n.law {
                        NormalLawSpec::Constant => {
                            let stiffness = n
                                .stiffness
                                .clone()
                                .unwrap_or(Quantity::Number(DEFAULT_HERTZ_SPRING));
                            let key = format!("{field}.normal.stiffness");
                            let id = quantities.add(&stiffness, &key)?;
                            checks.push((id, key, Requirement::Positive));
                            NormalLaw::Constant(id)
                        }
                        NormalLawSpec::Hertz => {
                            if n.stiffness.is_some() {
                                return Err(FieldError::new(
                                    format!("{field}.normal.stiffness"),
                                    "the hertz law takes its stiffness from the profiles; give a stiffness only with \"law\": \"constant\"",
                                ));
                            }
                            NormalLaw::Hertz
                        }
                    })
                }
            };
            let wheel_load = quantities.add(&t.wheel_load, &format!("{field}.wheel_load"))?;
            checks.push((
                wheel_load,
                format!("{field}.wheel_load"),
                Requirement::Positive,
            ));
            let friction = quantities.add(&t.friction, &format!("{field}.friction"))?;
            checks.push((friction, format!("{field}.friction"), Requirement::Positive));
            Contact::Table(Box::new(table_contact(
                t, &mut files, wheel_load, friction, normal,
            )?))
        }
    };
    if !bodies.iter().any(|b| b.is_wheelset) {
        return Err(FieldError::new(
            "model.bodies",
            "the vehicle has no wheelset, so nothing touches the track",
        ));
    }
    // The moving track: a body under each wheelset, on springs and dampers
    // to the ground (the suspension's `None` end: laterally and vertically
    // the ground and the reference moving at V coincide).
    let mut rails = vec![None; bodies.len()];
    if let TrackSpec::Moving(track) = &spec.track {
        let field = "model.track";
        // Only an elastic contact has vertical dynamics for the track to take.
        let vertical = matches!(&contact, Contact::Table(t) if t.normal.is_some());
        if track.stiffness.x.is_some() || track.damping.x.is_some() {
            return Err(FieldError::new(
                format!("{field}.stiffness"),
                "the track moves laterally (y) and vertically (z) only; remove x",
            ));
        }
        let mass = quantities.add(&track.mass, &format!("{field}.mass"))?;
        checks.push((mass, format!("{field}.mass"), Requirement::Positive));
        let mut stiffness = [None; 3];
        let mut damping = [None; 3];
        for (d, axis) in [(1usize, "y"), (2, "z")] {
            if d == 2 && !vertical {
                continue;
            }
            let given = if d == 1 {
                &track.stiffness.y
            } else {
                &track.stiffness.z
            };
            let key = format!("{field}.stiffness.{axis}");
            let Some(k) = given else {
                return Err(FieldError::new(
                    key,
                    "the moving track needs a stiffness to the ground in this direction",
                ));
            };
            let id = quantities.add(k, &key)?;
            checks.push((id, key, Requirement::Positive));
            stiffness[d] = Some(id);
            let given = if d == 1 {
                &track.damping.y
            } else {
                &track.damping.z
            };
            let key = format!("{field}.damping.{axis}");
            damping[d] = quantities.optional(given, &key)?;
            if let Some(id) = damping[d] {
                checks.push((id, key, Requirement::NonNegative));
            }
        }
        if !vertical && (track.stiffness.z.is_some() || track.damping.z.is_some()) {
            return Err(FieldError::new(
                format!("{field}.stiffness.z"),
                "without elastic normal contact (\"normal\" in a table contact) the track moves laterally only; remove z",
            ));
        }
        for w in 0..bodies.len() {
            if !bodies[w].is_wheelset {
                continue;
            }
            let name = format!("{}_track", bodies[w].name);
            let mut states = [None; 5];
            for (dof, wanted) in [(Dof::Lateral, true), (Dof::Vertical, vertical)] {
                if wanted {
                    states[dof.slot()] = Some(state_names.len());
                    state_names.push(format!("{name}.{}", dof.name()));
                    state_names.push(format!("{name}.{}_dot", dof.name()));
                }
            }
            rails[w] = Some(bodies.len());
            let x = bodies[w].x;
            bodies.push(Body {
                name: name.clone(),
                is_wheelset: false,
                mass,
                inertia: [None; 3],
                states,
                link: None,
                x,
                is_track: true,
            });
            rails.push(None);
            mirror_pairs.push((elements.len(), elements.len()));
            elements.push(Element {
                name: format!("{name}_support"),
                bodies: [Some(bodies.len() - 1), None],
                points: [[0.0; 3]; 2],
                stiffness,
                damping,
                series: [None; 3],
            });
        }
    }

    let curve = match &spec.curve {
        None => None,
        Some(c) => Some(curve(c, &mut quantities, &mut checks, &bodies, &elements)?),
    };

    // Rails as beams: their modal states and the sleepers' after the
    // vehicle's.
    let beam = match &spec.track {
        TrackSpec::Beam(track) => {
            let field = "model.track";
            if !matches!(&contact, Contact::Table(_)) {
                return Err(FieldError::new(
                    field,
                    "the beam track needs the table contact: the conical contact does not resolve the two wheels' forces",
                ));
            }
            if !track.start.is_finite() {
                return Err(FieldError::new(format!("{field}.start"), "must be finite"));
            }
            let numbers = crate::rail::beam_track::BeamTrack {
                length: track.length,
                modes: track.modes,
                bending_stiffness: track.bending_stiffness,
                mass_per_length: track.mass_per_length,
                sleeper_spacing: track.sleeper_spacing,
                pad_stiffness: track.pad.stiffness,
                pad_damping: track.pad.damping,
                sleeper_mass: track.sleeper_mass,
                ballast_stiffness: track.ballast.stiffness,
                ballast_damping: track.ballast.damping,
            };
            let prepare = |numbers: &crate::rail::beam_track::BeamTrack, field: &str| {
                numbers
                    .prepare()
                    .map_err(|(key, message)| FieldError::new(format!("{field}.{key}"), message))
            };
            let lateral = prepare(&numbers, field)?;
            let first = state_names.len();
            beam_state_names(&mut state_names, &numbers, "q", "y");
            let vertical = match &track.vertical {
                None => None,
                Some(v) => {
                    let key = format!("{field}.vertical");
                    if !matches!(&contact, Contact::Table(t) if t.normal.is_some()) {
                        return Err(FieldError::new(
                            key,
                            "vertical rail beams need the elastic normal contact (\"normal\" in the table contact): with quasi-static normal forces nothing moves vertically",
                        ));
                    }
                    let numbers = crate::rail::beam_track::BeamTrack {
                        bending_stiffness: v.bending_stiffness,
                        pad_stiffness: v.pad.stiffness,
                        pad_damping: v.pad.damping,
                        ballast_stiffness: v.ballast.stiffness,
                        ballast_damping: v.ballast.damping,
                        ..numbers.clone()
                    };
                    let prepared = prepare(&numbers, &key)?;
                    let first = state_names.len();
                    beam_state_names(&mut state_names, &numbers, "w", "z");
                    Some((prepared, first))
                }
            };
            Some(super::BeamRails {
                track: lateral,
                first_state: first,
                vertical,
                start: track.start,
            })
        }
        _ => None,
    };

    let count = quantities.expressions.len();
    let tape = compile_parameter_expressions(&parameter_names, &quantities.expressions)
        .map_err(|e| FieldError::new(e.field.clone(), e.message.clone()))?;
    let mut values = vec![0.0; count];
    tape.evaluate(0.0, &[], &defaults, &mut values);
    for (id, field, requirement) in &checks {
        let v = values[*id];
        let ok = match requirement {
            Requirement::Positive => v > 0.0 && v.is_finite(),
            Requirement::NonNegative => v >= 0.0 && v.is_finite(),
            Requirement::NonZero => v != 0.0 && v.is_finite(),
            Requirement::Below(limit) => v.abs() < *limit,
        };
        if !ok {
            let need = match requirement {
                Requirement::Positive => "positive".to_string(),
                Requirement::NonNegative => "zero or positive".to_string(),
                Requirement::NonZero => "finite and not zero".to_string(),
                Requirement::Below(limit) => format!("smaller in size than {limit}"),
            };
            return Err(FieldError::new(
                field,
                format!("is {v} at the default parameters; it must be {need}"),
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
    let symmetric = symmetric && irregularities.is_none() && curve.is_none() && beam.is_none();
    let symmetry = symmetric.then(|| {
        let n = state_names.len();
        let mut sign = vec![1.0; n];
        for body in &bodies {
            for dof in [Dof::Lateral, Dof::Roll, Dof::Yaw] {
                if let Some(i) = body.states[dof.slot()] {
                    debug_assert!(dof.is_antisymmetric());
                    sign[i] = -1.0;
                    sign[i + 1] = -1.0;
                }
            }
        }
        let mut target: Vec<usize> = (0..n).collect();
        // Mirrored pairs of bodies swap (each slot with its partner's).
        for (b, partner) in partners.iter().enumerate() {
            if let Some(p) = *partner {
                for slot in 0..5 {
                    if let (Some(i), Some(j)) = (bodies[b].states[slot], bodies[p].states[slot]) {
                        target[i] = j;
                        if slot != Dof::Spin.slot() {
                            target[i + 1] = j + 1;
                        }
                    }
                }
            }
        }
        // Node states: a lateral node flips sign, longitudinal and vertical
        // ones keep it; mirrored pairs swap.
        for &(a, b) in &mirror_pairs {
            for d in 0..3 {
                if let (Some((_, i)), Some((_, j))) = (elements[a].series[d], elements[b].series[d])
                {
                    target[i] = j;
                    target[j] = i;
                    let s = if d == 1 { -1.0 } else { 1.0 };
                    sign[i] = s;
                    sign[j] = s;
                }
            }
        }
        Symmetry { target, sign }
    });
    let hosts: Vec<bool> = (0..bodies.len())
        .map(|b| {
            bodies
                .iter()
                .any(|l| l.link.as_ref().is_some_and(|k| k.host == b))
        })
        .collect();
    Ok(RailwayVehicle {
        id: super::next_vehicle_id(),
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
    })
}

/// The curve of `spec`: a steady curve (radius and cant may be parameter
/// expressions) or a layout of sections. Elements between bodies must
/// then have ends that meet, since the bodies' positions place their frames.
fn curve(
    spec: &super::spec::CurveSpec,
    quantities: &mut Quantities,
    checks: &mut Vec<(usize, String, Requirement)>,
    bodies: &[Body],
    elements: &[Element],
) -> Result<Curve, FieldError> {
    use crate::rail::curve::{Section, TrackLayout};
    let field = "model.curve";
    let base = spec.cant_base.unwrap_or(1.5);
    if !(base.is_finite() && base > 0.0) {
        return Err(FieldError::new(
            format!("{field}.cant_base"),
            format!("{base} m is not a positive distance"),
        ));
    }
    for (k, element) in elements.iter().enumerate() {
        let [Some(a), Some(b)] = element.bodies else {
            continue;
        };
        let [pa, pb] = element.points;
        // A linked body's centre of gravity is at its link point.
        let x_of = |b: usize| match &bodies[b].link {
            Some(link) => bodies[link.host].x + link.point[0],
            None => bodies[b].x,
        };
        let along = (x_of(a) + pa[0]) - (x_of(b) + pb[0]);
        if along.abs() > 1e-6 {
            return Err(FieldError::new(
                "model.suspension",
                format!(
                    "element '{}' (element {k} as generated): in a curve its two ends must be at the same place along the vehicle, but body '{}' at x = {} m with at = {:?} and body '{}' at x = {} m with at2 = {:?} put them {along:.4} m apart; give the bodies' x (model.bodies[].x) so that x + at[0] = x2 + at2[0]",
                    element.name,
                    bodies[a].name,
                    bodies[a].x,
                    pa,
                    bodies[b].name,
                    bodies[b].x,
                    pb,
                ),
            ));
        }
    }
    match (&spec.radius, &spec.sections) {
        (Some(radius), None) => {
            if spec.start.is_some() {
                return Err(FieldError::new(
                    format!("{field}.start"),
                    "a steady curve has no start; start places the vehicle on a layout of sections",
                ));
            }
            let radius_id = quantities.add(radius, &format!("{field}.radius"))?;
            checks.push((radius_id, format!("{field}.radius"), Requirement::NonZero));
            let cant = spec.cant.clone().unwrap_or(Quantity::Number(0.0));
            let cant_id = quantities.add(&cant, &format!("{field}.cant"))?;
            checks.push((cant_id, format!("{field}.cant"), Requirement::Below(base)));
            Ok(Curve::Steady {
                radius: radius_id,
                cant: cant_id,
                base,
            })
        }
        (None, Some(sections)) => {
            if spec.cant.is_some() {
                return Err(FieldError::new(
                    format!("{field}.cant"),
                    "with sections, each section gives its own cant",
                ));
            }
            // Each section's end values; transitions take their neighbours'.
            let mut ends: Vec<Option<(f64, f64)>> = Vec::new();
            for (k, section) in sections.iter().enumerate() {
                let key = format!("{field}.sections[{k}]");
                if section.transition {
                    if section.radius.is_some() || section.cant.is_some() {
                        return Err(FieldError::new(
                            key,
                            "a transition takes its curvature and cant from the sections on either side; remove radius and cant",
                        ));
                    }
                    ends.push(None);
                    continue;
                }
                let curvature = match section.radius {
                    None => 0.0,
                    Some(r) if r.is_finite() && r != 0.0 => 1.0 / r,
                    Some(r) => {
                        return Err(FieldError::new(
                            format!("{key}.radius"),
                            format!("{r} m is not a radius (finite, not zero; leave it out for straight track)"),
                        ))
                    }
                };
                let cant = section.cant.unwrap_or(0.0);
                if !(cant.is_finite() && cant.abs() < base) {
                    return Err(FieldError::new(
                        format!("{key}.cant"),
                        format!("{cant} m is not a cant smaller in size than the base {base} m"),
                    ));
                }
                ends.push(Some((curvature, cant)));
            }
            let mut built = Vec::new();
            for (k, section) in sections.iter().enumerate() {
                let key = format!("{field}.sections[{k}]");
                let (from, to) = match ends[k] {
                    Some(end) => (end, end),
                    None => {
                        let before = k.checked_sub(1).and_then(|j| ends[j]);
                        let after = ends.get(k + 1).copied().flatten();
                        match (before, after) {
                            (Some(b), Some(a)) => (b, a),
                            _ => {
                                return Err(FieldError::new(
                                    key,
                                    "a transition needs a straight or a curve on both sides",
                                ))
                            }
                        }
                    }
                };
                built.push(Section {
                    length: section.length,
                    curvature: [from.0, to.0],
                    cant: [from.1, to.1],
                });
            }
            let layout = TrackLayout::new(built)
                .map_err(|e| FieldError::new(format!("{field}.sections"), e))?;
            let start = spec.start.unwrap_or(0.0);
            if !start.is_finite() {
                return Err(FieldError::new(
                    format!("{field}.start"),
                    "must be a finite position",
                ));
            }
            Ok(Curve::Layout {
                layout,
                start,
                base,
            })
        }
        (Some(_), Some(_)) => Err(FieldError::new(
            field,
            "give either radius (a steady curve) or sections (a layout), not both",
        )),
        (None, None) => Err(FieldError::new(
            field,
            "give radius (a steady curve, with cant) or sections (a layout)",
        )),
    }
}

/// The contact models hold wheelsets' z and φ: refuse them as DOFs.
fn lateral_wheelsets_only(bodies: &[Body], why: &str) -> Result<(), FieldError> {
    for (k, body) in bodies.iter().enumerate() {
        let vertical =
            body.states[Dof::Vertical.slot()].is_some() || body.states[Dof::Roll.slot()].is_some();
        if body.is_wheelset && vertical {
            return Err(FieldError::new(
                format!("model.bodies[{k}].dofs"),
                format!("wheelset '{}': {why}; leave them out", body.name),
            ));
        }
    }
    Ok(())
}

/// Elastic contact makes wheelsets' z and φ degrees of freedom: require them.
fn vertical_wheelsets_required(bodies: &[Body]) -> Result<(), FieldError> {
    for (k, body) in bodies.iter().enumerate() {
        let vertical =
            body.states[Dof::Vertical.slot()].is_some() && body.states[Dof::Roll.slot()].is_some();
        if body.is_wheelset && !vertical {
            return Err(FieldError::new(
                format!("model.bodies[{k}].dofs"),
                format!(
                    "wheelset '{}': elastic normal contact (\"normal\") needs z and phi among its dofs",
                    body.name
                ),
            ));
        }
    }
    Ok(())
}

/// The beam track's state names: `rail_r.Q1 …`, their `_dot`s, the same
/// for `rail_l`, then `sleeperI.Y` and `sleeperI.Y_dot`.
fn beam_state_names(
    names: &mut Vec<String>,
    numbers: &crate::rail::beam_track::BeamTrack,
    q: &str,
    y: &str,
) {
    for rail in ["rail_r", "rail_l"] {
        for suffix in ["", "_dot"] {
            for n in 1..=numbers.modes {
                names.push(format!("{rail}.{q}{n}{suffix}"));
            }
        }
    }
    for i in 1..=numbers.sleepers() {
        names.push(format!("sleeper{i}.{y}"));
        names.push(format!("sleeper{i}.{y}_dot"));
    }
}

/// The default constant Hertzian spring c_hertz [N/m] (thesis eq. 3.12:
/// the order of the linearised Hertz spring of a wheel at its static
/// load).
const DEFAULT_HERTZ_SPRING: f64 = 1e9;

/// Compute and prepare the geometry table from the profiles read before.
fn table_contact(
    t: &super::spec::TableSpec,
    files: &mut VehicleFiles,
    wheel_load: usize,
    friction: usize,
    normal: Option<NormalLaw>,
) -> Result<TableContact, FieldError> {
    use crate::rail::creep::CreepLaw;
    use crate::rail::geometry::{geometry_table, GeometryParams, RailPlacement, TrackSetup};
    use crate::rail::hertz::Material;
    use crate::rail::table::{monotone_slopes, ContactTable, Interpolation, Side};
    let field = "model.contact";
    let interpolation = match t.interpolation {
        InterpolationSpec::Linear => Interpolation::Linear,
        InterpolationSpec::Cubic => Interpolation::CubicSpline,
        InterpolationSpec::Monotone => Interpolation::Monotone,
    };
    let law = match t.law {
        CreepLawSpec::ShenHedrickElkins => CreepLaw::ShenHedrickElkins,
        CreepLawSpec::Linear => CreepLaw::Linear,
        CreepLawSpec::Fastsim => {
            let grid = t.fastsim_grid.unwrap_or(20);
            if !(2..=100).contains(&grid) {
                return Err(FieldError::new(
                    format!("{field}.fastsim_grid"),
                    format!("{grid} strips and elements: use 2 to 100"),
                ));
            }
            CreepLaw::Fastsim {
                strips: grid,
                elements: grid,
            }
        }
    };
    let unread = |key: &str| {
        Err(FieldError::new(
            format!("{field}.{key}"),
            "the profile was not read before assembly",
        ))
    };
    let wheel = files.wheel.take().unwrap_or_else(|| unread("wheel"))?;
    let rail = files.rail.take().unwrap_or_else(|| unread("rail"))?;
    let defaults = TrackSetup::default();
    let setup = TrackSetup {
        rails: RailPlacement::Gauge {
            gauge: t.gauge.unwrap_or(1.435),
            depth: 0.014,
        },
        inclination: t.inclination.unwrap_or(defaults.inclination),
        nominal_radius: t.radius.unwrap_or(defaults.nominal_radius),
        ..defaults
    };
    let defaults = GeometryParams::default();
    if let Some(gap) = t.two_point_gap {
        if normal.is_none() {
            return Err(FieldError::new(
                format!("{field}.two_point_gap"),
                "independent second contact patches need elastic normal contact (\"normal\"): with quasi-static normal forces the load cannot be shared between two patches",
            ));
        }
        if !(gap > 0.0 && gap <= 5e-3) {
            return Err(FieldError::new(
                format!("{field}.two_point_gap"),
                format!("{gap} m is not a gap in (0, 0.005] m"),
            ));
        }
    }
    let params = GeometryParams {
        range: t.range.unwrap_or(0.012),
        step: t.step.unwrap_or(1e-4),
        two_point_gap: t.two_point_gap.unwrap_or(defaults.two_point_gap),
        // No knot at the centred position: small orbits about it, and the
        // normal-form coefficients there, see one smooth cubic.
        staggered: true,
        ..defaults
    };
    let geometry = geometry_table(&wheel, &rail, &setup, &params).map_err(|e| {
        FieldError::new(
            field,
            format!("the contact geometry cannot be computed: {e}"),
        )
    })?;
    let table =
        ContactTable::new(&geometry, interpolation).map_err(|e| FieldError::new(field, e))?;
    let material = Material::default();
    let unit_y: Vec<f64> = geometry.rows.iter().map(|r| r.y).collect();
    let mut axes = Vec::with_capacity(unit_y.len());
    for &y in &unit_y {
        let g = table
            .side(Side::Right, y)
            .map_err(|e| FieldError::new(field, e.to_string()))?;
        let a = unit_contact(&g, &material).ok_or_else(|| {
            FieldError::new(
                field,
                format!(
                    "at y = {:.2} mm the wheel and rail profiles conform (no Hertz ellipse)",
                    y * 1e3
                ),
            )
        })?;
        axes.push(a);
    }
    let centre = table
        .side(Side::Right, 0.0)
        .map_err(|e| FieldError::new(field, e.to_string()))?;
    // The unit contacts follow the table's interpolant: smooth where it is.
    let unit_slopes = match table.interpolation() {
        Interpolation::Linear => Vec::new(),
        Interpolation::CubicSpline | Interpolation::Monotone => {
            let column = |f: fn(&UnitContact) -> f64| -> Vec<f64> {
                monotone_slopes(&unit_y, &axes.iter().map(f).collect::<Vec<_>>())
            };
            let (a, b, q) = (column(|u| u.a), column(|u| u.b), column(|u| u.approach));
            (0..unit_y.len()).map(|k| [a[k], b[k], q[k]]).collect()
        }
    };
    let patches = match t.two_point_gap {
        Some(gap) => Some(
            PatchTracks::new(&geometry.rows, params.jump, gap, &material)
                .map_err(|e| FieldError::new(field, e))?,
        ),
        None => None,
    };
    let mut contact = TableContact {
        table,
        patches,
        centre_patches: Vec::new(),
        unit_slopes,
        unit_y,
        unit_contacts: axes,
        centre,
        law,
        material,
        wheel_load,
        friction,
        normal,
    };
    // Every patch of the centred wheelset, the main contact first with the
    // unit contact its interpolant gives at y = 0.
    contact.centre_patches = vec![main_patch(&contact.centre, contact.unit_at(0.0))];
    if let Some(tracks) = &contact.patches {
        let (others, main_continues) = tracks.at(0.0);
        if !main_continues {
            return Err(FieldError::new(
                format!("{field}.two_point_gap"),
                "the main contact jumps next to y = 0; choose a smaller table step",
            ));
        }
        contact.centre_patches.extend(others.into_iter().flatten());
    }
    Ok(contact)
}
