//! Adam (Kingma & Ba, 2015) over the stacked parameters of a population, with its state held
//! per parameter as flat tensors so that one member's share can be cut out (for its own
//! checkpoint) and put back.
//!
//! The arithmetic is burn's `Adam` with its defaults (β1 0.9, β2 0.999, ε 1e-5, no weight
//! decay, no AMSGrad), operation for operation in f32, so an agent trained with this optimizer
//! follows the same trajectory bit for bit as it did with burn's (`tests/golden.rs`).
//! Every operation is elementwise, so the members of a stack never mix. The update runs on the
//! host in one pass per parameter (the moments live there): a dozen tensor operations per
//! parameter, each allocating its output, cost more than the arithmetic at these sizes.

use crate::checkpoint::{Reader, Writer};
use crate::error::RlError;
use burn::module::{Module, ModuleMapper, Param};
use burn::optim::GradientsParams;
use burn::tensor::{Tensor, TensorData};

const BETA_1: f32 = 0.9;
const BETA_2: f32 = 0.999;
const EPSILON: f32 = 1e-5;

/// The two moments and the step count of one parameter (flat, on the host).
#[derive(Clone, Debug)]
struct Moments {
    m1: Vec<f32>,
    m2: Vec<f32>,
    time: i32,
}

/// One member's state of one parameter as a checkpoint holds it: `(time, m1, m2)`, or `None`
/// for a parameter not stepped yet.
pub(crate) type MemberState = Option<(i32, Vec<f32>, Vec<f32>)>;

/// Adam's state for every parameter of one module, in the module's visiting order.
#[derive(Clone, Debug, Default)]
pub struct Adam {
    state: Vec<Option<Moments>>,
    /// The gradients of the last step, per parameter (the tests compare the two update paths
    /// by them).
    #[cfg(test)]
    pub(crate) last_grads: Vec<Vec<f32>>,
}

impl Adam {
    /// An optimizer with no state yet (the first step initializes it).
    pub fn new() -> Self {
        Self::default()
    }

    /// One step of every parameter that has a gradient: `θ ← θ − lr · m̂ / (√v̂ + ε)`.
    pub fn step<M: Module>(&mut self, lr: f64, module: M, grads: GradientsParams) -> M {
        let mut mapper = Stepper {
            lr,
            grads,
            state: &mut self.state,
            index: 0,
            #[cfg(test)]
            seen: Vec::new(),
        };
        let module = module.map(&mut mapper);
        #[cfg(test)]
        {
            self.last_grads = mapper.seen;
        }
        module
    }

    /// One step of every parameter of a module held on the host (`params` in the module's
    /// visiting order, `grads` alike): the same arithmetic as [`step`](Self::step).
    pub(crate) fn step_host(&mut self, lr: f64, params: &mut [Vec<f32>], grads: &[Vec<f32>]) {
        if self.state.len() < params.len() {
            self.state.resize(params.len(), None);
        }
        for ((state, theta), grad) in self.state.iter_mut().zip(params.iter_mut()).zip(grads) {
            step_values(state, lr, theta, grad);
        }
        #[cfg(test)]
        {
            self.last_grads = grads.to_vec();
        }
    }

    /// Writes the share of member `member` of `members` (each parameter's first dimension is
    /// `members · k`; the member owns rows `member·k .. (member+1)·k`).
    pub(crate) fn write_member(&self, w: &mut Writer, member: usize, members: usize) {
        w.u64(self.state.len() as u64);
        for s in &self.state {
            match s {
                None => w.u32(0),
                Some(m) => {
                    w.u32(1);
                    w.u64(m.time as u64);
                    for v in [&m.m1, &m.m2] {
                        let n = v.len() / members;
                        w.f32s(&v[member * n..(member + 1) * n]);
                    }
                }
            }
        }
    }

    /// Reads the shares written by [`write_member`](Self::write_member) of every member, in
    /// member order, and stacks them. Members must agree on which parameters have state and on
    /// its step count (they are stepped together).
    pub(crate) fn read_members(readers: &mut [Reader]) -> Result<Self, RlError> {
        let mut parts: Vec<Vec<MemberState>> = Vec::with_capacity(readers.len());
        for r in readers.iter_mut() {
            // Each parameter's state: a flag, 4 bytes at least.
            let n = r.count(4)?;
            let mut v = Vec::with_capacity(n);
            for _ in 0..n {
                v.push(match r.u32()? {
                    0 => None,
                    _ => {
                        let time = r.u64()? as i32;
                        Some((time, r.f32s()?, r.f32s()?))
                    }
                });
            }
            parts.push(v);
        }
        Self::stack(parts, readers.first().map(|r| r.path().to_string()).unwrap_or_default())
    }

    /// Stacks per-member states (each a list of `(time, m1, m2)` per parameter).
    pub(crate) fn stack(parts: Vec<Vec<MemberState>>, path: String) -> Result<Self, RlError> {
        let fail = |m: &str| RlError::Checkpoint {
            path: path.clone(),
            message: m.to_string(),
        };
        let count = parts.first().map_or(0, |p| p.len());
        if parts.iter().any(|p| p.len() != count) {
            return Err(fail("the members' optimizer states cover different parameters"));
        }
        let mut state = Vec::with_capacity(count);
        for j in 0..count {
            let first = parts[0][j].as_ref().map(|s| s.0);
            if parts.iter().any(|p| p[j].as_ref().map(|s| s.0) != first) {
                return Err(fail("the members' optimizer states are at different steps"));
            }
            state.push(first.map(|time| {
                Moments {
                    m1: parts
                        .iter()
                        .flat_map(|p| p[j].as_ref().unwrap().1.iter().copied())
                        .collect(),
                    m2: parts
                        .iter()
                        .flat_map(|p| p[j].as_ref().unwrap().2.iter().copied())
                        .collect(),
                    time,
                }
            }));
        }
        Ok(Self {
            state,
            #[cfg(test)]
            last_grads: Vec::new(),
        })
    }
}

/// A tensor's values as f32 on the host.
fn host_values(d: TensorData) -> Vec<f32> {
    d.convert::<f32>().try_into_vec::<f32>().expect("f32 values")
}

/// One Adam step of one parameter's values `theta` with gradient `grad` and state `state`
/// (initialized on the first step): burn's arithmetic, operation for operation.
fn step_values(state: &mut Option<Moments>, lr: f64, theta: &mut [f32], grad: &[f32]) {
    let (f1, f2) = (1.0 - BETA_1, 1.0 - BETA_2);
    let moments = match state.take() {
        Some(Moments { mut m1, mut m2, time }) => {
            for ((a, b), &g) in m1.iter_mut().zip(m2.iter_mut()).zip(grad) {
                *a = *a * BETA_1 + g * f1;
                *b = *b * BETA_2 + (g * g) * f2;
            }
            Moments { m1, m2, time: time + 1 }
        }
        None => Moments {
            m1: grad.iter().map(|&g| g * f1).collect(),
            m2: grad.iter().map(|&g| (g * g) * f2).collect(),
            time: 1,
        },
    };
    let bias_correction2_sqrt = (1.0 - BETA_2.powi(moments.time)).sqrt();
    let combined_factor = bias_correction2_sqrt / (1.0 - BETA_1.powi(moments.time));
    let eps = EPSILON * bias_correction2_sqrt;
    let lr = lr as f32;
    for ((p, &a), &b) in theta.iter_mut().zip(&moments.m1).zip(&moments.m2) {
        // burn's order: (m1·c) / (√m2 + ε'), times lr, subtracted; no fused multiply-add.
        let update = (a * combined_factor) / (b.sqrt() + eps);
        *p -= update * lr;
    }
    *state = Some(moments);
}

struct Stepper<'a> {
    lr: f64,
    grads: GradientsParams,
    state: &'a mut Vec<Option<Moments>>,
    index: usize,
    #[cfg(test)]
    seen: Vec<Vec<f32>>,
}

impl ModuleMapper for Stepper<'_> {
    fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
        let j = self.index;
        self.index += 1;
        if self.state.len() <= j {
            self.state.resize(j + 1, None);
        }
        let (id, tensor, mapper) = param.consume();
        let Some(grad) = self.grads.remove::<D>(id) else {
            return Param::from_mapped_value(id, tensor, mapper);
        };
        let require_grad = tensor.is_require_grad();
        let (dims, device) = (tensor.dims(), tensor.device());
        let mut theta = host_values(tensor.inner().into_data());
        let grad = host_values(grad.into_data());
        step_values(&mut self.state[j], self.lr, &mut theta, &grad);
        #[cfg(test)]
        self.seen.push(grad.clone());
        let mut t = Tensor::<D>::from_data(TensorData::new(theta, dims), &device);
        if require_grad {
            t = t.require_grad();
        }
        Param::from_mapped_value(id, t, mapper)
    }
}
