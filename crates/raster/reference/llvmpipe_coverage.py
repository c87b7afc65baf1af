"""Coverage masks of Mesa llvmpipe for fill-rule edge cases, the reference of
`crates/raster/tests/llvmpipe_coverage.rs`.

Usage: PYOPENGL_PLATFORM=osmesa python3 llvmpipe_coverage.py
Needs `apt-get install libosmesa6` and `pip install PyOpenGL numpy`. Produced with Mesa
22.3.6 (llvmpipe, LLVM 15) on Debian 12. Writes `llvmpipe_coverage.bin` next to this file.

Every triangle is drawn alone into a cleared 32×32 RGBA8 framebuffer (no depth, no blending,
no culling, no multisampling) and read back with glReadPixels, whose row 0 is the *bottom*
row. The vertices sit on dyadic window positions (integers, ½, ¼, 1/256 of a pixel, so
exactly representable and exactly snapped by an 8-sub-pixel-bit rasterizer) and are given in
NDC `x_n = 2·x_w/32 − 1`, exact in f32, so that the viewport transform is exact in any
implementation and only the fill rule decides the pixels whose centres lie on an edge.

File layout, little-endian: b"IGLPCOV1", u32 width, u32 height, u32 count; then `count`
triangles of three (x_n, y_n) f32 pairs; then `count` masks of width·height bits, rows
bottom-up, bit `x % 8` of byte `(row·width + x) / 8`.
"""
import os
import struct

os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")
import numpy as np
from OpenGL import GL, arrays
from OpenGL import osmesa

W = H = 32

ctx = osmesa.OSMesaCreateContextExt(osmesa.OSMESA_RGBA, 0, 0, 0, None)
buf = arrays.GLubyteArray.zeros((H, W, 4))
assert osmesa.OSMesaMakeCurrent(ctx, buf, GL.GL_UNSIGNED_BYTE, W, H)
renderer = GL.glGetString(GL.GL_RENDERER).decode()
assert "llvmpipe" in renderer, renderer

VS = """#version 130
in vec2 pos; void main() { gl_Position = vec4(pos, 0.0, 1.0); }"""
FS = """#version 130
out vec4 color; void main() { color = vec4(1.0); }"""
prog = GL.glCreateProgram()
for kind, src in ((GL.GL_VERTEX_SHADER, VS), (GL.GL_FRAGMENT_SHADER, FS)):
    s = GL.glCreateShader(kind)
    GL.glShaderSource(s, src)
    GL.glCompileShader(s)
    assert GL.glGetShaderiv(s, GL.GL_COMPILE_STATUS), GL.glGetShaderInfoLog(s)
    GL.glAttachShader(prog, s)
GL.glBindAttribLocation(prog, 0, "pos")
GL.glLinkProgram(prog)
GL.glUseProgram(prog)
GL.glViewport(0, 0, W, H)
GL.glDisable(GL.GL_DEPTH_TEST)
GL.glDisable(GL.GL_CULL_FACE)
vbo = GL.glGenBuffers(1)
GL.glBindBuffer(GL.GL_ARRAY_BUFFER, vbo)
GL.glVertexAttribPointer(0, 2, GL.GL_FLOAT, GL.GL_FALSE, 0, None)
GL.glEnableVertexAttribArray(0)

rng = np.random.default_rng(7)
tris = []  # window coordinates, y up (GL window space)


def add(*v):
    tris.append(np.array(v, np.float64).reshape(3, 2))


# 1. Axis-aligned right triangles and split quads with edges exactly through pixel centres
#    (k + 1/2) and along pixel edges (integers): horizontal/vertical ties, both windings.
for (x0, y0, x1, y1) in [(4.5, 4.5, 12.5, 12.5), (4, 4, 12, 12), (3.5, 8, 20.5, 9), (10, 2.5, 11, 29.5),
                         (0.5, 0.5, 31.5, 31.5), (7.5, 7.5, 8.5, 8.5)]:
    for a, b, c, d in [((x0, y0), (x1, y0), (x1, y1), (x0, y1))]:
        add(a, b, c)  # counter-clockwise
        add(a, c, d)
        add(a, c, b)  # clockwise
        add(a, d, c)
        add(b, c, d)
        add(b, d, a)
# 2. Fans around a centre pixel's centre, spokes through other centres (diagonal ties).
for cx, cy in [(16.5, 16.5), (15.5, 10.5)]:
    ring = [(cx + 6, cy), (cx + 6, cy + 6), (cx, cy + 6), (cx - 6, cy + 6), (cx - 6, cy), (cx - 6, cy - 6),
            (cx, cy - 6), (cx + 6, cy - 6)]
    for k in range(8):
        add((cx, cy), ring[k], ring[(k + 1) % 8])
        add((cx, cy), ring[(k + 1) % 8], ring[k])
# 3. Random triangles on ½, ¼ and 1/256 pixel grids (the last: ties are rare, snapping exact),
#    inside the window. With vertices in [−4, 36] an earlier run differed from the rule on 10
#    of 180 triangles, always at centres on an edge that crosses the window border: llvmpipe
#    evidently does not resolve those ties by the rule (our guess: it moves such edges, e.g.
#    by clipping, with rounding), so they are not a test of the fill convention.
for grid in (2, 4, 256):
    for _ in range(60):
        add(*(rng.integers(0, 32 * grid + 1, size=(3, 2)) / grid))
# 4. Thin slivers and tiny triangles around centres (sub-pixel sizes on the 1/256 grid).
for _ in range(40):
    c = rng.integers(2, 30, size=2) + 0.5
    d = rng.integers(-192, 193, size=(3, 2)) / 256
    add(*(c + d))
for _ in range(20):
    y = rng.integers(4, 28) + 0.5
    x0, x1 = sorted(rng.integers(0, 33, size=2))
    add((x0, y), (x1 + 1, y), (x1 + 1, y + rng.integers(1, 257) / 256))

masks = []
for t in tris:
    ndc = (2.0 * t / np.array([W, H]) - 1.0).astype(np.float32)
    assert np.all(((ndc.astype(np.float64) + 1.0) * np.array([W, H]) / 2.0) == t), t
    GL.glBufferData(GL.GL_ARRAY_BUFFER, ndc.nbytes, ndc, GL.GL_STATIC_DRAW)
    GL.glClearColor(0, 0, 0, 0)
    GL.glClear(GL.GL_COLOR_BUFFER_BIT)
    GL.glDrawArrays(GL.GL_TRIANGLES, 0, 3)
    GL.glFinish()
    px = GL.glReadPixels(0, 0, W, H, GL.GL_RED, GL.GL_UNSIGNED_BYTE)
    img = np.frombuffer(px, np.uint8).reshape(H, W)
    assert set(np.unique(img)) <= {0, 255}
    masks.append(np.packbits(img.reshape(-1) == 255, bitorder="little"))

out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "llvmpipe_coverage.bin")
with open(out, "wb") as f:
    f.write(b"IGLPCOV1" + struct.pack("<III", W, H, len(tris)))
    for t in tris:
        f.write((2.0 * t / np.array([W, H]) - 1.0).astype("<f4").tobytes())
    for m in masks:
        f.write(m.tobytes())
covered = sum(int(np.unpackbits(m).sum()) for m in masks)
print(f"{renderer}: {len(tris)} triangles, {covered} covered pixels -> {out}")
