//! The subcommands that run the FE tire and soil tests: `test`, `calibrate`, `tire-info`
//! ([`tire`]); `regenerate` and `report` are in [`crate::pipeline::cli`].

pub mod tire;
