//! The structured evaluation of a phase search's candidates ([`super::PhaseEvaluation::Structured`]).
//!
//! V (27) is affine in each sub-surface's phase factor: `V = D + Σ_q θ_q U_q`, with `D` the
//! direct links and `U_q ∈ C^{K×M}` the phase-free term of sub-surface q
//! ([`ChannelWorkspace::subsurface_terms`]). With every phase but θ_q fixed,
//! `V0 = V − θ_q U_q` is fixed too, and
//!
//! ```text
//! V Vᴴ = G0 + θ C + conj(θ) Cᴴ,   G0 = V0 V0ᴴ + U_q U_qᴴ,   C = U_q V0ᴴ,
//! ```
//!
//! so the candidates of one coordinate share G0 and C (one K×M update and two K×K×M products
//! when the coordinate is opened), and each candidate costs a K×K sum and the Gram-only zero
//! forcing and water-filling ([`ZfWorkspace::gram_sum_rate`]): no V, no Gram product and no
//! precoder per candidate.

use crate::error::EnvError;
use aris_beamforming::ZfWorkspace;
use aris_channel::Complex64 as C;
use aris_channel::{ChannelModel, ChannelWorkspace};

/// One slot's V as a function of its phases, its Gram matrix, and the coordinate being varied.
#[derive(Debug, Clone, PartialEq, Default)]
pub(super) struct SlotTerms {
    k: usize,
    m: usize,
    /// U_q, I·N̄ blocks of K×M, row-major.
    u: Vec<C>,
    /// U_q U_qᴴ, I·N̄ blocks of K×K, row-major.
    uu: Vec<C>,
    /// D, K×M row-major.
    direct: Vec<C>,
    covered: Vec<bool>,
    /// V at the phases set, K×M row-major.
    v: Vec<C>,
    /// V Vᴴ at the phases set: formed by `rate_at_phases`, then updated as coordinates close.
    g: Vec<C>,
    /// The open coordinate's G0 and C, and a candidate's Gram matrix, K×K row-major.
    g0: Vec<C>,
    c: Vec<C>,
    trial: Vec<C>,
    /// C + Cᴴ and i(C − Cᴴ) of the open coordinate.
    cos_part: Vec<C>,
    sin_part: Vec<C>,
    /// The open coordinate and its phase factor when opened.
    open: usize,
    theta_open: C,
}

impl SlotTerms {
    /// Takes the realized slot's terms from `ws` (allocating only when the sizes grow).
    pub(super) fn load(&mut self, ws: &ChannelWorkspace, model: &ChannelModel) -> Result<(), EnvError> {
        ws.subsurface_terms(model, &mut self.u)
            .map_err(|e| EnvError::Physics(e.to_string()))?;
        let d = ws.direct();
        let (k, m) = d.shape();
        (self.k, self.m) = (k, m);
        self.direct.resize(k * m, C::default());
        for r in 0..k {
            for c in 0..m {
                self.direct[r * m + c] = d[(r, c)];
            }
        }
        self.covered.clear();
        self.covered.extend_from_slice(&ws.channel().covered);
        let nq = self.u.len() / (k * m);
        self.uu.resize(nq * k * k, C::default());
        for q in 0..nq {
            let u = &self.u[q * k * m..(q + 1) * k * m];
            gram(u, u, k, m, &mut self.uu[q * k * k..(q + 1) * k * k], true);
        }
        self.v.resize(k * m, C::default());
        for buf in [
            &mut self.g,
            &mut self.g0,
            &mut self.c,
            &mut self.trial,
            &mut self.cos_part,
            &mut self.sin_part,
        ] {
            buf.resize(k * k, C::default());
        }
        Ok(())
    }

    /// Sets V and its Gram matrix at `phases` (one per sub-surface), from scratch, and returns
    /// the sum-rate.
    pub(super) fn rate_at_phases(
        &mut self,
        zf: &mut ZfWorkspace,
        phases: &[f64],
        noise: f64,
        power: f64,
    ) -> Result<f64, EnvError> {
        self.set_phases(phases);
        zf.gram_sum_rate(&self.g, &self.covered, noise, power)
            .map_err(|e| EnvError::Physics(e.to_string()))
    }

    /// Sets V and its Gram matrix at `phases` from scratch, dropping the rounding that the
    /// updates of [`close`](Self::close) accumulate (the search refreshes once a pass).
    pub(super) fn set_phases(&mut self, phases: &[f64]) {
        let (k, m) = (self.k, self.m);
        self.v.copy_from_slice(&self.direct);
        for (q, &ph) in phases.iter().enumerate() {
            let theta = C::from_polar(1.0, ph);
            for (v, u) in self.v.iter_mut().zip(&self.u[q * k * m..(q + 1) * k * m]) {
                *v += theta * u;
            }
        }
        gram(&self.v, &self.v, k, m, &mut self.g, true);
    }

    /// Opens coordinate `q`, now at phase `phase`: C = U_q V0ᴴ = U_q Vᴴ − conj(θ_q) U_q U_qᴴ
    /// and G0 = V Vᴴ − θ_q C − conj(θ_q) Cᴴ.
    pub(super) fn open(&mut self, q: usize, phase: f64) {
        let (k, m) = (self.k, self.m);
        let theta = C::from_polar(1.0, phase);
        gram(&self.u[q * k * m..(q + 1) * k * m], &self.v, k, m, &mut self.c, false);
        for (c, uu) in self.c.iter_mut().zip(&self.uu[q * k * k..(q + 1) * k * k]) {
            *c -= theta.conj() * uu;
        }
        combine(&self.g, &self.c, -theta, k, &mut self.g0);
        // θ C + conj(θ) Cᴴ = cos φ (C + Cᴴ) + sin φ · i(C − Cᴴ), both parts Hermitian: a
        // candidate's Gram matrix is then two real scalings and a sum, entry by entry.
        for i in 0..k {
            for j in 0..k {
                let (cij, cji) = (self.c[i * k + j], self.c[j * k + i].conj());
                self.cos_part[i * k + j] = cij + cji;
                self.sin_part[i * k + j] = C::new(0.0, 1.0) * (cij - cji);
            }
        }
        (self.open, self.theta_open) = (q, theta);
    }

    /// The sum-rate with the open coordinate at `phase` and the others as they were opened.
    pub(super) fn rate_at(
        &mut self,
        zf: &mut ZfWorkspace,
        phase: f64,
        noise: f64,
        power: f64,
    ) -> Result<f64, EnvError> {
        let (sin, cos) = phase.sin_cos();
        for (((t, g0), c), s) in self
            .trial
            .iter_mut()
            .zip(&self.g0)
            .zip(&self.cos_part)
            .zip(&self.sin_part)
        {
            *t = g0 + c * cos + s * sin;
        }
        zf.gram_sum_rate(&self.trial, &self.covered, noise, power)
            .map_err(|e| EnvError::Physics(e.to_string()))
    }

    /// The coordinate opened last.
    pub(super) fn open_coordinate(&self) -> usize {
        self.open
    }

    /// Closes the open coordinate at `phase`: V += (θ − θ_q) U_q and V Vᴴ = G0 + θ C + conj(θ) Cᴴ
    /// (unchanged where the phase is).
    pub(super) fn close(&mut self, phase: f64) {
        let (k, m, q) = (self.k, self.m, self.open);
        let theta = C::from_polar(1.0, phase);
        if theta == self.theta_open {
            return;
        }
        let delta = theta - self.theta_open;
        for (v, u) in self.v.iter_mut().zip(&self.u[q * k * m..(q + 1) * k * m]) {
            *v += delta * u;
        }
        combine(&self.g0, &self.c, theta, k, &mut self.g);
    }

    /// V Vᴴ as updated, and as formed from scratch from the V updated (for tests).
    #[cfg(test)]
    fn grams(&self) -> (Vec<C>, Vec<C>) {
        let mut fresh = vec![C::default(); self.k * self.k];
        gram(&self.v, &self.v, self.k, self.m, &mut fresh, true);
        (self.g.clone(), fresh)
    }
}

/// `out = base + θ c + conj(θ) cᴴ` (K×K row-major, Hermitian when `base` is): the upper
/// triangle, mirrored.
fn combine(base: &[C], c: &[C], theta: C, k: usize, out: &mut [C]) {
    for i in 0..k {
        for j in i..k {
            let z = base[i * k + j] + theta * c[i * k + j] + (theta * c[j * k + i]).conj();
            out[i * k + j] = z;
            out[j * k + i] = z.conj();
        }
    }
}

/// `out = A Bᴴ` for K×M row-major `a` and `b` (K×K row-major); `hermitian` when A = B, so
/// only the upper triangle is computed and mirrored.
fn gram(a: &[C], b: &[C], k: usize, m: usize, out: &mut [C], hermitian: bool) {
    for i in 0..k {
        let ai = &a[i * m..(i + 1) * m];
        let start = if hermitian { i } else { 0 };
        for j in start..k {
            let bj = &b[j * m..(j + 1) * m];
            let mut s = C::default();
            for (x, y) in ai.iter().zip(bj) {
                s += x * y.conj();
            }
            out[i * k + j] = s;
            if hermitian {
                out[j * k + i] = s.conj();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ArisEnv, EnvConfig};
    use aris_beamforming::ZfOptions;
    use aris_channel::RisMount;
    use rand::{Rng, SeedableRng};

    /// Random slots of the paper scenario (N = 40 and 200, with the direct link): every
    /// candidate's structured rate equals the full evaluation's (V, Gram matrix, zero forcing
    /// and water-filling from scratch) within 1e-9 relative, and after a run of opened and
    /// closed coordinates the updated Gram matrix still equals V Vᴴ.
    #[test]
    fn structured_rates_equal_full_evaluations() {
        for (n, direct) in [(40, false), (200, false), (40, true)] {
            let mut config = EnvConfig::default();
            config.scenario.n_elements = n;
            if direct {
                config.channel.direct_link = crate::config::DirectLinkKind::Rayleigh;
            }
            let env = ArisEnv::new(config.clone()).unwrap();
            let model = env.channel.clone();
            let users = env.users().to_vec();
            let mut ws = ChannelWorkspace::new(&model, users.len(), 1);
            let mut zf = ZfWorkspace::new(ZfOptions::default());
            let mut terms = SlotTerms::default();
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(n as u64);
            let (noise, power) = (config.noise_w(), config.channel.bs_power_w);
            let mut worst = 0.0f64;
            for _ in 0..20 {
                let pose = aris_channel::ArisPose {
                    position_m: aris_dynamics::Vec3::new(
                        rng.random_range(0.0..150.0),
                        rng.random_range(0.0..150.0),
                        100.0,
                    ),
                    attitude: aris_dynamics::EulerAngles::new(
                        rng.random_range(-0.3..0.3),
                        rng.random_range(-0.3..0.3),
                        0.0,
                    ),
                };
                ws.realize(&model, &[pose], &users, RisMount::Tilted, &mut rng).unwrap();
                terms.load(&ws, &model).unwrap();
                let nq = model.params().n_subsurfaces();
                let mut phases: Vec<f64> = (0..nq).map(|_| rng.random_range(0.0..std::f64::consts::TAU)).collect();
                let full = |phases: &[f64], ws: &mut ChannelWorkspace, zf: &mut ZfWorkspace| {
                    let ch = ws.cascade(&model, phases).unwrap();
                    zf.solve(&ch.v, &ch.covered, noise, power).unwrap().sum_rate
                };
                let r = terms.rate_at_phases(&mut zf, &phases, noise, power).unwrap();
                let f = full(&phases, &mut ws, &mut zf);
                worst = worst.max((r - f).abs() / f.max(1e-300));
                // Three passes of nq coordinates each, refreshed between passes as the
                // search does.
                for step in 0..3 * nq {
                    if step > 0 && step % nq == 0 {
                        let (updated, fresh) = terms.grams();
                        let scale = fresh.iter().map(|z| z.norm()).fold(0.0, f64::max);
                        let err = updated
                            .iter()
                            .zip(&fresh)
                            .map(|(a, b)| (a - b).norm())
                            .fold(0.0, f64::max);
                        assert!(
                            err <= 1e-12 * scale,
                            "N = {n}: updated Gram off by {err:e} of {scale:e}"
                        );
                        terms.set_phases(&phases);
                    }
                    let q = rng.random_range(0..nq);
                    terms.open(q, phases[q]);
                    for _ in 0..3 {
                        let ph = rng.random_range(0.0..std::f64::consts::TAU);
                        let r = terms.rate_at(&mut zf, ph, noise, power).unwrap();
                        let mut trial = phases.clone();
                        trial[q] = ph;
                        let f = full(&trial, &mut ws, &mut zf);
                        worst = worst.max((r - f).abs() / f.max(1e-300));
                    }
                    phases[q] = rng.random_range(0.0..std::f64::consts::TAU);
                    terms.close(phases[q]);
                }
            }
            assert!(
                worst <= 1e-9,
                "N = {n}, direct {direct}: worst relative difference {worst:e}"
            );
        }
    }
}
