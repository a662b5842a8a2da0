//! Controller links: one trait for reading joint snapshots and writing user frames.
