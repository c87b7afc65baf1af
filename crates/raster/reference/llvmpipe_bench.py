"""Mesa llvmpipe (through OSMesa) on the raster bench's workloads, for a side-by-side run.

Usage: LP_NUM_THREADS=N PYOPENGL_PLATFORM=osmesa python3 llvmpipe_bench.py
Needs `apt-get install libosmesa6` and `pip install PyOpenGL numpy`. Prints one line per
workload: name, seconds per frame (best of 5), throughput. The geometry matches
benches/raster.rs (same counts and sizes; its own random numbers).
"""
import ctypes
import os
import sys
import time

os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")
import numpy as np
from OpenGL import GL, arrays
from OpenGL import osmesa

W, H = 1920, 1080

ctx = osmesa.OSMesaCreateContextExt(osmesa.OSMESA_RGBA, 24, 0, 0, None)
buf = arrays.GLubyteArray.zeros((H, W, 4))
assert osmesa.OSMesaMakeCurrent(ctx, buf, GL.GL_UNSIGNED_BYTE, W, H)
print("renderer:", GL.glGetString(GL.GL_RENDERER).decode(), GL.glGetString(GL.GL_VERSION).decode(), file=sys.stderr)

VS = """#version 130
in vec4 pos; in vec2 uv; out vec2 v_uv;
void main() { gl_Position = pos; v_uv = uv; }"""
FS_FLAT = """#version 130
out vec4 color; uniform vec4 c; void main() { color = c; }"""
FS_TEX = """#version 130
in vec2 v_uv; out vec4 color; uniform sampler2D t; void main() { color = texture(t, v_uv); }"""


def program(fs):
    p = GL.glCreateProgram()
    for kind, src in ((GL.GL_VERTEX_SHADER, VS), (GL.GL_FRAGMENT_SHADER, fs)):
        s = GL.glCreateShader(kind)
        GL.glShaderSource(s, src)
        GL.glCompileShader(s)
        if not GL.glGetShaderiv(s, GL.GL_COMPILE_STATUS):
            raise RuntimeError(GL.glGetShaderInfoLog(s))
        GL.glAttachShader(p, s)
    GL.glBindAttribLocation(p, 0, "pos")
    GL.glBindAttribLocation(p, 1, "uv")
    GL.glLinkProgram(p)
    return p


def upload(pos, uv=None):
    n = len(pos)
    if uv is None:
        uv = np.zeros((n, 2), np.float32)
    for loc, data, comps in ((0, pos, 4), (1, uv, 2)):
        b = GL.glGenBuffers(1)
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, b)
        GL.glBufferData(GL.GL_ARRAY_BUFFER, data.astype(np.float32).nbytes, data.astype(np.float32), GL.GL_STATIC_DRAW)
        GL.glVertexAttribPointer(loc, comps, GL.GL_FLOAT, GL.GL_FALSE, 0, None)
        GL.glEnableVertexAttribArray(loc)
    return n


def timed(n_vertices, reps=5):
    best = 1e9
    for _ in range(reps):
        GL.glClear(GL.GL_DEPTH_BUFFER_BIT)
        GL.glFinish()
        t0 = time.perf_counter()
        GL.glDrawArrays(GL.GL_TRIANGLES, 0, n_vertices)
        GL.glFinish()
        best = min(best, time.perf_counter() - t0)
    return best


rng = np.random.default_rng(1)
GL.glEnable(GL.GL_DEPTH_TEST)
GL.glDepthFunc(GL.GL_LESS)
flat = program(FS_FLAT)
GL.glUseProgram(flat)
GL.glUniform4f(GL.glGetUniformLocation(flat, "c"), 0.2, 0.5, 0.8, 0.5)

# 1M triangles of ~10 px (legs 4.5 px, random rotation), random depth.
m = 1_000_000
c = np.stack([rng.random(m) * W, rng.random(m) * H, 2 * rng.random(m) - 1], 1)
a = rng.random(m) * 2 * np.pi
pos = np.zeros((m, 3, 4), np.float32)
for k, (dx, dy) in enumerate([(0, 0), (4.5, 0), (0, 4.5)]):
    x = c[:, 0] + np.cos(a) * dx - np.sin(a) * dy
    y = c[:, 1] + np.sin(a) * dx + np.cos(a) * dy
    pos[:, k] = np.stack([2 * x / W - 1, 1 - 2 * y / H, c[:, 2], np.ones(m)], 1)
n = upload(pos.reshape(-1, 4))
t = timed(n)
print(f"small_tris {t:.4f} s {m / t / 1e6:.3f} Mtri/s")

# 100 screen-sized triangles (50 full-screen quads, far to near): every fragment passes.
quads = []
for k in range(50):
    z = 0.9 - 1.8 * k / 50
    quads += [(-1, -1, z, 1), (1, -1, z, 1), (1, 1, z, 1), (-1, -1, z, 1), (1, 1, z, 1), (-1, 1, z, 1)]
n = upload(np.array(quads, np.float32))
px = 100 * W * H / 2
t = timed(n)
print(f"fill_depth {t:.4f} s {px / t / 1e9:.3f} Gpx/s")
GL.glEnable(GL.GL_BLEND)
GL.glBlendFunc(GL.GL_SRC_ALPHA, GL.GL_ONE_MINUS_SRC_ALPHA)
GL.glDepthMask(GL.GL_FALSE)
t = timed(n)
print(f"fill_over {t:.4f} s {px / t / 1e9:.3f} Gpx/s")
GL.glDisable(GL.GL_BLEND)
GL.glDepthMask(GL.GL_TRUE)
GL.glDisable(GL.GL_DEPTH_TEST)

# Textured full-screen quad, 1024² checkerboard, trilinear, s ∈ [0, 2].
tex = GL.glGenTextures(1)
GL.glBindTexture(GL.GL_TEXTURE_2D, tex)
ij = np.indices((1024, 1024)).sum(0) // 32 % 2
img = np.where(ij[..., None] == 0, [230, 230, 230, 255], [25, 51, 76, 255]).astype(np.uint8)
GL.glTexImage2D(GL.GL_TEXTURE_2D, 0, GL.GL_RGBA8, 1024, 1024, 0, GL.GL_RGBA, GL.GL_UNSIGNED_BYTE, img)
GL.glGenerateMipmap(GL.GL_TEXTURE_2D)
GL.glTexParameteri(GL.GL_TEXTURE_2D, GL.GL_TEXTURE_MIN_FILTER, GL.GL_LINEAR_MIPMAP_LINEAR)
GL.glTexParameteri(GL.GL_TEXTURE_2D, GL.GL_TEXTURE_MAG_FILTER, GL.GL_LINEAR)
texp = program(FS_TEX)
GL.glUseProgram(texp)
q = np.array([(-1, -1, 0, 1), (1, -1, 0, 1), (1, 1, 0, 1), (-1, -1, 0, 1), (1, 1, 0, 1), (-1, 1, 0, 1)], np.float32)
uv = np.array([(0, 0), (2, 0), (2, 1), (0, 0), (2, 1), (0, 1)], np.float32)
n = upload(q, uv)
t = timed(n, reps=10)
print(f"textured_trilinear {t:.4f} s {W * H / t / 1e6:.1f} Mpx/s")
