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

    /// Evaluate at `(t, x, p)` into `out` (length [`Tape::output_count`]).
    pub fn evaluate(&self, t: f64, x: &[f64], p: &[f64], out: &mut [f64]) {
        self.evaluate_with(t, x, p, |regs, outputs| {
            for (o, &r) in out.iter_mut().zip(outputs) {
                *o = regs[r as usize];
            }
        });
    }
}
