//! A profiling driver (run it alone or under `perf`): renders the bench's fill, blend and
//! small-triangle workloads on one thread, for each colour format, and reports on stderr the
//! *CPU* time per frame read from `/proc/self/stat` (so that other jobs sharing the machine
//! inflate it much less than wall time).
//!
//! `cargo run --release -p infographe-raster --example raster_profile [fill|over|small|tex|all]`
//! (`tex`: the textured full-screen quad, RGBA8 and f32 texels, block / quad / pixel lookups).

use glam::Vec4;
use infographe_raster::*;

/// Process CPU time (user + system) in seconds, from `/proc/self/stat` (Linux; 0 elsewhere).
fn cpu_seconds() -> f64 {
    let Ok(s) = std::fs::read_to_string("/proc/self/stat") else {
        return 0.0;
    };
    // Fields after the parenthesised command name; utime and stime are fields 14 and 15.
    let rest = s.rsplit_once(')').map_or("", |(_, r)| r);
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11..13).map_or(0.0, |v| {
        v.iter().filter_map(|x| x.parse::<f64>().ok()).sum()
    });
    ticks / 100.0
}

#[path = "../workload.rs"]
mod workload;
use workload::{
    Lookup, Textured, checker_texture, depth_state, screen_triangles, small_triangles,
    textured_quad, textured_vs,
};

fn main() {
    let (w, h) = (1920u32, 1080u32);
    let which = std::env::args().nth(1).unwrap_or_else(|| "all".into());
    let frames: usize = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(4);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a one-thread pool");
    let vs = VertexFn::new(&[], |p: &Vec4, _: &mut [f32]| *p);
    // The benches' flat shader, or with `RASTER_PROFILE_SHADER=closure` the same colour from
    // a per-fragment closure (the pipeline then detects the uniform block itself).
    let colour = Vec4::new(0.2, 0.5, 0.8, 0.5);
    let closure = FragmentFn::new(move |_| Some(colour));
    let constant = ConstantColor(colour);
    let by_closure = std::env::var("RASTER_PROFILE_SHADER").is_ok_and(|s| s == "closure");
    let small = small_triangles(w, h);
    // `RASTER_PROFILE_SCREEN=n` draws n screen-sized triangles instead of 100 (smaller runs
    // under callgrind); `RASTER_PROFILE_FORMAT=8` or `=f32` keeps one colour format.
    let env = |k: &str| std::env::var(k).ok();
    let screen = screen_triangles(
        env("RASTER_PROFILE_SCREEN")
            .and_then(|s| s.parse().ok())
            .unwrap_or(100),
    );
    let only = env("RASTER_PROFILE_FORMAT");
    let cases: [(&str, &[Vec4], Option<BlendState>); 3] = [
        ("small", &small, None),
        ("fill", &screen, None),
        ("over", &screen, Some(BlendState::over())),
    ];
    for format in [ColorFormat::Rgba32F, ColorFormat::Rgba8Unorm] {
        match (only.as_deref(), format) {
            (Some("8"), ColorFormat::Rgba32F) | (Some("f32"), ColorFormat::Rgba8Unorm) => continue,
            _ => {}
        }
        let mut target =
            RenderTarget::with_format(w, h, DepthFormat::Unorm24, SamplePattern::Single, format)
                .expect("a 1080p target");
        for (name, tris, blend) in cases {
            if which != "all" && which != name {
                continue;
            }
            let idx: Vec<u32> = (0..tris.len() as u32).collect();
            let st = depth_state(blend);
            let (t0, c0) = (std::time::Instant::now(), cpu_seconds());
            let mut fragments = 0;
            for _ in 0..frames {
                pool.install(|| {
                    target.clear_depth(1.0);
                    let stats = if by_closure {
                        draw(&mut target, &st, &vs, &closure, tris, &idx)
                    } else {
                        draw(&mut target, &st, &vs, &constant, tris, &idx)
                    };
                    fragments = stats.expect("valid draw").fragments;
                });
            }
            let cpu = (cpu_seconds() - c0) / frames as f64;
            let wall = t0.elapsed().as_secs_f64() / frames as f64;
            eprintln!(
                "{name:5} {format:?}: {:.1} ms CPU, {:.1} ms wall per frame, {fragments} fragments",
                1e3 * cpu,
                1e3 * wall
            );
        }
    }
    if which == "all" || which == "tex" {
        let (quad, idx) = textured_quad();
        let tvs = textured_vs();
        // `RASTER_PROFILE_PRECISION=fixed8`: llvmpipe's 8-bit fixed-point filtering (RGBA8
        // texels only; f32 texels ignore it).
        let sampler = infographe_texture::Sampler::trilinear().with_precision(
            if env("RASTER_PROFILE_PRECISION").is_some_and(|p| p == "fixed8") {
                infographe_texture::FilterPrecision::Fixed8
            } else {
                infographe_texture::FilterPrecision::Exact
            },
        );
        let mut target = RenderTarget::with_format(
            w,
            h,
            DepthFormat::Unorm24,
            SamplePattern::Single,
            ColorFormat::Rgba8Unorm,
        )
        .expect("a 1080p target");
        let st = PipelineState {
            depth: None,
            ..PipelineState::default()
        };
        // `RASTER_PROFILE_LOOKUP=block` (or `quad`, `pixel`) keeps one lookup,
        // `RASTER_PROFILE_TEXELS=f32` (or `rgba8`) one texel storage.
        let (one, texels) = (env("RASTER_PROFILE_LOOKUP"), env("RASTER_PROFILE_TEXELS"));
        for rgba8 in [true, false] {
            if texels.as_deref().is_some_and(|t| (t == "rgba8") != rgba8) {
                continue;
            }
            let tex = checker_texture(rgba8);
            for lookup in [Lookup::Block, Lookup::Quad, Lookup::Pixel] {
                let name = format!("{lookup:?}").to_lowercase();
                if one.as_deref().is_some_and(|o| o != name) {
                    continue;
                }
                let fs = Textured {
                    tex: tex.bind(&sampler),
                    lookup,
                };
                let c0 = cpu_seconds();
                for _ in 0..frames {
                    pool.install(|| draw(&mut target, &st, &tvs, &fs, &quad, &idx).expect("draw"));
                }
                let cpu = (cpu_seconds() - c0) / frames as f64;
                let texels = if rgba8 { "rgba8" } else { "f32" };
                eprintln!(
                    "tex {texels:5} {lookup:?}: {:.1} ms CPU per frame, {:.1} ns/px",
                    1e3 * cpu,
                    1e9 * cpu / f64::from(w * h)
                );
            }
        }
    }
}
