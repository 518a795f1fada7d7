//! The iceoryx2 worker loop of the hoap-evaluator binary: join a run, announce, wait for jobs, evaluate, answer.
