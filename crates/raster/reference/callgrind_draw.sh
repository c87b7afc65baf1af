#!/bin/sh
# Instructions per pixel inside `infographe_raster::draw` under callgrind (deterministic, so
# usable on a shared machine), for one case of the profiling driver:
#   crates/raster/reference/callgrind_draw.sh fill|over 8|f32
# Draws 4 screen-sized triangles at 1920×1080 (4·1920·1080/2 pixels) into an RGBA8 (`8`) or
# f32 target. Needs valgrind. The numbers in README.md and benches/raster.rs come from here.
set -e
cd "$(dirname "$0")/../../.."
cargo build --release -q -p infographe-raster --example raster_profile
out=$(mktemp)
RASTER_PROFILE_SCREEN=4 RASTER_PROFILE_FORMAT="$2" valgrind --tool=callgrind \
  --callgrind-out-file="$out" target/release/examples/raster_profile "$1" 1 >/dev/null 2>&1
callgrind_annotate --inclusive=yes "$out" | grep -m1 "infographe_raster::pipeline::draw \[" |
  awk -v px=$((4 * 1920 * 1080 / 2)) '{ v = $1; gsub(",", "", v); printf "%.1f instructions per pixel\n", v / px }'
rm -f "$out"
