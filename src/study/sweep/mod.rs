//! Design sweeps: sweep files, design spaces, batched parallel evaluation in
//! stages, resumable output, shards and their merge.
//!
//! Imports run down this list: outputs -> list -> spec -> space -> table -> reasons
//! -> tally -> front -> folder -> stages -> run -> merge, pick, refine,
//! sensitivity (docs/architecture.md).

pub mod batch;
pub mod evaluate;
pub mod factored;
pub mod folder;
pub mod front;
pub mod list;
pub mod merge;
pub mod outputs;
pub mod pick;
pub mod reasons;
pub mod refine;
pub mod run;
pub mod sensitivity;
pub mod space;
pub mod spec;
pub mod stages;
pub mod table;
pub mod tally;

pub use merge::merge;
pub use spec::{load_folder_spec, load_spec};
