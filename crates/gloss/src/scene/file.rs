//! The scene file: TOML (or JSON with the same schema) → [`Scene`].
