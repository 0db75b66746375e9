//! Radau5's evolving memory, each field declared once ([`codec_struct!`](crate::codec_struct)
//! gives it its bytes, the derives its copy and comparison), and the integrator as bytes
//! (fmi2SerializeFMUstate) and back.

use super::*;

/// What the integrator knows of its Jacobian and of the iteration matrices' factors.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Linearization {
    /// To be evaluated (and the iteration matrices factored) before the next step.
    Stale,
    /// Evaluated at an earlier point and kept, because Newton contracted fast with it;
    /// factored for step size `h` if `Some(h)`.
    Kept(Option<f64>),
    /// Evaluated at the current point (no step accepted since); factored for `h` if
    /// `Some(h)`.
    Fresh(Option<f64>),
}

impl Linearization {
    /// The step size the iteration matrices are factored for, if they are.
    pub(super) fn factored_for(self) -> Option<f64> {
        match self {
            Linearization::Stale => None,
            Linearization::Kept(h) | Linearization::Fresh(h) => h,
        }
    }

    /// The same Jacobian with factors for `h` (`None`: none usable).
    pub(super) fn with_factors(self, h: Option<f64>) -> Self {
        match self {
            Linearization::Stale => Linearization::Stale,
            Linearization::Kept(_) => Linearization::Kept(h),
            Linearization::Fresh(_) => Linearization::Fresh(h),
        }
    }

    /// The Jacobian, if there is one, now belongs to an earlier point.
    pub(super) fn aged(self) -> Self {
        match self {
            Linearization::Fresh(h) => Linearization::Kept(h),
            other => other,
        }
    }
}

impl Codec for Linearization {
    fn put(&self, out: &mut Vec<u8>) {
        let tag = match self {
            Linearization::Stale => 0,
            Linearization::Kept(_) => 1,
            Linearization::Fresh(_) => 2,
        };
        out.put_u8(tag);
        if !matches!(self, Linearization::Stale) {
            self.factored_for().put(out);
        }
    }
    fn get(r: &mut Reader<'_>) -> Result<Self, String> {
        match r.u8()? {
            0 => Ok(Linearization::Stale),
            1 => Ok(Linearization::Kept(Codec::get(r)?)),
            2 => Ok(Linearization::Fresh(Codec::get(r)?)),
            b => Err(format!("solver state: invalid Jacobian status {b}")),
        }
    }
}

/// What is known at the cached point (`Memory::t`, `Memory::x`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Cached {
    /// Nothing: the next call takes the caller's point.
    Nothing,
    /// The state; its right-hand side is to be evaluated (it changed at this point).
    State,
    /// The state and its right-hand side `Memory::f`.
    StateAndRhs,
}

impl Codec for Cached {
    fn put(&self, out: &mut Vec<u8>) {
        out.put_u8(*self as u8);
    }
    fn get(r: &mut Reader<'_>) -> Result<Self, String> {
        match r.u8()? {
            0 => Ok(Cached::Nothing),
            1 => Ok(Cached::State),
            2 => Ok(Cached::StateAndRhs),
            b => Err(format!("solver state: invalid point status {b}")),
        }
    }
}

crate::codec_struct! {
    /// An accepted step, as Gustafsson's predictive controller remembers it.
    #[derive(Clone, Copy, Debug, PartialEq)]
    pub(super) struct AcceptedStep {
        /// Its size.
        pub h: f64,
        /// Its error estimate (at least 1e-2).
        pub err: f64,
    }
}

crate::codec_struct! {
    /// The simplified Newton iteration's memory from one step to the next (Hairer's
    /// THETA and FACCON).
    #[derive(Clone, Copy, Debug, PartialEq)]
    pub(super) struct Contraction {
        /// Contraction factor of the last iteration (decides Jacobian reuse).
        pub theta: f64,
        /// theta / (1 - theta) of the last converged iteration: the factor from the last
        /// increment to the remaining error, carried as the next step's first estimate.
        pub faccon: f64,
    }
}

crate::codec_struct! {
    /// Step-size control, point and linearization status: all that
    /// [`Radau5::reset`] restarts.
    #[derive(Clone, Copy, Debug, PartialEq)]
    pub(super) struct Control {
        /// Proposed next step size; 0 means "choose automatically".
        pub h: f64,
        /// The last accepted step, for Gustafsson's predictive controller (dropped at
        /// discontinuities).
        pub predictor: Option<AcceptedStep>,
        /// No step accepted since construction or reset.
        pub before_first_step: bool,
        /// The previous step attempt was rejected.
        pub after_rejection: bool,
        /// No step accepted since the last discontinuity.
        pub after_discontinuity: bool,
        /// The first step accepted after the last discontinuity (0: none yet).
        pub h_after_discontinuity: f64,
        /// An input jump was carried (`Radau5::jump`) and no step accepted since: the
        /// error estimate is refined as at a first step.
        pub after_jump: bool,
        /// The step size the error control asked for after the first step accepted after
        /// the last carried jump (0: none yet): where the next carried jump starts.
        pub h_after_jump: f64,
        /// What is known at the cached point.
        pub point: Cached,
        /// Size of the last accepted step, if its collocation polynomial (the dense
        /// output, `Memory::cont`) belongs to the cached point.
        pub dense_output: Option<f64>,
        /// The Newton iteration's contraction.
        pub newton: Contraction,
        /// The Jacobian and the factors.
        pub linearization: Linearization,
    }
}

impl Control {
    /// The memory of an integrator that has taken no step, with first step proposal `h`.
    pub(super) fn start(h: f64) -> Self {
        Control {
            h,
            predictor: None,
            before_first_step: true,
            after_rejection: false,
            after_discontinuity: false,
            h_after_discontinuity: 0.0,
            after_jump: false,
            h_after_jump: 0.0,
            point: Cached::Nothing,
            dense_output: None,
            newton: Contraction { theta: 0.0, faccon: 1.0 },
            linearization: Linearization::Stale,
        }
    }

    /// Every step size finite and non-negative, every other number finite.
    fn is_valid(&self) -> bool {
        let sizes = [
            Some(self.h),
            Some(self.h_after_discontinuity),
            Some(self.h_after_jump),
            self.dense_output,
            self.linearization.factored_for(),
        ];
        let predictor = self.predictor.map_or([0.0; 2], |p| [p.h, p.err]);
        let others = [self.newton.theta, self.newton.faccon].into_iter().chain(predictor);
        sizes.into_iter().flatten().all(|h| h.is_finite() && h >= 0.0) && others.into_iter().all(f64::is_finite)
    }
}

crate::codec_struct! {
    /// The cached point, the dense output and the counters: the integrator's memory that
    /// [`Radau5::reset`] keeps (allocated once, in [`Radau5::new`]).
    #[derive(Clone, Debug, PartialEq)]
    pub(super) struct Memory {
        /// Time of the cached point.
        pub t: f64,
        /// State at the cached point.
        pub x: Vec<f64>,
        /// Its right-hand side `f(t, x)` (see `Control::point`).
        pub f: Vec<f64>,
        /// Dense output: divided differences of the last step's collocation polynomial
        /// (`3 n`), relative to the cached point, in units of that step's size.
        pub cont: Vec<f64>,
        /// Work counters.
        pub stats: Statistics,
    }
}

impl Memory {
    /// Storage for `n` states.
    pub(super) fn new(n: usize) -> Self {
        Memory { t: 0.0, x: vec![0.0; n], f: vec![0.0; n], cont: vec![0.0; 3 * n], stats: Statistics::default() }
    }
}

impl Radau5 {
    /// Append the complete integrator memory (little-endian) to `out`.
    ///
    /// Together with the caller's `t` and `x` this is everything needed to
    /// continue bit-identically; [`decode`](Self::decode) reads it back.
    pub fn encode(&self, out: &mut Vec<u8>) {
        out.put_u64(self.n as u64);
        encode_options(&self.options, out);
        self.ctl.put(out);
        self.mem.put(out);
        if self.pattern_mask.is_empty() {
            out.put_f64s(&self.jac);
        } else {
            // With a declared structure every other entry is zero.
            for (v, _) in self.jac.iter().zip(&self.pattern_mask).filter(|(_, &k)| k) {
                out.put_f64(*v);
            }
        }
        self.mats.encode(out);
    }

    /// Read an integrator written by [`encode`](Self::encode), advancing `bytes`
    /// past it. Checks lengths, flags, pivot indices and options, so corrupt
    /// input gives an error, not a panic or a huge allocation.
    pub fn decode(bytes: &mut &[u8]) -> Result<Self, String> {
        let mut r = Reader::new(bytes);
        let n64 = r.u64()?;
        let n = usize::try_from(n64).map_err(|_| "solver state: dimension too large".to_string())?;
        // The state and its derivative alone take 16 n bytes: refuse dimensions the
        // input can not hold (before anything of that size is allocated).
        let need = n.checked_mul(16);
        if need.is_none_or(|need| need > r.remaining()) && n > 0 {
            return Err(format!("solver state truncated or corrupt (dimension {n64})"));
        }
        let options = decode_options(&mut r, n)?;
        // Without a structure the Jacobian follows in 8 n^2 bytes. With one, only its
        // entries do; a corrupt dimension is then bounded by a pattern of at least n
        // entries (16 bytes each, read above) before Radau5::new allocates 32 n^2 bytes.
        let dense_jac = n.checked_mul(n).and_then(|v| v.checked_mul(8));
        let pattern_ok = options.jacobian_pattern.as_ref().is_some_and(|p| p.len() >= n);
        if !pattern_ok && dense_jac.is_none_or(|need| need > r.remaining()) && n > 0 {
            return Err(format!("solver state truncated or corrupt (dimension {n64})"));
        }
        let mut s = Radau5::new(n, options).map_err(|e| format!("solver state: {e}"))?;
        s.ctl = Control::get(&mut r)?;
        s.mem = Memory::get(&mut r)?;
        if (s.mem.x.len(), s.mem.f.len(), s.mem.cont.len()) != (n, n, 3 * n) {
            return Err(format!("solver state: vectors of the wrong length for dimension {n}"));
        }
        if s.pattern_mask.is_empty() {
            s.jac = r.f64s(n * n, "jacobian")?;
        } else {
            let entries = s.pattern_mask.iter().filter(|&&k| k).count();
            let mut values = r.f64s(entries, "jacobian")?.into_iter();
            for (v, &k) in s.jac.iter_mut().zip(&s.pattern_mask) {
                *v = if k { values.next().unwrap_or(0.0) } else { 0.0 };
            }
        }
        s.mats.decode(&mut r)?;
        if !s.ctl.is_valid() || !s.mem.t.is_finite() {
            return Err("solver state: invalid step-size data".to_string());
        }
        *bytes = r.rest();
        Ok(s)
    }
}

fn encode_options(o: &Options, out: &mut Vec<u8>) {
    out.put_f64(o.rtol);
    out.put_f64s(&o.atol);
    out.put_f64(o.h_init);
    out.put_f64(o.h_max);
    out.put_f64(o.h_min);
    out.put_u64(o.max_steps);
    out.put_f64(o.theta_jac);
    match &o.jacobian_pattern {
        None => out.put_bool(false),
        Some(p) => {
            out.put_bool(true);
            out.put_u64(p.len() as u64);
            for &(i, j) in p {
                out.put_indices(&[i, j]);
            }
        }
    }
}

fn decode_options(r: &mut Reader<'_>, n: usize) -> Result<Options, String> {
    let rtol = r.f64()?;
    let atol = r.f64s(n, "atol")?;
    let mut options = Options::with_atol(rtol, atol);
    options.h_init = r.f64()?;
    options.h_max = r.f64()?;
    options.h_min = r.f64()?;
    options.max_steps = r.u64()?;
    options.theta_jac = r.f64()?;
    if r.bool()? {
        let len = r.u64()?;
        // Each entry takes 16 bytes: refuse lengths the input can not hold.
        if len.checked_mul(16).is_none_or(|b| b > r.remaining() as u64) {
            return Err("solver state truncated or corrupt (pattern length)".to_string());
        }
        let mut p = Vec::with_capacity(len as usize);
        for _ in 0..len {
            let ij = r.indices(2, n, "pattern entry")?;
            p.push((ij[0], ij[1]));
        }
        options.jacobian_pattern = Some(p);
    }
    Ok(options)
}
