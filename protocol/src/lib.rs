//! Wire types and service names shared by the coordinator and its evaluators.
//!
//! Everything that crosses a process boundary lives here and nothing else:
//! `#[repr(C)]`, fixed-size, `ZeroCopySend` request and result types, the wire
//! version checked when an evaluator joins a run, and the iceoryx2 service
//! names of a run. No physics, no search.
