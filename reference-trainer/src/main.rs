use clap::Parser;
use rmrl_gts_trainer::cli::{Cli, run};

#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() {
    if let Err(e) = run(Cli::parse()) {
        eprintln!("rmrl-gts: {e}");
        std::process::exit(1);
    }
}
