//! With the `mujoco` feature, binaries and tests find libmujoco.so.3.17.0 through
//! an rpath to MUJOCO_DYNAMIC_LINK_DIR (set by .cargo/config.toml): no LD_LIBRARY_PATH.
fn main() {
    println!("cargo::rerun-if-env-changed=MUJOCO_DYNAMIC_LINK_DIR");
    if std::env::var_os("CARGO_FEATURE_MUJOCO").is_some()
        && let Ok(dir) = std::env::var("MUJOCO_DYNAMIC_LINK_DIR")
    {
        println!("cargo::rustc-link-arg=-Wl,-rpath,{dir}");
    }
}
