//! Work counters of the integrator.

crate::codec_struct! {
    /// Cumulative work counters (plain data, part of the integrator state; they
    /// survive [`Radau5::reset`](super::Radau5::reset) and are serialized with it).
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
    pub struct Statistics {
        /// Accepted steps.
        pub accepted_steps: u64,
        /// Rejected step attempts: failed error tests, Newton failures, singular
        /// iteration matrices and non-finite right-hand sides.
        pub rejected_steps: u64,
        /// Right-hand-side evaluations, including those spent on finite-difference
        /// Jacobians and on the choice of the first step.
        pub rhs_evaluations: u64,
        /// Jacobian evaluations (analytic or finite-difference).
        pub jacobian_evaluations: u64,
        /// LU factorizations; the real and the complex factorization of one
        /// iteration matrix count as one.
        pub lu_factorizations: u64,
        /// Simplified Newton iterations (each costs three right-hand sides and one
        /// real plus one complex back substitution).
        pub newton_iterations: u64,
        /// Real or complex factorizations that fell back to dense LU with partial
        /// pivoting although the Jacobian's structure is known (the sparse
        /// factorization's diagonal pivots were zero or cancelled).
        pub dense_fallbacks: u64,
    }
}
