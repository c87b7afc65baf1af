"""Directional albedo of the GGX conductor with F0 = 1 (single scattering), by quadrature.

Reference for `bsdf::tests::microfacet_energy_loss_vs_roughness`; run with
`python3 crates/lighting/reference/ggx_albedo.py` (numpy). Midpoint rule on 1500 x 3000 cells
in (cos theta_i, phi) of the upper hemisphere (6000 x 12000 for the peaked alpha = 0.05 lobe);
refining the grid by 2 changes every value by < 3e-4 (measured), the rule being second order.
The formulas are written from the literature, not from the Rust code: isotropic GGX
D = a^2 / (pi cos^4 (a^2 + tan^2)^2), Smith Lambda = (sqrt(1 + a^2 tan^2) - 1) / 2 and the
height-correlated G = 1 / (1 + Lambda_o + Lambda_i).
"""
import numpy as np


def lam(a, ct):
    t2 = (1 - ct * ct) / (ct * ct)
    return (np.sqrt(1 + a * a * t2) - 1) / 2


def ggx_d(a, cm):
    t2 = (1 - cm * cm) / (cm * cm)
    return a * a / (np.pi * cm**4 * (a * a + t2) ** 2)


def albedo(a, theta_deg, n=1500):
    th = np.radians(theta_deg)
    wo = np.array([np.sin(th), 0.0, np.cos(th)])
    z = (np.arange(n) + 0.5) / n
    ph = (np.arange(2 * n) + 0.5) / (2 * n) * 2 * np.pi
    zz, pp = np.meshgrid(z, ph)
    s = np.sqrt(1 - zz * zz)
    wi = np.stack([s * np.cos(pp), s * np.sin(pp), zz], -1)
    h = wi + wo
    h /= np.linalg.norm(h, axis=-1, keepdims=True)
    g = 1 / (1 + lam(a, wo[2]) + lam(a, zz))
    f = ggx_d(a, h[..., 2]) * g / (4 * wo[2] * zz)
    return (f * zz).sum() * (1 / n) * (2 * np.pi / (2 * n))


if __name__ == "__main__":
    for a in [0.05, 0.3, 0.6, 1.0]:
        n = 6000 if a < 0.1 else 1500
        print(a, [round(albedo(a, t, n), 4) for t in [0, 60, 80]])
