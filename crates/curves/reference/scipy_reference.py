#!/usr/bin/env python3
"""Reference values for infographe-curves from scipy.interpolate.

Run from this directory:  python3 scipy_reference.py > scipy_reference.txt
(produced with scipy 1.17.1, numpy 2.x, Python 3.11). The Rust tests embed the output with
include_str! and assert agreement to 1e-12; they never run Python.

Format, one record a line, floats in repr (shortest round-trip) form:
  data <set> <field> v0 v1 ...         input data sets
  eval <case> x y dy                   value and first derivative at x
"""
import numpy as np
import scipy
from scipy.interpolate import (BarycentricInterpolator, CubicHermiteSpline,
                               CubicSpline, PchipInterpolator)

def f(v):
    return repr(float(v))

def emit_data(name, field, values):
    print("data", name, field, " ".join(f(v) for v in values))

def emit_eval(case, xs, interp, deriv=None):
    for x in xs:
        y = interp(x)
        dy = deriv(x) if deriv is not None else float("nan")
        print("eval", case, f(x), f(y), f(dy))

print(f"# scipy {scipy.__version__}, numpy {np.__version__}")

# Set A: non-uniform, non-monotone data.
ax = np.array([0.0, 0.3, 0.7, 1.2, 1.5, 2.1, 2.6, 3.0, 3.8])
ay = np.sin(2.0 * ax) + 0.3 * ax**2
ad = 2.0 * np.cos(2.0 * ax) + 0.6 * ax
emit_data("A", "x", ax); emit_data("A", "y", ay); emit_data("A", "dydx", ad)
# Evaluation points: the nodes' interior, the nodes themselves and a little extrapolation.
aq = np.concatenate([np.linspace(-0.25, 4.05, 44), ax])

s = CubicSpline(ax, ay, bc_type="natural")
emit_eval("natural_A", aq, s, s.derivative())
s = CubicSpline(ax, ay, bc_type="clamped")   # scipy's 'clamped' is zero end slopes
emit_eval("clamped0_A", aq, s, s.derivative())
s = CubicSpline(ax, ay, bc_type=((1, 0.5), (1, -1.25)))
emit_eval("clamped_A", aq, s, s.derivative())
s = CubicHermiteSpline(ax, ay, ad)
emit_eval("hermite_A", aq, s, s.derivative())
s = PchipInterpolator(ax, ay)
emit_eval("pchip_A", aq, s, s.derivative())
b = BarycentricInterpolator(ax, ay)
emit_eval("barycentric_A", np.linspace(0.0, 3.8, 39), b)

# Set B: monotone data with a flat run and uneven steps (exercises PCHIP's zero slopes).
bx = np.array([0.0, 1.0, 1.5, 3.0, 4.0, 4.2, 6.0, 7.0])
by = np.array([0.0, 0.1, 0.1, 2.0, 2.5, 4.0, 4.1, 8.0])
emit_data("B", "x", bx); emit_data("B", "y", by)
bq = np.concatenate([np.linspace(-0.5, 7.5, 41), bx])
s = PchipInterpolator(bx, by)
emit_eval("pchip_B", bq, s, s.derivative())

# Set C: Runge's function at 21 Chebyshev points of the second kind on [-1, 1].
n = 20
cx = np.sin(np.pi * (2.0 * np.arange(n + 1) - n) / (2.0 * n))
cx[0], cx[-1] = -1.0, 1.0
cy = 1.0 / (1.0 + 25.0 * cx**2)
emit_data("C", "x", cx); emit_data("C", "y", cy)
b = BarycentricInterpolator(cx, cy)
emit_eval("barycentric_C", np.linspace(-0.99, 0.99, 45), b)
