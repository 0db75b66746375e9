//! The closed-loop landing rollout of `cosim/master.py` with the compiled brake compiled, for
//! the campaigns: in rig coupling ([`rollout`]) and through the valve's port ([`port`]); the
//! valve FMU and the brake FMU loaded once through the `fmi` crate, instantiated afresh for
//! every run; the anti-skid law of `cosim/antiskid_law.py` ported ([`antiskid`]); the
//! campaign's figures of each run ([`metrics`]). The binary `brake-rollout` (src/main.rs)
//! reads runs as JSON lines and writes rows.

pub mod antiskid;
pub mod fmu;
pub mod metrics;
pub mod port;
pub mod rollout;
