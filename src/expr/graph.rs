//! Expression graph: a hash-consed DAG of operations over the inputs
//! `t`, states and parameters, with light algebraic simplification and exact
//! symbolic differentiation.
//!
//! Every node is created once (equal subexpressions share one node), so a
//! definition used by several equations, and the derivative pieces shared by
//! several Jacobian entries, are computed once per evaluation.

use super::parse::{BinaryOp, Function};
use std::collections::HashMap;

/// Index of a node in a [`Graph`]. Children always have smaller ids than
/// their parents, so id order is an evaluation order.
pub type NodeId = u32;

/// What a graph input refers to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Input {
    /// The time t [s].
    Time,
    /// A state, by index.
    State(u32),
    /// A parameter, by index.
    Parameter(u32),
}

/// One operation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Node {
    /// A constant, stored as its bit pattern so nodes can be hashed.
    Constant(u64),
    /// A time, state or parameter input.
    Input(Input),
    /// Negation.
    Neg(NodeId),
    /// A function of one argument.
    Unary(Function, NodeId),
    /// An operator of two arguments.
    Binary(BinaryOp, NodeId, NodeId),
    /// `a^k` for a small integer `k`, computed by `powi`.
    PowInt(NodeId, i32),
}

/// A growing DAG of expression nodes.
#[derive(Default)]
pub struct Graph {
    nodes: Vec<Node>,
    lookup: HashMap<Node, NodeId>,
}

impl Graph {
    /// An empty graph.
    pub fn new() -> Self {
        Self::default()
    }

    /// The node with id `id`.
    pub fn node(&self, id: NodeId) -> Node {
        self.nodes[id as usize]
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// True when the graph holds no node.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    fn intern(&mut self, node: Node) -> NodeId {
        if let Some(&id) = self.lookup.get(&node) {
            return id;
        }
        let id = self.nodes.len() as NodeId;
        self.nodes.push(node);
        self.lookup.insert(node, id);
        id
    }

    /// The constant value of a node, if it is a constant.
    pub fn constant_value(&self, id: NodeId) -> Option<f64> {
        match self.node(id) {
            Node::Constant(bits) => Some(f64::from_bits(bits)),
            _ => None,
        }
    }

    /// The node of a constant (shared between equal constants).
    pub fn constant(&mut self, value: f64) -> NodeId {
        // Normalise -0.0 to 0.0 so both intern to the same node.
        let value = if value == 0.0 { 0.0 } else { value };
        self.intern(Node::Constant(value.to_bits()))
    }

    /// The node of an input.
    pub fn input(&mut self, input: Input) -> NodeId {
        self.intern(Node::Input(input))
    }

    /// The node of -a.
    pub fn neg(&mut self, a: NodeId) -> NodeId {
        if let Some(v) = self.constant_value(a) {
            return self.constant(-v);
        }
        if let Node::Neg(inner) = self.node(a) {
            return inner;
        }
        self.intern(Node::Neg(a))
    }

    /// The node of function(a).
    pub fn unary(&mut self, function: Function, a: NodeId) -> NodeId {
        if let Some(v) = self.constant_value(a) {
            return self.constant(function.apply(v));
        }
        self.intern(Node::Unary(function, a))
    }

    /// The node of a^k for an integer k (as products).
    pub fn pow_int(&mut self, a: NodeId, k: i32) -> NodeId {
        match k {
            0 => self.constant(1.0),
            1 => a,
            _ => {
                if let Some(v) = self.constant_value(a) {
                    return self.constant(v.powi(k));
                }
                self.intern(Node::PowInt(a, k))
            }
        }
    }

    /// The node of a + b.
    pub fn add(&mut self, a: NodeId, b: NodeId) -> NodeId {
        self.binary(BinaryOp::Add, a, b)
    }
    /// The node of a - b.
    pub fn sub(&mut self, a: NodeId, b: NodeId) -> NodeId {
        self.binary(BinaryOp::Sub, a, b)
    }
    /// The node of a b.
    pub fn mul(&mut self, a: NodeId, b: NodeId) -> NodeId {
        self.binary(BinaryOp::Mul, a, b)
    }
    /// The node of a / b.
    pub fn div(&mut self, a: NodeId, b: NodeId) -> NodeId {
        self.binary(BinaryOp::Div, a, b)
    }

    /// A binary node, after constant folding and the identities
    /// `a+0 = a`, `a-0 = a`, `0-a = -a`, `a*1 = a`, `a*0 = 0`, `a/1 = a`,
    /// `0/a = 0`, `a^k` → `powi` for integer `|k| ≤ 64`.
    pub fn binary(&mut self, op: BinaryOp, a: NodeId, b: NodeId) -> NodeId {
        let (ca, cb) = (self.constant_value(a), self.constant_value(b));
        if let (Some(x), Some(y)) = (ca, cb) {
            return self.constant(apply_binary(op, x, y));
        }
        match op {
            BinaryOp::Add => {
                if ca == Some(0.0) {
                    return b;
                }
                if cb == Some(0.0) {
                    return a;
                }
            }
            BinaryOp::Sub => {
                if cb == Some(0.0) {
                    return a;
                }
                if ca == Some(0.0) {
                    return self.neg(b);
                }
                if a == b {
                    return self.constant(0.0);
                }
            }
            BinaryOp::Mul => {
                if ca == Some(0.0) || cb == Some(0.0) {
                    return self.constant(0.0);
                }
                if ca == Some(1.0) {
                    return b;
                }
                if cb == Some(1.0) {
                    return a;
                }
                if ca == Some(-1.0) {
                    return self.neg(b);
                }
                if cb == Some(-1.0) {
                    return self.neg(a);
                }
            }
            BinaryOp::Div => {
                if cb == Some(1.0) {
                    return a;
                }
                if ca == Some(0.0) {
                    return self.constant(0.0);
                }
            }
            BinaryOp::Pow => {
                if let Some(k) = cb {
                    if k.fract() == 0.0 && k.abs() <= 64.0 {
                        return self.pow_int(a, k as i32);
                    }
                    if k == 0.5 {
                        return self.unary(Function::Sqrt, a);
                    }
                }
            }
            BinaryOp::Min | BinaryOp::Max => {
                if a == b {
                    return a;
                }
            }
        }
        // Commutative operations get a canonical operand order so that
        // `a*b` and `b*a` share one node.
        let commutative = matches!(
            op,
            BinaryOp::Add | BinaryOp::Mul | BinaryOp::Min | BinaryOp::Max
        );
        let (a, b) = if commutative && b < a { (b, a) } else { (a, b) };
        self.intern(Node::Binary(op, a, b))
    }

    /// `∂node/∂input`, as a new node; `memo` caches derivatives of shared
    /// subexpressions for this one input (pass a fresh map per input).
    pub fn derivative(
        &mut self,
        node: NodeId,
        with_respect_to: Input,
        memo: &mut HashMap<NodeId, NodeId>,
    ) -> NodeId {
        if let Some(&d) = memo.get(&node) {
            return d;
        }
        let d = match self.node(node) {
            Node::Constant(_) => self.constant(0.0),
            Node::Input(input) => self.constant(if input == with_respect_to { 1.0 } else { 0.0 }),
            Node::Neg(a) => {
                let da = self.derivative(a, with_respect_to, memo);
                self.neg(da)
            }
            Node::PowInt(a, k) => {
                // d(a^k) = k a^(k-1) da
                let da = self.derivative(a, with_respect_to, memo);
                if self.constant_value(da) == Some(0.0) {
                    da
                } else {
                    let power = self.pow_int(a, k - 1);
                    let kc = self.constant(k as f64);
                    let factor = self.mul(kc, power);
                    self.mul(factor, da)
                }
            }
            Node::Unary(function, a) => {
                let da = self.derivative(a, with_respect_to, memo);
                if self.constant_value(da) == Some(0.0) {
                    da
                } else {
                    let outer = self.unary_derivative(function, a, node);
                    self.mul(outer, da)
                }
            }
            Node::Binary(op, a, b) => {
                let da = self.derivative(a, with_respect_to, memo);
                let db = self.derivative(b, with_respect_to, memo);
                self.binary_derivative(op, a, b, da, db, node)
            }
        };
        memo.insert(node, d);
        d
    }

    /// `f'(a)` for `node = f(a)`.
    fn unary_derivative(&mut self, function: Function, a: NodeId, node: NodeId) -> NodeId {
        match function {
            Function::Sqrt => {
                // 1 / (2 sqrt(a))
                let two = self.constant(2.0);
                let denominator = self.mul(two, node);
                let one = self.constant(1.0);
                self.div(one, denominator)
            }
            Function::Exp => node,
            Function::Ln => {
                let one = self.constant(1.0);
                self.div(one, a)
            }
            Function::Sin => self.unary(Function::Cos, a),
            Function::Cos => {
                let s = self.unary(Function::Sin, a);
                self.neg(s)
            }
            Function::Tan => {
                // 1 + tan^2
                let one = self.constant(1.0);
                let square = self.pow_int(node, 2);
                self.add(one, square)
            }
            Function::Tanh => {
                // 1 - tanh^2
                let one = self.constant(1.0);
                let square = self.pow_int(node, 2);
                self.sub(one, square)
            }
            Function::Sinh => self.unary(Function::Cosh, a),
            Function::Cosh => self.unary(Function::Sinh, a),
            Function::Atan => {
                let one = self.constant(1.0);
                let square = self.pow_int(a, 2);
                let denominator = self.add(one, square);
                self.div(one, denominator)
            }
            Function::Abs => self.unary(Function::Sign, a),
            Function::Sign => self.constant(0.0),
        }
    }

    fn binary_derivative(
        &mut self,
        op: BinaryOp,
        a: NodeId,
        b: NodeId,
        da: NodeId,
        db: NodeId,
        node: NodeId,
    ) -> NodeId {
        let zero_a = self.constant_value(da) == Some(0.0);
        let zero_b = self.constant_value(db) == Some(0.0);
        if zero_a && zero_b {
            return self.constant(0.0);
        }
        match op {
            BinaryOp::Add => self.add(da, db),
            BinaryOp::Sub => self.sub(da, db),
            BinaryOp::Mul => {
                let left = self.mul(da, b);
                let right = self.mul(a, db);
                self.add(left, right)
            }
            BinaryOp::Div => {
                // (da - node db) / b
                let correction = self.mul(node, db);
                let numerator = self.sub(da, correction);
                self.div(numerator, b)
            }
            BinaryOp::Pow => {
                // d(a^b) = a^b (db ln a + b da / a)
                let mut sum = self.constant(0.0);
                if !zero_b {
                    let log_a = self.unary(Function::Ln, a);
                    sum = self.mul(db, log_a);
                }
                if !zero_a {
                    let ratio = self.div(da, a);
                    let term = self.mul(b, ratio);
                    sum = self.add(sum, term);
                }
                self.mul(node, sum)
            }
            BinaryOp::Min | BinaryOp::Max => {
                // min(a,b) = (a+b)/2 - |a-b|/2, max(a,b) = (a+b)/2 + |a-b|/2
                let half = self.constant(0.5);
                let mean_slope = self.add(da, db);
                let mean_slope = self.mul(half, mean_slope);
                let gap = self.sub(a, b);
                let gap_sign = self.unary(Function::Sign, gap);
                let slope_gap = self.sub(da, db);
                let switch = self.mul(gap_sign, slope_gap);
                let switch = self.mul(half, switch);
                if op == BinaryOp::Min {
                    self.sub(mean_slope, switch)
                } else {
                    self.add(mean_slope, switch)
                }
            }
        }
    }
}

/// Evaluate a binary operation on numbers.
pub fn apply_binary(op: BinaryOp, a: f64, b: f64) -> f64 {
    match op {
        BinaryOp::Add => a + b,
        BinaryOp::Sub => a - b,
        BinaryOp::Mul => a * b,
        BinaryOp::Div => a / b,
        BinaryOp::Pow => a.powf(b),
        BinaryOp::Min => a.min(b),
        BinaryOp::Max => a.max(b),
    }
}
