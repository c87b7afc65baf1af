#!/bin/sh
# Runs Mesa llvmpipe (reference/llvmpipe_bench.py through OSMesa) and infographe-raster's
# criterion bench (benches/raster.rs) one after the other on the same machine, 1 and 2
# threads. Needs `apt-get install libosmesa6`, `pip install PyOpenGL numpy`.
set -e
cd "$(dirname "$0")"
for n in 1 2; do
  echo "== llvmpipe, LP_NUM_THREADS=$n"
  LP_NUM_THREADS=$n PYOPENGL_PLATFORM=osmesa python3 llvmpipe_bench.py
done
echo "== infographe-raster"
cd ../../.. && cargo bench --bench raster -- --warm-up-time 2 --measurement-time 6 2>&1 |
  grep -E "^[a-z0-9_]+/|thrpt:"
