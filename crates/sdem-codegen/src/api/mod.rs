//! The generation API: what every caller uses to make programs.
//!
//! - [`kinds`]: one table of function kinds (name, inputs, outputs, summary);
//!   [`catalogue`]: which kinds a robot has, and selection by name;
//! - [`options`]: [`Options`], one plain value holding every choice;
//! - [`routes`]: each kind's candidate lowerings, chosen among by the one
//!   [`crate::passes::keep_cheapest`]; [`compose`]: the lowerings made of others;
//! - [`driver`]: [`generate`], the only way programs are made (the
//!   [`crate::Builder`], `sdem build/eval/verify/simulate/view` and the
//!   in-process compiled model all call it).
//!
//! ```no_run
//! use sdem_codegen::api::{generate, Options};
//!
//! let robot = sdem_dynamics::model::load("robot.toml").unwrap();
//! let options = Options {
//!     friction: true,
//!     ..Options::functions(["inverse-dynamics", "mass_matrix"])
//! };
//! let (unit, report) = generate(&robot, &options).unwrap();
//! assert_eq!(unit.functions[0].program.name, "inverse_dynamics");
//! for r in &report.functions {
//!     println!("{r}");
//! }
//! ```

pub mod catalogue;
pub mod compose;
pub mod driver;
pub mod kinds;
pub mod options;
pub mod routes;
pub mod table;

pub use catalogue::{Catalogue, Kind};
pub use driver::{generate, Generated};
pub use options::{Budget, Method, Options, Parameters, ProgressFn};
pub use table::{legend, TABLE};
