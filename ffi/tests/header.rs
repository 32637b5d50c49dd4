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

#[test]
fn each_status_in_the_header_carries_its_message() {
    // The enum's values as cbindgen writes them: "  // message" then "  RMRL_GTS_X = code,".
    let header = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../include/rmrl_gts.h")).unwrap();
    let body = header.split("enum RmrlGtsStatus").nth(1).and_then(|s| s.split("};").next()).expect("the status enum");
    let lines: Vec<&str> = body.lines().map(str::trim).collect();
    let mut checked = 0;
    for pair in lines.windows(2) {
        let (Some(comment), Some((name, code))) = (pair[0].strip_prefix("// "), pair[1].trim_end_matches(',').split_once(" = ")) else {
            continue;
        };
        let code: i32 = code.parse().unwrap_or_else(|_| panic!("{name}: code {code}"));
        // SAFETY: rmrl_gts_status_str returns a static NUL-terminated string for every code.
        let message = unsafe { std::ffi::CStr::from_ptr(rmrl_gts::rmrl_gts_status_str(code)) }.to_str().unwrap();
        assert_eq!(comment, message, "{name}");
        checked += 1;
    }
    assert_eq!(checked, 33, "4 ABI statuses and the core's 29 errors");
}

#[test]
fn the_header_version_macros_are_cargos_and_the_librarys() {
    let header = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../include/rmrl_gts.h")).unwrap();
    let define = |name: &str| -> String {
        let prefix = format!("#define {name} ");
        header.lines().find_map(|l| l.strip_prefix(&prefix)).unwrap_or_else(|| panic!("{name} is not defined")).trim().to_string()
    };
    assert_eq!(define("RMRL_GTS_VERSION_MAJOR"), env!("CARGO_PKG_VERSION_MAJOR"));
    assert_eq!(define("RMRL_GTS_VERSION_MINOR"), env!("CARGO_PKG_VERSION_MINOR"));
    assert_eq!(define("RMRL_GTS_VERSION_PATCH"), env!("CARGO_PKG_VERSION_PATCH"));
    assert_eq!(define("RMRL_GTS_VERSION_STRING"), format!("\"{}\"", env!("CARGO_PKG_VERSION")));
    // SAFETY: rmrl_gts_version returns a static NUL-terminated string.
    let library = unsafe { std::ffi::CStr::from_ptr(rmrl_gts::rmrl_gts_version()) }.to_str().unwrap();
    assert_eq!(library, env!("CARGO_PKG_VERSION"));
}
