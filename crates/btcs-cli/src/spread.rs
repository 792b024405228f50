//! Where the independent runs of a sweep or a Monte Carlo are computed: on this process's
//! threads, or (feature `mpi`) on every rank of an MPI job through `crate::cluster`. Either
//! way the results come back in their order, so the files are the same.

use btcs::opt::evaluator::Done;
use rayon::prelude::*;
use serde::Serialize;
use serde::de::DeserializeOwned;

/// Computes run k (0-based) of a command: the same closure on every rank.
pub type Run<'a, T> = &'a (dyn Fn(usize) -> Result<T, String> + Sync);

/// Where runs are computed.
pub enum Spread<'a> {
    /// On this many threads of this process (0: one per core).
    Threads(usize),
    /// On every rank of an MPI job (this is rank 0).
    #[cfg(feature = "mpi")]
    Ranks(&'a std::cell::RefCell<crate::cluster::Master>),
    /// Holds the lifetime in a build without MPI; it cannot be constructed.
    #[doc(hidden)]
    #[cfg(not(feature = "mpi"))]
    _Unused(std::marker::PhantomData<&'a ()>, std::convert::Infallible),
}

impl Spread<'_> {
    /// Runs `0..n` of `run`, in order, calling `done(k, n)` as each completes; the first error
    /// in run order, if any.
    pub fn map<T>(&self, n: usize, run: Run<T>, done: Done) -> Result<Vec<T>, String>
    where
        T: Serialize + DeserializeOwned + Send,
    {
        match self {
            Spread::Threads(jobs) => {
                let pool =
                    rayon::ThreadPoolBuilder::new().num_threads(*jobs).build().map_err(|e| e.to_string())?;
                let finished = std::sync::atomic::AtomicUsize::new(0);
                let results: Vec<Result<T, String>> = pool.install(|| {
                    (0..n)
                        .into_par_iter()
                        .map(|k| {
                            let r = run(k);
                            done(finished.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1, n);
                            r
                        })
                        .collect()
                });
                results.into_iter().collect()
            }
            #[cfg(feature = "mpi")]
            Spread::Ranks(master) => {
                let inputs: Vec<Vec<f64>> = (0..n).map(|k| vec![k as f64]).collect();
                let task = task_bytes(run);
                let bytes = master.borrow_mut().map(&inputs, &task, done);
                bytes
                    .iter()
                    .map(|b| {
                        serde_json::from_slice::<Result<T, String>>(b)
                            .map_err(|e| format!("a result from another rank cannot be read: {e}"))?
                    })
                    .collect()
            }
            #[cfg(not(feature = "mpi"))]
            Spread::_Unused(_, never) => match *never {},
        }
    }
}

/// `run` as the byte-level task every rank computes: item `[k]` gives run k's result as JSON.
pub fn task_bytes<'a, T: Serialize>(run: Run<'a, T>) -> impl Fn(&[f64]) -> Vec<u8> + Sync + 'a {
    move |input: &[f64]| {
        let k = input.first().map_or(usize::MAX, |&k| k as usize);
        let result = run(k);
        // A run's result is numbers and names: it serialises.
        serde_json::to_vec(&result).unwrap_or_default()
    }
}

/// Serde for a run's criteria between ranks: as in `summary.json` but with each value as its
/// bit pattern, so that a NaN or an infinity (which JSON writes as `null`) comes back as it
/// went (`#[serde(with = "crate::spread::criteria_wire")]`).
pub mod criteria_wire {
    use btcs::pipeline::CriterionValue;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    #[derive(Serialize, Deserialize)]
    struct Wire {
        name: String,
        bits: u64,
        unit: String,
        limits: btcs::criteria::Limits,
        kind: String,
        basis: btcs::criteria::Basis,
    }

    /// Serialises the criteria.
    pub fn serialize<S: Serializer>(v: &[CriterionValue], s: S) -> Result<S::Ok, S::Error> {
        let wire: Vec<Wire> = v
            .iter()
            .map(|c| Wire {
                name: c.name.clone(),
                bits: c.value.to_bits(),
                unit: c.unit.clone(),
                limits: c.limits,
                kind: c.kind.clone(),
                basis: c.basis.clone(),
            })
            .collect();
        wire.serialize(s)
    }

    /// Deserialises the criteria.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<CriterionValue>, D::Error> {
        Ok(Vec::<Wire>::deserialize(d)?
            .into_iter()
            .map(|w| CriterionValue {
                name: w.name,
                value: f64::from_bits(w.bits),
                unit: w.unit,
                limits: w.limits,
                kind: w.kind,
                basis: w.basis,
            })
            .collect())
    }
}
