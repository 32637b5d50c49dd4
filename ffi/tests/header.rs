//! The checked-in `include/rmrl_gts.h` must be exactly what cbindgen makes of
//! `ffi/src/lib.rs` now. `RMRL_GTS_BLESS_HEADER=1` rewrites it.

use std::path::Path;

#[test]
fn checked_in_header_matches_cbindgen_output() {
    let crate_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(crate_dir.join("cbindgen.toml")).expect("cbindgen.toml");
    let mut generated = Vec::new();
    cbindgen::Builder::new().with_crate(crate_dir).with_config(config).generate().expect("cbindgen failed").write(&mut generated);
    let generated = String::from_utf8(generated).unwrap();
    let path = crate_dir.join("../include/rmrl_gts.h");
    if std::env::var_os("RMRL_GTS_BLESS_HEADER").is_some() {
        std::fs::write(&path, &generated).unwrap();
    }
    let checked_in = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(checked_in == generated, "include/rmrl_gts.h is stale: run RMRL_GTS_BLESS_HEADER=1 cargo test -p rmrl-gts-ffi --test header");
}
