//! `hoap-evo`: parse the command line, run the command, report.

use clap::Parser;
use hoap_coordinator::{cli::Cli, dispatch, init_logging};

fn main() {
    let cli = Cli::parse();
    init_logging(cli.verbose);
    if let Err(failure) = dispatch(&cli) {
        eprintln!("error: {failure}");
        std::process::exit(failure.exit_code());
    }
}
