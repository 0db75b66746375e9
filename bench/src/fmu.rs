//! The benchmarks of the packaged FMU through its C ABI (`src/bin/fmu_bench.rs`): one
//! module per section of its output, beside the C ABI, the problems and the allocator.

pub mod abi;
pub mod allocations;
pub mod allocator;
pub mod c_abi;
pub mod initialization;
pub mod port;
pub mod problem;
pub mod throughput;
pub mod time_split;
