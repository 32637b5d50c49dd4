//! With the `mujoco` feature, binaries and tests find libmujoco.so.3.17.0 through
//! an rpath to MUJOCO_DYNAMIC_LINK_DIR (set by .cargo/config.toml): no LD_LIBRARY_PATH.
//! Every build also records the commit it was built from (`RMRL_GTS_COMMIT`,
//! for provenance.json): `git rev-parse HEAD`, `+dirty` when the trainer's or
//! the engine's tracked files differ from it, `unknown` outside a git checkout.
use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok().filter(|o| o.status.success())?;
    Some(String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn main() {
    println!("cargo::rerun-if-env-changed=MUJOCO_DYNAMIC_LINK_DIR");
    if std::env::var_os("CARGO_FEATURE_MUJOCO").is_some()
        && let Ok(dir) = std::env::var("MUJOCO_DYNAMIC_LINK_DIR")
    {
        println!("cargo::rustc-link-arg=-Wl,-rpath,{dir}");
    }
    let commit = match git(&["rev-parse", "HEAD"]) {
        Some(head) => {
            // The code only: results/ changes under a running campaign.
            let code = ["../Cargo.toml", "../Cargo.lock", "../core", "../reference-trainer"];
            let dirty = git(&[&["status", "--porcelain", "--untracked-files=no", "--"][..], &code].concat()).is_some_and(|s| !s.is_empty());
            if dirty { format!("{head}+dirty") } else { head }
        }
        None => "unknown".into(),
    };
    println!("cargo::rustc-env=RMRL_GTS_COMMIT={commit}");
    // A new commit, a staged change or an edit of the trainer's or the engine's sources.
    if let Some(git_dir) = git(&["rev-parse", "--absolute-git-dir"]) {
        for f in ["HEAD", "index", "packed-refs"] {
            println!("cargo::rerun-if-changed={git_dir}/{f}");
        }
        if let Some(head_ref) = git(&["symbolic-ref", "-q", "HEAD"]) {
            println!("cargo::rerun-if-changed={git_dir}/{head_ref}");
        }
    }
    for dir in ["src", "tests", "../core/src"] {
        println!("cargo::rerun-if-changed={dir}");
    }
}
