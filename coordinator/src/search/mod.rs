//! The search core: problems, operators, GA, MOGA, NSGA-II and the island model. No I/O.
