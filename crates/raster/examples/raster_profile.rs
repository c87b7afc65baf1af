//! A profiling driver (run under `perf`): renders the bench's fill and small-triangle
//! workloads once each and reports wall times on stderr.

use glam::Vec4;
use infographe_raster::*;

fn main() {
    let (w, h) = (1920u32, 1080u32);
    let which = std::env::args().nth(1).unwrap_or_default();
    let vs = VertexFn::new(&[], |p: &Vec4, _: &mut [f32]| *p);
    let fs = FragmentFn::new(|_| Some(Vec4::new(0.2, 0.5, 0.8, 0.5)));
    let mut target = RenderTarget::new(w, h, DepthFormat::Unorm24).unwrap();
    let mut tris = Vec::new();
    if which == "small" {
        let mut s = 1u64;
        let mut f = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 40) as f32 / (1u64 << 24) as f32
        };
        for _ in 0..1_000_000 {
            let (cx, cy, z) = (f() * w as f32, f() * h as f32, 2.0 * f() - 1.0);
            for (dx, dy) in [(0.0, 0.0), (4.5, 0.0), (0.0, 4.5)] {
                let (x, y) = (cx + dx, cy + dy);
                tris.push(Vec4::new(
                    2.0 * x / w as f32 - 1.0,
                    1.0 - 2.0 * y / h as f32,
                    z,
                    1.0,
                ));
            }
        }
    } else {
        for k in 0..50 {
            let z = 0.9 - 1.8 * k as f32 / 50.0;
            for (x, y) in [
                (-1.0, -1.0),
                (1.0, -1.0),
                (1.0, 1.0),
                (-1.0, -1.0),
                (1.0, 1.0),
                (-1.0, 1.0),
            ] {
                tris.push(Vec4::new(x, y, z, 1.0));
            }
        }
    }
    let idx: Vec<u32> = (0..tris.len() as u32).collect();
    for _ in 0..3 {
        let t0 = std::time::Instant::now();
        target.clear_depth(1.0);
        let st = draw(
            &mut target,
            &PipelineState::default(),
            &vs,
            &fs,
            &tris,
            &idx,
        )
        .unwrap();
        eprintln!("{which}: {:?} {} fragments", t0.elapsed(), st.fragments);
    }
}
