//! Tokens of the `.loop` language (being written on its own branch).
