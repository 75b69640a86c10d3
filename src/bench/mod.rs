//! Benchmarks behind `rayme bench` (ray throughput against raw Embree) and `rayme bench-frame`
//! (whole-frame render time, variants side by side).

pub mod frame;
pub mod plot;
pub mod quality;
mod rays;

pub use rays::*;
