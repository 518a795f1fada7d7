//! End-to-end tests of hoap-evo live in tests/tests/; this library holds their helpers.
