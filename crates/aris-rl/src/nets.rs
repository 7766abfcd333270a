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

/// One layer of both critics: weights `[2, in, out]` and biases `[2, 1, out]`, so that both
/// critics' layer is one batched matrix product.
#[derive(Module, Debug)]
pub struct StackedLinear {
    weight: Param<Tensor<3>>,
    bias: Param<Tensor<3>>,
}

/// Two Q networks `Q_i(s, a)` trained together (one backward pass, one optimizer). Their
/// layers are stacked (`[2, in, out]`), so each layer of both critics is one batched matmul;
/// critic i computes exactly what an [`Mlp`] with critic i's weights computes (tested).
#[derive(Module, Debug)]
pub struct TwinCritic {
    layers: Vec<StackedLinear>,
}

impl TwinCritic {
    /// Two critics `obs + act → hidden... → 1`. The generator is drawn from exactly as for
    /// two [`Mlp`]s built one after the other (critic 1's layers, then critic 2's).
    pub fn new(obs_dim: usize, act_dim: usize, hidden: &[usize], device: &Device, rng: &mut ChaCha8Rng) -> Self {
        let mut sizes = vec![obs_dim + act_dim];
        sizes.extend_from_slice(hidden);
        sizes.push(1);
        let draws: Vec<Vec<(Vec<f32>, Vec<f32>)>> = (0..2)
            .map(|_| {
                sizes
                    .windows(2)
                    .map(|w| {
                        let bound = 1.0 / (w[0] as f32).sqrt();
                        let mut draw =
                            |n: usize| -> Vec<f32> { (0..n).map(|_| rng.random_range(-bound..bound)).collect() };
                        (draw(w[0] * w[1]), draw(w[1]))
                    })
                    .collect()
            })
            .collect();
        let layers = sizes
            .windows(2)
            .enumerate()
            .map(|(l, w)| {
                let weight = [draws[0][l].0.as_slice(), draws[1][l].0.as_slice()].concat();
                let bias = [draws[0][l].1.as_slice(), draws[1][l].1.as_slice()].concat();
                StackedLinear {
                    weight: Param::from_tensor(Tensor::<3>::from_data(
                        TensorData::new(weight, [2, w[0], w[1]]),
                        device,
                    )),
                    bias: Param::from_tensor(Tensor::<3>::from_data(TensorData::new(bias, [2, 1, w[1]]), device)),
                }
            })
            .collect();
        Self { layers }
    }

    /// `(Q1, Q2)`, each `[batch, 1]`.
    pub fn forward(&self, obs: Tensor<2>, act: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        let b = obs.shape().dims::<2>()[0];
        let x = Tensor::cat(vec![obs, act], 1).unsqueeze_dim::<3>(0);
        let mut x = Tensor::cat(vec![x.clone(), x], 0);
        let last = self.layers.len() - 1;
        for (i, l) in self.layers.iter().enumerate() {
            x = x.matmul(l.weight.val()) + l.bias.val();
            if i < last {
                x = relu(x);
            }
        }
        let q1 = x.clone().narrow(0, 0, 1).reshape([b, 1]);
        let q2 = x.narrow(0, 1, 1).reshape([b, 1]);
        (q1, q2)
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
        .map(|(t, s)| Linear {
            weight: polyak(t.weight, &s.weight, tau),
            bias: match (t.bias, &s.bias) {
                (Some(tb), Some(sb)) => Some(polyak(tb, sb, tau)),
                (b, _) => b,
            },
        })
        .collect();
    Mlp { layers }
}

/// `target ← τ·source + (1-τ)·target` for one parameter; `source` may live on the autodiff
/// device.
fn polyak<const D: usize>(target: Param<Tensor<D>>, source: &Param<Tensor<D>>, tau: f64) -> Param<Tensor<D>> {
    let s = source.val().inner();
    target.map(|t| t.mul_scalar(1.0 - tau) + s.mul_scalar(tau))
}

/// Polyak averaging of twin critics.
pub fn soft_update_twin(target: TwinCritic, source: &TwinCritic, tau: f64) -> TwinCritic {
    let layers = target
        .layers
        .into_iter()
        .zip(&source.layers)
        .map(|(t, s)| StackedLinear {
            weight: polyak(t.weight, &s.weight, tau),
            bias: polyak(t.bias, &s.bias, tau),
        })
        .collect();
    TwinCritic { layers }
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

#[cfg(test)]
mod tests {
    use super::*;
    use burn::optim::GradientsParams;

    /// The stacked critics compute what two separate MLPs with the same weights compute, and
    /// their gradients agree, bit for bit on flex.
    #[test]
    fn stacked_twin_critic_equals_two_mlps() {
        let device = crate::Backend::default_cpu().device().autodiff();
        let (o, a, b) = (5, 3, 17);
        let hidden = [16, 12];
        let twin = TwinCritic::new(o, a, &hidden, &device, &mut init_rng(3));
        let mut rng = init_rng(3);
        let sizes = [o + a, 16, 12, 1];
        let q1 = Mlp::new(&sizes, &device, &mut rng);
        let q2 = Mlp::new(&sizes, &device, &mut rng);
        let data: Vec<f32> = (0..b * (o + a)).map(|i| ((i * 37 % 101) as f32 / 50.0) - 1.0).collect();
        let obs_data: Vec<f32> = (0..b)
            .flat_map(|r| data[r * (o + a)..r * (o + a) + o].to_vec())
            .collect();
        let act_data: Vec<f32> = (0..b)
            .flat_map(|r| data[r * (o + a) + o..(r + 1) * (o + a)].to_vec())
            .collect();
        let obs = tensor2(&obs_data, b, o, &device);
        let act = tensor2(&act_data, b, a, &device).require_grad();
        let (t1, t2) = twin.forward(obs.clone(), act.clone());
        let x = Tensor::cat(vec![obs, act.clone()], 1);
        let (m1, m2) = (q1.forward(x.clone()), q2.forward(x));
        assert_eq!(host(t1.clone().inner()), host(m1.clone().inner()));
        assert_eq!(host(t2.clone().inner()), host(m2.clone().inner()));
        // Gradients with respect to the weights (per critic) and the actions (summed).
        let loss_t = (t1.square() + t2.mul_scalar(3.0)).mean();
        let loss_m = (m1.square() + m2.mul_scalar(3.0)).mean();
        let gt = loss_t.backward();
        let mut gm = loss_m.backward();
        let grad_act_t = host(act.grad(&gt).unwrap());
        let grad_act_m = host(act.grad(&gm).unwrap());
        for (x, y) in grad_act_t.iter().zip(&grad_act_m) {
            assert!((x - y).abs() <= 1e-6 * y.abs().max(1.0), "{x} vs {y}");
        }
        let gp_t = GradientsParams::from_grads(gt, &twin);
        let gp_m1 = GradientsParams::from_module(&mut gm, &q1);
        let gp_m2 = GradientsParams::from_module(&mut gm, &q2);
        for l in 0..3 {
            let w = gp_t.get::<3>(twin.layers[l].weight.id).unwrap();
            let w = w.into_data().try_to_vec::<f32>().unwrap();
            let half = w.len() / 2;
            let w1 = gp_m1
                .get::<2>(q1.layers[l].weight.id)
                .unwrap()
                .into_data()
                .try_to_vec::<f32>()
                .unwrap();
            let w2 = gp_m2
                .get::<2>(q2.layers[l].weight.id)
                .unwrap()
                .into_data()
                .try_to_vec::<f32>()
                .unwrap();
            assert_eq!(&w[..half], &w1[..]);
            assert_eq!(&w[half..], &w2[..]);
        }
    }
}
