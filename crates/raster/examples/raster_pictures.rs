//! Runs the xtask picture writer (`xtask/src/raster_pictures.rs`) from this crate, so that it
//! is compiled and checked with the crate: `cargo run -p infographe-raster --example
//! raster_pictures -- DIR`.

#[path = "../../../xtask/src/raster_pictures.rs"]
mod raster_pictures;

fn main() -> anyhow::Result<()> {
    let dir = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "target/raster-pictures".into());
    raster_pictures::run(std::path::Path::new(&dir))
}
