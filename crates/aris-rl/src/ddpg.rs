//! DDPG (Lillicrap et al. 2016): a deterministic tanh actor, one Q critic, target copies of
//! both with Polyak averaging, Gaussian exploration noise.
//!
//! Three switches, all off by default (the paper's DDPG), turn it into TD3 (Fujimoto et al.
//! 2018), whose remedies address DDPG's overestimated values: `twin_critics` (the target takes
//! the smaller of two critics), `target_noise_std` (clipped noise on the target action) and
//! `policy_delay` (critic updates per actor and target update).
//!
//! Like [`Sac`](crate::Sac), a [`Ddpg`] is a population of S members trained in lockstep on the
//! shared off-policy core; its critic is `n` Q networks per member (SB3's `n_critics`: 1 for
//! DDPG, 2 for TD3). Read top to bottom: the configuration, the learner's state, one update
//! (the fused path by default, `fused::ddpg`; burn's autodiff below), acting, and the
//! learner's part of a checkpoint (the earlier formats' readers are in `legacy.rs`).

use crate::UpdateMetrics;
use crate::adam::Adam;
use crate::checkpoint::{Reader, Writer, read_stacked};
use crate::error::{RlError, check_losses};
use crate::fused::UpdatePath;
use crate::fused::ddpg::FusedDdpg;
use crate::legacy;
use crate::nets::{Critics, StackedMlp, draw_mlp, host3, init_rng, sizes, soft_update, tensor3};
use crate::offpolicy::{Core, Header, Learner, LearnerConfig, OffPolicy, host_values};
use crate::replay::Replay;
use burn::module::Module;
use burn::optim::GradientsParams;
use burn::tensor::Tensor;
use rand_chacha::ChaCha8Rng;

/// DDPG hyperparameters.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DdpgConfig {
    /// Actor learning rate.
    pub lr_actor: f64,
    /// Critic learning rate.
    pub lr_critic: f64,
    /// Discount γ.
    pub gamma: f64,
    /// Polyak τ.
    pub tau: f64,
    /// Minibatch size.
    pub batch_size: usize,
    /// Replay capacity (uniform replay).
    pub buffer_size: usize,
    /// Hidden widths.
    pub hidden: Vec<usize>,
    /// Random steps before learning.
    pub learning_starts: u64,
    /// Standard deviation of the Gaussian exploration noise (action units).
    pub noise_std: f64,
    /// Two critics, the target taking the smaller value (TD3's clipped double Q); the actor
    /// follows the first. `false` is DDPG's single critic.
    pub twin_critics: bool,
    /// Standard deviation of the Gaussian noise added to the target actor's action before the
    /// target critic values it (TD3's target policy smoothing); 0 is off (DDPG).
    pub target_noise_std: f64,
    /// The target noise is clipped to ±this (action units).
    pub target_noise_clip: f64,
    /// Critic updates per actor and target update (TD3's delayed policy update); 1 is DDPG.
    pub policy_delay: u64,
    /// Weight λ of a penalty λ·mean(u²) on the actor's pre-tanh outputs u, added to the actor
    /// loss: it keeps the tanh out of saturation, where its gradient vanishes and a
    /// deterministic actor stays at a bound (bang-bang flight). 0 is DDPG.
    pub preactivation_penalty: f64,
    /// How the gradient step is computed: `fused` (by hand on the host, the default) or
    /// `autodiff` (burn's backward pass, which every run before the fused path used, and what
    /// a checkpoint or configuration without the setting reads as); see [`UpdatePath`].
    #[serde(default = "UpdatePath::legacy")]
    pub update: UpdatePath,
    /// Seed.
    #[serde(skip)]
    pub seed: u64,
}

/// The tag of a DDPG checkpoint whose configuration is a named-field header and whose
/// optimizer states are [`Adam`]'s; the earlier formats (`legacy.rs`): `ddpg.json` (the same
/// header, burn's optimizer records), `ddpg` and `ddpg2` (the fields by position).
const DDPG_V3: &[u8] = b"ddpg.v3";

impl Default for DdpgConfig {
    fn default() -> Self {
        Self {
            lr_actor: 5e-4,
            lr_critic: 5e-4,
            gamma: 0.99,
            tau: 0.005,
            batch_size: 256,
            buffer_size: 500_000,
            hidden: vec![256, 256],
            learning_starts: 1000,
            noise_std: 0.1,
            twin_critics: false,
            target_noise_std: 0.0,
            target_noise_clip: 0.5,
            policy_delay: 1,
            preactivation_penalty: 0.0,
            update: UpdatePath::default(),
            seed: 0,
        }
    }
}

impl DdpgConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), RlError> {
        use crate::error::{check_hidden, check_non_negative, check_positive, check_unit, ensure};
        for (field, v) in [("lr_actor", self.lr_actor), ("lr_critic", self.lr_critic)] {
            check_positive(field, v)?;
        }
        check_unit("gamma", self.gamma)?;
        check_positive("tau", self.tau).and(check_unit("tau", self.tau))?;
        check_hidden(&self.hidden)?;
        let batch_ok = self.batch_size > 0 && self.buffer_size >= self.batch_size;
        ensure(
            batch_ok,
            "batch_size",
            self.batch_size,
            "must be positive and at most buffer_size",
        )?;
        for (field, v) in [
            ("noise_std", self.noise_std),
            ("target_noise_std", self.target_noise_std),
            ("target_noise_clip", self.target_noise_clip),
            ("preactivation_penalty", self.preactivation_penalty),
        ] {
            check_non_negative(field, v)?;
        }
        ensure(
            self.policy_delay > 0,
            "policy_delay",
            self.policy_delay,
            "must be at least 1",
        )?;
        Ok(())
    }
}

impl LearnerConfig for DdpgConfig {
    fn seed(&self) -> u64 {
        self.seed
    }
    fn with_seed(&self, seed: u64) -> Self {
        DdpgConfig { seed, ..self.clone() }
    }
    fn for_policy(&self) -> Self {
        DdpgConfig {
            buffer_size: self.batch_size,
            ..self.clone()
        }
    }
    fn batch_size(&self) -> usize {
        self.batch_size
    }
    fn learning_starts(&self) -> u64 {
        self.learning_starts
    }
    fn validate(&self) -> Result<(), RlError> {
        DdpgConfig::validate(self)
    }
    fn replay(&self, obs_dim: usize, act_dim: usize) -> Replay {
        Replay::uniform(self.buffer_size, obs_dim, act_dim)
    }
}

/// The DDPG agent: a population of [`members`](OffPolicy::members) members (one for a single
/// run) on the off-policy core.
pub type Ddpg = OffPolicy<DdpgLearner>;

/// DDPG's networks, targets and optimizers for every member of a population (the learner of
/// [`Ddpg`]).
pub struct DdpgLearner {
    config: DdpgConfig,
    actor: StackedMlp,
    critic: Critics,
    target_actor: StackedMlp,
    target_critic: Critics,
    opt_actor: Adam,
    opt_critic: Adam,
    /// Each member's last actor loss, reported on the updates that skip the actor.
    last_actor_loss: Vec<f64>,
    /// The target-policy noise of an update.
    noise: Vec<f32>,
    /// The fused path's actions before the exploration noise.
    act: Vec<f32>,
    /// On the fused path, the trained values (the modules above then hold the values they were
    /// built or loaded with, and [`modules`](DdpgLearner::modules) gives the current ones).
    fused: Option<Box<FusedDdpg>>,
}

impl std::fmt::Debug for DdpgLearner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DdpgLearner")
            .field("config", &self.config)
            .field("fused", &self.fused.is_some())
            .finish_non_exhaustive()
    }
}

impl DdpgLearner {
    /// On the fused path, the host state from the modules' values (after building or loading
    /// them); the Adam states are shared by both paths.
    fn refresh_fused(&mut self) {
        self.fused = (self.config.update == UpdatePath::Fused).then(|| {
            Box::new(FusedDdpg::new(
                self.actor.to_host(),
                self.critic.to_host(),
                self.target_actor.to_host(),
                self.target_critic.to_host(),
            ))
        });
    }

    /// The networks with their current values: actor, critics, target actor, target critics.
    fn modules(&self) -> (StackedMlp, Critics, StackedMlp, Critics) {
        match &self.fused {
            None => (
                self.actor.clone(),
                self.critic.clone(),
                self.target_actor.clone(),
                self.target_critic.clone(),
            ),
            Some(f) => (
                self.actor.clone().with_host(&f.actor),
                self.critic.clone().with_host(&f.critic),
                self.target_actor.clone().with_host(&f.target_actor),
                self.target_critic.clone().with_host(&f.target_critic),
            ),
        }
    }

    /// The target-policy noise of every member's minibatch rows, drawn after the minibatch
    /// from the member's generator (none when `target_noise_std` is 0).
    fn draw_noise(&mut self, core: &mut Core) {
        let (s, b, a) = (core.len(), core.batch_size, core.act_dim);
        let (std, clip) = (self.config.target_noise_std, self.config.target_noise_clip);
        let n = b * a;
        let noise = &mut self.noise;
        noise.resize(if std > 0.0 { s * n } else { 0 }, 0.0);
        core.sample_host(|i, rng| {
            if std > 0.0 {
                for x in &mut noise[i * n..(i + 1) * n] {
                    *x = (std * aris_normal::sample_standard_normal(rng)).clamp(-clip, clip) as f32;
                }
            }
        });
    }

    /// One gradient step on the fused path: the draws of the autodiff path below, the losses'
    /// gradients by hand (`fused::ddpg`).
    fn update_fused(&mut self, core: &mut Core) -> Result<Vec<UpdateMetrics>, RlError> {
        self.draw_noise(core);
        core.updates += 1;
        let c = &self.config;
        let rates = crate::fused::ddpg::Rates {
            lr_actor: c.lr_actor,
            lr_critic: c.lr_critic,
            gamma: c.gamma,
            tau: c.tau,
            policy_delay: c.policy_delay,
            preactivation_penalty: c.preactivation_penalty,
        };
        let fused = self.fused.as_mut().expect("the fused path");
        fused.update(
            core,
            &mut self.opt_actor,
            &mut self.opt_critic,
            rates,
            &self.noise,
            &mut self.last_actor_loss,
        )
    }

    /// One gradient step by burn's autodiff: the critics, and every `policy_delay` calls the
    /// actor and both targets.
    fn update_autodiff(&mut self, core: &mut Core) -> Result<Vec<UpdateMetrics>, RlError> {
        let (s, b, a) = (core.len(), core.batch_size, core.act_dim);
        let inner = core.inner.clone();
        let (std, clip) = (self.config.target_noise_std, self.config.target_noise_clip);
        let mut eps = vec![0.0f32; if std > 0.0 { s * b * a } else { 0 }];
        let n = b * a;
        let batch = core.sample(|i, rng| {
            if std > 0.0 {
                for x in &mut eps[i * n..(i + 1) * n] {
                    *x = (std * aris_normal::sample_standard_normal(rng)).clamp(-clip, clip) as f32;
                }
            }
        });
        let mut next_a = self.target_actor.forward(batch.next_obs.clone()).tanh();
        if std > 0.0 {
            next_a = (next_a + tensor3(&eps, s, b, a, &inner)).clamp(-1.0, 1.0);
        }
        let tq = self.target_critic.min(batch.next_obs, next_a);
        let y = batch.rewards + (batch.not_done * tq).mul_scalar(self.config.gamma);
        let y = Tensor::from_inner(y);
        // Mean squared error against y, averaged over the critics.
        let q = self.critic.forward(batch.obs.clone(), batch.actions);
        let k = q.len();
        // The value diagnostics: the smaller critic's Q and the critics' mean |Q − y| per row.
        let q_min = host3(
            q.iter()
                .skip(1)
                .fold(q[0].clone(), |m, x| m.min_pair(x.clone()))
                .detach()
                .inner(),
        );
        let td = host3(
            q.iter()
                .map(|x| (x.clone() - y.clone()).abs())
                .reduce(|acc, x| acc + x)
                .expect("at least one critic")
                .mul_scalar(1.0 / k as f64)
                .detach()
                .inner(),
        );
        let mut sq = q.into_iter().map(|q| (q - y.clone()).square());
        let first = sq.next().expect("at least one critic");
        let mut critic_loss = sq.fold(first, |acc, x| acc + x).mean_dim(1);
        if k > 1 {
            critic_loss = critic_loss.mul_scalar(1.0 / k as f64);
        }
        let critic_values = host_values(critic_loss.clone().inner());
        check_losses("train/critic_loss", &critic_values, core.steps())?;
        let grads = GradientsParams::from_grads(critic_loss.sum().backward(), &self.critic);
        self.critic = self.opt_critic.step(self.config.lr_critic, self.critic.clone(), grads);
        core.updates += 1;

        if core.updates.is_multiple_of(self.config.policy_delay) {
            let u = self.actor.forward(batch.obs.clone());
            let q1 = self
                .critic
                .clone()
                .no_grad()
                .forward(batch.obs, u.clone().tanh())
                .swap_remove(0);
            let mut actor_loss = q1.mean_dim(1).neg();
            if self.config.preactivation_penalty > 0.0 {
                let penalty = u.square().reshape([s, b * a]).mean_dim(1).reshape([s, 1, 1]);
                actor_loss = actor_loss + penalty.mul_scalar(self.config.preactivation_penalty);
            }
            let actor_values = host_values(actor_loss.clone().inner());
            check_losses("train/actor_loss", &actor_values, core.steps())?;
            let grads = GradientsParams::from_grads(actor_loss.sum().backward(), &self.actor);
            self.actor = self.opt_actor.step(self.config.lr_actor, self.actor.clone(), grads);
            self.last_actor_loss = actor_values;

            let tau = self.config.tau;
            self.target_actor = soft_update(self.target_actor.clone(), &self.actor, tau);
            self.target_critic = soft_update(self.target_critic.clone(), &self.critic, tau);
        }
        Ok(UpdateMetrics::per_member(&q_min, &td, b, |i| UpdateMetrics {
            critic_loss: critic_values[i],
            actor_loss: self.last_actor_loss[i],
            ..UpdateMetrics::default()
        }))
    }
}

impl Learner for DdpgLearner {
    type Config = DdpgConfig;
    type Actor = StackedMlp;
    const NAME: &'static str = "DDPG";
    const TAG: &'static [u8] = DDPG_V3;
    const TAGS: &'static [&'static [u8]] = &[
        DDPG_V3,
        legacy::DDPG_JSON,
        legacy::DDPG_POSITIONAL,
        legacy::DDPG2_POSITIONAL,
    ];
    const POLICY_TAG: &'static [u8] = b"ddpg.policy.v1";

    fn build(core: &mut Core, config: DdpgConfig) -> Self {
        let (obs_dim, act_dim) = (core.obs_dim, core.act_dim);
        let mut init: Vec<ChaCha8Rng> = core.members.iter().map(|m| init_rng(m.seed)).collect();
        let actor_sizes = sizes(obs_dim, &config.hidden, act_dim);
        let nets: Vec<_> = init.iter_mut().map(|r| draw_mlp(&actor_sizes, r)).collect();
        let actor = StackedMlp::from_draws(&actor_sizes, &nets, &core.device);
        let n = if config.twin_critics { 2 } else { 1 };
        let critic = Critics::new(obs_dim, act_dim, &config.hidden, n, &core.device, &mut init);
        let mut ddpg = Self {
            target_actor: actor.valid(),
            target_critic: critic.valid(),
            opt_actor: Adam::new(),
            opt_critic: Adam::new(),
            last_actor_loss: vec![0.0; core.len()],
            noise: Vec::new(),
            act: Vec::new(),
            fused: None,
            actor,
            critic,
            config,
        };
        ddpg.refresh_fused();
        ddpg
    }

    fn config(&self) -> &DdpgConfig {
        &self.config
    }

    fn act(&mut self, core: &mut Core, obs: &[f32], deterministic: bool, out: &mut [f32]) {
        let (s, o, a) = (core.len(), core.obs_dim, core.act_dim);
        let mut act = std::mem::take(&mut self.act);
        match &mut self.fused {
            Some(f) => {
                act.resize(s * a, 0.0);
                f.act(obs, &mut act);
            }
            None => {
                act = host3(self.actor.valid().forward(tensor3(obs, s, 1, o, &core.inner)).tanh());
            }
        }
        let noise_std = self.config.noise_std as f32;
        let members = core.members.iter_mut().zip(out.chunks_exact_mut(a));
        for ((m, out), act) in members.zip(act.chunks_exact(a)) {
            for (d, &x) in out.iter_mut().zip(act) {
                let noise = if deterministic {
                    0.0
                } else {
                    noise_std * aris_normal::sample_standard_normal(&mut m.rng) as f32
                };
                *d = (x + noise).clamp(-1.0, 1.0);
            }
        }
        self.act = act;
    }

    fn update(&mut self, core: &mut Core) -> Result<Vec<UpdateMetrics>, RlError> {
        if self.fused.is_some() {
            self.update_fused(core)
        } else {
            self.update_autodiff(core)
        }
    }

    fn actor(&self) -> StackedMlp {
        match &self.fused {
            None => self.actor.clone(),
            Some(f) => self.actor.clone().with_host(&f.actor),
        }
    }

    fn set_actor(&mut self, actor: StackedMlp) {
        if let Some(f) = &mut self.fused {
            f.actor = actor.to_host();
        }
        self.actor = actor;
    }

    fn header_extra(&self, member: usize) -> Option<f64> {
        Some(self.last_actor_loss[member])
    }

    /// The critics, both targets and the two optimizer states.
    fn write_networks(&self, w: &mut Writer, member: usize, members: usize) {
        let (_, critic, target_actor, target_critic) = self.modules();
        w.member_module(&critic, member, members);
        w.member_module(&target_actor, member, members);
        w.member_module(&target_critic, member, members);
        self.opt_actor.write_member(w, member, members);
        self.opt_critic.write_member(w, member, members);
    }

    fn read_header(r: &mut Reader, tag: &[u8]) -> Result<Header<DdpgConfig>, RlError> {
        match tag {
            legacy::DDPG_POSITIONAL => legacy::ddpg_header(r, false),
            legacy::DDPG2_POSITIONAL => legacy::ddpg_header(r, true),
            _ => r.json(),
        }
    }

    fn read_networks(
        &mut self,
        readers: &mut [Reader],
        tag: &[u8],
        actor_ids: Vec<Vec<u64>>,
        core: &Core,
    ) -> Result<(), RlError> {
        let (device, inner) = (&core.device, &core.inner);
        let (critic, critic_ids) = read_stacked(readers, self.critic.clone(), device)?;
        let (target_actor, _) = read_stacked(readers, self.target_actor.clone(), inner)?;
        let (target_critic, _) = read_stacked(readers, self.target_critic.clone(), inner)?;
        (self.critic, self.target_actor, self.target_critic) = (critic, target_actor, target_critic);
        [self.opt_actor, self.opt_critic] =
            legacy::read_optimizers(readers, tag == DDPG_V3, &[&actor_ids, &critic_ids])?
                .try_into()
                .expect("two optimizers");
        Ok(())
    }

    /// The header's last actor loss (none in the first format: 0).
    fn read_tail(
        &mut self,
        _: &mut Reader,
        _: &Core,
        member: usize,
        _: &[u8],
        header: &Header<DdpgConfig>,
    ) -> Result<(), RlError> {
        self.last_actor_loss[member] = header.last_actor_loss.unwrap_or(0.0);
        Ok(())
    }

    fn loaded(&mut self) {
        self.refresh_fused();
    }

    /// Actor, critics, target actor, target critics.
    fn member_parameters(&self, member: usize, members: usize) -> Vec<f32> {
        let (actor, critic, target_actor, target_critic) = self.modules();
        let mut v = crate::checkpoint::member_values(&actor, member, members);
        v.extend(crate::checkpoint::member_values(&critic, member, members));
        v.extend(crate::checkpoint::member_values(&target_actor, member, members));
        v.extend(crate::checkpoint::member_values(&target_critic, member, members));
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Backend;
    use crate::fused::testing::{assert_acts_alike, assert_close, assert_grads_close, fill_random};

    /// A population of two on `update`, its buffers filled with the same random transitions.
    fn filled(update: UpdatePath, td3: bool) -> Ddpg {
        let (o, a) = (5, 2);
        let config = DdpgConfig {
            hidden: vec![16, 12],
            batch_size: 32,
            buffer_size: 256,
            learning_starts: 0,
            twin_critics: td3,
            target_noise_std: if td3 { 0.2 } else { 0.0 },
            policy_delay: if td3 { 2 } else { 1 },
            preactivation_penalty: if td3 { 0.0 } else { 3.0 },
            update,
            ..DdpgConfig::default()
        };
        let mut ddpg = Ddpg::population(o, a, config, &[3, 9], Backend::default_cpu()).unwrap();
        fill_random(&mut ddpg, o, a);
        ddpg
    }

    /// DDPG's (with the pre-activation penalty) and TD3's fused update: every parameter's
    /// gradient and every loss within 1e-5 relative of the autodiff update's, on the same
    /// minibatches and target noise, over several updates (the policy delay skipping the actor
    /// on some); the actions too.
    #[test]
    fn the_fused_update_equals_burns_autodiff() {
        for td3 in [false, true] {
            let mut auto = filled(UpdatePath::Autodiff, td3);
            let mut fused = filled(UpdatePath::Fused, td3);
            for round in 0..4 {
                fused.learner.actor = auto.learner.actor.clone();
                fused.learner.critic = auto.learner.critic.clone();
                fused.learner.target_actor = auto.learner.target_actor.clone();
                fused.learner.target_critic = auto.learner.target_critic.clone();
                (fused.learner.opt_actor, fused.learner.opt_critic) =
                    (auto.learner.opt_actor.clone(), auto.learner.opt_critic.clone());
                fused.core = auto.core.clone();
                fused.learner.last_actor_loss = auto.learner.last_actor_loss.clone();
                fused.learner.refresh_fused();
                let want = auto.train_step().unwrap();
                let got = fused.train_step().unwrap();
                crate::fused::testing::assert_metrics_close(&got, &want, &format!("td3 {td3} round {round}"));
                let (f, a) = (&fused.learner, &auto.learner);
                let optimizers = [
                    (&f.opt_critic, &a.opt_critic, "critic"),
                    (&f.opt_actor, &a.opt_actor, "actor"),
                ];
                assert_grads_close(&optimizers, &format!("td3 {td3} round {round}"));
                // The targets moved alike.
                let (_, _, ta, tc) = fused.learner.modules();
                for (f, a, what) in [
                    (
                        crate::nets::module_values(&ta),
                        crate::nets::module_values(&auto.learner.target_actor),
                        "target actor",
                    ),
                    (
                        crate::nets::module_values(&tc),
                        crate::nets::module_values(&auto.learner.target_critic),
                        "target critic",
                    ),
                ] {
                    for (x, y) in f.iter().zip(&a) {
                        assert_close(x, y, what);
                    }
                }
            }
            fused.learner.actor = auto.learner.actor.clone();
            fused.learner.refresh_fused();
            assert_acts_alike(&mut fused, &mut auto);
        }
    }
}
