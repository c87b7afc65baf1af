"""Writes the 8-bit sRGB decode table of crates/texture/src/texel.rs (SRGB8_TO_LINEAR).

Entry b is the IEC 61966-2-1 EOTF of b/255 evaluated in f64 and rounded once to f32, as
bit patterns. The Rust test `texel_srgb8_table_is_f64_eotf_rounded` recomputes every entry
with infographe_color::rgb::srgb_decode and compares the bits, so this script is only the
generator, not the reference. Run: python3 srgb8_table.py > table.txt
"""
import struct

def eotf(e):
    return e / 12.92 if e <= 0.04045 else ((e + 0.055) / 1.055) ** 2.4

bits = [struct.unpack("<I", struct.pack("<f", eotf(b / 255.0)))[0] for b in range(256)]
for k in range(0, 256, 8):
    print("    " + " ".join(f"0x{x:08x}," for x in bits[k:k + 8]))
