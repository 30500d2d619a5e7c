//! The `.loop` parser (being written on its own branch).
