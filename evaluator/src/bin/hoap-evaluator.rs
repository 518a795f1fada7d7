//! hoap-evaluator: the worker process of an evaluation pool. Started by
//! `hoap-evo`; not meant to be run by hand.

fn main() {
    eprintln!("hoap-evaluator: not yet wired to a pool");
    std::process::exit(2);
}
