//! Channel parameters, one slot's fading draw and the cascaded channel (22)-(27).

use crate::arrays::{ula_response, upa_response};
use crate::error::{ChannelError, check_finite, check_non_negative, check_positive, check_vec3};
use crate::gain::ris_gain;
use crate::geometry::unit_direction;
use aris_dynamics::{AngleRole, EulerAngles, FlightState, Rot3, Vec3};
use aris_normal::{Ziggurat, ziggurat};
use nalgebra::DMatrix;
use num_complex::Complex64 as C;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::FRAC_1_SQRT_2;

/// The random generator of the fading: ChaCha with 8 rounds, seeded, portable and
/// reproducible across platforms (8 rounds are ample for simulation and keep the per-slot draw
/// of about 1300 normals fast).
pub type ChannelRng = ChaCha8Rng;

/// A [`ChannelRng`] from a 64-bit seed.
pub fn channel_rng(seed: u64) -> ChannelRng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// The optional direct BS-user link h_BS,k.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DirectLink {
    /// No direct link (the paper's blocked scenario; the default).
    Blocked,
    /// Rayleigh fading with its own path-loss exponent and an extra blockage loss:
    /// `h_BS,k = sqrt(ρ_0 d^{-exponent} 10^{-loss/10}) CN(0, I_M)`.
    Rayleigh {
        /// Path-loss exponent of the BS-user link (specification: 3.5).
        path_loss_exponent: f64,
        /// Extra blockage loss, dB (specification: 20).
        extra_loss_db: f64,
    },
}

impl DirectLink {
    /// The specification's optional direct link: Rayleigh, exponent 3.5, 20 dB blockage.
    pub const RAYLEIGH_BLOCKED: DirectLink = DirectLink::Rayleigh {
        path_loss_exponent: 3.5,
        extra_loss_db: 20.0,
    };
}

/// How the RIS is mounted.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RisMount {
    /// Fixed beneath the UAV: the RIS tilts with the attitude (the proposed, tilt-aware model).
    Tilted,
    /// Held level whatever the attitude (gimballed), R = I for gain and steering: the
    /// "ARIS without tilting" scheme. The flight dynamics are not affected.
    Level,
}

/// Every channel parameter (specification section 1). `Default` gives the paper's values.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelParams {
    /// M, BS antennas (ULA along global x, half-wavelength).
    pub m_antennas: usize,
    /// N, RIS elements.
    pub n_elements: usize,
    /// Ñ, elements per sub-surface (they share one phase); N must be a multiple of Ñ.
    pub elements_per_subsurface: usize,
    /// q_B, BS position, metres.
    pub bs_position_m: Vec3,
    /// ρ_0, path loss at 1 m, dB (*assumption*: -30 dB).
    pub path_loss_1m_db: f64,
    /// α_1, path-loss exponent BS-RIS.
    pub alpha_bs_ris: f64,
    /// α_2, path-loss exponent RIS-user.
    pub alpha_ris_gu: f64,
    /// K_1, Rician factor BS-RIS (linear).
    pub rician_bs_ris: f64,
    /// K_2, Rician factor RIS-user (linear).
    pub rician_ris_gu: f64,
    /// z, Lambertian exponent of the RIS pattern (*assumption*: 1).
    pub lambert_z: f64,
    /// D_m, maximum directivity; `None` means the Lambertian value 2(z + 1).
    pub max_directivity: Option<f64>,
    /// κ_min, coverage threshold on the RIS gain (Algorithm 1).
    pub kappa_min: f64,
    /// The direct BS-user link.
    pub direct_link: DirectLink,
}

impl Default for ChannelParams {
    fn default() -> Self {
        Self {
            m_antennas: 8,
            n_elements: 40,
            elements_per_subsurface: 10,
            bs_position_m: Vec3::new(100.0, 100.0, 10.0),
            path_loss_1m_db: -30.0,
            alpha_bs_ris: 2.0,
            alpha_ris_gu: 2.0,
            rician_bs_ris: 10.0,
            rician_ris_gu: 10.0,
            lambert_z: 1.0,
            max_directivity: None,
            kappa_min: 1e-4,
            direct_link: DirectLink::Blocked,
        }
    }
}

impl ChannelParams {
    /// Checks every field; the error names the field, the value and the rule.
    pub fn validate(&self) -> Result<(), ChannelError> {
        if self.m_antennas == 0 {
            return Err(ChannelError::InvalidCount {
                field: "m_antennas",
                value: 0,
                rule: "must be at least 1",
            });
        }
        if self.elements_per_subsurface == 0 {
            return Err(ChannelError::InvalidCount {
                field: "elements_per_subsurface",
                value: 0,
                rule: "must be at least 1",
            });
        }
        if self.n_elements == 0 || !self.n_elements.is_multiple_of(self.elements_per_subsurface) {
            return Err(ChannelError::Subsurfaces {
                n_elements: self.n_elements,
                per_subsurface: self.elements_per_subsurface,
            });
        }
        check_vec3("bs_position_m", 0, &self.bs_position_m)?;
        check_finite("path_loss_1m_db", self.path_loss_1m_db)?;
        check_non_negative("alpha_bs_ris", self.alpha_bs_ris)?;
        check_non_negative("alpha_ris_gu", self.alpha_ris_gu)?;
        check_non_negative("rician_bs_ris", self.rician_bs_ris)?;
        check_non_negative("rician_ris_gu", self.rician_ris_gu)?;
        check_non_negative("lambert_z", self.lambert_z)?;
        if let Some(d) = self.max_directivity {
            check_positive("max_directivity", d)?;
        }
        check_non_negative("kappa_min", self.kappa_min)?;
        if let DirectLink::Rayleigh {
            path_loss_exponent,
            extra_loss_db,
        } = self.direct_link
        {
            check_non_negative("direct_path_loss_exponent", path_loss_exponent)?;
            check_finite("direct_extra_loss_db", extra_loss_db)?;
        }
        Ok(())
    }

    /// N̄ = N / Ñ, the number of sub-surfaces (one phase each).
    pub fn n_subsurfaces(&self) -> usize {
        self.n_elements / self.elements_per_subsurface
    }
}

/// Validated channel parameters with their derived constants.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelModel {
    params: ChannelParams,
    rho0: f64,
    d_m: f64,
    los_bs: f64,
    nlos_bs: f64,
    los_gu: f64,
    nlos_gu: f64,
}

impl ChannelModel {
    /// Validates the parameters and precomputes the Rician and path-loss constants.
    pub fn new(params: ChannelParams) -> Result<Self, ChannelError> {
        params.validate()?;
        let rician = |k: f64| ((k / (1.0 + k)).sqrt(), (1.0 / (1.0 + k)).sqrt());
        let (los_bs, nlos_bs) = rician(params.rician_bs_ris);
        let (los_gu, nlos_gu) = rician(params.rician_ris_gu);
        Ok(Self {
            rho0: 10f64.powf(params.path_loss_1m_db / 10.0),
            d_m: params.max_directivity.unwrap_or(2.0 * (params.lambert_z + 1.0)),
            los_bs,
            nlos_bs,
            los_gu,
            nlos_gu,
            params,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &ChannelParams {
        &self.params
    }

    /// ρ_0 as a linear power ratio.
    pub fn rho0(&self) -> f64 {
        self.rho0
    }

    /// D_m in use.
    pub fn max_directivity(&self) -> f64 {
        self.d_m
    }
}

/// Where an ARIS is and how it is tilted, as seen by the channel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArisPose {
    /// Position q = (x, y, H), metres (for position uncertainty, the estimate q̂).
    pub position_m: Vec3,
    /// Attitude Φ.
    pub attitude: EulerAngles,
}

impl From<&FlightState> for ArisPose {
    fn from(s: &FlightState) -> Self {
        Self {
            position_m: s.position_m,
            attitude: s.attitude,
        }
    }
}

/// One slot's cascaded channel and the geometry behind it (I ARIS, K users).
#[derive(Debug, Clone, PartialEq)]
pub struct CascadedChannel {
    /// V ∈ C^{K×M}, row k = v_k = Σ_i g_{i,k} h_{i,k}ᴴ Θ_i G_i + h_BS,kᴴ (27).
    pub v: DMatrix<C>,
    /// g_{i,k} = κ_{i,k}, RIS gain (26) of ARIS i for user k, at index `i·K + k`.
    pub gains: Vec<f64>,
    /// cos γ_B of each ARIS (21).
    pub cos_bs: Vec<f64>,
    /// cos γ_k of each ARIS and user, at index `i·K + k` (21).
    pub cos_gu: Vec<f64>,
    /// Whether user k is covered: some ARIS has κ_{i,k} > κ_min, or a direct link exists.
    pub covered: Vec<bool>,
    /// d_{R,B} of each ARIS, metres.
    pub distance_bs_m: Vec<f64>,
    /// d_{R,k} of each ARIS and user, metres, at index `i·K + k`.
    pub distance_gu_m: Vec<f64>,
}

impl CascadedChannel {
    fn empty() -> Self {
        Self {
            v: DMatrix::zeros(0, 0),
            gains: Vec::new(),
            cos_bs: Vec::new(),
            cos_gu: Vec::new(),
            covered: Vec::new(),
            distance_bs_m: Vec::new(),
            distance_gu_m: Vec::new(),
        }
    }
}

/// Reusable buffers for one slot's channels. The sizes (K users, I ARIS) follow the inputs;
/// buffers only grow when they change, so a loop over slots allocates nothing.
#[derive(Debug, Clone)]
pub struct ChannelWorkspace {
    k: usize,
    i: usize,
    /// G_i ∈ C^{N×M}, per ARIS (22), row-major (entry (n, m) at n·M + m), so that the
    /// partial products B run over the antennas with independent sums.
    g: Vec<Vec<C>>,
    /// Column k holds h_{i,k} ∈ C^N, per ARIS (23).
    h: Vec<DMatrix<C>>,
    /// Per ARIS, the phase-free partial products B_{i,k}[s, :] = Σ_{n in sub-surface s}
    /// conj(h_{i,k,n}) G_i[n, :], at index `(k·N̄ + s)·M + m`. Because the Ñ elements of a
    /// sub-surface share one phase, V = Σ_i Σ_s g_{i,k} θ_{i,s} B_{i,k}[s, :] (27), so
    /// [`ChannelWorkspace::cascade`] costs K·N̄·M instead of K·N·M (a phase search re-uses B).
    b: Vec<Vec<C>>,
    /// Row k holds h_BS,kᴴ (zero when blocked).
    direct: DMatrix<C>,
    a_b: Vec<C>,
    a_r: Vec<C>,
    theta: Vec<C>,
    acc: Vec<C>,
    out: CascadedChannel,
    realized: bool,
}

impl ChannelWorkspace {
    /// Buffers for `k_users` users and `n_aris` ARIS under `model`.
    pub fn new(model: &ChannelModel, k_users: usize, n_aris: usize) -> Self {
        let p = &model.params;
        let mut ws = Self {
            k: 0,
            i: 0,
            g: Vec::new(),
            h: Vec::new(),
            b: Vec::new(),
            direct: DMatrix::zeros(0, 0),
            a_b: vec![C::default(); p.m_antennas],
            a_r: vec![C::default(); p.n_elements],
            theta: vec![C::default(); p.n_subsurfaces()],
            acc: vec![C::default(); p.m_antennas],
            out: CascadedChannel::empty(),
            realized: false,
        };
        ws.ensure_shape(model, k_users, n_aris);
        ws
    }

    fn ensure_shape(&mut self, model: &ChannelModel, k: usize, i: usize) {
        let (n, m) = (model.params.n_elements, model.params.m_antennas);
        let n_sub = model.params.n_subsurfaces();
        if self.a_b.len() != m || self.a_r.len() != n || self.theta.len() != n_sub {
            self.a_b.resize(m, C::default());
            self.a_r.resize(n, C::default());
            self.acc.resize(m, C::default());
            self.theta.resize(n_sub, C::default());
            self.g.clear();
            self.h.clear();
            self.b.clear();
            self.k = usize::MAX;
        }
        if self.k == k && self.i == i {
            return;
        }
        self.k = k;
        self.i = i;
        self.g.resize_with(i, || vec![C::default(); n * m]);
        self.h.resize_with(i, || DMatrix::zeros(n, k));
        for h in &mut self.h {
            if h.shape() != (n, k) {
                *h = DMatrix::zeros(n, k);
            }
        }
        self.b.resize_with(i, Vec::new);
        for b in &mut self.b {
            b.resize(k * n_sub * m, C::default());
        }
        self.direct = DMatrix::zeros(k, m);
        let o = &mut self.out;
        o.v = DMatrix::zeros(k, m);
        o.gains.resize(i * k, 0.0);
        o.cos_bs.resize(i, 0.0);
        o.cos_gu.resize(i * k, 0.0);
        o.covered.resize(k, false);
        o.distance_bs_m.resize(i, 0.0);
        o.distance_gu_m.resize(i * k, 0.0);
    }

    /// Draws one slot's channels for the given ARIS poses and user positions: the geometry,
    /// the gains (26) and the Rician fading of (22), (23) (and the direct link if enabled).
    ///
    /// The random stream is consumed in a fixed order that does not depend on the geometry:
    /// per ARIS, G̃_i column by column (M columns of N entries), then h̃_{i,k} for k = 0..K-1;
    /// after all ARIS, the direct links (if enabled) user by user. Two schemes flown with the
    /// same seed therefore see the same fading.
    pub fn realize<R: Rng + ?Sized>(
        &mut self,
        model: &ChannelModel,
        aris: &[ArisPose],
        users_m: &[Vec3],
        mount: RisMount,
        rng: &mut R,
    ) -> Result<(), ChannelError> {
        if aris.is_empty() {
            return Err(ChannelError::InvalidCount {
                field: "aris",
                value: 0,
                rule: "must hold at least one ARIS",
            });
        }
        if users_m.is_empty() {
            return Err(ChannelError::InvalidCount {
                field: "users_m",
                value: 0,
                rule: "must hold at least one user",
            });
        }
        for (idx, a) in aris.iter().enumerate() {
            check_vec3("aris", idx, &a.position_m)?;
            a.attitude.validate(AngleRole::Attitude)?;
        }
        for (idx, u) in users_m.iter().enumerate() {
            check_vec3("users_m", idx, u)?;
        }
        let (k, n_aris) = (users_m.len(), aris.len());
        self.ensure_shape(model, k, n_aris);
        self.realized = false;
        let p = &model.params;
        let (n, m) = (p.n_elements, p.m_antennas);
        let (rows, cols) = (p.n_subsurfaces(), p.elements_per_subsurface);
        let d_m = model.d_m;
        let zig = ziggurat();

        for (i, pose) in aris.iter().enumerate() {
            let rot = match mount {
                RisMount::Tilted => pose.attitude.rotation(),
                RisMount::Level => Rot3::identity(),
            };
            let normal = rot * Vec3::new(0.0, 0.0, -1.0); // (19)
            let q = pose.position_m;
            let (e_b, d_b) = unit_direction(&p.bs_position_m, &q).ok_or(ChannelError::Coincident {
                field: "bs_position_m",
                index: 0,
            })?;
            let cos_b = -normal.dot(&e_b); // (21)
            self.out.cos_bs[i] = cos_b;
            self.out.distance_bs_m[i] = d_b;

            // G_i = sqrt(ρ0 / d^α1) (sqrt(K1/(1+K1)) a_R(Rᵀ(-e_B)) a_B(e_B)ᴴ + sqrt(1/(1+K1)) G̃)  (22)
            let to_body = rot.inverse(); // ũ = Rᵀ u
            ula_response(&e_b, &mut self.a_b);
            upa_response(&(to_body * (-e_b)), rows, cols, &mut self.a_r);
            let amp = (model.rho0 * d_b.powf(-p.alpha_bs_ris)).sqrt();
            let (los, nlos) = (amp * model.los_bs, amp * model.nlos_bs);
            let g = &mut self.g[i];
            for c in 0..m {
                let ab = self.a_b[c].conj() * los;
                for r in 0..n {
                    g[r * m + c] = self.a_r[r] * ab + complex_normal(zig, rng) * nlos;
                }
            }

            // h_{i,k} = sqrt(ρ0 / d^α2) (sqrt(K2/(1+K2)) a_R(Rᵀ(-e_k)) + sqrt(1/(1+K2)) h̃)  (23)
            let h = self.h[i].as_mut_slice();
            for (j, user) in users_m.iter().enumerate() {
                let (e_k, d_k) = unit_direction(user, &q).ok_or(ChannelError::Coincident {
                    field: "users_m",
                    index: j,
                })?;
                let cos_k = -normal.dot(&e_k); // (21)
                let idx = i * k + j;
                self.out.cos_gu[idx] = cos_k;
                self.out.distance_gu_m[idx] = d_k;
                self.out.gains[idx] = ris_gain(cos_b, cos_k, p.lambert_z, d_m); // (26)
                upa_response(&(to_body * (-e_k)), rows, cols, &mut self.a_r);
                let amp = (model.rho0 * d_k.powf(-p.alpha_ris_gu)).sqrt();
                let (los, nlos) = (amp * model.los_gu, amp * model.nlos_gu);
                let hk = &mut h[j * n..(j + 1) * n];
                for (r, slot) in hk.iter_mut().enumerate() {
                    *slot = self.a_r[r] * los + complex_normal(zig, rng) * nlos;
                }
                if self.out.gains[idx] == 0.0 {
                    continue; // no contribution to V; B is not needed (the draw order stays fixed)
                }
                // B_{i,k}[s, :] = Σ_{n in s} conj(h_kn) G[n, :]: one accumulator per antenna,
                // so the antennas' sums are independent and the loop is not latency-bound.
                let g = &self.g[i];
                let b = &mut self.b[i][j * rows * m..(j + 1) * rows * m];
                for (sub, acc) in b.chunks_exact_mut(m).enumerate() {
                    acc.fill(C::default());
                    for r in sub * cols..(sub + 1) * cols {
                        let u = hk[r].conj();
                        for (a, gg) in acc.iter_mut().zip(&g[r * m..(r + 1) * m]) {
                            *a += u * gg;
                        }
                    }
                }
            }
        }

        match p.direct_link {
            DirectLink::Blocked => self.direct.fill(C::default()),
            DirectLink::Rayleigh {
                path_loss_exponent,
                extra_loss_db,
            } => {
                for (j, user) in users_m.iter().enumerate() {
                    let d = (user - p.bs_position_m).norm().max(1.0);
                    let amp = (model.rho0 * d.powf(-path_loss_exponent) * 10f64.powf(-extra_loss_db / 10.0)).sqrt();
                    for c in 0..m {
                        // CN(0,1) is circularly symmetric, so this is also a draw of h_BS,kᴴ.
                        self.direct[(j, c)] = complex_normal(zig, rng) * amp;
                    }
                }
            }
        }

        let direct = p.direct_link != DirectLink::Blocked;
        for j in 0..k {
            self.out.covered[j] = direct || (0..n_aris).any(|i| self.out.gains[i * k + j] > p.kappa_min);
        }
        self.realized = true;
        Ok(())
    }

    /// Combines the last realized channels with the phase shifts into V (27).
    ///
    /// `phases_rad` holds N̄ phases per ARIS, ARIS by ARIS (index `i·N̄ + n̄`); sub-surface n̄
    /// covers elements `n̄·Ñ .. (n̄+1)·Ñ`, so Θ_i = diag(θ_i ⊗ 1_Ñ).
    pub fn cascade(&mut self, model: &ChannelModel, phases_rad: &[f64]) -> Result<&CascadedChannel, ChannelError> {
        if !self.realized {
            return Err(ChannelError::NotRealized);
        }
        let p = &model.params;
        let (n, m, n_sub) = (p.n_elements, p.m_antennas, p.n_subsurfaces());
        if self.a_r.len() != n || self.a_b.len() != m || self.theta.len() != n_sub {
            return Err(ChannelError::ModelMismatch);
        }
        let expected = self.i * n_sub;
        if phases_rad.len() != expected {
            return Err(ChannelError::LengthMismatch {
                field: "phases_rad",
                found: phases_rad.len(),
                expected,
            });
        }
        for &ph in phases_rad {
            check_finite("phases_rad", ph)?;
        }
        let k = self.k;
        let v = &mut self.out.v;
        v.copy_from(&self.direct);
        for i in 0..self.i {
            for (t, &ph) in self.theta.iter_mut().zip(&phases_rad[i * n_sub..(i + 1) * n_sub]) {
                *t = C::from_polar(1.0, ph);
            }
            let b = &self.b[i];
            for j in 0..k {
                let gain = self.out.gains[i * k + j];
                if gain == 0.0 {
                    continue; // behind the surface: this ARIS adds nothing for user j (26)
                }
                // v_k += g_k Σ_s θ_s B_k[s, :]  (27)
                self.acc.fill(C::default());
                for (theta, row) in self
                    .theta
                    .iter()
                    .zip(b[j * n_sub * m..(j + 1) * n_sub * m].chunks_exact(m))
                {
                    let t = theta * gain;
                    for (a, bb) in self.acc.iter_mut().zip(row) {
                        *a += t * bb;
                    }
                }
                for (c, a) in self.acc.iter().enumerate() {
                    v[(j, c)] += a;
                }
            }
        }
        Ok(&self.out)
    }

    /// The terms of V (27) one sub-surface at a time, for a search that changes one phase at
    /// a time: `V = direct + Σ_q θ_q U_q`, where q = i·N̄ + s runs over the sub-surfaces ARIS
    /// by ARIS (the order of [`cascade`](Self::cascade)'s phases) and `U_q ∈ C^{K×M}` has row
    /// k = g_{i,k} B_{i,k}[s, :] (zero where the gain is 0). Fills `out` with I·N̄ blocks of
    /// K×M, each row-major (entry (q, k, m) at (q·K + k)·M + m); the direct links are
    /// [`direct`](Self::direct). Allocates only when `out` is too short.
    pub fn subsurface_terms(&self, model: &ChannelModel, out: &mut Vec<C>) -> Result<(), ChannelError> {
        if !self.realized {
            return Err(ChannelError::NotRealized);
        }
        let p = &model.params;
        let (m, n_sub) = (p.m_antennas, p.n_subsurfaces());
        if self.a_b.len() != m || self.theta.len() != n_sub {
            return Err(ChannelError::ModelMismatch);
        }
        let k = self.k;
        out.resize(self.i * n_sub * k * m, C::default());
        for i in 0..self.i {
            for j in 0..k {
                let gain = self.out.gains[i * k + j];
                for s in 0..n_sub {
                    let q = i * n_sub + s;
                    let row = &mut out[(q * k + j) * m..(q * k + j + 1) * m];
                    if gain == 0.0 {
                        row.fill(C::default()); // behind the surface (26); B was not computed
                        continue;
                    }
                    let b = &self.b[i][(j * n_sub + s) * m..(j * n_sub + s + 1) * m];
                    for (o, bb) in row.iter_mut().zip(b) {
                        *o = bb * gain;
                    }
                }
            }
        }
        Ok(())
    }

    /// [`realize`](Self::realize) then [`cascade`](Self::cascade).
    pub fn draw<R: Rng + ?Sized>(
        &mut self,
        model: &ChannelModel,
        aris: &[ArisPose],
        users_m: &[Vec3],
        phases_rad: &[f64],
        mount: RisMount,
        rng: &mut R,
    ) -> Result<&CascadedChannel, ChannelError> {
        self.realize(model, aris, users_m, mount, rng)?;
        self.cascade(model, phases_rad)
    }

    /// The last result.
    pub fn channel(&self) -> &CascadedChannel {
        &self.out
    }

    /// G_i ∈ C^{N×M} of ARIS `i` from the last draw (22), as a new matrix (for inspection;
    /// the workspace stores it row-major).
    pub fn bs_ris(&self, i: usize) -> Option<DMatrix<C>> {
        let m = self.a_b.len();
        let n = self.a_r.len();
        (self.realized && i < self.g.len()).then(|| DMatrix::from_fn(n, m, |r, c| self.g[i][r * m + c]))
    }

    /// The RIS-user channels of ARIS `i` from the last draw, N×K, column k = h_{i,k} (23).
    pub fn ris_gu(&self, i: usize) -> Option<&DMatrix<C>> {
        self.h.get(i).filter(|_| self.realized)
    }

    /// The direct links from the last draw, K×M, row k = h_BS,kᴴ (zero when blocked).
    pub fn direct(&self) -> &DMatrix<C> {
        &self.direct
    }
}

/// Draws one slot's cascaded channel and returns it (allocating). See [`ChannelWorkspace`].
pub fn cascaded_channel<R: Rng + ?Sized>(
    model: &ChannelModel,
    aris: &[ArisPose],
    users_m: &[Vec3],
    phases_rad: &[f64],
    mount: RisMount,
    rng: &mut R,
) -> Result<CascadedChannel, ChannelError> {
    let mut ws = ChannelWorkspace::new(model, users_m.len(), aris.len());
    ws.draw(model, aris, users_m, phases_rad, mount, rng)?;
    Ok(ws.out)
}

/// Fills `out` with i.i.d. CN(0, 1) samples (real and imaginary parts N(0, 1/2)).
pub fn fill_complex_normal<R: Rng + ?Sized>(rng: &mut R, out: &mut [C]) {
    let zig = ziggurat();
    for o in out {
        *o = complex_normal(zig, rng);
    }
}

#[inline(always)]
fn complex_normal<R: Rng + ?Sized>(t: &Ziggurat, rng: &mut R) -> C {
    let re = t.sample(rng);
    let im = t.sample(rng);
    C::new(re * FRAC_1_SQRT_2, im * FRAC_1_SQRT_2)
}
