//! Networks written once and shared by every algorithm: the MLP builder, the tanh-squashed
//! Gaussian actor, the deterministic actor, the twin Q critic and the value network, plus the
//! Polyak target update and host <-> tensor helpers.

use burn::module::{Module, Param};
use burn::nn::Linear;
use burn::tensor::activation::{relu, softplus};
use burn::tensor::{Device, Tensor, TensorData};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// The generator that initializes an agent's networks: its seed on a stream of its own, so
/// that initialization does not shift the agent's exploration and sampling stream.
pub fn init_rng(seed: u64) -> ChaCha8Rng {
    use rand::SeedableRng;
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    r.set_stream(7);
    r
}

/// A multilayer perceptron: Linear layers with ReLU between them (none after the last).
#[derive(Module, Debug)]
pub struct Mlp {
    layers: Vec<Linear>,
}

impl Mlp {
    /// `sizes = [input, hidden..., output]`. Weights and biases are drawn from `rng`,
    /// uniform in ±1/sqrt(fan_in) (burn's and PyTorch's default for linear layers), not from
    /// burn's global generator: two agents built from one seed are identical even when other
    /// threads use burn at the same time.
    pub fn new(sizes: &[usize], device: &Device, rng: &mut ChaCha8Rng) -> Self {
        let layers = sizes
            .windows(2)
            .map(|w| {
                let (fan_in, fan_out) = (w[0], w[1]);
                let bound = 1.0 / (fan_in as f32).sqrt();
                let mut draw = |n: usize| -> Vec<f32> { (0..n).map(|_| rng.random_range(-bound..bound)).collect() };
                // burn's Linear computes x·W with W of shape [d_input, d_output].
                let weight = Tensor::<2>::from_data(TensorData::new(draw(fan_in * fan_out), [fan_in, fan_out]), device);
                let bias = Tensor::<1>::from_data(TensorData::new(draw(fan_out), [fan_out]), device);
                Linear {
                    weight: Param::from_tensor(weight),
                    bias: Some(Param::from_tensor(bias)),
                }
            })
            .collect();
        Self { layers }
    }

    /// Forward pass on a `[batch, input]` tensor.
    pub fn forward(&self, x: Tensor<2>) -> Tensor<2> {
        let last = self.layers.len() - 1;
        let mut x = x;
        for (i, l) in self.layers.iter().enumerate() {
            x = l.forward(x);
            if i < last {
                x = relu(x);
            }
        }
        x
    }
}

/// The tanh-squashed Gaussian policy of SAC: the trunk outputs the mean and log-std of each
/// action dimension; actions are `tanh(mean + std ε)`.
#[derive(Module, Debug)]
pub struct GaussianActor {
    net: Mlp,
    act_dim: usize,
    log_std_min: f64,
    log_std_max: f64,
}

impl GaussianActor {
    /// An actor `obs → hidden... → 2·act`.
    pub fn new(
        obs_dim: usize,
        act_dim: usize,
        hidden: &[usize],
        log_std: (f64, f64),
        device: &Device,
        rng: &mut ChaCha8Rng,
    ) -> Self {
        let mut sizes = vec![obs_dim];
        sizes.extend_from_slice(hidden);
        sizes.push(2 * act_dim);
        Self {
            net: Mlp::new(&sizes, device, rng),
            act_dim,
            log_std_min: log_std.0,
            log_std_max: log_std.1,
        }
    }

    /// Mean and clamped log-std, each `[batch, act]`.
    pub fn distribution(&self, obs: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        let out = self.net.forward(obs);
        let mean = out.clone().narrow(1, 0, self.act_dim);
        let log_std = out
            .narrow(1, self.act_dim, self.act_dim)
            .clamp(self.log_std_min, self.log_std_max);
        (mean, log_std)
    }

    /// A reparameterized sample `a = tanh(mean + std ε)` with its log-probability `[batch, 1]`.
    /// `eps` is standard normal noise of shape `[batch, act]`, drawn by the caller so that
    /// training is reproducible from the agent's own generator.
    pub fn sample(&self, obs: Tensor<2>, eps: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        let (mean, log_std) = self.distribution(obs);
        let u = mean + log_std.clone().exp() * eps.clone();
        let gauss = (eps.square().mul_scalar(-0.5) - log_std)
            .sum_dim(1)
            .add_scalar(-0.5 * (2.0 * std::f64::consts::PI).ln() * self.act_dim as f64);
        // log(1 - tanh(u)²) = 2 (log 2 - u - softplus(-2u)), stable for large |u|.
        let squash = (u.clone().neg() - softplus(u.clone().mul_scalar(-2.0), 1.0))
            .add_scalar(std::f64::consts::LN_2)
            .mul_scalar(2.0)
            .sum_dim(1);
        (u.tanh(), gauss - squash)
    }

    /// The deterministic action `tanh(mean)`.
    pub fn mode(&self, obs: Tensor<2>) -> Tensor<2> {
        self.distribution(obs).0.tanh()
    }
}

/// Two Q networks `Q_i(s, a)` trained together (one backward pass, one optimizer).
#[derive(Module, Debug)]
pub struct TwinCritic {
    q1: Mlp,
    q2: Mlp,
}

impl TwinCritic {
    /// Two critics `obs + act → hidden... → 1`.
    pub fn new(obs_dim: usize, act_dim: usize, hidden: &[usize], device: &Device, rng: &mut ChaCha8Rng) -> Self {
        let mut sizes = vec![obs_dim + act_dim];
        sizes.extend_from_slice(hidden);
        sizes.push(1);
        Self {
            q1: Mlp::new(&sizes, device, rng),
            q2: Mlp::new(&sizes, device, rng),
        }
    }

    /// `(Q1, Q2)`, each `[batch, 1]`.
    pub fn forward(&self, obs: Tensor<2>, act: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        let x = Tensor::cat(vec![obs, act], 1);
        (self.q1.forward(x.clone()), self.q2.forward(x))
    }

    /// The first critic alone (DDPG uses one).
    pub fn q1(&self, obs: Tensor<2>, act: Tensor<2>) -> Tensor<2> {
        self.q1.forward(Tensor::cat(vec![obs, act], 1))
    }
}

/// A scalar trainable parameter (SAC's log-temperature).
#[derive(Module, Debug)]
pub struct Scalar {
    /// The value, shape `[1]`.
    pub value: Param<Tensor<1>>,
}

impl Scalar {
    /// A parameter holding `v`.
    pub fn new(v: f32, device: &Device) -> Self {
        Self {
            value: Param::from_tensor(Tensor::<1>::from_data(TensorData::new(vec![v], [1]), device)),
        }
    }
}

/// Polyak averaging `target ← τ·source + (1-τ)·target` of two MLPs of the same shape.
/// `source` may live on the autodiff device; `target` holds plain tensors.
pub fn soft_update_mlp(target: Mlp, source: &Mlp, tau: f64) -> Mlp {
    let layers = target
        .layers
        .into_iter()
        .zip(&source.layers)
        .map(|(t, s)| {
            let sw = s.weight.val().inner();
            let weight = t.weight.map(|w| w.mul_scalar(1.0 - tau) + sw.mul_scalar(tau));
            let bias = match (t.bias, &s.bias) {
                (Some(tb), Some(sb)) => {
                    let sb = sb.val().inner();
                    Some(tb.map(|b| b.mul_scalar(1.0 - tau) + sb.mul_scalar(tau)))
                }
                (b, _) => b,
            };
            Linear { weight, bias }
        })
        .collect();
    Mlp { layers }
}

/// Polyak averaging of twin critics.
pub fn soft_update_twin(target: TwinCritic, source: &TwinCritic, tau: f64) -> TwinCritic {
    TwinCritic {
        q1: soft_update_mlp(target.q1, &source.q1, tau),
        q2: soft_update_mlp(target.q2, &source.q2, tau),
    }
}

/// A `[rows, cols]` tensor from host data (copied).
pub fn tensor2(data: &[f32], rows: usize, cols: usize, device: &Device) -> Tensor<2> {
    Tensor::<2>::from_data(TensorData::new(data.to_vec(), [rows, cols]), device)
}

/// The values of a tensor on the host.
pub fn host(t: Tensor<2>) -> Vec<f32> {
    let d = t.into_data();
    d.as_slice::<f32>()
        .map(|s| s.to_vec())
        .unwrap_or_else(|_| d.convert::<f32>().as_slice::<f32>().expect("f32").to_vec())
}

/// A scalar tensor's value on the host.
pub fn scalar(t: Tensor<1>) -> f64 {
    t.into_scalar::<f32>() as f64
}
