//! The shared library carries the SONAME `librmrl_gts.so.MAJOR` on Linux, as
//! distributions require: a program linked against it records that name, so an
//! ABI-breaking release (a new major) is never loaded in its place.
fn main() {
    println!("cargo::rerun-if-changed=build.rs");
    if std::env::var("CARGO_CFG_TARGET_OS").as_deref() == Ok("linux") {
        let major = std::env::var("CARGO_PKG_VERSION_MAJOR").expect("cargo sets the package version");
        println!("cargo::rustc-cdylib-link-arg=-Wl,-soname,librmrl_gts.so.{major}");
    }
}
