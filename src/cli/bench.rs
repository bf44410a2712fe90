//! `tiresweep bench`.

use super::args::*;
use crate::model::tire::{self};
use crate::model::units::Dim;
use crate::report::output;
use anyhow::Result;

#[derive(clap::Args, Debug)]
pub struct Args {
    #[arg(long, default_value = tire::DEFAULT_TIRE)]
    tire: String,
    #[arg(long, default_value = "1.0 in", allow_hyphen_values = true)]
    deflection: String,
    #[arg(long, default_value = "30", allow_hyphen_values = true)]
    repeat: String,
    /// Override a tire-file key: --set plies.crown_angle="38 deg" (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE", allow_hyphen_values = true)]
    set: Vec<String>,
}

pub fn run(a: Args) -> Result<()> {
    let Args {
        tire,
        deflection,
        repeat,
        set,
    } = a;
    let h = quantity("--deflection", &deflection, Dim::Length)?;
    let repeat = count("--repeat", &repeat)?;
    let t = load_tire_with(&tire, None, &set)?;
    let text =
        crate::study::phases::load_solve(&t, h, repeat).map_err(|e| blame("--deflection", e))?;
    output::print(&text)?;
    Ok(())
}
