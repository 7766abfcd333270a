"""A straightforward numpy model of one slot (N = 40, M = K = 8), for a speed comparison.

Same physics as the Rust hot path: Z-Y-X rotation, incidence cosines (21), Lambertian gain (26),
Rician G and h_k (22, 23) with ULA/UPA LoS parts, V (27), zero forcing (32) and exact
water-filling (33, 34). Run: python3 xtask/reference/numpy_slot.py  (needs numpy)
"""
import time
import numpy as np

M, N, NT, K = 8, 40, 10, 8
NS = N // NT
RHO0, KR, Z, DM, SIGMA2, PMAX = 1e-3, 10.0, 1.0, 4.0, 1e-12, 20.0
BS = np.array([100.0, 100.0, 10.0])
rng = np.random.default_rng(2019)
USERS = np.c_[rng.uniform(0, 150, (K, 2)), np.zeros(K)]


def rot(r, p, y):
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return rz @ ry @ rx


def upa(u):
    r, c = np.divmod(np.arange(N), NT)
    return np.exp(1j * np.pi * (c * u[0] + r * u[1]))


def slot(q, att, phases):
    R = rot(*att)
    normal = R @ np.array([0.0, 0.0, -1.0])
    d_b = np.linalg.norm(q - BS)
    e_b = (q - BS) / d_b
    cos_b = -normal @ e_b
    a_b = np.exp(1j * np.pi * np.arange(M) * e_b[0])
    g_los = np.outer(upa(R.T @ -e_b), a_b.conj())
    g_nlos = (rng.standard_normal((N, M)) + 1j * rng.standard_normal((N, M))) / np.sqrt(2)
    G = np.sqrt(RHO0 / d_b**2) * (np.sqrt(KR / (1 + KR)) * g_los + np.sqrt(1 / (1 + KR)) * g_nlos)
    theta = np.repeat(np.exp(1j * phases), NT)
    V = np.zeros((K, M), complex)
    covered = np.zeros(K, bool)
    for k in range(K):
        d_k = np.linalg.norm(q - USERS[k])
        e_k = (q - USERS[k]) / d_k
        cos_k = -normal @ e_k
        gain = DM**2 * abs(cos_b * cos_k) ** Z if cos_b > 0 and cos_k > 0 else 0.0
        h_nlos = (rng.standard_normal(N) + 1j * rng.standard_normal(N)) / np.sqrt(2)
        h = np.sqrt(RHO0 / d_k**2) * (np.sqrt(KR / (1 + KR)) * upa(R.T @ -e_k) + np.sqrt(1 / (1 + KR)) * h_nlos)
        V[k] = gain * (h.conj() * theta) @ G
        covered[k] = gain > 1e-4
    Vc = V[covered]
    inv = np.linalg.inv(Vc @ Vc.conj().T)
    nu = np.real(np.diag(inv))
    floors = np.sort(nu * SIGMA2)
    for c in range(1, len(floors) + 1):
        level = (PMAX + floors[:c].sum()) / c
        if c == len(floors) or level <= floors[c]:
            break
    q_pow = np.maximum(level - nu * SIGMA2, 0)
    W = Vc.conj().T @ inv @ np.diag(np.sqrt(q_pow / nu))
    return np.log2(1 + q_pow / nu / SIGMA2).sum(), W


q = np.array([60.0, 70.0, 100.0])
att = (0.1, -0.15, 0.8)
ph = np.array([0.0, 1.0, 2.0, 3.0])
for _ in range(200):
    slot(q, att, ph)
times = []
for _ in range(15):
    t = time.perf_counter()
    for _ in range(200):
        slot(q, att, ph)
    times.append((time.perf_counter() - t) / 200)
print(f"numpy slot (N=40, M=K=8): median {np.median(times) * 1e6:.0f} us over 15 x 200 slots")
