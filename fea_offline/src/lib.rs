//! `fea_offline`: the FE application. The command line (`verify`, `bench`, `check`, `test`,
//! `calibrate`, `tire-info`, `regenerate`, `report`, `provenance`) and the table pipeline that runs the
//! virtual tests of `fe_tire`, identifies the rigid ring parameters with `ring_model` and
//! writes the parameter tables and their report.
//!
//! - [`pipeline`]: `regenerate` (tests in parallel → identification → tables), `--reuse`,
//!   the table builder, the report, and the provenance that ties results to the code that
//!   made them;
//! - [`cli`]: the subcommands' arguments and their runs.

pub mod cli;
pub mod pipeline;
