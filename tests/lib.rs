//! Workspace-level end-to-end tests for sdem; the tests live in `tests/tests/`.
