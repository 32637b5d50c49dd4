use clap::Parser;
use rmrl_gts_trainer::cli::{Cli, run};

#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() {
    if let Err(e) = run(Cli::parse()) {
        // One line, whatever the source: some parsers' messages span several.
        let text = e.to_string();
        let line: Vec<&str> = text.lines().map(str::trim).filter(|l| !l.is_empty()).collect();
        eprintln!("rmrl-gts: {}", line.join(" "));
        std::process::exit(1);
    }
}
