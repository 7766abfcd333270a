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

/// One slot's V as a function of its phases, and the coordinate being varied.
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
    /// V at the phases set, K×M row-major, and without the open coordinate's term.
    v: Vec<C>,
    v0: Vec<C>,
    /// The open coordinate's G0 and C, and the candidates' Gram matrices (also V Vᴴ of
    /// `rate_at_phases`), K×K row-major.
    g0: Vec<C>,
    c: Vec<C>,
    trial: Vec<C>,
    trial2: Vec<C>,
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
        ws.subsurface_terms(model, &mut self.u)?;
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
        self.v0.resize(k * m, C::default());
        for buf in [
            &mut self.g0,
            &mut self.c,
            &mut self.trial,
            &mut self.trial2,
            &mut self.cos_part,
            &mut self.sin_part,
        ] {
            buf.resize(k * k, C::default());
        }
        Ok(())
    }

    /// Sets V at `phases` (one per sub-surface), from scratch, and returns the sum-rate.
    pub(super) fn rate_at_phases(
        &mut self,
        zf: &mut ZfWorkspace,
        phases: &[f64],
        noise: f64,
        power: f64,
    ) -> Result<f64, EnvError> {
        self.set_phases(phases);
        gram(&self.v, &self.v, self.k, self.m, &mut self.trial, true);
        zf.gram_sum_rate(&self.trial, &self.covered, noise, power)
            .map_err(EnvError::from)
    }

    /// Sets V at `phases` from scratch, dropping the rounding that the updates of
    /// [`close`](Self::close) accumulate (the search refreshes once a pass).
    pub(super) fn set_phases(&mut self, phases: &[f64]) {
        let (k, m) = (self.k, self.m);
        self.v.copy_from_slice(&self.direct);
        for (q, &ph) in phases.iter().enumerate() {
            let theta = C::from_polar(1.0, ph);
            for (v, u) in self.v.iter_mut().zip(&self.u[q * k * m..(q + 1) * k * m]) {
                *v += theta * u;
            }
        }
    }

    /// Opens coordinate `q`, now at phase `phase`: V0 = V − θ_q U_q, G0 = V0 V0ᴴ + U_q U_qᴴ and
    /// C = U_q V0ᴴ.
    pub(super) fn open(&mut self, q: usize, phase: f64) {
        let (k, m) = (self.k, self.m);
        let theta = C::from_polar(1.0, phase);
        let u = &self.u[q * k * m..(q + 1) * k * m];
        for ((v0, v), u) in self.v0.iter_mut().zip(&self.v).zip(u) {
            *v0 = v - theta * u;
        }
        // G0 and C formed afresh from V0 (updating V Vᴴ instead would carry the updates'
        // rounding into G0's small eigenvalues, which the rates are sensitive to).
        gram(&self.v0, &self.v0, k, m, &mut self.g0, true);
        for (g0, uu) in self.g0.iter_mut().zip(&self.uu[q * k * k..(q + 1) * k * k]) {
            *g0 += uu;
        }
        gram(u, &self.v0, k, m, &mut self.c, false);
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

    /// [`rate_at`](Self::rate_at) of two phases, their factorizations in lockstep
    /// ([`ZfWorkspace::gram_sum_rates2`]).
    pub(super) fn rate_at2(
        &mut self,
        zf: &mut ZfWorkspace,
        phases: [f64; 2],
        noise: f64,
        power: f64,
    ) -> Result<[f64; 2], EnvError> {
        self.candidate_gram(phases[0], false);
        self.candidate_gram(phases[1], true);
        zf.gram_sum_rates2([&self.trial, &self.trial2], &self.covered, noise, power)
            .map_err(EnvError::from)
    }

    /// The sum-rate with the open coordinate at `phase` and the others as they were opened.
    pub(super) fn rate_at(
        &mut self,
        zf: &mut ZfWorkspace,
        phase: f64,
        noise: f64,
        power: f64,
    ) -> Result<f64, EnvError> {
        self.candidate_gram(phase, false);
        zf.gram_sum_rate(&self.trial, &self.covered, noise, power)
            .map_err(EnvError::from)
    }

    /// The open coordinate's Gram matrix at `phase`, G0 + cos φ (C + Cᴴ) + sin φ · i(C − Cᴴ),
    /// into `trial` (`trial2` when `second`).
    fn candidate_gram(&mut self, phase: f64, second: bool) {
        let (sin, cos) = phase.sin_cos();
        let out = if second { &mut self.trial2 } else { &mut self.trial };
        for (((t, g0), c), s) in out.iter_mut().zip(&self.g0).zip(&self.cos_part).zip(&self.sin_part) {
            *t = g0 + c * cos + s * sin;
        }
    }

    /// The coordinate opened last.
    pub(super) fn open_coordinate(&self) -> usize {
        self.open
    }

    /// Closes the open coordinate at `phase`: V = V0 + θ U_q (unchanged where the phase is).
    pub(super) fn close(&mut self, phase: f64) {
        let (k, m, q) = (self.k, self.m, self.open);
        let theta = C::from_polar(1.0, phase);
        if theta == self.theta_open {
            return;
        }
        for ((v, v0), u) in self.v.iter_mut().zip(&self.v0).zip(&self.u[q * k * m..(q + 1) * k * m]) {
            *v = v0 + theta * u;
        }
    }

    /// The largest entry of V as updated minus V formed from scratch at `phases`, relative to
    /// V's largest entry (for tests).
    #[cfg(test)]
    fn v_drift(&self, phases: &[f64]) -> f64 {
        let mut fresh = self.clone();
        fresh.set_phases(phases);
        let scale = fresh.v.iter().map(|z| z.norm()).fold(0.0, f64::max);
        let err = self
            .v
            .iter()
            .zip(&fresh.v)
            .map(|(a, b)| (a - b).norm())
            .fold(0.0, f64::max);
        err / scale
    }
}

/// `out = A Bᴴ` for K×M row-major `a` and `b` (K×K row-major); `hermitian` when A = B, so
/// only the upper triangle is computed and mirrored.
fn gram(a: &[C], b: &[C], k: usize, m: usize, out: &mut [C], hermitian: bool) {
    // The common antenna counts get their own copy, m a constant there, so that the dot
    // products unroll.
    match m {
        4 => gram_body(a, b, k, 4, out, hermitian),
        8 => gram_body(a, b, k, 8, out, hermitian),
        16 => gram_body(a, b, k, 16, out, hermitian),
        _ => gram_body(a, b, k, m, out, hermitian),
    }
}

#[inline(always)]
fn gram_body(a: &[C], b: &[C], k: usize, m: usize, out: &mut [C], hermitian: bool) {
    for i in 0..k {
        let ai = &a[i * m..(i + 1) * m];
        let start = if hermitian { i } else { 0 };
        for j in start..k {
            let bj = &b[j * m..(j + 1) * m];
            // Σ x conj(y) as four independent real sums: the chains overlap, and the loop
            // vectorizes.
            let (mut rr, mut ii, mut ri, mut ir) = (0.0, 0.0, 0.0, 0.0);
            for (x, y) in ai.iter().zip(bj) {
                rr += x.re * y.re;
                ii += x.im * y.im;
                ri += x.re * y.im;
                ir += x.im * y.re;
            }
            let s = C::new(rr + ii, ir - ri);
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
                        let drift = terms.v_drift(&phases);
                        assert!(drift <= 1e-13, "N = {n}: the updated V is off by {drift:e}");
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
