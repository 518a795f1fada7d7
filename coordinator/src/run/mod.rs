//! Runs: configuration, checkpoints, the run directory, plots and progress; observers of the search core.
