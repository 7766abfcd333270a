//! Networks written once and shared by every algorithm: the MLP builder, the tanh-squashed
//! Gaussian actor, the deterministic actor, the twin Q critic and the value network, plus the
//! Polyak target update and host <-> tensor helpers.

use burn::module::{Module, Param};
use burn::nn::Linear;
use burn::tensor::activation::{relu, softplus};
use burn::tensor::{Device, Tensor, TensorData};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

use aris_mlp::HostMlp;

/// The generator that initializes an agent's networks: its seed on a stream of its own, so
/// that initialization does not shift the agent's exploration and sampling stream.
pub fn init_rng(seed: u64) -> ChaCha8Rng {
    aris_env::rng::NETWORK_INIT.generator(seed)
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
        relu_chain(&self.layers, x, |l, x| l.forward(x))
    }
}

/// PPO's Gaussian policy head on one [`Mlp`]: the trunk outputs the mean and log-std of each
/// action dimension.
#[derive(Module, Debug)]
pub struct GaussianActor {
    net: Mlp,
    act_dim: usize,
    /// The clamp of the log-std head, (min, max).
    log_std: (f64, f64),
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
        Self {
            net: Mlp::new(&sizes(obs_dim, hidden, 2 * act_dim), device, rng),
            act_dim,
            log_std,
        }
    }

    /// Mean and clamped log-std, each `[batch, act]`.
    pub fn distribution(&self, obs: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        gaussian_head(self.net.forward(obs), self.act_dim, self.log_std)
    }
}

/// A Gaussian policy head: the trunk's last axis holds the means, then the log-stds (clamped
/// to `log_std`).
fn gaussian_head<const D: usize>(out: Tensor<D>, act_dim: usize, log_std: (f64, f64)) -> (Tensor<D>, Tensor<D>) {
    let mean = out.clone().narrow(D - 1, 0, act_dim);
    let log_std = out.narrow(D - 1, act_dim, act_dim).clamp(log_std.0, log_std.1);
    (mean, log_std)
}

/// `[input, hidden..., output]`.
pub fn sizes(input: usize, hidden: &[usize], output: usize) -> Vec<usize> {
    let mut s = vec![input];
    s.extend_from_slice(hidden);
    s.push(output);
    s
}

/// The parameters of one MLP of the given sizes, drawn from `rng` exactly as [`Mlp::new`]
/// draws them: per layer the weights (`fan_in × fan_out`, row-major), then the biases, uniform
/// in ±1/sqrt(fan_in).
pub fn draw_mlp(sizes: &[usize], rng: &mut ChaCha8Rng) -> Vec<(Vec<f32>, Vec<f32>)> {
    sizes
        .windows(2)
        .map(|w| {
            let bound = 1.0 / (w[0] as f32).sqrt();
            let mut draw = |n: usize| -> Vec<f32> { (0..n).map(|_| rng.random_range(-bound..bound)).collect() };
            (draw(w[0] * w[1]), draw(w[1]))
        })
        .collect()
}

/// One layer of N networks: weights `[N, in, out]`, biases `[N, 1, out]`, so that the layer
/// of all N is one batched matrix product.
#[derive(Module, Debug)]
pub struct StackedLinear {
    weight: Param<Tensor<3>>,
    bias: Param<Tensor<3>>,
}

/// N MLPs of the same sizes evaluated as one: input `[N, batch, in]`, output
/// `[N, batch, out]`, one batched matmul per layer. Network j computes exactly what an
/// [`Mlp`] with network j's weights computes (tested), and nothing mixes two networks: the
/// gradient of network j's parameters comes from network j's slice of the input alone.
///
/// A population of S agents stacks its members' networks along the first dimension: the
/// actors as `N = S`, the critics as `N = S·n` (member s, critic k at index `s·n + k`).
#[derive(Module, Debug)]
pub struct StackedMlp {
    layers: Vec<StackedLinear>,
}

impl StackedMlp {
    /// The stack of `nets.len()` networks whose parameters `nets[j]` were drawn by
    /// [`draw_mlp`] with these `sizes`.
    pub fn from_draws(sizes: &[usize], nets: &[Vec<(Vec<f32>, Vec<f32>)>], device: &Device) -> Self {
        let n = nets.len();
        let layers = sizes
            .windows(2)
            .enumerate()
            .map(|(l, w)| {
                let weight: Vec<f32> = nets.iter().flat_map(|net| net[l].0.iter().copied()).collect();
                let bias: Vec<f32> = nets.iter().flat_map(|net| net[l].1.iter().copied()).collect();
                StackedLinear {
                    weight: Param::from_tensor(Tensor::<3>::from_data(
                        TensorData::new(weight, [n, w[0], w[1]]),
                        device,
                    )),
                    bias: Param::from_tensor(Tensor::<3>::from_data(TensorData::new(bias, [n, 1, w[1]]), device)),
                }
            })
            .collect();
        Self { layers }
    }

    /// Forward pass: `[N, batch, in] → [N, batch, out]`, ReLU between layers.
    pub fn forward(&self, x: Tensor<3>) -> Tensor<3> {
        relu_chain(&self.layers, x, |l, x| x.matmul(l.weight.val()) + l.bias.val())
    }

    /// The host copy of the stack's values (what the fused update trains).
    pub(crate) fn to_host(&self) -> HostMlp {
        let mut sizes = Vec::with_capacity(self.layers.len() + 1);
        let mut nets = 0;
        for (l, layer) in self.layers.iter().enumerate() {
            let [n, fan_in, fan_out] = layer.weight.val().dims();
            if l == 0 {
                sizes.push(fan_in);
            }
            sizes.push(fan_out);
            nets = n;
        }
        HostMlp {
            sizes,
            nets,
            params: module_values(self),
        }
    }

    /// This stack with the values of `host` (its parameters' ids kept).
    pub(crate) fn with_host(self, host: &HostMlp) -> Self {
        with_values(self, &host.params)
    }
}

/// Every float parameter's values of a module on the host, in visiting order.
pub(crate) fn module_values<M: Module>(m: &M) -> Vec<Vec<f32>> {
    let mut collect = CollectParams { out: Vec::new() };
    m.visit(&mut collect);
    collect.out
}

/// `m` with its float parameters' values replaced by `values` (visiting order, each of the
/// parameter's length), on the parameters' devices, their ids kept.
pub(crate) fn with_values<M: Module>(m: M, values: &[Vec<f32>]) -> M {
    m.map(&mut SetValues { values: values.iter() })
}

/// The mapper of [`with_values`].
struct SetValues<'a> {
    values: std::slice::Iter<'a, Vec<f32>>,
}

impl burn::module::ModuleMapper for SetValues<'_> {
    fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
        let v = self.values.next().expect("a value for every parameter");
        param.map(|t| {
            let (dims, device, grad) = (t.dims(), t.device(), t.is_require_grad());
            assert_eq!(v.len(), dims.iter().product::<usize>(), "a parameter's length");
            let t = Tensor::<D>::from_data(TensorData::new(v.clone(), dims), &device);
            if grad { t.require_grad() } else { t }
        })
    }
}

/// `layer` applied to `x` for each of `layers` in order, with a ReLU after every one but the
/// last.
fn relu_chain<L, const D: usize>(layers: &[L], x: Tensor<D>, layer: impl Fn(&L, Tensor<D>) -> Tensor<D>) -> Tensor<D> {
    let last = layers.len() - 1;
    layers.iter().enumerate().fold(x, |x, (i, l)| {
        let y = layer(l, x);
        if i < last { relu(y) } else { y }
    })
}

/// The tanh-squashed Gaussian policies of a population of SAC agents: for each member the
/// trunk outputs the mean and log-std of each action dimension; actions are
/// `tanh(mean + std ε)`. Tensors are `[members, batch, ·]`.
#[derive(Module, Debug)]
pub struct SquashedGaussian {
    net: StackedMlp,
    act_dim: usize,
    /// The clamp of the log-std head, (min, max).
    log_std: (f64, f64),
}

impl SquashedGaussian {
    /// One actor `obs → hidden... → 2·act` per generator in `rngs` (member order), each drawn
    /// from its member's generator as a single agent draws it.
    pub fn new(
        obs_dim: usize,
        act_dim: usize,
        hidden: &[usize],
        log_std: (f64, f64),
        device: &Device,
        rngs: &mut [ChaCha8Rng],
    ) -> Self {
        let sizes = sizes(obs_dim, hidden, 2 * act_dim);
        let nets: Vec<_> = rngs.iter_mut().map(|r| draw_mlp(&sizes, r)).collect();
        Self {
            net: StackedMlp::from_draws(&sizes, &nets, device),
            act_dim,
            log_std,
        }
    }

    /// Mean and clamped log-std, each `[members, batch, act]`.
    pub fn distribution(&self, obs: Tensor<3>) -> (Tensor<3>, Tensor<3>) {
        gaussian_head(self.net.forward(obs), self.act_dim, self.log_std)
    }

    /// A reparameterized sample `a = tanh(mean + std ε)` with its log-probability
    /// `[members, batch, 1]`. `eps` is standard normal noise of the actions' shape, drawn by
    /// the caller from each member's own generator.
    pub fn sample(&self, obs: Tensor<3>, eps: Tensor<3>) -> (Tensor<3>, Tensor<3>) {
        let (mean, log_std) = self.distribution(obs);
        let u = mean + log_std.clone().exp() * eps.clone();
        let gauss = (eps.square().mul_scalar(-0.5) - log_std)
            .sum_dim(2)
            .add_scalar(-0.5 * (2.0 * std::f64::consts::PI).ln() * self.act_dim as f64);
        // log(1 - tanh(u)²) = 2 (log 2 - u - softplus(-2u)), stable for large |u|.
        let squash = (u.clone().neg() - softplus(u.clone().mul_scalar(-2.0), 1.0))
            .add_scalar(std::f64::consts::LN_2)
            .mul_scalar(2.0)
            .sum_dim(2);
        (u.tanh(), gauss - squash)
    }

    /// The deterministic action `tanh(mean)`.
    pub fn mode(&self, obs: Tensor<3>) -> Tensor<3> {
        self.distribution(obs).0.tanh()
    }

    /// The trunk's values on the host.
    pub(crate) fn to_host(&self) -> HostMlp {
        self.net.to_host()
    }

    /// This actor with the trunk's values of `host`.
    pub(crate) fn with_host(self, host: &HostMlp) -> Self {
        Self {
            net: self.net.with_host(host),
            ..self
        }
    }

    /// The clamp of the log-std head, (min, max).
    pub(crate) fn log_std_range(&self) -> (f64, f64) {
        self.log_std
    }
}

/// The Q networks of a population: `n` per member (SB3's `n_critics`: 1 for DDPG, 2 for SAC's
/// and TD3's clipped double Q), stacked as `N = members·n`, trained together (one backward
/// pass, one optimizer).
#[derive(Module, Debug)]
pub struct Critics {
    net: StackedMlp,
    n: usize,
}

impl Critics {
    /// `n` critics `obs + act → hidden... → 1` per generator in `rngs`; each member's are drawn
    /// one after the other from its generator, as a single agent draws them.
    pub fn new(
        obs_dim: usize,
        act_dim: usize,
        hidden: &[usize],
        n: usize,
        device: &Device,
        rngs: &mut [ChaCha8Rng],
    ) -> Self {
        let sizes = sizes(obs_dim + act_dim, hidden, 1);
        let nets: Vec<_> = rngs
            .iter_mut()
            .flat_map(|r| (0..n).map(|_| draw_mlp(&sizes, r)).collect::<Vec<_>>())
            .collect();
        Self {
            net: StackedMlp::from_draws(&sizes, &nets, device),
            n,
        }
    }

    /// Critics per member.
    pub fn n(&self) -> usize {
        self.n
    }

    /// The networks' values on the host (`members · n` networks).
    pub(crate) fn to_host(&self) -> HostMlp {
        self.net.to_host()
    }

    /// These critics with the values of `host`.
    pub(crate) fn with_host(self, host: &HostMlp) -> Self {
        Self {
            net: self.net.with_host(host),
            ..self
        }
    }

    /// `Q_k(s, a)` for k = 1..n, each `[members, batch, 1]`.
    pub fn forward(&self, obs: Tensor<3>, act: Tensor<3>) -> Vec<Tensor<3>> {
        let [s, b, _] = obs.dims();
        let x = Tensor::cat(vec![obs, act], 2);
        if self.n == 1 {
            return vec![self.net.forward(x)];
        }
        let [_, _, input] = x.dims();
        let x = x.unsqueeze_dim::<4>(1);
        let x = Tensor::cat(vec![x; self.n], 1).reshape([s * self.n, b, input]);
        let q = self.net.forward(x).reshape([s, self.n, b, 1]);
        (0..self.n)
            .map(|k| q.clone().narrow(1, k, 1).reshape([s, b, 1]))
            .collect()
    }

    /// The value a target uses: `min_k Q_k`.
    pub fn min(&self, obs: Tensor<3>, act: Tensor<3>) -> Tensor<3> {
        let mut q = self.forward(obs, act).into_iter();
        let first = q.next().expect("at least one critic");
        q.fold(first, |m, x| m.min_pair(x))
    }
}

/// A scalar trainable parameter per member (SAC's log-temperature), shape `[members, 1, 1]`.
#[derive(Module, Debug)]
pub struct Scalars {
    /// The values.
    pub value: Param<Tensor<3>>,
}

impl Scalars {
    /// `members` parameters holding `v`.
    pub fn new(v: f32, members: usize, device: &Device) -> Self {
        Self {
            value: Param::from_tensor(Tensor::<3>::from_data(
                TensorData::new(vec![v; members], [members, 1, 1]),
                device,
            )),
        }
    }
}

/// Polyak averaging `target ← τ·source + (1-τ)·target` of every parameter of two modules of
/// the same architecture. `source` may live on the autodiff device; `target` holds plain
/// tensors.
pub fn soft_update<M: Module>(target: M, source: &M, tau: f64) -> M {
    target.map(&mut Polyak {
        sources: module_values(source).into_iter(),
        tau,
    })
}

/// Every float parameter's values of a module, flattened on the host, in visiting order.
struct CollectParams {
    out: Vec<Vec<f32>>,
}

impl burn::module::ModuleVisitor for CollectParams {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        let d = param.val().inner().into_data().convert::<f32>();
        self.out.push(d.try_into_vec::<f32>().expect("f32 parameters"));
    }
}

/// Polyak averaging on the host, one pass per parameter: `t·(1−τ) + s·τ` in f32 with both
/// factors rounded to f32 first, as burn's `mul_scalar`s compute it (no fused multiply-add).
struct Polyak {
    sources: std::vec::IntoIter<Vec<f32>>,
    tau: f64,
}

impl burn::module::ModuleMapper for Polyak {
    fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
        let s = self.sources.next().expect("same architecture");
        let (keep, take) = ((1.0 - self.tau) as f32, self.tau as f32);
        param.map(|t| {
            let (dims, device) = (t.dims(), t.device());
            let mut v = t
                .into_data()
                .convert::<f32>()
                .try_into_vec::<f32>()
                .expect("f32 parameters");
            polyak(&mut v, &s, keep, take);
            Tensor::<D>::from_data(TensorData::new(v, dims), &device)
        })
    }
}

/// `t ← t·keep + s·take` elementwise (no fused multiply-add): the Polyak step of every path.
pub(crate) fn polyak(target: &mut [f32], source: &[f32], keep: f32, take: f32) {
    for (x, &y) in target.iter_mut().zip(source) {
        *x = *x * keep + y * take;
    }
}

/// A `[members, rows, cols]` tensor from host data (copied).
pub fn tensor3(data: &[f32], members: usize, rows: usize, cols: usize, device: &Device) -> Tensor<3> {
    Tensor::<3>::from_data(TensorData::new(data.to_vec(), [members, rows, cols]), device)
}

/// The values of a tensor on the host, row-major.
pub fn host3(t: Tensor<3>) -> Vec<f32> {
    let d = t.into_data();
    d.as_slice::<f32>()
        .map(|s| s.to_vec())
        .unwrap_or_else(|_| d.convert::<f32>().as_slice::<f32>().expect("f32").to_vec())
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

    fn grad_of<const D: usize>(g: &GradientsParams, id: burn::module::ParamId) -> Vec<f32> {
        g.get::<D>(id).unwrap().into_data().try_to_vec::<f32>().unwrap()
    }

    /// The stacked critics compute what two separate MLPs with the same weights compute, and
    /// their gradients agree (weights and biases bit for bit on flex; the action gradient,
    /// summed over the critics, to rounding).
    #[test]
    fn stacked_twin_critic_equals_two_mlps() {
        let device = crate::Backend::default_cpu().device().autodiff();
        let (o, a, b) = (5, 3, 17);
        let hidden = [16, 12];
        let twin = Critics::new(o, a, &hidden, 2, &device, &mut [init_rng(3)]);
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
        let q = twin.forward(obs.clone().unsqueeze_dim(0), act.clone().unsqueeze_dim(0));
        let (t1, t2) = (q[0].clone().reshape([b, 1]), q[1].clone().reshape([b, 1]));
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
            let stacked = &twin.net.layers[l];
            for (t, m1, m2) in [
                (
                    grad_of::<3>(&gp_t, stacked.weight.id),
                    grad_of::<2>(&gp_m1, q1.layers[l].weight.id),
                    grad_of::<2>(&gp_m2, q2.layers[l].weight.id),
                ),
                (
                    grad_of::<3>(&gp_t, stacked.bias.id),
                    grad_of::<1>(&gp_m1, q1.layers[l].bias.as_ref().unwrap().id),
                    grad_of::<1>(&gp_m2, q2.layers[l].bias.as_ref().unwrap().id),
                ),
            ] {
                let half = t.len() / 2;
                assert_eq!(&t[..half], &m1[..], "layer {l}");
                assert_eq!(&t[half..], &m2[..], "layer {l}");
            }
        }
    }
}
