//! Compiling the selected kinds into a [`Unit`]: each kind by its routes
//! ([`crate::api::routes::choose`]), with its summary.

use super::{Kind, RobotOutputs};
use crate::api::routes;
use crate::backend::{Unit, UnitFunction};
use crate::passes::{Pipeline, Report};
use crate::Result;

impl RobotOutputs {
    /// Optimises every selected function and collects them into a [`Unit`].
    ///
    /// Which derivation each function comes from follows [`RobotOutputs::method`]
    /// and the candidates of [`crate::api::routes`]: with [`super::Method::Auto`]
    /// (at `-O2`) every route that exists is made and the one with the lower
    /// [`crate::OpCounts::cost`] is kept; the report's `route` says which, its
    /// passes record every comparison.
    pub fn compile(&self, kinds: &[Kind], pipeline: &Pipeline) -> Result<(Unit, Vec<Report>)> {
        self.catalogue().check_names(kinds)?;
        let mut functions: Vec<UnitFunction> = Vec::new();
        let mut reports: Vec<Report> = Vec::new();
        for kind in kinds {
            let (program, report) = match kind {
                Kind::ForwardDynamicsDerivatives => {
                    // Reuse M and the inverse-dynamics derivatives when compiled already.
                    let done = |k: &Kind| {
                        kinds[..functions.len()]
                            .iter()
                            .position(|x| x == k)
                            .map(|i| (&functions[i], &reports[i]))
                    };
                    routes::forward_dynamics_derivatives(
                        self,
                        done(&Kind::MassMatrix),
                        done(&Kind::InverseDynamicsDerivatives),
                        pipeline,
                    )?
                }
                Kind::Floating(name) => routes::floating(self, name, pipeline)?,
                _ => routes::choose(self, kind, pipeline)?,
            };
            let takes_pi = program.inputs.iter().any(|i| i.name == "pi");
            let summary = self.summary_with_pi(kind, takes_pi);
            functions.push(UnitFunction { program, summary });
            reports.push(report);
        }
        Ok((
            Unit {
                robot: self.name.clone(),
                joints: self.joints.clone(),
                functions,
            },
            reports,
        ))
    }
}
