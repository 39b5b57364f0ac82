//! The base parameters of a robot as the code generator takes them: sdem-num finds
//! them numerically ([`sdem_num::identify::BaseParameters`]) and [`base_map`] turns
//! them into sdem-codegen's plain [`BaseMap`], so that `sdem build` (and a build script
//! through [`NumericBase`]) can generate the base regressor and the `runtime-base`
//! dynamics.
//!
//! ```
//! use sdem_codegen::Builder;
//! let mut builder = Builder::new();
//! builder.base_parameters(sdem::base::NumericBase);
//! ```

use sdem_codegen::base::{BaseMap, BaseParameterSource, SourceError};
use sdem_dynamics::Robot;
use sdem_num::identify::{BaseParameters, IdentifyError};

/// The [`BaseMap`] of found base parameters.
pub fn map_of(base: &BaseParameters) -> BaseMap {
    let k = base.combination();
    BaseMap {
        independent: base.independent().to_vec(),
        combination: (0..k.nrows())
            .flat_map(|r| (0..k.ncols()).map(move |c| k[(r, c)]))
            .collect(),
        standard: base.standard_count(),
        expressions: (0..base.count()).map(|i| base.expression(i)).collect(),
    }
}

/// The base parameters of `robot`, found numerically, as a [`BaseMap`].
pub fn base_map(robot: &Robot) -> Result<BaseMap, IdentifyError> {
    Ok(map_of(&BaseParameters::find(robot)?))
}

/// [`base_map`] as a [`BaseParameterSource`] for [`sdem_codegen::Builder::base_parameters`].
#[derive(Clone, Copy, Debug, Default)]
pub struct NumericBase;

impl BaseParameterSource for NumericBase {
    fn base_map(&self, robot: &Robot) -> Result<BaseMap, SourceError> {
        Ok(base_map(robot)?)
    }
}
