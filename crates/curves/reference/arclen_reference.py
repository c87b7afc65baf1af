"""Reference arc lengths for curves/src/param.rs tests, by mpmath at 40 significant digits.

Run:  python3 arclen_reference.py > arclen_reference.txt   (mpmath 1.3.0)

Each line: name length. The integrand |C'(t)| is split at the speed minimum so that mpmath's
tanh-sinh quadrature sees smooth pieces; the printed value has 20 significant digits.
"""
import mpmath as mp

mp.mp.dps = 40


def bezier_speed(p):
    def speed(t):
        s = 1 - t
        d = [3 * (s * s * (p[1][k] - p[0][k]) + 2 * s * t * (p[2][k] - p[1][k]) + t * t * (p[3][k] - p[2][k])) for k in range(2)]
        return mp.sqrt(d[0] ** 2 + d[1] ** 2)
    return speed


def length(speed, t0, t1):
    # Split at the speed minimum (found on a fine grid, then refined) and at the ends.
    grid = [t0 + (t1 - t0) * mp.mpf(k) / 4000 for k in range(4001)]
    k = min(range(len(grid)), key=lambda i: speed(grid[i]))
    tmin = mp.findroot(lambda t: mp.diff(lambda u: speed(u) ** 2, t), grid[k]) if 0 < k < 4000 else grid[k]
    pts = [t0, tmin, t1] if t0 < tmin < t1 else [t0, t1]
    return mp.quad(speed, pts)


# Near-cusp cubic: with P2 = (0, 1) the curve has a cusp at t = 1/2; moving P2 by 0.02 leaves
# a speed minimum of ~0.015 near t = 0.5 (not a panel boundary).
near_cusp = [(0, 0), (1, 1), (mp.mpf("0.02"), 1), (1, 0)]
print("bezier_near_cusp", mp.nstr(length(bezier_speed(near_cusp), mp.mpf(0), mp.mpf(1)), 20))
# A sharper one: speed minimum ~1.5e-4.
sharp = [(0, 0), (1, 1), (mp.mpf("0.0002"), 1), (1, 0)]
print("bezier_sharp_cusp", mp.nstr(length(bezier_speed(sharp), mp.mpf(0), mp.mpf(1)), 20))
