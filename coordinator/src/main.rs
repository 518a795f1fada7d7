//! `hoap-evo`: parse the command line, run the command, report.

use clap::Parser;
use hoap_coordinator::{cli::Cli, commands, logging};

fn main() {
    let cli = Cli::parse();
    logging::init(cli.verbose);
    if let Err(failure) = commands::dispatch(&cli) {
        eprintln!("error: {failure}");
        std::process::exit(failure.exit_code());
    }
}
