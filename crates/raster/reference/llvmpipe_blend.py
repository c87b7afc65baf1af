"""Mesa llvmpipe's "over" blending into an RGBA8 framebuffer, the reference of
`crates/raster/tests/llvmpipe_blend.rs`.

Usage: PYOPENGL_PLATFORM=osmesa python3 llvmpipe_blend.py
Needs `apt-get install libosmesa6` and `pip install PyOpenGL numpy`. Produced with Mesa
22.3.6 (llvmpipe, LLVM 15) on Debian 12. Writes `llvmpipe_blend.bin` next to this file.

A 64×64 RGBA8 framebuffer is filled with random destination bytes D (glDrawPixels), then a
full-screen quad is drawn whose fragment shader outputs random source bytes S exactly
(texelFetch of an RGBA8 texture: the values b/255 of the codes), blended with
glBlendFuncSeparate(SRC_ALPHA, ONE_MINUS_SRC_ALPHA, ONE, ZERO) (the course's over operator:
colour S·α + D·(1 − α), alpha S.α) and read back (glReadPixels). A second pass uses
glBlendFunc(SRC_ALPHA, ONE_MINUS_SRC_ALPHA) (alpha blended like the colour, what the speed
bench draws). Half the source alphas are drawn from {0, 1, 2, 127, 128, 253, 254, 255}.

File layout: b"IGLPBLD1", u32 width, u32 height; then S, D, R_over, R_func, each
width·height·4 bytes in glReadPixels order (rows bottom-up, RGBA).
"""
import os
import struct

os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")
import numpy as np
from OpenGL import GL, arrays
from OpenGL import osmesa

W = H = 64

ctx = osmesa.OSMesaCreateContextExt(osmesa.OSMESA_RGBA, 0, 0, 0, None)
buf = arrays.GLubyteArray.zeros((H, W, 4))
assert osmesa.OSMesaMakeCurrent(ctx, buf, GL.GL_UNSIGNED_BYTE, W, H)
renderer = GL.glGetString(GL.GL_RENDERER).decode()
assert "llvmpipe" in renderer, renderer

VS = """#version 130
in vec2 pos; void main() { gl_Position = vec4(pos, 0.0, 1.0); }"""
FS = """#version 130
uniform sampler2D s; out vec4 color;
void main() { color = texelFetch(s, ivec2(gl_FragCoord.xy), 0); }"""
prog = GL.glCreateProgram()
for kind, src in ((GL.GL_VERTEX_SHADER, VS), (GL.GL_FRAGMENT_SHADER, FS)):
    sh = GL.glCreateShader(kind)
    GL.glShaderSource(sh, src)
    GL.glCompileShader(sh)
    assert GL.glGetShaderiv(sh, GL.GL_COMPILE_STATUS), GL.glGetShaderInfoLog(sh)
    GL.glAttachShader(prog, sh)
GL.glBindAttribLocation(prog, 0, "pos")
GL.glLinkProgram(prog)
GL.glUseProgram(prog)
GL.glViewport(0, 0, W, H)
GL.glDisable(GL.GL_DEPTH_TEST)

rng = np.random.default_rng(11)
src = rng.integers(0, 256, (H, W, 4), dtype=np.uint8)
special = np.array([0, 1, 2, 127, 128, 253, 254, 255], dtype=np.uint8)
pick = rng.random((H, W)) < 0.5
src[..., 3] = np.where(pick, special[rng.integers(0, 8, (H, W))], src[..., 3])
dst = rng.integers(0, 256, (H, W, 4), dtype=np.uint8)

tex = GL.glGenTextures(1)
GL.glBindTexture(GL.GL_TEXTURE_2D, tex)
GL.glPixelStorei(GL.GL_UNPACK_ALIGNMENT, 1)
GL.glTexImage2D(GL.GL_TEXTURE_2D, 0, GL.GL_RGBA8, W, H, 0, GL.GL_RGBA, GL.GL_UNSIGNED_BYTE, src)
GL.glTexParameteri(GL.GL_TEXTURE_2D, GL.GL_TEXTURE_MIN_FILTER, GL.GL_NEAREST)
GL.glTexParameteri(GL.GL_TEXTURE_2D, GL.GL_TEXTURE_MAG_FILTER, GL.GL_NEAREST)
GL.glUniform1i(GL.glGetUniformLocation(prog, "s"), 0)

quad = np.array([(-1, -1), (1, -1), (1, 1), (-1, -1), (1, 1), (-1, 1)], np.float32)
vbo = GL.glGenBuffers(1)
GL.glBindBuffer(GL.GL_ARRAY_BUFFER, vbo)
GL.glBufferData(GL.GL_ARRAY_BUFFER, quad.nbytes, quad, GL.GL_STATIC_DRAW)
GL.glVertexAttribPointer(0, 2, GL.GL_FLOAT, GL.GL_FALSE, 0, None)
GL.glEnableVertexAttribArray(0)


def blended(separate):
    """Fills the framebuffer with `dst`, draws the quad with blending, reads it back."""
    GL.glDisable(GL.GL_BLEND)
    GL.glUseProgram(0)
    GL.glWindowPos2i(0, 0)
    GL.glDrawPixels(W, H, GL.GL_RGBA, GL.GL_UNSIGNED_BYTE, dst)
    back = np.frombuffer(GL.glReadPixels(0, 0, W, H, GL.GL_RGBA, GL.GL_UNSIGNED_BYTE), np.uint8)
    assert (back.reshape(H, W, 4) == dst).all(), "glDrawPixels did not store the bytes"
    GL.glUseProgram(prog)
    GL.glEnable(GL.GL_BLEND)
    if separate:
        GL.glBlendFuncSeparate(GL.GL_SRC_ALPHA, GL.GL_ONE_MINUS_SRC_ALPHA, GL.GL_ONE, GL.GL_ZERO)
    else:
        GL.glBlendFunc(GL.GL_SRC_ALPHA, GL.GL_ONE_MINUS_SRC_ALPHA)
    GL.glDrawArrays(GL.GL_TRIANGLES, 0, 6)
    GL.glFinish()
    out = GL.glReadPixels(0, 0, W, H, GL.GL_RGBA, GL.GL_UNSIGNED_BYTE)
    return np.frombuffer(out, np.uint8).reshape(H, W, 4)


r_over = blended(True)
r_func = blended(False)
path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "llvmpipe_blend.bin")
with open(path, "wb") as f:
    f.write(b"IGLPBLD1" + struct.pack("<II", W, H))
    for a in (src, dst, r_over, r_func):
        f.write(a.tobytes())
print(renderer, "->", path)
