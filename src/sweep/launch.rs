//! Whether this process is one of several started by an MPI launcher (`mpirun`, `mpiexec`,
//! `srun`), read from the environment the launcher sets, so that a build without MPI can
//! refuse to run N copies of one sweep into one folder, and a build with it knows to start
//! MPI.

/// The launchers' variables: Open MPI's `mpirun`, MPICH's (Hydra) `mpiexec` and Slurm's
/// `srun --mpi=pmi2` (world size, rank), and PMIx (`srun --mpi=pmix`: rank only).
const VARIABLES: [(&str, &str); 3] = [
    ("OMPI_COMM_WORLD_SIZE", "OMPI_COMM_WORLD_RANK"),
    ("PMI_SIZE", "PMI_RANK"),
    ("", "PMIX_RANK"),
];

/// An MPI launch seen in the environment.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Launch {
    /// The variables it was seen by, as set ("OMPI_COMM_WORLD_SIZE=3").
    pub seen: String,
    /// World size, when the launcher says it.
    pub size: Option<usize>,
    /// This process's rank, when the launcher says it.
    pub rank: Option<usize>,
}

impl Launch {
    /// Whether this process is one of several (world size above 1, or a rank above 0).
    pub fn is_parallel(&self) -> bool {
        self.size.is_some_and(|n| n > 1) || self.rank.is_some_and(|r| r > 0)
    }
}

/// The MPI launch this process belongs to, if any (from the first launcher whose variables
/// are set).
pub fn detect() -> Option<Launch> {
    detect_in(|k| std::env::var(k).ok())
}

/// [`detect`] over any environment.
pub fn detect_in(var: impl Fn(&str) -> Option<String>) -> Option<Launch> {
    VARIABLES.iter().find_map(|(size_var, rank_var)| {
        let size = (!size_var.is_empty()).then(|| var(size_var)).flatten();
        let rank = var(rank_var);
        if size.is_none() && rank.is_none() {
            return None;
        }
        let seen = [(size_var, &size), (rank_var, &rank)]
            .iter()
            .filter_map(|(k, v)| v.as_ref().map(|v| format!("{k}={v}")))
            .collect::<Vec<_>>()
            .join(" ");
        Some(Launch {
            seen,
            size: size.and_then(|s| s.trim().parse().ok()),
            rank: rank.and_then(|r| r.trim().parse().ok()),
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env<'a>(pairs: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<String> + 'a {
        move |k| {
            pairs
                .iter()
                .find(|(n, _)| *n == k)
                .map(|(_, v)| v.to_string())
        }
    }

    #[test]
    fn launchers_are_recognised_by_their_variables() {
        assert_eq!(detect_in(env(&[("PATH", "/bin")])), None);
        let open_mpi = detect_in(env(&[
            ("OMPI_COMM_WORLD_SIZE", "3"),
            ("OMPI_COMM_WORLD_RANK", "0"),
        ]))
        .unwrap();
        assert_eq!((open_mpi.size, open_mpi.rank), (Some(3), Some(0)));
        assert!(open_mpi.is_parallel());
        assert_eq!(
            open_mpi.seen,
            "OMPI_COMM_WORLD_SIZE=3 OMPI_COMM_WORLD_RANK=0"
        );
        // mpirun -n 1: a launch, not a parallel one.
        let one = detect_in(env(&[("PMI_SIZE", "1"), ("PMI_RANK", "0")])).unwrap();
        assert!(!one.is_parallel());
        // PMIx gives only the rank: every rank but 0 knows it is one of several.
        let pmix = detect_in(env(&[("PMIX_RANK", "2")])).unwrap();
        assert_eq!((pmix.size, pmix.rank), (None, Some(2)));
        assert!(pmix.is_parallel());
        assert!(!detect_in(env(&[("PMIX_RANK", "0")])).unwrap().is_parallel());
    }
}
