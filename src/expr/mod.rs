//! Expressions in problem files: parsing, a shared expression graph with exact
//! symbolic derivatives, and compiled tapes for the right-hand side and its
//! Jacobian.
//!
//! Why our own and not an expression crate: the crates that compile
//! expressions (exmex, fasteval, evalexpr) either lack symbolic derivatives or
//! lack two-argument functions (`min(a, b)`), and none shares subexpressions
//! across a *set* of expressions. Here every definition, equation and Jacobian
//! entry lives in one hash-consed graph, so a definition used by three
//! equations, and its derivative, are each computed once per evaluation; and
//! errors name the equation, the symbol and the column.

pub mod graph;
pub mod parse;
pub mod tape;

use graph::{Graph, Input, NodeId};
use parse::{Ast, BinaryOp};
use std::collections::HashMap;
use tape::Tape;
use thiserror::Error;

/// Names that the expression language reserves.
pub const RESERVED_NAMES: [&str; 2] = ["t", "pi"];

/// An error in a model's expressions, naming the field it is in
/// (e.g. `model.equations.x`).
#[derive(Clone, Debug, PartialEq, Error)]
#[error("{field}: {message}")]
pub struct ModelError {
    /// The field of the problem file the error is in.
    pub field: String,
    /// What is wrong.
    pub message: String,
}

/// A set of ODE right-hand sides compiled from text, with their Jacobian.
#[derive(Clone, Debug)]
pub struct CompiledModel {
    /// Computes `f(t, x, p)` (one output per state).
    pub rhs: Tape,
    /// Computes the structurally non-zero Jacobian entries.
    pub jacobian: Tape,
    /// `(row, column)` of each output of [`CompiledModel::jacobian`].
    pub jacobian_entries: Vec<(usize, usize)>,
    /// Compiled definitions, evaluable for output (`definition_names[k]`).
    pub definitions: Tape,
    /// Names of the definitions, in evaluation order.
    pub definition_names: Vec<String>,
}

/// Where a name points.
#[derive(Clone, Copy)]
enum Symbol {
    Input(Input),
    Definition(usize),
}

struct Builder<'a> {
    graph: Graph,
    symbols: HashMap<&'a str, Symbol>,
    definitions: &'a [(String, Ast)],
    /// Node of each definition once built.
    definition_nodes: Vec<Option<NodeId>>,
    /// Definitions being built, for cycle detection.
    in_progress: Vec<usize>,
}

impl<'a> Builder<'a> {
    fn build(&mut self, ast: &Ast, field: &str) -> Result<NodeId, ModelError> {
        Ok(match ast {
            Ast::Number(v) => self.graph.constant(*v),
            Ast::Name { name, column } => match self.symbols.get(name.as_str()).copied() {
                Some(Symbol::Input(input)) => self.graph.input(input),
                Some(Symbol::Definition(k)) => self.definition(k)?,
                None => {
                    return Err(ModelError {
                        field: field.to_string(),
                        message: format!(
                            "unknown symbol '{name}' at column {column} (not a state, \
                             parameter or definition)"
                        ),
                    })
                }
            },
            Ast::Neg(a) => {
                let a = self.build(a, field)?;
                self.graph.neg(a)
            }
            Ast::Unary(function, a) => {
                let a = self.build(a, field)?;
                self.graph.unary(*function, a)
            }
            Ast::Binary(op, a, b) => {
                let a = self.build(a, field)?;
                let b = self.build(b, field)?;
                self.graph.binary(*op, a, b)
            }
        })
    }

    fn definition(&mut self, k: usize) -> Result<NodeId, ModelError> {
        if let Some(node) = self.definition_nodes[k] {
            return Ok(node);
        }
        if let Some(start) = self.in_progress.iter().position(|&d| d == k) {
            let mut cycle: Vec<&str> = self.in_progress[start..]
                .iter()
                .map(|&d| self.definitions[d].0.as_str())
                .collect();
            cycle.push(&self.definitions[k].0);
            return Err(ModelError {
                field: format!("model.definitions.{}", self.definitions[k].0),
                message: format!("definitions form a cycle: {}", cycle.join(" -> ")),
            });
        }
        self.in_progress.push(k);
        let (name, ast) = &self.definitions[k];
        let node = self.build(ast, &format!("model.definitions.{name}"))?;
        self.in_progress.pop();
        self.definition_nodes[k] = Some(node);
        Ok(node)
    }
}

/// Compile a model: `states` in order, `parameters` in order, named
/// `definitions` (in any order; they may use each other), and one equation per
/// state, in the order of `states`.
///
/// Names must already be checked unique (the problem loader does this).
pub fn compile_model(
    states: &[String],
    parameters: &[String],
    definitions: &[(String, Ast)],
    equations: &[Ast],
) -> Result<CompiledModel, ModelError> {
    let mut symbols: HashMap<&str, Symbol> = HashMap::new();
    symbols.insert("t", Symbol::Input(Input::Time));
    for (i, s) in states.iter().enumerate() {
        symbols.insert(s, Symbol::Input(Input::State(i as u32)));
    }
    for (i, p) in parameters.iter().enumerate() {
        symbols.insert(p, Symbol::Input(Input::Parameter(i as u32)));
    }
    for (k, (name, _)) in definitions.iter().enumerate() {
        symbols.insert(name, Symbol::Definition(k));
    }
    let mut builder = Builder {
        graph: Graph::new(),
        symbols,
        definitions,
        definition_nodes: vec![None; definitions.len()],
        in_progress: Vec::new(),
    };
    // Build every definition, used or not, so that errors in unused ones are
    // still reported.
    for k in 0..definitions.len() {
        builder.definition(k)?;
    }
    let mut rhs_nodes = Vec::with_capacity(states.len());
    for (state, ast) in states.iter().zip(equations) {
        rhs_nodes.push(builder.build(ast, &format!("model.equations.{state}"))?);
    }
    let definition_nodes: Vec<NodeId> = builder
        .definition_nodes
        .iter()
        .map(|n| n.expect("all definitions built"))
        .collect();
    let mut graph = builder.graph;

    let mut jacobian_nodes = Vec::new();
    let mut jacobian_entries = Vec::new();
    for j in 0..states.len() {
        let mut memo = HashMap::new();
        for (i, &f) in rhs_nodes.iter().enumerate() {
            let d = graph.derivative(f, Input::State(j as u32), &mut memo);
            if graph.constant_value(d) != Some(0.0) {
                jacobian_nodes.push(d);
                jacobian_entries.push((i, j));
            }
        }
    }
    Ok(CompiledModel {
        rhs: Tape::compile(&graph, &rhs_nodes),
        jacobian: Tape::compile(&graph, &jacobian_nodes),
        jacobian_entries,
        definitions: Tape::compile(&graph, &definition_nodes),
        definition_names: definitions.iter().map(|(n, _)| n.clone()).collect(),
    })
}

/// Compile standalone expressions of the parameters (e.g. the numbers of a
/// vehicle description): one tape output per `(field, expression)`, in
/// order; evaluate with an empty state. Errors name the field.
pub fn compile_parameter_expressions(
    parameters: &[String],
    expressions: &[(String, Ast)],
) -> Result<Tape, ModelError> {
    let mut symbols: HashMap<&str, Symbol> = HashMap::new();
    for (i, p) in parameters.iter().enumerate() {
        symbols.insert(p, Symbol::Input(Input::Parameter(i as u32)));
    }
    let mut builder = Builder {
        graph: Graph::new(),
        symbols,
        definitions: &[],
        definition_nodes: Vec::new(),
        in_progress: Vec::new(),
    };
    let mut outputs = Vec::with_capacity(expressions.len());
    for (field, ast) in expressions {
        outputs.push(builder.build(ast, field)?);
    }
    Ok(Tape::compile(&builder.graph, &outputs))
}

/// True when `ast` is `x`, `-x` or `+x` for a single name; returns the name and
/// the sign (used for symmetry maps).
pub fn signed_name(ast: &Ast) -> Option<(&str, f64)> {
    match ast {
        Ast::Name { name, .. } => Some((name, 1.0)),
        Ast::Neg(inner) => signed_name(inner).map(|(n, s)| (n, -s)),
        Ast::Binary(BinaryOp::Mul, a, b) => match (a.as_ref(), b.as_ref()) {
            (Ast::Number(v), other) | (other, Ast::Number(v)) if v.abs() == 1.0 => {
                signed_name(other).map(|(n, s)| (n, s * v))
            }
            _ => None,
        },
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(list: &[&str]) -> Vec<String> {
        list.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn definitions_in_any_order_and_exact_jacobian() {
        // f = [ a*y, b ], a = 2*b, b = x^3 + p
        let defs = vec![
            ("a".to_string(), parse::parse("2*b").unwrap()),
            ("b".to_string(), parse::parse("x^3 + p").unwrap()),
        ];
        let eqs = vec![parse::parse("a*y").unwrap(), parse::parse("b").unwrap()];
        let model = compile_model(&names(&["x", "y"]), &names(&["p"]), &defs, &eqs).unwrap();
        let (x, y, p) = (1.5, -0.7, 0.3);
        let mut f = [0.0; 2];
        model.rhs.evaluate(0.0, &[x, y], &[p], &mut f);
        let b = x * x * x + p;
        assert!((f[0] - 2.0 * b * y).abs() < 1e-14);
        assert!((f[1] - b).abs() < 1e-14);
        let mut entries = vec![0.0; model.jacobian_entries.len()];
        model.jacobian.evaluate(0.0, &[x, y], &[p], &mut entries);
        let mut jac = [[0.0; 2]; 2];
        for (&(i, j), v) in model.jacobian_entries.iter().zip(&entries) {
            jac[i][j] = *v;
        }
        // Truth by hand: ∂f0/∂x = 6x²y, ∂f0/∂y = 2b, ∂f1/∂x = 3x², ∂f1/∂y = 0.
        let expected = [[6.0 * x * x * y, 2.0 * b], [3.0 * x * x, 0.0]];
        for i in 0..2 {
            for j in 0..2 {
                assert!((jac[i][j] - expected[i][j]).abs() < 1e-13, "{i},{j}");
            }
        }
        assert_eq!(model.jacobian_entries.len(), 3, "structural zero dropped");
    }

    #[test]
    fn cycle_is_named() {
        let defs = vec![
            ("a".to_string(), parse::parse("b + 1").unwrap()),
            ("b".to_string(), parse::parse("c * 2").unwrap()),
            ("c".to_string(), parse::parse("a").unwrap()),
        ];
        let eqs = vec![parse::parse("a").unwrap()];
        let error = compile_model(&names(&["x"]), &[], &defs, &eqs).unwrap_err();
        assert!(error.message.contains("a -> b -> c -> a"), "{error}");
    }

    #[test]
    fn unknown_symbol_names_equation_and_column() {
        let eqs = vec![parse::parse("x + 2*foo").unwrap()];
        let error = compile_model(&names(&["x"]), &[], &[], &eqs).unwrap_err();
        assert_eq!(error.field, "model.equations.x");
        assert!(error.message.contains("'foo' at column 7"), "{error}");
    }

    #[test]
    fn derivatives_of_every_function_match_differences() {
        let functions = [
            "sqrt(x+3)",
            "exp(x)",
            "ln(x+3)",
            "sin(x)",
            "cos(x)",
            "tan(x)",
            "tanh(x)",
            "sinh(x)",
            "cosh(x)",
            "atan(x)",
            "abs(x)",
            "sign(x)*x^2",
            "min(x, 0.1)",
            "max(x^2, 0.1)",
            "x^2.5",
            "2^x",
            "x^x",
            "(x+1)^-3",
            "1/(1+x^2)",
        ];
        for text in functions {
            let eqs = vec![parse::parse(text).unwrap()];
            let model = compile_model(&names(&["x"]), &[], &[], &eqs).unwrap();
            for x in [0.37, 0.81, 1.3] {
                let mut d = [0.0];
                if model.jacobian.output_count() == 1 {
                    model.jacobian.evaluate(0.0, &[x], &[], &mut d);
                }
                let h = 1e-6;
                let (mut fp, mut fm) = ([0.0], [0.0]);
                model.rhs.evaluate(0.0, &[x + h], &[], &mut fp);
                model.rhs.evaluate(0.0, &[x - h], &[], &mut fm);
                let fd = (fp[0] - fm[0]) / (2.0 * h);
                // Central differences with h = 1e-6 are accurate to ~1e-9 here.
                assert!(
                    (d[0] - fd).abs() < 1e-7 * (1.0 + fd.abs()),
                    "{text} at {x}: {} vs {fd}",
                    d[0]
                );
            }
        }
    }

    #[test]
    fn signed_names() {
        assert_eq!(signed_name(&parse::parse("-x").unwrap()), Some(("x", -1.0)));
        assert_eq!(signed_name(&parse::parse("y").unwrap()), Some(("y", 1.0)));
        assert_eq!(
            signed_name(&parse::parse("-1*y").unwrap()),
            Some(("y", -1.0))
        );
        assert_eq!(signed_name(&parse::parse("2*y").unwrap()), None);
    }
}
