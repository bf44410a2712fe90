//! Model B placeholder during development.
pub const SWEEP_OUTPUTS: &[&str] = &[];
pub fn sweep_outputs(
    _ob: &toml::Table,
    _t: &crate::tire::Tire,
    _s: &crate::loading::LoadSolver,
    _c: &crate::contact::Contact,
) -> anyhow::Result<Vec<f64>> {
    anyhow::bail!("not yet")
}
