//! What a model provides: its identity, its variable table and its physics.

use crate::logger::Logger;
use crate::snapshot::{Reader, Writer};
use crate::store::Store;
use crate::variables::Group;

/// Static description of an FMU.
#[derive(Debug, Clone, Copy)]
pub struct ModelInfo {
    /// modelName and modelIdentifier (also the shared-library name).
    pub name: &'static str,
    /// The GUID (fmi2Instantiate rejects any other).
    pub guid: &'static str,
    /// One-line description.
    pub description: &'static str,
    /// Version string of the model.
    pub version: &'static str,
    /// Default experiment (start, stop, step), if any.
    pub default_experiment: Option<(f64, f64, f64)>,
    /// Extra log categories (name, description).
    pub log_categories: &'static [(&'static str, &'static str)],
}

/// A co-simulation model: the only thing an FMU crate implements.
///
/// The layer owns the variable values ([`Store`]); the model reads parameters and inputs
/// from it and writes outputs into it. A step that returns an error must leave the model
/// unchanged (the layer keeps the time and the store).
pub trait Model: Clone + Sized + 'static {
    /// Identity of the FMU.
    const INFO: ModelInfo;
    /// The variable table.
    fn variables() -> &'static [Group];
    /// A model before any parameter is applied.
    fn new() -> Self;
    /// Validates the parameters and computes the outputs at the start time; called in
    /// initialization mode (when the master reads values after setting some) and at
    /// fmi2ExitInitializationMode. Errors name the offending parameter.
    fn prepare(&mut self, vars: &mut Store, log: &Logger, start_time: f64) -> Result<(), String>;
    /// Advances from t to t + h (h > 0, checked by the layer).
    fn do_step(&mut self, vars: &mut Store, log: &Logger, t: f64, h: f64) -> Result<(), String>;
    /// fmi2Terminate (and fmi2FreeInstance of a running instance): flush, close.
    fn terminate(&mut self, _vars: &mut Store, _log: &Logger) {}
    /// Writes the dynamic state (everything `do_step` changes besides the store).
    fn save(&self, w: &mut Writer);
    /// Reads what [`Model::save`] wrote.
    fn load(&mut self, r: &mut Reader) -> Result<(), String>;
}
