//! A compiled expression: the nodes a set of outputs needs, in evaluation
//! order, as a flat list of register instructions (one register per node).
//!
//! Evaluation is one pass over the list with no allocation: the register file
//! is a thread-local buffer reused across calls.

use super::graph::{apply_binary, Graph, Input, Node, NodeId};
use super::parse::{BinaryOp, Function};
use std::cell::RefCell;
use std::collections::HashMap;

#[derive(Clone, Copy, Debug)]
enum Instruction {
    Constant(f64),
    Time,
    State(u32),
    Parameter(u32),
    Neg(u32),
    Unary(Function, u32),
    Binary(BinaryOp, u32, u32),
    Add(u32, u32),
    Sub(u32, u32),
    Mul(u32, u32),
    Div(u32, u32),
    PowInt(u32, i32),
}

/// A compiled list of instructions computing `outputs` from `(t, x, p)`.
#[derive(Clone, Debug)]
pub struct Tape {
    instructions: Vec<Instruction>,
    outputs: Vec<u32>,
}

thread_local! {
    static REGISTERS: RefCell<Vec<f64>> = const { RefCell::new(Vec::new()) };
    static LANES: RefCell<(Vec<f64>, Vec<bool>)> = const { RefCell::new((Vec::new(), Vec::new())) };
}

impl Tape {
    /// Compile the nodes reachable from `outputs` into a tape whose `k`-th
    /// result is the value of `outputs[k]`.
    pub fn compile(graph: &Graph, outputs: &[NodeId]) -> Tape {
        let mut needed = vec![false; graph.len()];
        let mut stack: Vec<NodeId> = outputs.to_vec();
        while let Some(id) = stack.pop() {
            if needed[id as usize] {
                continue;
            }
            needed[id as usize] = true;
            match graph.node(id) {
                Node::Constant(_) | Node::Input(_) => {}
                Node::Neg(a) | Node::Unary(_, a) | Node::PowInt(a, _) => stack.push(a),
                Node::Binary(_, a, b) => {
                    stack.push(a);
                    stack.push(b);
                }
            }
        }
        let mut register_of: HashMap<NodeId, u32> = HashMap::new();
        let mut instructions = Vec::new();
        for id in 0..graph.len() as NodeId {
            if !needed[id as usize] {
                continue;
            }
            let r = |n: NodeId| register_of[&n];
            let instruction = match graph.node(id) {
                Node::Constant(bits) => Instruction::Constant(f64::from_bits(bits)),
                Node::Input(Input::Time) => Instruction::Time,
                Node::Input(Input::State(i)) => Instruction::State(i),
                Node::Input(Input::Parameter(i)) => Instruction::Parameter(i),
                Node::Neg(a) => Instruction::Neg(r(a)),
                Node::Unary(f, a) => Instruction::Unary(f, r(a)),
                Node::PowInt(a, k) => Instruction::PowInt(r(a), k),
                Node::Binary(op, a, b) => match op {
                    BinaryOp::Add => Instruction::Add(r(a), r(b)),
                    BinaryOp::Sub => Instruction::Sub(r(a), r(b)),
                    BinaryOp::Mul => Instruction::Mul(r(a), r(b)),
                    BinaryOp::Div => Instruction::Div(r(a), r(b)),
                    _ => Instruction::Binary(op, r(a), r(b)),
                },
            };
            register_of.insert(id, instructions.len() as u32);
            instructions.push(instruction);
        }
        let outputs = outputs.iter().map(|id| register_of[id]).collect();
        Tape {
            instructions,
            outputs,
        }
    }

    /// Number of instructions (a measure of evaluation cost).
    pub fn len(&self) -> usize {
        self.instructions.len()
    }

    /// True when the tape computes nothing.
    pub fn is_empty(&self) -> bool {
        self.instructions.is_empty()
    }

    /// True when a result depends on the time `t` (an instruction reads it).
    pub fn reads_time(&self) -> bool {
        self.instructions
            .iter()
            .any(|instruction| matches!(instruction, Instruction::Time))
    }

    /// Number of results.
    pub fn output_count(&self) -> usize {
        self.outputs.len()
    }

    /// Evaluate at `(t, x, p)` and hand the results to `consume`.
    pub fn evaluate_with<R>(
        &self,
        t: f64,
        x: &[f64],
        p: &[f64],
        consume: impl FnOnce(&[f64], &[u32]) -> R,
    ) -> R {
        REGISTERS.with(|cell| {
            let mut registers = cell.borrow_mut();
            if registers.len() < self.instructions.len() {
                registers.resize(self.instructions.len(), 0.0);
            }
            let regs = &mut registers[..];
            for (k, instruction) in self.instructions.iter().enumerate() {
                let value = match *instruction {
                    Instruction::Constant(v) => v,
                    Instruction::Time => t,
                    Instruction::State(i) => x[i as usize],
                    Instruction::Parameter(i) => p[i as usize],
                    Instruction::Neg(a) => -regs[a as usize],
                    Instruction::Unary(f, a) => f.apply(regs[a as usize]),
                    Instruction::Add(a, b) => regs[a as usize] + regs[b as usize],
                    Instruction::Sub(a, b) => regs[a as usize] - regs[b as usize],
                    Instruction::Mul(a, b) => regs[a as usize] * regs[b as usize],
                    Instruction::Div(a, b) => regs[a as usize] / regs[b as usize],
                    Instruction::PowInt(a, n) => regs[a as usize].powi(n),
                    Instruction::Binary(op, a, b) => {
                        apply_binary(op, regs[a as usize], regs[b as usize])
                    }
                };
                regs[k] = value;
            }
            consume(regs, &self.outputs)
        })
    }

    /// Forward mode: the outputs' derivatives along the `k` columns of
    /// `directions` (`n × k`, row-major, one row per state) into
    /// `derivatives` (`outputs × k`, row-major): `J V` without forming `J`,
    /// at `k + 1` times the cost of one evaluation. The rules are those of
    /// the symbolic Jacobian ([`super::graph`]); a term whose factor does
    /// not depend on the state is left out, as there (so `a^b` with a
    /// constant `b` never takes `ln a`).
    pub fn derivatives_along(
        &self,
        t: f64,
        x: &[f64],
        p: &[f64],
        directions: &[f64],
        k: usize,
        derivatives: &mut [f64],
    ) {
        let length = self.instructions.len();
        self.evaluate_with(t, x, p, |regs, outputs| {
            LANES.with(|cell| {
                let (lanes, varies) = &mut *cell.borrow_mut();
                lanes.resize(length * k, 0.0);
                varies.resize(length, false);
                for (r, instruction) in self.instructions.iter().enumerate() {
                    let (done, rest) = lanes.split_at_mut(r * k);
                    let out = &mut rest[..k];
                    let lane = |a: u32| &done[a as usize * k..(a as usize + 1) * k];
                    let value = |a: u32| regs[a as usize];
                    let mut depends = true;
                    match *instruction {
                        Instruction::Constant(_)
                        | Instruction::Time
                        | Instruction::Parameter(_) => {
                            out.fill(0.0);
                            depends = false;
                        }
                        Instruction::State(i) => {
                            out.copy_from_slice(&directions[i as usize * k..(i as usize + 1) * k])
                        }
                        Instruction::Neg(a) => {
                            depends = varies[a as usize];
                            scaled(out, lane(a), -1.0);
                        }
                        Instruction::Unary(f, a) => {
                            depends = varies[a as usize];
                            if depends {
                                scaled(out, lane(a), unary_slope(f, value(a), regs[r]));
                            } else {
                                out.fill(0.0);
                            }
                        }
                        Instruction::PowInt(a, n) => {
                            depends = varies[a as usize];
                            if depends {
                                let slope = match n {
                                    2 => 2.0 * value(a),
                                    _ => f64::from(n) * value(a).powi(n - 1),
                                };
                                scaled(out, lane(a), slope);
                            } else {
                                out.fill(0.0);
                            }
                        }
                        Instruction::Add(a, b) | Instruction::Sub(a, b) => {
                            let sign = if matches!(instruction, Instruction::Add(..)) {
                                1.0
                            } else {
                                -1.0
                            };
                            let (va, vb) = (varies[a as usize], varies[b as usize]);
                            depends = va || vb;
                            combined(out, lane(a), va, 1.0, lane(b), vb, sign);
                        }
                        Instruction::Mul(a, b) => {
                            let (va, vb) = (varies[a as usize], varies[b as usize]);
                            depends = va || vb;
                            combined(out, lane(a), va, value(b), lane(b), vb, value(a));
                        }
                        Instruction::Div(a, b) => {
                            // (da − node db) / b
                            let (va, vb) = (varies[a as usize], varies[b as usize]);
                            depends = va || vb;
                            let inverse = 1.0 / value(b);
                            combined(out, lane(a), va, inverse, lane(b), vb, -regs[r] * inverse);
                        }
                        Instruction::Binary(op, a, b) => {
                            let (va, vb) = (varies[a as usize], varies[b as usize]);
                            depends = va || vb;
                            let (ca, cb) = binary_slopes(op, value(a), value(b), regs[r], vb, va);
                            combined(out, lane(a), va, ca, lane(b), vb, cb);
                        }
                    }
                    varies[r] = depends;
                }
                for (o, &r) in outputs.iter().enumerate() {
                    derivatives[o * k..(o + 1) * k]
                        .copy_from_slice(&lanes[r as usize * k..(r as usize + 1) * k]);
                }
            })
        });
    }

    /// Evaluate at `(t, x, p)` into `out` (length [`Tape::output_count`]).
    pub fn evaluate(&self, t: f64, x: &[f64], p: &[f64], out: &mut [f64]) {
        self.evaluate_with(t, x, p, |regs, outputs| {
            for (o, &r) in out.iter_mut().zip(outputs) {
                *o = regs[r as usize];
            }
        });
    }
}

/// `out = c · a`.
#[inline(always)]
fn scaled(out: &mut [f64], a: &[f64], c: f64) {
    for (o, v) in out.iter_mut().zip(a) {
        *o = c * v;
    }
}

/// `out = ca · a + cb · b`, each term only where its operand depends on
/// the state (so an infinite or undefined slope of a constant operand does
/// not enter).
#[inline(always)]
fn combined(out: &mut [f64], a: &[f64], use_a: bool, ca: f64, b: &[f64], use_b: bool, cb: f64) {
    match (use_a, use_b) {
        (true, true) => {
            for ((o, x), y) in out.iter_mut().zip(a).zip(b) {
                *o = ca * x + cb * y;
            }
        }
        (true, false) => scaled(out, a, ca),
        (false, true) => scaled(out, b, cb),
        (false, false) => out.fill(0.0),
    }
}

/// `f'(a)` for `value = f(a)`, as [`super::graph`] differentiates.
fn unary_slope(f: Function, a: f64, value: f64) -> f64 {
    match f {
        Function::Sqrt => 1.0 / (2.0 * value),
        Function::Exp => value,
        Function::Ln => 1.0 / a,
        Function::Sin => a.cos(),
        Function::Cos => -a.sin(),
        Function::Tan => 1.0 + value * value,
        Function::Tanh => 1.0 - value * value,
        Function::Sinh => a.cosh(),
        Function::Cosh => a.sinh(),
        Function::Atan => 1.0 / (1.0 + a * a),
        Function::Abs => Function::Sign.apply(a),
        Function::Sign => 0.0,
    }
}

/// The slopes `(∂/∂a, ∂/∂b)` of `value = a op b` for the operations without
/// their own instruction (power, min, max); `b_varies` and `a_varies` say
/// which terms the symbolic rule keeps.
fn binary_slopes(
    op: BinaryOp,
    a: f64,
    b: f64,
    value: f64,
    b_varies: bool,
    a_varies: bool,
) -> (f64, f64) {
    match op {
        // d(a^b) = a^b (db ln a + b da / a)
        BinaryOp::Pow => (
            if a_varies { value * b / a } else { 0.0 },
            if b_varies { value * a.ln() } else { 0.0 },
        ),
        // min = (a+b)/2 − |a−b|/2, max = (a+b)/2 + |a−b|/2
        BinaryOp::Min | BinaryOp::Max => {
            let sign = Function::Sign.apply(a - b);
            let switch = if op == BinaryOp::Min {
                -0.5 * sign
            } else {
                0.5 * sign
            };
            (0.5 + switch, 0.5 - switch)
        }
        BinaryOp::Add => (1.0, 1.0),
        BinaryOp::Sub => (1.0, -1.0),
        BinaryOp::Mul => (b, a),
        BinaryOp::Div => (1.0 / b, -value / b),
    }
}
