//! rayme's integration tests, in one binary so that they link once: each module is one area
//! (closed-form renders, loaders, hostile files, the CLI, backends...), `common` their helpers.

mod common;

mod alpha_and_sides;
mod area_lights;
mod backends;
mod bad_input;
mod compressed_gltf;
mod denoise;
mod depth_of_field;
mod distributed;
mod environment;
mod exporter_files;
mod frames;
mod gallery;
mod glossy;
mod gpu_instancing;
mod hostile_files;
mod images;
mod loaders;
mod materials;
mod obj_maps;
mod profile;
mod progressive;
mod render;
mod sky;
mod soft_shadows;
mod stability;
mod trace;
mod viewer;
mod whitted;
