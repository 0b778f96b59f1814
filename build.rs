//! Gives every binary, test and example of the package an rpath to MuJoCo's shared library, so
//! they run from any directory without `LD_LIBRARY_PATH`. Shared by the `wbc` and `wbc-player`
//! packages (`build = "../build.rs"`). Cargo hands us an absolute `MUJOCO_DYNAMIC_LINK_DIR`
//! (`.cargo/config.toml` sets it with `relative = true`).
fn main() {
    println!("cargo::rerun-if-env-changed=MUJOCO_DYNAMIC_LINK_DIR");
    if let Ok(dir) = std::env::var("MUJOCO_DYNAMIC_LINK_DIR") {
        println!("cargo::rustc-link-arg=-Wl,-rpath,{dir}");
    }
}
