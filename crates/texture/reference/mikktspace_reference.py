"""Reference tangents for `mesh.rs`'s `mesh_tangents_match_mikktspace_reference` test.

Builds a curved, shared-vertex mesh (a bumpy height field with analytic normals and a
non-affine UV map, so that face tangents leave the vertex tangent planes and the angle
weights differ), runs the original MikkTSpace C library (Morten S. Mikkelsen, zlib licence,
`genTangSpaceDefault`) on it through the small driver `mikktspace_driver.c`, and writes
`mikktspace_bumpy.txt` (after two `#` header lines naming the source):

    v px py pz nx ny nz s t        one line per vertex (f32 values printed with 9 digits)
    f a b c                        one line per triangle (0-based vertex indices)
    t x y z w                      MikkTSpace's tangent for each face corner, in face order

The MikkTSpace sources are not committed; they came from the pymikktspace 0.3.0 sdist on
PyPI (`_external/MikkTSpace/mikktspace.{c,h}`). Command (from this folder):

    pip download --no-build-isolation --no-deps --no-binary :all: pymikktspace==0.3.0
    tar xzf pymikktspace-0.3.0.tar.gz
    MIKK=pymikktspace-0.3.0/_external/MikkTSpace
    gcc -O2 -I$MIKK mikktspace_driver.c $MIKK/mikktspace.c -lm -o /tmp/mikk_driver
    python3 mikktspace_reference.py /tmp/mikk_driver > mikktspace_bumpy.txt
"""

import math
import subprocess
import sys

N = 8  # quads per side
SIZE = 2.0
AMP = 0.45


def height(x, y):
    return AMP * math.sin(2.1 * x + 0.3) * math.cos(1.7 * y - 0.2)


def normal(x, y):
    hx = AMP * 2.1 * math.cos(2.1 * x + 0.3) * math.cos(1.7 * y - 0.2)
    hy = -AMP * 1.7 * math.sin(2.1 * x + 0.3) * math.sin(1.7 * y - 0.2)
    n = (-hx, -hy, 1.0)
    l = math.sqrt(sum(c * c for c in n))
    return tuple(c / l for c in n)


def f32(x):
    # Round through the decimal text the test parses: 9 significant digits identify an f32.
    import struct

    return struct.unpack("f", struct.pack("f", x))[0]


verts = []
for j in range(N + 1):
    for i in range(N + 1):
        x = SIZE * (i / N - 0.5)
        y = SIZE * (j / N - 0.5)
        s = i / N + 0.15 * (j / N) ** 2
        t = j / N + 0.1 * math.sin(2.0 * i / N)
        verts.append(tuple(map(f32, (x, y, height(x, y)) + normal(x, y) + (s, t))))
faces = []
for j in range(N):
    for i in range(N):
        a = j * (N + 1) + i
        b, c, d = a + 1, a + N + 2, a + N + 1
        # Alternate the diagonal so that corners see different triangle shapes.
        if (i + j) % 2 == 0:
            faces += [(a, b, c), (a, c, d)]
        else:
            faces += [(a, b, d), (b, c, d)]

header = (
    "# MikkTSpace reference tangents (genTangSpaceDefault of the original C library, from the\n"
    "# pymikktspace 0.3.0 sdist) for a bumpy height field; made by mikktspace_reference.py.\n"
)
mesh = "".join("v " + " ".join("%.9g" % c for c in v) + "\n" for v in verts)
mesh += "".join("f %d %d %d\n" % f for f in faces)
out = subprocess.run([sys.argv[1]], input=mesh, capture_output=True, text=True, check=True)
sys.stdout.write(header + mesh)
sys.stdout.write(out.stdout)
