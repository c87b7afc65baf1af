//! infographe-raster: the course's rasterization pipeline, from vertices to pixels.
