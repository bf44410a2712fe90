//! What a person reads, layer 5 (docs/architecture.md): result tables and
//! JSON ([`output`]) and the plots ([`plot`]).

pub mod columns;
pub mod output;
pub mod plot;
