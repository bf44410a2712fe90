//! `tiresweep tires`: the embedded tires.

use crate::model::tire::{self, Tire};
use crate::model::units::{self, Dim};
use crate::report::output;
use anyhow::{Context, Result};

pub fn tires() -> Result<()> {
    let mut s = String::new();
    for (name, text) in tire::EMBEDDED {
        let t = Tire::from_toml_str(text).context(name.to_string())?;
        s += &format!(
            "{name:<18} {} plies, crown angle {:.1} deg, {:.1} psi\n",
            t.plies.count,
            t.plies.crown_angle.to_degrees(),
            units::to_unit(t.pressure, Dim::Pressure, "psi")
        );
    }
    output::print(&s)?;
    Ok(())
}
